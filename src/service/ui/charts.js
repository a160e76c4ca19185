// Charts on Apache ECharts (canvas): the ground map of levels with the sector outlines, and the
// trials of a job. Tooltips are drawn on the canvas (richText) because the page's CSP keeps
// inline styles out. Every chart has its numbers beside it as a table or a CSV download.
import * as echarts from "./vendor/echarts.js";

const MARGIN = { left: 70, right: 110, top: 40, bottom: 60 };

export const VIRIDIS = ["#440154", "#472d7b", "#3b528b", "#2c728e", "#21918c", "#28ae80", "#5ec962", "#addc30", "#fde725"];
export const CIVIDIS = ["#00224e", "#123570", "#3b496c", "#575d6d", "#707173", "#8a8678", "#a59c74", "#c3b369", "#e1cc55", "#fee838"];
// blue–white–red, symmetric about zero (ColorBrewer RdBu reversed)
export const DIVERGING = ["#2166ac", "#4393c3", "#92c5de", "#d1e5f0", "#f7f7f7", "#fddbc7", "#f4a582", "#d6604d", "#b2182b"];

// the colour bar's end labels, with the unit
function legend(lo, hi, unit) {
  return [`${hi.toFixed(1)} ${unit}`, `${lo.toFixed(1)} ${unit}`];
}

function dark() {
  return window.matchMedia && window.matchMedia("(prefers-color-scheme: dark)").matches;
}

function base(el, resized = () => {}) {
  const chart = echarts.init(el, dark() ? "dark" : null, { renderer: "canvas" });
  new ResizeObserver(() => { chart.resize(); resized(); }).observe(el);
  return chart;
}

// The sector's outline on the ground [m]: centre, the two radii and the arc (azimuth positive to
// port: x = r cos az, y = r sin az).
function outline(sector) {
  const points = [[0, 0]];
  const from = sector.centre_deg - sector.half_width_deg;
  const to = sector.centre_deg + sector.half_width_deg;
  for (let k = 0; k <= 40; k++) {
    const az = ((from + (to - from) * k / 40) * Math.PI) / 180;
    points.push([sector.radius_m * Math.cos(az), sector.radius_m * Math.sin(az)]);
  }
  points.push([0, 0]);
  return points;
}

// The colour of t ∈ [0, 1] on a palette (linear between its stops, as ECharts' visualMap does),
// tabulated once per palette.
function lookup(palette, n = 256) {
  const stops = palette.map((c) => [1, 3, 5].map((i) => parseInt(c.slice(i, i + 2), 16)));
  const table = new Array(n);
  for (let k = 0; k < n; k++) {
    const t = (k / (n - 1)) * (stops.length - 1);
    const i = Math.min(Math.floor(t), stops.length - 2);
    const f = t - i;
    const [r, g, b] = [0, 1, 2].map((c) => Math.round(stops[i][c] + (stops[i + 1][c] - stops[i][c]) * f));
    table[k] = `rgb(${r},${g},${b})`;
  }
  return table;
}

// A ground map seen from above, to scale: one square per observer coloured by level, the flight
// direction (x) to the right, port (y) up. ECharts draws the axes, legend, sector outline and
// tooltip over invisible markers at the observers (set once); the squares are painted by hand on a
// canvas below them, because re-running ECharts' scatter pipeline on 5551 points costs about ten
// times the 100 ms a slider move may take. `update(values)` repaints that canvas only.
export class GroundMap {
  constructor(el, grid, { title, unit = "dB", palette = VIRIDIS, symmetric = false } = {}) {
    this.el = el;
    this.grid = grid;
    this.symmetric = symmetric;
    this.unit = unit;
    this.colours = lookup(palette);
    this.values = null;
    this.spacing = grid.spec.spacing_m || 5;
    const xs = grid.positions_m.map((p) => p[0]);
    const ys = grid.positions_m.map((p) => p[1]);
    this.extent = { x: [Math.min(...xs), Math.max(...xs)], y: [Math.min(...ys), Math.max(...ys)] };
    el.classList.add("layered");
    this.canvas = document.createElement("canvas");
    this.canvas.className = "cells";
    this.canvas.setAttribute("aria-hidden", "true");
    el.append(this.canvas);
    const host = document.createElement("div");
    host.className = "layer";
    el.append(host);
    this.chart = base(host, () => this.fit());
    this.chart.setOption({
      animation: false,
      backgroundColor: "transparent",
      title: { text: title, left: "center", textStyle: { fontSize: 14 } },
      tooltip: { renderMode: "richText", formatter: (p) => p.seriesId === "observers" && this.values
        ? `x ${p.value[0].toFixed(0)} m, y ${p.value[1].toFixed(0)} m: ${this.values[p.dataIndex].toFixed(2)} ${unit} (observer ${p.dataIndex})`
        : p.seriesName },
      grid: { left: MARGIN.left, right: MARGIN.right, top: MARGIN.top, bottom: MARGIN.bottom },
      xAxis: { type: "value", name: "x, ahead: flight direction → [m]", nameLocation: "middle", nameGap: 30,
               min: this.extent.x[0] - this.spacing / 2, max: this.extent.x[1] + this.spacing / 2, splitLine: { show: false },
               axisLabel: { showMinLabel: false, showMaxLabel: false } },
      yAxis: { type: "value", name: "y, to port [m]", nameLocation: "middle", nameGap: 45,
               min: this.extent.y[0] - this.spacing / 2, max: this.extent.y[1] + this.spacing / 2, splitLine: { show: false },
               axisLabel: { showMinLabel: false, showMaxLabel: false } },
      visualMap: { type: "continuous", seriesIndex: 2, right: 10, top: "middle", calculable: false,
                   text: [unit, ""], inRange: { color: palette }, min: 0, max: 1, precision: 1 },
      series: [
        { id: "observers", type: "scatter", symbol: "rect", symbolSize: 4, itemStyle: { opacity: 0 },
          emphasis: { itemStyle: { opacity: 1, color: "transparent", borderColor: dark() ? "#fff" : "#000", borderWidth: 1 } },
          data: grid.positions_m.map((p) => [p[0], p[1]]), large: false },
        { id: "sector", name: "sector", type: "line", data: [], showSymbol: false, silent: true,
          lineStyle: { color: dark() ? "#ffffff" : "#000000", width: 2, type: "dashed" } },
        { id: "legend", type: "scatter", data: [], silent: true },
      ],
    });
    this.fit();
  }

  // the plot to scale (as many metres per pixel across as along), then squares that tile it
  fit() {
    const width = this.el.clientWidth - MARGIN.left - MARGIN.right;
    const ratio = (this.extent.y[1] - this.extent.y[0] + this.spacing) / (this.extent.x[1] - this.extent.x[0] + this.spacing);
    const height = Math.round(width * ratio + MARGIN.top + MARGIN.bottom);
    if (width > 0 && Math.abs(this.el.clientHeight - height) > 1) {
      this.el.style.height = `${height}px`;
      this.chart.resize();
    }
    const a = this.chart.convertToPixel({ gridIndex: 0 }, [0, 0]);
    const b = this.chart.convertToPixel({ gridIndex: 0 }, [this.spacing, this.spacing]);
    if (a && b) {
      const size = [Math.abs(b[0] - a[0]), Math.abs(b[1] - a[1])];
      if (!this.size || this.size[0] !== size[0] || this.size[1] !== size[1]) {
        this.size = size;
        this.chart.setOption({ series: [{ id: "observers", symbolSize: size }] });
      }
    }
    if (this.values) this.paint();
  }

  setSector(sector) {
    this.sector = sector;
    this.chart.setOption({ series: [{ id: "sector", name: `${sector.name} sector`, data: outline(sector) }] });
  }

  update(values) {
    let lo = Infinity, hi = -Infinity;
    for (const v of values) { if (v < lo) lo = v; if (v > hi) hi = v; }
    if (this.symmetric) { const m = Math.max(Math.abs(lo), Math.abs(hi), 0.1); lo = -m; hi = m; }
    this.values = values;
    this.range = [lo, hi];
    this.chart.setOption({ visualMap: { min: lo, max: hi, text: legend(lo, hi, this.unit) } });
    this.paint();
    this.el.dataset.values = String(values.length);
    this.el.dataset.range = `${lo},${hi}`;
  }

  // one filled square per observer, in device pixels, under the chart's transparent canvas
  paint() {
    const ratio = window.devicePixelRatio || 1;
    const w = this.el.clientWidth, hgt = this.el.clientHeight;
    if (this.canvas.width !== Math.round(w * ratio) || this.canvas.height !== Math.round(hgt * ratio)) {
      this.canvas.width = Math.round(w * ratio);
      this.canvas.height = Math.round(hgt * ratio);
    }
    const ctx = this.canvas.getContext("2d");
    ctx.setTransform(ratio, 0, 0, ratio, 0, 0);
    ctx.clearRect(0, 0, w, hgt);
    const origin = this.chart.convertToPixel({ gridIndex: 0 }, [0, 0]);
    const unit = this.chart.convertToPixel({ gridIndex: 0 }, [1, 1]);
    if (!origin || !unit) return;
    const sx = unit[0] - origin[0], sy = unit[1] - origin[1];
    const half = this.spacing / 2;
    const cw = Math.abs(sx * this.spacing) + 0.5, ch = Math.abs(sy * this.spacing) + 0.5;
    const [lo, hi] = this.range;
    const scale = hi > lo ? (this.colours.length - 1) / (hi - lo) : 0;
    const p = this.grid.positions_m;
    for (let i = 0; i < this.values.length; i++) {
      const k = Math.max(0, Math.min(this.colours.length - 1, Math.round((this.values[i] - lo) * scale)));
      ctx.fillStyle = this.colours[k];
      ctx.fillRect(origin[0] + sx * (p[i][0] - half), origin[1] + sy * (p[i][1] + half), cw, ch);
    }
  }

  onClick(handler) {
    this.chart.on("click", (p) => { if (p.seriesId === "observers") handler(p.dataIndex); });
  }

  dispose() {
    this.chart.dispose();
    this.el.replaceChildren();
    this.el.classList.remove("layered");
  }
}

// The hemisphere seen from below: azimuth around (0° ahead, positive to port), the angle from the
// nadir out to the horizon at the rim; one marker per observer coloured by level.
export class HemispherePolar {
  constructor(el, grid, { title, unit = "dB", palette = VIRIDIS } = {}) {
    this.chart = base(el);
    this.unit = unit;
    this.coords = grid.positions_m.map(([x, y, z]) => {
      const r = Math.hypot(x, y, z);
      const az = (Math.atan2(y, x) * 180) / Math.PI;
      return [(Math.acos(Math.max(-1, Math.min(1, -z / r))) * 180) / Math.PI, (az + 360) % 360];
    });
    this.chart.setOption({
      animation: false,
      title: { text: title, subtext: "around: azimuth (0° ahead, 90° port); out: angle from the nadir, rings every 30° to the horizon",
               left: "center", textStyle: { fontSize: 14 } },
      tooltip: { renderMode: "richText", formatter: (p) =>
        `azimuth ${p.value[1].toFixed(0)}°, ${p.value[0].toFixed(0)}° from the nadir: ${p.value[2].toFixed(2)} ${unit}` },
      polar: { radius: "75%", center: ["45%", "55%"] },
      angleAxis: { type: "value", min: 0, max: 360, startAngle: 0, clockwise: false, interval: 45,
                   name: "azimuth [deg]", axisLabel: { formatter: "{value}°" } },
      radiusAxis: { type: "value", min: 0, max: 90, interval: 30, axisLabel: { show: false } },
      visualMap: { type: "continuous", dimension: 2, right: 10, top: "middle", calculable: false,
                   text: [unit, ""], inRange: { color: palette }, min: 0, max: 1, precision: 1 },
      series: [{ id: "levels", type: "scatter", coordinateSystem: "polar", symbolSize: 7, data: [], itemStyle: { opacity: 1 } }],
    });
  }

  update(values) {
    let lo = Infinity, hi = -Infinity;
    for (const v of values) { if (v < lo) lo = v; if (v > hi) hi = v; }
    const data = values.map((v, i) => [this.coords[i][0], this.coords[i][1], v]);
    this.chart.setOption({ visualMap: { min: lo, max: hi, text: legend(lo, hi, this.unit) }, series: [{ id: "levels", data }] });
  }
}

// The phases of every trial on parallel axes (one per rotor after the reference, in degrees),
// each line coloured by its level; the brush on an axis filters, and is kept across updates.
export function parallelChart(el, rotors, period) {
  const chart = base(el);
  const axes = [];
  for (let k = 1; k < rotors; k++) axes.push({ dim: k - 1, name: `rotor ${k + 1} [deg]`, min: -period / 2, max: period / 2 });
  axes.push({ dim: rotors - 1, name: "sector mean [dB]", scale: true });
  chart.setOption({
    animation: false,
    title: { text: "Trial phases, coloured by sector mean", left: "center", textStyle: { fontSize: 14 } },
    parallel: { left: 60, right: 110, top: 60, bottom: 40 },
    parallelAxis: axes,
    visualMap: { type: "continuous", dimension: rotors - 1, right: 10, top: "middle", calculable: false,
                 text: ["dB", ""], inRange: { color: VIRIDIS }, min: 0, max: 1, precision: 1 },
    series: [{ id: "trials", type: "parallel", lineStyle: { width: 1, opacity: 0.45 }, progressive: 2000, data: [] }],
  });
  return {
    update(trials) {
      const data = [];
      let lo = Infinity, hi = -Infinity;
      for (const t of trials) {
        if (t.value_db == null) continue;
        data.push([...t.phases_deg.slice(1), t.value_db]);
        if (t.value_db < lo) lo = t.value_db;
        if (t.value_db > hi) hi = t.value_db;
      }
      chart.setOption({ visualMap: { min: lo, max: hi, text: legend(lo, hi, "dB") }, series: [{ id: "trials", data }] });
    },
  };
}

// Resolves once the browser has painted what the charts were just given.
export function painted() {
  return new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(resolve)));
}

// Spectrum at one observer: SPL per kept harmonic.
export function spectrumChart(el) {
  const chart = base(el);
  chart.setOption({
    animation: false,
    tooltip: { renderMode: "richText", trigger: "axis" },
    grid: { left: 60, right: 20, top: 30, bottom: 50 },
    title: { text: "click an observer on the map", left: "center", textStyle: { fontSize: 13 } },
    xAxis: { type: "category", name: "frequency [Hz]", nameLocation: "middle", nameGap: 30, data: [] },
    yAxis: { type: "value", name: "SPL [dB]", scale: true },
    series: [{ id: "spl", type: "bar", data: [] }],
  });
  return {
    update(spectrum) {
      chart.setOption({
        title: { text: `observer ${spectrum.observer}`, left: "center", textStyle: { fontSize: 13 } },
        xAxis: { data: spectrum.frequency_hz.map((f) => f.toFixed(1)) },
        series: [{ id: "spl", data: spectrum.spl_db }],
      });
      el.dataset.observer = String(spectrum.observer);
    },
  };
}

// A job's trials: every value and the best so far against the evaluation number; zoom kept across
// updates (only the data change).
export function trialsChart(el) {
  const chart = base(el);
  chart.setOption({
    animation: false,
    tooltip: { renderMode: "richText", trigger: "axis" },
    legend: { top: 0 },
    grid: { left: 60, right: 30, top: 40, bottom: 95 },
    dataZoom: [{ type: "inside" }, { type: "slider", bottom: 10 }],
    xAxis: { type: "value", name: "evaluation [-]", nameLocation: "middle", nameGap: 28, min: 0 },
    yAxis: { type: "value", name: "sector mean OASPL [dB]", scale: true },
    series: [
      { id: "trials", name: "trial", type: "scatter", symbolSize: 5, data: [] },
      { id: "best", name: "best so far", type: "line", step: "end", showSymbol: false, data: [] },
    ],
  });
  return {
    update(trials) {
      const points = [], best = [];
      let b = Infinity;
      for (const t of trials) {
        if (t.value_db == null) continue;
        points.push([t.evaluation, t.value_db]);
        if (t.value_db < b) b = t.value_db;
        best.push([t.evaluation, b]);
      }
      chart.setOption({ series: [{ id: "trials", data: points }, { id: "best", data: best }] });
    },
  };
}

// A trade-off between two sectors: every evaluation, the non-dominated set joined in order and
// the unsynchronised reference point.
export function paretoChart(el, r) {
  const chart = base(el);
  const evaluated = r.history.filter((t) => t.value_db != null && t.pareto_db != null).map((t) => [t.value_db, t.pareto_db]);
  const front = r.pareto.map((p) => p.objectives_db);
  const [a, b] = r.pareto_summary.reference_db;
  chart.setOption({
    animation: false,
    tooltip: { renderMode: "richText", trigger: "item" },
    legend: { top: 0 },
    grid: { left: 70, right: 30, top: 40, bottom: 60 },
    xAxis: { type: "value", name: `${r.sector} sector [dB]`, nameLocation: "middle", nameGap: 30, scale: true },
    yAxis: { type: "value", name: `${r.pareto_summary.sector} sector [dB]`, nameLocation: "middle", nameGap: 45, scale: true },
    series: [
      { name: "evaluation", type: "scatter", symbolSize: 4, data: evaluated, itemStyle: { color: "#a0a0a0" } },
      { name: "non-dominated", type: "line", data: front, symbolSize: 6 },
      { name: "unsynchronised", type: "scatter", symbol: "diamond", symbolSize: 10, data: [[a, b]] },
    ],
  });
}
