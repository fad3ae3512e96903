// The four plots (uPlot): θ and θd, the error e, the command u, and D̂ against
// D, every controller overlaid, with the frozen reference in grey. The data
// arrive decimated by the server (min/max per pixel column); this file only
// draws them.
import uPlot from "uplot";

// Each controller's colour comes from the server (the scenario's "styles", the
// table the CLI figures use: include/eostab/io/style.hpp), by name; FALLBACK only
// before a scenario is loaded.
const FALLBACK = "#1f77b4";
const colours = new Map();
/** Sets the colours of a loaded scenario's controllers ({name: {colour, dash}}). */
export function setStyles(styles) {
  colours.clear();
  for (const [name, s] of Object.entries(styles || {})) colours.set(name, s.colour);
}
/** A controller's colour, the same in every figure of eostab. */
export function colourOf(name) {
  return colours.get(name) || FALLBACK;
}
const GREY = "#9a9a9a";
// Line width 1 and no dashes: the solid hairline is the fast path of a software rasterizer (Chromium
// without a GPU draws a 1.5 px line about twice as slowly, and dashing dense min/max traces costs as much
// as all the rest of a redraw). D is drawn in a lighter tone of its controller's colour instead.

/** The colour halfway to white (opaque: no blending to pay for). */
function light(hex) {
  const n = parseInt(hex.slice(1), 16);
  const mix = (v) => Math.round(v + (255 - v) * 0.55);
  return "#" + [n >> 16, (n >> 8) & 255, n & 255].map((v) => mix(v).toString(16).padStart(2, "0")).join("");
}

const PLOTS = [
  { id: "theta", title: "tracking: θ and θd", unit: "rad", column: "theta_rad", reference: true },
  { id: "error", title: "error e = θ − θd", unit: "rad", column: "error_rad" },
  // u itself (lighter) and its moving RMS over the answer's u_rms_window_s: a
  // switching law's command is a band at any zoom; its RMS reads as a level.
  { id: "u", title: "command u (lighter) and its moving RMS", unit: "V", column: "u_rms_V", also: "u_V" },
  { id: "dist", title: "disturbance: D̂ and D (lighter)", unit: "rad/s²", column: "d_hat", also: "d" },
];

function seriesFor(plot, names, refNames) {
  const s = [{ label: "t [s]" }];
  // The reference first, so the current curves are drawn over it.
  for (const n of refNames || []) {
    s.push({ label: `ref ${n}`, stroke: GREY, width: 1 });
    if (plot.also) s.push({ label: `ref ${n} D`, stroke: light(GREY), width: 1 });
  }
  if (plot.reference) s.push({ label: "θd", stroke: "#000", width: 1 });
  names.forEach((n) => {
    // D first, so D̂ (what the controller uses) is drawn over it.
    if (plot.also) s.push({ label: `${n} D`, stroke: light(colourOf(n)), width: 1 });
    s.push({ label: n, stroke: colourOf(n), width: 1 });
  });
  return s;
}

/** [x, (θd,) one or two columns per controller] of a response. */
function table(plot, data, withReference) {
  const cols = [data.t_s];
  if (plot.reference && withReference) cols.push(data.reference_rad);
  for (const c of data.controllers) {
    if (plot.also) cols.push(c[plot.also]);
    cols.push(c[plot.column]);
  }
  return cols;
}

function legendItem(text, color) {
  const item = document.createElement("span");
  item.className = "key";
  const line = document.createElement("span");
  line.className = "line";
  line.style.borderTopColor = color; // CSSOM: allowed by the CSP
  item.append(line, text);
  return item;
}

/** The same numbers in every column (a plot whose data did not change is not drawn again). */
function sameColumns(a, b) {
  if (a.length !== b.length) return false;
  for (let c = 0; c < a.length; c++) {
    const x = a[c];
    const y = b[c];
    if (x === y) continue;
    if (!x || !y || x.length !== y.length) return false;
    for (let i = 0; i < x.length; i++) if (x[i] !== y[i] && !(x[i] !== x[i] && y[i] !== y[i])) return false;
  }
  return true;
}

export class Plots {
  /** @param onWindow ([t0, t1] | null) when the user selects a window (drag) or resets it (double click) */
  constructor(root, onWindow) {
    this.root = root;
    this.onWindow = onWindow;
    this.plots = [];
    this.layout = "";
    this.sync = uPlot.sync("eostab");
    this.cachedWidth = 0;
    this.measure();
  }

  /** Reads the plots' width from the layout: at start and on a resize only, never while drawing. */
  measure() {
    this.cachedWidth = Math.max(200, Math.floor(this.root.clientWidth - 8));
  }

  width() {
    return this.cachedWidth;
  }

  build(names, refNames) {
    for (const p of this.plots) p.u.destroy();
    this.root.replaceChildren();
    this.plots = [];
    this.measure();
    const width = this.width();
    // Shown while a preview is drawn (the class on the root greys the plots; style.css).
    const badge = document.createElement("div");
    badge.className = "preview-badge";
    badge.textContent = "preview: simulated at the control period, exact run follows";
    this.root.append(badge);
    const legend = document.createElement("div");
    legend.className = "legend";
    names.forEach((n) => legend.append(legendItem(n, colourOf(n))));
    legend.append(
      legendItem("θd (the reference input)", "#000"),
      legendItem("lighter tone: D, the true disturbance; u, the raw command", light("#555555")),
    );
    if (refNames) legend.append(legendItem(`frozen reference (${refNames.join(", ")})`, GREY));
    this.root.append(legend);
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
          series: seriesFor(plot, names, refNames),
          cursor: { sync: { key: this.sync.key }, drag: { x: true, y: false, setScale: false } },
          legend: { show: false },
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
      this.plots.push({ plot, u, drawn: null });
    }
    this.layout = JSON.stringify([names, refNames || null]);
  }

  /**
   * Hands a response to the plots (`ref`: a frozen response, or null; `provisional`: a preview, drawn
   * greyed with its badge). Only a plot whose columns changed is given new data; uPlot draws it in a
   * microtask. Nothing here reads the layout.
   */
  draw(data, ref, provisional = false) {
    const names = data.controllers.map((c) => c.name);
    const refNames = ref ? ref.data.controllers.map((c) => c.name) : null;
    const layout = JSON.stringify([names, refNames]);
    if (layout !== this.layout) this.build(names, refNames);
    if (this.root.classList.contains("provisional") !== provisional) this.root.classList.toggle("provisional");
    this.redrawn = 0;
    for (const entry of this.plots) {
      const { plot, u } = entry;
      const cur = table(plot, data, true);
      let aligned = cur;
      if (ref) {
        const r = table(plot, ref.data, false);
        const sameX = r[0].length === cur[0].length && r[0].every((x, i) => x === cur[0][i]);
        aligned = sameX ? [cur[0], ...r.slice(1), ...cur.slice(1)] : uPlot.join([r, cur]);
      }
      if (entry.drawn && sameColumns(entry.drawn, aligned)) continue;
      entry.drawn = aligned;
      u.setData(aligned);
      this.redrawn++;
    }
  }

  /** Series drawn per plot (without x). */
  seriesCount() {
    return this.plots.map(({ u }) => u.series.length - 1);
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

  /** Plots given new data by the last draw() (0 to 4). */
  redrawnCount() {
    return this.redrawn;
  }
}
