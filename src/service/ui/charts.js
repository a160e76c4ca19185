// Charts on Apache ECharts (canvas): the ground map of levels with the sector outlines, and the
// trials of a job. Tooltips are drawn on the canvas (richText) because the page's CSP keeps
// inline styles out. Every chart has its numbers beside it as a table or a CSV download.
import * as echarts from "./vendor/echarts.js";

const MARGIN = { left: 70, right: 110, top: 40, bottom: 60 };

export const VIRIDIS = ["#440154", "#472d7b", "#3b528b", "#2c728e", "#21918c", "#28ae80", "#5ec962", "#addc30", "#fde725"];
export const CIVIDIS = ["#00224e", "#123570", "#3b496c", "#575d6d", "#707173", "#8a8678", "#a59c74", "#c3b369", "#e1cc55", "#fee838"];
// blue–white–red, symmetric about zero (ColorBrewer RdBu reversed)
export const DIVERGING = ["#2166ac", "#4393c3", "#92c5de", "#d1e5f0", "#f7f7f7", "#fddbc7", "#f4a582", "#d6604d", "#b2182b"];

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

// A ground map seen from above, to scale: one square per observer coloured by level, the flight
// direction (x) to the right, port (y) up. `update(values)` redraws the colours only.
export class GroundMap {
  constructor(el, grid, { title, unit = "dB", palette = VIRIDIS, symmetric = false } = {}) {
    this.el = el;
    this.chart = base(el, () => this.fit());
    this.grid = grid;
    this.symmetric = symmetric;
    this.unit = unit;
    this.spacing = grid.spec.spacing_m || 5;
    const xs = grid.positions_m.map((p) => p[0]);
    const ys = grid.positions_m.map((p) => p[1]);
    this.extent = { x: [Math.min(...xs), Math.max(...xs)], y: [Math.min(...ys), Math.max(...ys)] };
    this.sector = null;
    this.chart.setOption({
      animation: false,
      title: { text: title, left: "center", textStyle: { fontSize: 14 } },
      tooltip: { renderMode: "richText", formatter: (p) => p.seriesId === "levels"
        ? `x ${p.value[0].toFixed(0)} m, y ${p.value[1].toFixed(0)} m: ${p.value[2].toFixed(2)} ${unit} (observer ${p.dataIndex})`
        : p.seriesName },
      grid: { left: MARGIN.left, right: MARGIN.right, top: MARGIN.top, bottom: MARGIN.bottom },
      xAxis: { type: "value", name: "x, ahead: flight direction → [m]", nameLocation: "middle", nameGap: 30,
               min: this.extent.x[0], max: this.extent.x[1] },
      yAxis: { type: "value", name: "y, to port [m]", nameLocation: "middle", nameGap: 45,
               min: this.extent.y[0], max: this.extent.y[1] },
      visualMap: { type: "continuous", dimension: 2, right: 10, top: "middle", calculable: false,
                   text: [unit, ""], inRange: { color: palette }, min: 0, max: 1, precision: 1 },
      series: [
        { id: "levels", type: "scatter", symbol: "rect", symbolSize: 4, data: [], progressive: 0 },
        { id: "sector", name: "sector", type: "line", data: [], showSymbol: false, silent: true,
          lineStyle: { color: dark() ? "#ffffff" : "#000000", width: 2, type: "dashed" } },
      ],
    });
    this.fit();
  }

  // the plot to scale (as many metres per pixel across as along), then squares that tile it
  fit() {
    const width = this.el.clientWidth - MARGIN.left - MARGIN.right;
    const ratio = (this.extent.y[1] - this.extent.y[0]) / (this.extent.x[1] - this.extent.x[0]);
    const height = Math.round(width * ratio + MARGIN.top + MARGIN.bottom);
    if (width > 0 && Math.abs(this.el.clientHeight - height) > 1) {
      this.el.style.height = `${height}px`;
      this.chart.resize();
    }
    this.fitSymbols();
  }

  fitSymbols() {
    const a = this.chart.convertToPixel({ gridIndex: 0 }, [0, 0]);
    const b = this.chart.convertToPixel({ gridIndex: 0 }, [this.spacing, this.spacing]);
    if (!a || !b) return;
    const size = [Math.max(1, Math.abs(b[0] - a[0]) + 0.5), Math.max(1, Math.abs(b[1] - a[1]) + 0.5)];
    if (this.size && this.size[0] === size[0] && this.size[1] === size[1]) return;
    this.size = size;
    this.chart.setOption({ series: [{ id: "levels", symbolSize: size }] });
  }

  setSector(sector) {
    this.sector = sector;
    this.chart.setOption({ series: [{ id: "sector", name: `${sector.name} sector`, data: outline(sector) }] });
  }

  update(values) {
    let lo = Infinity, hi = -Infinity;
    for (const v of values) { if (v < lo) lo = v; if (v > hi) hi = v; }
    if (this.symmetric) { const m = Math.max(Math.abs(lo), Math.abs(hi), 0.1); lo = -m; hi = m; }
    const p = this.grid.positions_m;
    const data = new Array(values.length);
    for (let i = 0; i < values.length; i++) data[i] = [p[i][0], p[i][1], values[i]];
    this.chart.setOption({ visualMap: { min: lo, max: hi }, series: [{ id: "levels", data }] });
    this.fitSymbols();
  }

  onClick(handler) {
    this.chart.on("click", (p) => { if (p.seriesId === "levels") handler(p.dataIndex); });
  }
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
    grid: { left: 60, right: 30, top: 40, bottom: 70 },
    dataZoom: [{ type: "inside" }, { type: "slider", bottom: 10 }],
    xAxis: { type: "value", name: "evaluation [-]", nameLocation: "middle", nameGap: 30, min: 0 },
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
