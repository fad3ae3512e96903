// The four plots (uPlot): θ and θd, the error e, the command u, and D̂ against
// D, every controller overlaid, with the frozen reference in grey. The data
// arrive decimated by the server (min/max per pixel column); this file only
// draws them.
import uPlot from "uplot";

export const COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"];
const GREY = "#9a9a9a";

const PLOTS = [
  { id: "theta", title: "tracking: θ and θd", unit: "rad", column: "theta_rad", reference: true },
  { id: "error", title: "error e = θ − θd", unit: "rad", column: "error_rad" },
  { id: "u", title: "command u", unit: "V", column: "u_V" },
  { id: "dist", title: "disturbance: D̂ (solid) and D (dashed)", unit: "rad/s²", column: "d_hat", also: "d" },
];

function seriesFor(plot, names, ref) {
  const s = [{ label: "t [s]", value: (u, v) => (v == null ? "–" : v.toFixed(3)) }];
  const fmt = (u, v) => (v == null ? "–" : Number(v.toPrecision(5)).toString());
  if (plot.reference) s.push({ label: "θd", stroke: "#000", width: 1, dash: [6, 4], value: fmt });
  names.forEach((n, i) => {
    s.push({ label: n, stroke: COLORS[i % COLORS.length], width: 1.5, value: fmt });
    if (plot.also) s.push({ label: `${n} D`, stroke: COLORS[i % COLORS.length], width: 1, dash: [5, 3], value: fmt });
  });
  if (ref) {
    ref.names.forEach((n) => {
      s.push({ label: `ref ${n}`, stroke: GREY, width: 1.5, value: fmt });
      if (plot.also) s.push({ label: `ref ${n} D`, stroke: GREY, width: 1, dash: [5, 3], value: fmt });
    });
  }
  return s;
}

function table(plot, data) {
  const cols = [data.t_s];
  if (plot.reference) cols.push(data.reference_rad);
  for (const c of data.controllers) {
    cols.push(c[plot.column]);
    if (plot.also) cols.push(c[plot.also]);
  }
  return cols;
}

export class Plots {
  /** @param onWindow ([t0, t1] | null) when the user selects a window (drag) or resets it (double click) */
  constructor(root, onWindow) {
    this.root = root;
    this.onWindow = onWindow;
    this.plots = [];
    this.layout = "";
    this.sync = uPlot.sync("eostab");
  }

  width() {
    return Math.max(200, Math.floor(this.root.clientWidth - 8));
  }

  build(names, ref) {
    for (const p of this.plots) p.u.destroy();
    this.root.replaceChildren();
    this.plots = [];
    const width = this.width();
    for (const plot of PLOTS) {
      const box = document.createElement("div");
      box.className = "plot";
      box.dataset.plot = plot.id;
      this.root.append(box);
      const u = new uPlot(
        {
          title: plot.title,
          width,
          height: 210,
          scales: { x: { time: false } },
          axes: [{ label: "t [s]" }, { label: plot.unit, size: 70 }],
          series: seriesFor(plot, names, ref),
          cursor: { sync: { key: this.sync.key }, drag: { x: true, y: false, setScale: false } },
          legend: { live: true },
          hooks: {
            setSelect: [
              (self) => {
                if (self.select.width < 4) return;
                const t0 = self.posToVal(self.select.left, "x");
                const t1 = self.posToVal(self.select.left + self.select.width, "x");
                self.setSelect({ left: 0, width: 0, top: 0, height: 0 }, false);
                if (t1 > t0) this.onWindow([t0, t1]);
              },
            ],
          },
        },
        [[]],
        box,
      );
      u.over.addEventListener("dblclick", () => this.onWindow(null));
      this.plots.push({ plot, u });
    }
    this.layout = JSON.stringify([names, ref ? ref.names : null]);
  }

  /** Draws a response; `ref` is a frozen response (or null). Resolves after the frame is painted. */
  draw(data, ref) {
    const names = data.controllers.map((c) => c.name);
    const layout = JSON.stringify([names, ref ? ref.data.controllers.map((c) => c.name) : null]);
    if (layout !== this.layout) this.build(names, ref ? { names: ref.data.controllers.map((c) => c.name) } : null);
    for (const { plot, u } of this.plots) {
      const cur = table(plot, data);
      let aligned = cur;
      if (ref) {
        const r = table(plot, ref.data);
        if (plot.reference) r.splice(1, 1);  // one θd is enough
        const sameX = r[0].length === cur[0].length && r[0].every((x, i) => x === cur[0][i]);
        aligned = sameX ? cur.concat(r.slice(1)) : uPlot.join([cur, r]);
      }
      u.setData(aligned);
    }
    return new Promise((resolve) => requestAnimationFrame(() => resolve()));
  }

  /** A fingerprint of what is drawn (the browser test waits for it to change). */
  fingerprint() {
    const sums = [];
    for (const { u } of this.plots)
      for (let s = 1; s < u.data.length; s++) {
        let acc = 0;
        const col = u.data[s];
        for (let i = 0; i < col.length; i++) if (col[i] != null) acc += col[i] * ((i % 7) + 1);
        sums.push(acc);
      }
    return sums.join(",");
  }

  resize() {
    const width = this.width();
    for (const { u } of this.plots) u.setSize({ width, height: 210 });
  }
}
