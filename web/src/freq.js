// The frequency tab (docs/serve.md, "The loop in frequency"): the Bode plot of
// the closed loop (reference -> angle, T) and of the loop broken at the command
// (L = -u_c/u_p), with the coherence of each point and the classical margins.
// Every point is one POST /api/frequency, measured by the engine of `eostab
// freq`; the margins are POST /api/frequency-margins, the engine of `eostab
// margins`. The page only asks, one point at a time (the progress bar), and
// can stop between points (cancel).
import uPlot from "uplot";
import { colourOf } from "./plots.js";

/** The frequencies asked for: log-spaced [Hz]. */
export function frequencyGrid(fromHz = 0.2, toHz = 20, n = 16) {
  return Array.from({ length: n }, (_, i) => fromHz * Math.pow(toHz / fromHz, i / (n - 1)));
}

const LOOPS = [
  { id: "closed", label: "closed loop T = θ/θd" },
  { id: "broken", label: "broken loop L = −uc/up" },
];

function light(hex) {
  const n = parseInt(hex.slice(1), 16);
  const mix = (v) => Math.round(v + (255 - v) * 0.5);
  return "#" + [n >> 16, (n >> 8) & 255, n & 255].map((v) => mix(v).toString(16).padStart(2, "0")).join("");
}

export class FrequencyTab {
  /** @param post (path, body) -> {status, json}; @param input () -> {scenario, source, overrides} */
  constructor(root, post, input) {
    this.root = root;
    this.post = post;
    this.input = input;
    this.run = null; // {cancelled} of the measurement running
    this.points = { closed: [], broken: [] };
    this.plots = [];
    this.controller = "";
  }

  $(sel) {
    return this.root.querySelector(sel);
  }

  setControllers(names) {
    const sel = this.$("#freq-controller");
    sel.replaceChildren(...names.map((n) => new Option(n, n)));
    this.clear();
  }

  clear() {
    this.points = { closed: [], broken: [] };
    this.$("#freq-margins").textContent = "";
    this.$("#freq-status").textContent = "not computed: press compute";
    this.$("#freq-progress").value = 0;
    this.draw();
  }

  build(width) {
    for (const p of this.plots) p.destroy();
    this.plots = [];
    const box = this.$("#freq-plots");
    box.replaceChildren();
    const colour = colourOf(this.controller);
    const series = [{}, ...LOOPS.map((l, i) => ({ label: l.label, stroke: i === 0 ? colour : light(colour), width: 1.5, points: { show: true, size: 4 } }))];
    const spec = [
      { id: "gain", title: "gain", unit: "dB" },
      { id: "phase", title: "phase", unit: "°" },
      { id: "coherence", title: "coherence (1: linear at that frequency)", unit: "" },
    ];
    // One x axis for the three panels: log, cut to the measured frequencies, the same width.
    const grid = frequencyGrid();
    for (const s of spec) {
      const div = document.createElement("div");
      div.className = "plot";
      div.dataset.freqPlot = s.id;
      box.append(div);
      this.plots.push(
        new uPlot(
          {
            title: s.title,
            width,
            height: s.id === "coherence" ? 140 : 190,
            scales: { x: { time: false, distr: 3, range: [grid[0], grid.at(-1)] }, ...(s.id === "coherence" ? { y: { range: [0, 1.05] } } : {}) },
            axes: [{ label: "f [Hz]" }, { label: s.unit, size: 60 }],
            series,
            legend: { show: s.id === "gain" },
          },
          [[]],
          div,
        ),
      );
    }
    this.width = width;
  }

  draw() {
    const width = Math.max(200, Math.floor(this.$("#freq-plots").clientWidth || this.width || 600) - 8);
    if (!this.plots.length || width !== this.width || this.built !== this.controller) {
      this.build(width);
      this.built = this.controller;
    }
    const fs = [...new Set([...this.points.closed, ...this.points.broken].map((p) => p.f_hz))].sort((a, b) => a - b);
    const col = (loop, key) => fs.map((f) => {
      const p = this.points[loop].find((q) => q.f_hz === f);
      return p && p[key] !== null ? p[key] : null;
    });
    const unwrap = (v) => {
      let last = null;
      let shift = 0;
      return v.map((x) => {
        if (x === null) return null;
        if (last !== null) {
          while (x + shift - last > 180) shift -= 360;
          while (x + shift - last < -180) shift += 360;
        }
        last = x + shift;
        return last;
      });
    };
    const data = [
      [fs, col("closed", "gain_db"), col("broken", "gain_db")],
      [fs, unwrap(col("closed", "phase_deg")), unwrap(col("broken", "phase_deg"))],
      [fs, col("closed", "coherence"), col("broken", "coherence")],
    ];
    this.plots.forEach((u, i) => u.setData(data[i]));
  }

  cancel() {
    if (this.run) this.run.cancelled = true;
  }

  /** Measures both loops point by point, then the margins of the broken one. */
  async compute() {
    this.cancel();
    const run = { cancelled: false };
    this.run = run;
    this.controller = this.$("#freq-controller").value;
    this.points = { closed: [], broken: [] };
    this.$("#freq-margins").textContent = "";
    const grid = frequencyGrid();
    const total = grid.length * LOOPS.length;
    const bar = this.$("#freq-progress");
    bar.max = total;
    bar.value = 0;
    this.$("#freq-cancel").disabled = false;
    this.$("#freq-run").disabled = true;
    const status = this.$("#freq-status");
    let done = 0;
    const t0 = performance.now();
    try {
      for (const loop of LOOPS) {
        for (const f of grid) {
          if (run.cancelled) {
            status.textContent = `cancelled after ${done} of ${total} points`;
            return;
          }
          status.textContent = `${loop.label}: ${f.toPrecision(3)} Hz (${done + 1} of ${total})`;
          const res = await this.post("/api/frequency", { ...this.input(), controller: this.controller, loop: loop.id, f_hz: f });
          if (run.cancelled) {
            status.textContent = `cancelled after ${done} of ${total} points`;
            return;
          }
          if (res.status === 503) {
            await new Promise((r) => setTimeout(r, 1000 * (res.retryAfter || 1)));
            continue; // busy: this point is skipped, the next one asked
          }
          if (res.status !== 200) {
            status.textContent = res.json.error;
            return;
          }
          this.points[loop.id].push(res.json);
          bar.value = ++done;
          this.draw();
        }
      }
      status.textContent = `${done} points in ${((performance.now() - t0) / 1000).toFixed(1)} s`;
      const valid = this.points.broken.filter((p) => p.re !== null);
      const m = await this.post("/api/frequency-margins", {
        points: valid.map((p) => ({ frequency_hz: p.frequency_hz, re: p.re, im: p.im, coherence: p.coherence })),
      });
      this.$("#freq-margins").textContent = m.status === 200 ? marginsText(m.json) : m.json.error;
    } finally {
      if (this.run === run) {
        this.run = null;
        this.$("#freq-cancel").disabled = true;
        this.$("#freq-run").disabled = false;
      }
    }
  }
}

function fmt(v, d) {
  return v === null || v === undefined ? "–" : Number(v.toPrecision(d)).toString();
}

/** "gain margin 12.3 dB at 4.5 Hz · phase margin 45.6° at 1.2 Hz · delay margin 6.1 ms", or the notes. */
export function marginsText(m) {
  const parts = [];
  parts.push(m.gain_margin_db !== null ? `gain margin ${fmt(m.gain_margin_db, 3)} dB at ${fmt(m.phase_crossover_hz, 3)} Hz` : "gain margin: –");
  parts.push(m.phase_margin_deg !== null ? `phase margin ${fmt(m.phase_margin_deg, 3)}° at ${fmt(m.gain_crossover_hz, 3)} Hz` : "phase margin: –");
  if (m.delay_margin_s !== null) parts.push(`delay margin ${fmt(m.delay_margin_s * 1000, 3)} ms`);
  let text = parts.join(" · ");
  if (m.notes && m.notes.length) text += ` (${m.notes.join("; ")})`;
  return text;
}
