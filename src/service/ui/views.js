// The dashboard's views. Each renders into `main` from the API alone and stops its timers when
// `signal` aborts (the route changed). DOM is built with `h`, never from HTML strings.
import { get, post, del } from "./api.js";
import { GroundMap, HemispherePolar, spectrumChart, trialsChart, parallelChart, paretoChart, painted, VIRIDIS, CIVIDIS, DIVERGING } from "./charts.js";

export function h(tag, attrs = {}, ...children) {
  const el = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (v == null || v === false) continue;
    if (k.startsWith("on")) el.addEventListener(k.slice(2), v);
    else if (k === "text") el.textContent = v;
    else el.setAttribute(k, v === true ? "" : v);
  }
  for (const c of children.flat()) if (c != null) el.append(c instanceof Node ? c : String(c));
  return el;
}

const fmt = (v, digits = 2) => (v == null || Number.isNaN(v) ? "–" : Number(v).toFixed(digits));

function table(caption, head, rows, numeric = []) {
  return h("table", {},
    h("caption", { text: caption }),
    h("thead", {}, h("tr", {}, head.map((c, i) => h("th", { scope: "col", class: numeric.includes(i) ? "num" : null, text: c })))),
    h("tbody", {}, rows.map((r) => h("tr", {}, r.map((c, i) => h("td", { class: numeric.includes(i) ? "num" : null }, c))))));
}

function csvLink(name, head, rows) {
  const text = [head.join(","), ...rows.map((r) => r.join(","))].join("\n");
  const url = URL.createObjectURL(new Blob([text], { type: "text/csv" }));
  return h("a", { href: url, download: name }, `Download ${name}`);
}

// A CSV built when it is asked for (a map of thousands of rows is not worth building per redraw).
function lazyCsvLink(name, head, rows) {
  const a = h("a", { href: "#", download: name }, `Download ${name}`);
  a.addEventListener("click", () => {
    const text = [head.join(","), ...rows().map((r) => r.join(","))].join("\n");
    if (a.dataset.url) URL.revokeObjectURL(a.dataset.url);
    a.dataset.url = URL.createObjectURL(new Blob([text], { type: "text/csv" }));
    a.href = a.dataset.url;
  });
  return a;
}

function jsonLink(name, value) {
  const url = URL.createObjectURL(new Blob([JSON.stringify(value, null, 2)], { type: "application/json" }));
  return h("a", { href: url, download: name }, `Download ${name}`);
}

function failure(main, e) {
  main.append(h("p", { class: "error", role: "alert" }, e.message || String(e)));
}

function every(ms, signal, f) {
  let timer = null;
  const tick = async () => {
    if (signal.aborted) return;
    const again = await f();
    if (again !== false && !signal.aborted) timer = setTimeout(tick, typeof ms === "function" ? ms() : ms);
  };
  signal.addEventListener("abort", () => clearTimeout(timer));
  tick();
}

// Cases ------------------------------------------------------------------------------------------

export async function cases(main) {
  main.append(h("h1", { text: "Cases" }));
  const { cases } = await get("/v1/cases");
  main.append(table("The shipped cases", ["case", "description", "kind", "rotors", "blades"],
    cases.map((c) => [h("a", { href: `#/cases/${c.name}` }, c.name), c.description, c.kind, c.rotors, c.blades]), [3, 4]));
}

export async function caseDetail(main, name) {
  const c = await get(`/v1/cases/${encodeURIComponent(name)}`);
  main.append(h("h1", { text: `Case ${c.name}` }), h("p", { text: c.description }),
    table("Summary", ["kind", "rotors", "blades per rotor"], [[c.kind, c.rotors, c.blades]], [1, 2]),
    h("p", {}, h("a", { href: `#/solutions?case=${encodeURIComponent(c.name)}` }, "Build a solution of this case")),
    h("h2", { text: "Case file (TOML)" }), h("pre", { tabindex: "0", "aria-label": "case file" }, c.toml));
}

// Solutions --------------------------------------------------------------------------------------

export async function solutions(main, _params, query) {
  main.append(h("h1", { text: "Solutions" }));
  const { cases } = await get("/v1/cases");
  const form = h("form", { class: "stack", "aria-label": "Build a solution" },
    h("label", { for: "s-case" }, "case"),
    h("select", { id: "s-case", name: "case" }, cases.map((c) => h("option", { value: c.name, selected: c.name === query.get("case") }, c.name))),
    h("label", { for: "s-spacing" }, "ground spacing [m]"),
    h("input", { id: "s-spacing", name: "spacing", type: "number", min: "5", max: "150", step: "any", value: query.get("spacing") || "5" }),
    h("span", { class: "hint" }, "5 m: the thesis grid, 91 × 61 observers"),
    h("label", { for: "s-hemisphere" }, "also the hemisphere"),
    h("input", { id: "s-hemisphere", name: "hemisphere", type: "checkbox" }),
    h("label", { for: "s-harmonics" }, "BPF harmonics [-]"),
    h("input", { id: "s-harmonics", name: "harmonics", type: "number", min: "1", max: "40", value: "20" }),
    h("label", { for: "s-model" }, "rotor model"),
    h("select", { id: "s-model", name: "model" }, h("option", { value: "bemt" }, "bemt (blade elements, seconds)"),
      h("option", { value: "vortex" }, "vortex (isolated free wakes, minutes)")),
    h("span"), h("button", { type: "submit" }, "Build"),
    h("p", { class: "error", role: "alert", id: "s-error" }));
  form.addEventListener("submit", async (ev) => {
    ev.preventDefault();
    const f = new FormData(form);
    const grids = [{ kind: "ground", spacing_m: Number(f.get("spacing")) }];
    if (f.get("hemisphere")) grids.push({ kind: "hemisphere", step_deg: 5 });
    try {
      const s = await post("/v1/solutions", { case: f.get("case"), grids, bpf_harmonics: Number(f.get("harmonics")), rotor_model: f.get("model") });
      location.hash = `#/solutions/${s.id}`;
    } catch (e) { form.querySelector("#s-error").textContent = e.message; }
  });
  main.append(h("h2", { text: "Build one" }), form, h("h2", { text: "Cached" }));
  const list = await get("/v1/solutions?page_size=100");
  main.append(table("Solutions, newest first", ["id", "case", "status", "created"],
    list.solutions.map((s) => [h("a", { href: `#/solutions/${s.id}` }, s.id.slice(0, 12)), s.case,
      h("span", { class: `status-${s.status}` }, s.status), new Date(s.created_at_ms).toISOString()])));
}

export async function solution(main, { id }, _query, signal) {
  main.append(h("h1", { text: `Solution ${id.slice(0, 12)}` }));
  const status = h("p", { role: "status" });
  const body = h("div");
  main.append(status, body);
  const started = Date.now();
  every(1000, signal, async () => {
    const s = await get(`/v1/solutions/${id}`);
    status.replaceChildren(`case ${s.case}: `, h("span", { class: `status-${s.status}` }, s.status),
      s.status === "building" ? ` (${Math.round((Date.now() - started) / 1000)} s)` : "");
    if (s.status === "building") return true;
    body.replaceChildren();
    if (s.error) body.append(h("p", { class: "error" }, s.error));
    if (s.summary) renderSummary(body, s);
    return false;
  });
}

function renderSummary(body, s) {
  const t = s.summary.trim;
  body.append(
    h("p", {}, h("a", { href: `#/explore/${s.id}` }, "Explore phases on this solution"), " · ",
      h("a", { href: `#/jobs?solution=${s.id}` }, "Optimise the phases (submit a job)")),
    table("Trim state", ["pitch attitude [deg]", "collective [deg]", "iterations", "converged"],
      [[fmt(t.pitch_attitude_deg), t.collective_deg.map((c) => fmt(c)).join(", "), t.iterations, t.converged ? "yes" : "no"]], [0, 2]),
    table("Rotors (the loads the fields were built from)", ["rotor", "rotation", "blades", "rpm", "thrust [N]", "torque [N·m]", "power [W]"],
      s.summary.rotors.map((r) => [r.rotor, r.rotation, r.blades, fmt(r.rpm, 0), fmt(r.thrust_n, 1), fmt(r.torque_nm, 2), fmt(r.power_w, 0)]), [0, 2, 3, 4, 5, 6]),
    table("Grids", ["grid", "resolution"], s.summary.grids.map((g) => [g.name, JSON.stringify(g.spec)])));
  if (t.warnings.length) body.append(h("p", { class: "error" }, `trim warnings: ${t.warnings.join("; ")}`));
}

// Phase explorer ---------------------------------------------------------------------------------

export async function explore(main, { id }, query) {
  const s = await get(`/v1/solutions/${id}`);
  if (s.status !== "ready") throw new Error(`solution ${id} is ${s.status}`);
  const grid = await get(`/v1/solutions/${id}/grids/ground`);
  const hemisphere = s.summary.grids.some((g) => g.name === "hemisphere") ? await get(`/v1/solutions/${id}/grids/hemisphere`) : null;
  const rotors = s.summary.rotors;
  const blades = rotors[0].blades;
  const period = 360 / blades;
  const phases = (query.get("phases") || "").split(",").filter((v) => v !== "").map(Number);
  while (phases.length < rotors.length) phases.push(0);
  let sector = query.get("sector") || "front";
  let observer = null;
  let movedAt = null; // the first input not yet drawn [ms]

  main.append(h("h1", { text: `Phase explorer: ${s.case}` }));
  const figures = h("div", { class: "figures", role: "status", "aria-live": "polite" });
  const controls = h("div", { "aria-label": "Rotor phases" });
  const sectorSelect = h("select", { id: "x-sector" }, ["front", "port", "starboard"].map((n) => h("option", { value: n, selected: n === sector }, n)));
  const paletteSelect = h("select", { id: "x-palette" }, h("option", { value: "viridis" }, "viridis"), h("option", { value: "cividis" }, "cividis"));
  controls.append(h("div", { class: "row" }, h("label", { for: "x-sector" }, "sector"), sectorSelect,
    h("label", { for: "x-palette" }, "palette"), paletteSelect));
  controls.append(h("p", { class: "hint" }, `Phase of each rotor [deg]; one period is 360°/${blades} = ${period}°, rotor 1 the reference.`));
  const inputs = rotors.map((r, k) => {
    const slider = h("input", { type: "range", id: `x-phase-${k + 1}`, min: String(-period / 2), max: String(period / 2), step: "0.5",
      value: String(phases[k]), "aria-label": `rotor ${k + 1} phase [deg]` });
    const number = h("input", { type: "number", id: `x-phase-${k + 1}-value`, min: String(-period / 2), max: String(period / 2), step: "0.5",
      value: String(phases[k]), "aria-label": `rotor ${k + 1} phase value [deg]` });
    const set = (v) => {
      phases[k] = Number(v); slider.value = String(v); number.value = String(v);
      if (movedAt == null) movedAt = performance.now();
      schedule();
    };
    slider.addEventListener("input", () => set(slider.value));
    number.addEventListener("change", () => set(number.value));
    controls.append(h("div", { class: "slider" }, h("label", { for: `x-phase-${k + 1}` }, `rotor ${k + 1}`), slider, number));
    return { slider, number };
  });
  const observerInput = h("input", { id: "x-observer", type: "number", min: "0", max: String(grid.observers - 1), step: "1" });
  observerInput.addEventListener("change", () => {
    const i = Number(observerInput.value);
    if (Number.isInteger(i) && i >= 0 && i < grid.observers) { observer = i; schedule(); }
  });
  const mapEl = h("div", { class: "chart", id: "x-map", role: "img", "aria-label": "ground map of OASPL" });
  const spectrumEl = h("div", { class: "chart small", id: "x-spectrum", role: "img", "aria-label": "spectrum at the clicked observer" });
  const hemisphereEl = hemisphere && h("div", { class: "chart", id: "x-hemisphere", role: "img", "aria-label": "hemisphere polar of OASPL" });
  const downloads = h("p");
  main.append(h("div", { class: "explorer" }, controls, h("div", {}, figures, mapEl,
    h("div", { class: "row" }, h("label", { for: "x-observer" }, "spectrum at observer (or click the map)"), observerInput), spectrumEl, hemisphereEl, downloads)));
  const polar = hemisphere && new HemispherePolar(hemisphereEl, hemisphere, { title: "OASPL on the hemisphere, seen from below" });

  let map = new GroundMap(mapEl, grid, { title: "OASPL on the ground, 150 m below" });
  const spectrum = spectrumChart(spectrumEl);
  const setSector = () => map.setSector(grid.sectors.find((x) => x.name === sector));
  setSector();
  map.onClick((i) => { observer = i; observerInput.value = String(i); schedule(); });
  sectorSelect.addEventListener("change", () => { sector = sectorSelect.value; setSector(); schedule(); });
  paletteSelect.addEventListener("change", () => {
    map.dispose();
    map = new GroundMap(mapEl, grid, { title: "OASPL on the ground, 150 m below", palette: paletteSelect.value === "cividis" ? CIVIDIS : VIRIDIS });
    map.onClick((i) => { observer = i; observerInput.value = String(i); schedule(); });
    setSector();
    schedule();
  });

  // one evaluation in flight; a slider moved meanwhile asks again once it returns
  let busy = false, again = false;
  async function schedule() {
    if (busy) { again = true; return; }
    busy = true;
    const t0 = performance.now();
    const vector = phases.slice();
    try {
      const r = await post(`/v1/solutions/${id}/evaluations`, { grid: "ground", sector, phases_deg: [vector], map: true, grid_metrics: true,
        spectra_at: observer == null ? [] : [observer] });
      const m = r.results[0];
      map.update(m.oaspl_map_db);
      if (m.spectra && m.spectra.length) spectrum.update(m.spectra[0]);
      await painted();
      const since = movedAt ?? t0;
      movedAt = null;
      figures.dataset.redrawMs = String(performance.now() - since);
      let hemisphereLevels = null;
      if (polar) {
        const hm = await post(`/v1/solutions/${id}/evaluations`, { grid: "hemisphere", sector, phases_deg: [vector], map: true });
        hemisphereLevels = hm.results[0].oaspl_map_db;
        polar.update(hemisphereLevels);
      }
      const reduction = r.baseline_sector_mean_oaspl_db - m.sector_mean_oaspl_db;
      figures.replaceChildren(
        figure("sector mean", `${fmt(m.sector_mean_oaspl_db)} dB`, "x-mean"),
        figure("unsynchronised baseline", `${fmt(r.baseline_sector_mean_oaspl_db)} dB`, "x-baseline"),
        figure("reduction", `${fmt(reduction)} dB`, "x-reduction"),
        figure("grid maximum", `${fmt(m.grid.max_oaspl_db)} dB`, "x-max"),
        figure("observers in the sector", String(r.sector_observers), "x-observers"));
      figures.dataset.sectorMeanDb = String(m.sector_mean_oaspl_db);
      figures.dataset.phases = vector.join(",");
      const levels = m.oaspl_map_db;
      const spectrumAt = m.spectra && m.spectra.length ? m.spectra[0] : null;
      downloads.replaceChildren(...[lazyCsvLink("map.csv", ["observer", "x_m", "y_m", "z_m", "oaspl_db"],
        () => levels.map((v, i) => [i, ...grid.positions_m[i], v])),
        spectrumAt ? " · " : null, spectrumAt ? lazyCsvLink(`spectrum-observer-${spectrumAt.observer}.csv`, ["frequency_hz", "spl_db"],
          () => spectrumAt.frequency_hz.map((f, n) => [f, spectrumAt.spl_db[n]])) : null,
        hemisphereLevels ? " · " : null, hemisphereLevels ? lazyCsvLink("hemisphere.csv", ["observer", "x_m", "y_m", "z_m", "oaspl_db"],
          () => hemisphereLevels.map((v, i) => [i, ...hemisphere.positions_m[i], v])) : null].filter((x) => x != null));
      history.replaceState(null, "", `#/explore/${id}?sector=${sector}&phases=${vector.join(",")}`);
    } catch (e) {
      figures.replaceChildren(h("p", { class: "error", role: "alert" }, e.message));
    } finally {
      busy = false;
      if (again) { again = false; schedule(); }
    }
  }
  schedule();
  return inputs;
}

function figure(label, value, id) {
  return h("div", {}, h("div", { class: "value", id }, value), h("div", { class: "label" }, label));
}

// Jobs -------------------------------------------------------------------------------------------

const STATES = ["", "queued", "running", "cancelling", "succeeded", "failed", "cancelled"];

export async function jobs(main, _params, query) {
  main.append(h("h1", { text: "Jobs" }));
  const ready = (await get("/v1/solutions?page_size=100")).solutions.filter((s) => s.status === "ready");
  const form = h("form", { class: "stack", "aria-label": "Submit a job" },
    h("label", { for: "j-solution" }, "solution"),
    h("select", { id: "j-solution", name: "solution" }, ready.map((s) => h("option", { value: s.id, selected: s.id === query.get("solution") }, `${s.case} · ${s.id.slice(0, 8)}`))),
    h("label", { for: "j-sector" }, "sector"),
    h("select", { id: "j-sector", name: "sector" }, ["front", "port", "starboard"].map((n) => h("option", { value: n }, n))),
    h("label", { for: "j-method" }, "method"),
    h("select", { id: "j-method", name: "method" }, ["gp", "gp_scalar", "rbf", "random", "de", "exhaustive", "multistart"].map((n) => h("option", { value: n }, n))),
    h("label", { for: "j-budget" }, "budget [evaluations]"),
    h("input", { id: "j-budget", name: "budget", type: "number", min: "1", placeholder: "default: 15·(N−1) for gp" }),
    h("label", { for: "j-seed" }, "seed"),
    h("input", { id: "j-seed", name: "seed", type: "number", min: "0", value: "0" }),
    h("label", { for: "j-confirm" }, "full-simulation confirm"),
    h("input", { id: "j-confirm", name: "confirm", type: "checkbox" }),
    h("span", { class: "hint" }, "minutes on a vehicle (and the refinement, its default); none by default"),
    h("span"), h("button", { type: "submit" }, "Submit"),
    h("p", { class: "error", role: "alert", id: "j-error" }));
  form.addEventListener("submit", async (ev) => {
    ev.preventDefault();
    const f = new FormData(form);
    const body = { solution_id: f.get("solution"), sector: f.get("sector"), method: f.get("method"), seed: Number(f.get("seed")) };
    if (f.get("budget")) body.budget = Number(f.get("budget"));
    if (f.get("confirm")) body.confirm = true;
    try { const j = await post("/v1/jobs", body); location.hash = `#/jobs/${j.id}`; }
    catch (e) { form.querySelector("#j-error").textContent = e.message; }
  });
  main.append(h("h2", { text: "Submit" }), ready.length ? form : h("p", {}, "No ready solution: ", h("a", { href: "#/solutions" }, "build one"), " first."));

  const state = query.get("state") || "";
  const filter = h("select", { id: "j-state", "aria-label": "state filter" }, STATES.map((s) => h("option", { value: s, selected: s === state }, s || "any state")));
  filter.addEventListener("change", () => { location.hash = `#/jobs?state=${filter.value}`; });
  main.append(h("h2", { text: "List" }), h("div", { class: "row" }, h("label", { for: "j-state" }, "state"), filter));
  const holder = h("div");
  main.append(holder);
  const page = async (token) => {
    const list = await get(`/v1/jobs?page_size=20${state ? `&state=${state}` : ""}${token ? `&page_token=${token}` : ""}`);
    holder.replaceChildren(table("Jobs, newest first", ["job", "state", "sector", "method", "evaluations", "best [dB]", ""],
      list.jobs.map((j) => [h("a", { href: `#/jobs/${j.id}` }, j.id.slice(0, 12)), h("span", { class: `status-${j.state}` }, j.state),
        j.sector, j.method, `${j.progress.evaluations} / ${j.progress.budget}`, j.best ? fmt(j.best.sector_mean_oaspl_db) : "–",
        jobActions(j, () => page(token))]), [4, 5]));
    if (list.next_page_token) holder.append(h("button", { type: "button", onclick: () => page(list.next_page_token) }, "Next page"));
  };
  await page(null);
}

function jobActions(j, refresh) {
  const live = ["queued", "running"].includes(j.state);
  const b = live
    ? h("button", { type: "button", class: "danger", onclick: async () => { await post(`/v1/jobs/${j.id}/cancel`); refresh(); } }, "Cancel")
    : h("button", { type: "button", onclick: async () => { await del(`/v1/jobs/${j.id}`); refresh(); } }, "Delete");
  b.setAttribute("aria-label", `${live ? "cancel" : "delete"} job ${j.id.slice(0, 12)}`);
  return b;
}

export async function job(main, { id }, _query, signal) {
  main.append(h("h1", { text: `Job ${id.slice(0, 12)}` }));
  const j0 = await get(`/v1/jobs/${id}`);
  const solution = await get(`/v1/solutions/${j0.solution_id}`);
  const rotors = solution.summary ? solution.summary.rotors.length : 0;
  const period = solution.summary ? 360 / solution.summary.rotors[0].blades : 360;
  const status = h("div", { role: "status", "aria-live": "polite", id: "job-status" });
  const interval = h("input", { id: "job-interval", type: "number", min: "0.2", step: "0.1", value: "1" });
  const pause = h("button", { type: "button", "aria-pressed": "false", id: "job-pause" }, "Pause refresh");
  let paused = false;
  pause.addEventListener("click", () => { paused = !paused; pause.setAttribute("aria-pressed", String(paused)); pause.textContent = paused ? "Resume refresh" : "Pause refresh"; });
  const cancel = h("button", { type: "button", class: "danger", id: "job-cancel" }, "Cancel job");
  cancel.addEventListener("click", async () => { cancel.disabled = true; await post(`/v1/jobs/${id}/cancel`); });
  const chartEl = h("div", { class: "chart", id: "job-trials-chart", role: "img", "aria-label": "trial values and best so far against evaluation" });
  const parallelEl = h("div", { class: "chart", id: "job-parallel", role: "img", "aria-label": "parallel coordinates of the trial phases coloured by level" });
  const trialsEl = h("div", { id: "job-trials" });
  const resultLink = h("p", { id: "job-result" });
  main.append(status, h("div", { class: "row" }, h("label", { for: "job-interval" }, "refresh every [s]"), interval, pause, cancel),
    resultLink, chartEl, rotors > 1 ? parallelEl : null, trialsEl);
  const chart = trialsChart(chartEl);
  const parallel = rotors > 1 ? parallelChart(parallelEl, rotors, period) : null;
  const trials = [];
  let after = 0, shownPage = 0;
  const PAGE = 25;
  const drawTable = () => {
    const pages = Math.max(1, Math.ceil(trials.length / PAGE));
    shownPage = Math.min(shownPage, pages - 1);
    const newest = trials.length - shownPage * PAGE;
    const shown = trials.slice(Math.max(0, newest - PAGE), newest).reverse();
    const nav = h("div", { class: "row" },
      h("button", { type: "button", disabled: shownPage === 0, onclick: () => { shownPage -= 1; drawTable(); } }, "Newer"),
      h("span", {}, `page ${shownPage + 1} of ${pages}, ${trials.length} trials`),
      h("button", { type: "button", disabled: shownPage >= pages - 1, onclick: () => { shownPage += 1; drawTable(); } }, "Older"));
    trialsEl.replaceChildren(table("Trials, newest first", ["evaluation", "iteration", "phases [deg]", "sector mean [dB]"],
      shown.map((t) => [t.evaluation, t.iteration, t.phases_deg.map((p) => fmt(p, 1)).join(", "), t.value_db == null ? t.error : fmt(t.value_db)]), [0, 1, 3]),
      nav, h("p", {}, lazyCsvLink("trials.csv", ["evaluation", "iteration", "value_db", ...trials[0] ? trials[0].phases_deg.map((_, k) => `phase_${k + 1}_deg`) : []],
        () => trials.map((t) => [t.evaluation, t.iteration, t.value_db ?? "", ...t.phases_deg]))));
  };
  every(() => Math.max(200, 1000 * Number(interval.value || 1)), signal, async () => {
    if (paused) return true;
    const t0 = performance.now();
    const j = await get(`/v1/jobs/${id}`);
    let fresh = 0;
    for (;;) {
      const p = await get(`/v1/jobs/${id}/trials?after=${after}&limit=10000`);
      trials.push(...p.trials);
      fresh += p.trials.length;
      if (!p.trials.length || p.next_after === after) break;
      after = p.next_after;
      if (p.trials.length < 10000) break;
    }
    const c = j.progress.confirm;
    status.replaceChildren(h("p", {}, "state ", h("strong", { class: `status-${j.state}`, id: "job-state" }, j.state), ` · ${j.progress.phase} · `,
      h("progress", { id: "job-progress", max: String(j.progress.budget), value: String(j.progress.evaluations), "aria-label": "evaluations" }),
      ` ${j.progress.evaluations} / ${j.progress.budget} evaluations`,
      c ? ` · full simulation${c.round ? ` round ${c.round}` : ""}: revolution ${c.revolution} / ${c.revolutions}` : "",
      j.best ? ` · best ${fmt(j.best.sector_mean_oaspl_db)} dB at [${j.best.phases_deg.map((p) => fmt(p, 1)).join(", ")}]°` : ""),
      h("p", { class: "hint" }, `${j.method} on ${j.sector} sector of solution `, h("a", { href: `#/solutions/${j.solution_id}` }, j.solution_id.slice(0, 12)),
        ` · attempt ${j.attempts}`, j.worker ? ` · worker ${j.worker}` : ""));
    cancel.hidden = !["queued", "running"].includes(j.state);
    if (fresh) {
      chart.update(trials);
      if (parallel) parallel.update(trials);
      drawTable();
    }
    const final = ["succeeded", "failed", "cancelled"].includes(j.state);
    if (final && !resultLink.childNodes.length) {
      resultLink.append(j.state === "failed" ? h("span", { class: "error" }, j.error || "failed")
        : h("a", { href: `#/jobs/${id}/result`, id: "job-result-link" }, "Open the result"));
    }
    await painted();
    main.dataset.updateMs = String(performance.now() - t0);
    main.dataset.trials = String(trials.length);
    return !final;
  });
}

// Result -----------------------------------------------------------------------------------------

export async function result(main, { id }) {
  main.append(h("h1", { text: `Result of job ${id.slice(0, 12)}` }), h("p", {}, h("a", { href: `#/jobs/${id}` }, "Back to the job")));
  const [j, r] = await Promise.all([get(`/v1/jobs/${id}`), get(`/v1/jobs/${id}/result`)]);
  const grid = await get(`/v1/solutions/${j.solution_id}/grids/${r.grid}`);
  const design = r.refinement ? r.refinement.phases_deg : r.best_phases_deg;
  const e = await post(`/v1/solutions/${j.solution_id}/evaluations`, { grid: r.grid, sector: r.sector, phases_deg: [design], map: true, grid_metrics: true });
  const levels = e.results[0].oaspl_map_db;
  const change = levels.map((v, i) => v - e.baseline_oaspl_map_db[i]);
  renderResult(main, r);
  const sector = grid.sectors.find((x) => x.name === r.sector);
  const mapEl = h("div", { class: "chart", id: "r-map", role: "img", "aria-label": "OASPL at the returned phases on the grid" });
  const diffEl = h("div", { class: "chart", id: "r-difference", role: "img", "aria-label": "OASPL change from the unsynchronised baseline" });
  main.append(h("h2", { text: "Maps" }),
    h("p", { class: "hint" }, `At the ${r.refinement ? "refined" : "best"} phases [${design.map((p) => fmt(p, 1)).join(", ")}]°, fast model; the change is from the unsynchronised baseline, blue quieter.`),
    mapEl, diffEl);
  if (r.grid === "ground") {
    const map = new GroundMap(mapEl, grid, { title: "OASPL at the returned phases [dB]" });
    map.setSector(sector);
    map.update(levels);
    const diff = new GroundMap(diffEl, grid, { title: "Change from the unsynchronised baseline [dB]", palette: DIVERGING, symmetric: true });
    diff.setSector(sector);
    diff.update(change);
  } else {
    new HemispherePolar(mapEl, grid, { title: "OASPL at the returned phases [dB]" }).update(levels);
    new HemispherePolar(diffEl, grid, { title: "Change from the unsynchronised baseline [dB]", palette: DIVERGING }).update(change);
  }
  if (r.pareto) {
    const paretoEl = h("div", { class: "chart", id: "r-pareto", role: "img", "aria-label": `trade-off between the ${r.sector} and ${r.pareto_summary.sector} sectors` });
    main.append(h("h2", { text: "Trade-off" }),
      h("p", { class: "hint" }, `${r.pareto.length} non-dominated points; hypervolume ${fmt(r.pareto_summary.hypervolume_db2)} dB² below the unsynchronised point.`),
      paretoEl,
      table("Non-dominated points", [`${r.sector} [dB]`, `${r.pareto_summary.sector} [dB]`, "phases [deg]"],
        r.pareto.map((p) => [fmt(p.objectives_db[0]), fmt(p.objectives_db[1]), p.phases_deg.map((v) => fmt(v, 1)).join(", ")])));
    paretoChart(paretoEl, r);
  }
  const full = r.confirmation && r.confirmation.full;
  const head = ["observer", "x_m", "y_m", "z_m", "oaspl_db", "baseline_oaspl_db", "change_db"];
  if (full) head.push("full_minus_fast_db");
  const rows = levels.map((v, i) => [i, ...grid.positions_m[i], v, e.baseline_oaspl_map_db[i], change[i], ...full ? [full.difference_map_db[i]] : []]);
  if (full && r.grid === "ground") {
    const fullEl = h("div", { class: "chart", id: "r-full-difference", role: "img", "aria-label": "full minus fast model OASPL at the best phases" });
    main.append(h("p", { class: "hint" }, "Full minus fast model at the best phases: where the interaction of rotors and wakes moves the level."), fullEl);
    const fm = new GroundMap(fullEl, grid, { title: "Full − fast model at the best phases [dB]", palette: DIVERGING, symmetric: true });
    fm.setSector(sector);
    fm.update(full.difference_map_db);
  }
  main.append(h("p", {}, jsonLink("result.json", r), " · ", csvLink("maps.csv", head, rows), " · ",
    csvLink("trials.csv", ["evaluation", "value_db", ...r.best_phases_deg.map((_, k) => `phase_${k + 1}_deg`)],
      r.history.map((t) => [t.evaluation, t.value_db ?? "", ...t.phases_deg]))));
  await painted();
  main.dataset.drawn = "true";
}

function renderResult(el, r) {
  const rows = [
    ["best phases, fast model [deg]", r.best_phases_deg.map((p) => fmt(p, 2)).join(", ")],
    ["sector mean, fast model [dB]", fmt(r.sector_mean_oaspl_db)],
    ["unsynchronised baseline, fast model [dB]", fmt(r.baseline_sector_mean_oaspl_db)],
    ["reduction, fast model [dB]", fmt(r.reduction_db)],
    ["evaluations, stop", `${r.evaluations} of ${r.budget}, ${r.termination}`],
  ];
  for (const k of r.constraints || []) {
    rows.push([`constraint ${k.constraint} [dB]`, `${fmt(k.value_db)} against the limit ${fmt(k.limit_db)} (unsynchronised ${fmt(k.baseline_db)}): ${k.satisfied ? "met" : "violated"}`]);
  }
  const c = r.confirmation;
  if (c) {
    rows.push([`sector mean, ${c.model} model at the best phases [dB]`, fmt(c.confirmed_sector_mean_oaspl_db)]);
    rows.push([`${c.model} − fast at the best phases [dB]`, fmt(c.difference_db)]);
    if (c.full) {
      rows.push(["full model: unsynchronised baseline [dB]", fmt(c.full.baseline_sector_mean_oaspl_db)]);
      rows.push(["full model: reduction [dB]", fmt(c.full.reduction_db)]);
      rows.push(["interaction (full − isolated rotors) [dB]", fmt(c.full.interaction_db)]);
      rows.push(["full − fast over the sector: min, mean, max [dB]",
        [c.full.sector_difference_min_db, c.full.sector_difference_mean_db, c.full.sector_difference_max_db].map((v) => fmt(v)).join(", ")]);
    }
  }
  const f = r.refinement;
  if (f) {
    rows.push(["refined phases (full model) [deg]", f.phases_deg.map((p) => fmt(p, 2)).join(", ")]);
    rows.push(["refined: full model [dB]", fmt(f.full_sector_mean_oaspl_db)]);
    rows.push(["refined: confirmed reduction [dB]", fmt(f.confirmed_reduction_db)]);
    rows.push(["refinement", `${f.rounds.length} rounds, stop ${f.stop}${f.converged ? ", converged" : ", not converged"}; final model ${f.final_model}`]);
  }
  const warnings = [...r.warnings, ...(c && c.full ? c.full.warnings : [])];
  el.append(table("Result", ["", "value"], rows));
  if (r.feasible === false) {
    el.append(h("p", { class: "error", role: "note" }, "No evaluated point satisfies every constraint: the phases shown violate them least."));
  }
  if (c && Math.abs(c.difference_db) > 0.5) {
    el.append(h("p", { class: "error", role: "note" }, `The ${c.model} model disagrees with the fast model by ${fmt(c.difference_db)} dB at the best phases: read the ${c.model} value.`));
  }
  if (warnings.length) el.append(h("ul", { "aria-label": "warnings" }, warnings.map((w) => h("li", { text: w }))));
}
