// The dashboard's router: every view has a URL of its own (#/cases, #/cases/NAME, #/solutions,
// #/solutions/ID, #/explore/ID?sector=…&phases=…, #/jobs?state=…, #/jobs/ID, #/jobs/ID/result).
import { setToken, token } from "./api.js";
import * as views from "./views.js";

const routes = [
  [/^#\/cases\/([\w.-]+)$/, (m) => [views.caseDetail, m[1]]],
  [/^#\/cases$/, () => [views.cases]],
  [/^#\/solutions\/([0-9a-f]+)$/, (m) => [views.solution, { id: m[1] }]],
  [/^#\/solutions$/, () => [views.solutions]],
  [/^#\/explore\/([0-9a-f]+)$/, (m) => [views.explore, { id: m[1] }]],
  [/^#\/jobs\/([\w-]+)\/result$/, (m) => [views.result, { id: m[1] }]],
  [/^#\/jobs\/([\w-]+)$/, (m) => [views.job, { id: m[1] }]],
  [/^#\/jobs$/, () => [views.jobs]],
];

let controller = null;

async function render() {
  const [path, search = ""] = (location.hash || "#/cases").split("?");
  const query = new URLSearchParams(search);
  const main = document.getElementById("main");
  if (controller) controller.abort();
  controller = new AbortController();
  main.replaceChildren();
  for (const a of document.querySelectorAll("nav a")) {
    if (path.startsWith(a.getAttribute("href"))) a.setAttribute("aria-current", "page");
    else a.removeAttribute("aria-current");
  }
  const match = routes.map(([re, f]) => [re.exec(path), f]).find(([m]) => m);
  if (!match) { location.hash = "#/cases"; return; }
  const [view, params] = match[1](match[0]);
  document.title = `rotorphase · ${path.slice(2).split("/")[0] || "cases"}`;
  try {
    await view(main, params, query, controller.signal);
  } catch (e) {
    main.append(views.h("p", { class: "error", role: "alert" }, e.message || String(e)));
  }
}

document.getElementById("token").value = token();
document.getElementById("token-form").addEventListener("submit", (ev) => {
  ev.preventDefault();
  setToken(document.getElementById("token").value.trim());
  render();
});
window.addEventListener("hashchange", render);
render();
