// The parameter panel, drawn from POST /api/parameters (which the server
// derives from the key table, the one behind `eostab list`): a slider and a
// number field per numeric key, a list per choice, a box per boolean. This
// file holds no key names, units or ranges of its own.

function sig(v, digits) {
  return Number(v.toPrecision(digits));
}

/** Slider position <-> value for one key's slider spec {min, max, scale, step?, digits?}. */
export class SliderMap {
  constructor(spec) {
    this.spec = spec;
    this.discrete = spec.step !== undefined;
    this.positions = 1000;
  }
  attrs() {
    const s = this.spec;
    return this.discrete ? { min: s.min, max: s.max, step: s.step } : { min: 0, max: this.positions, step: 1 };
  }
  toValue(pos) {
    const s = this.spec;
    if (this.discrete) return Number(pos);
    const f = Number(pos) / this.positions;
    const v = s.scale === "log" ? s.min * Math.pow(s.max / s.min, f) : s.min + (s.max - s.min) * f;
    return sig(v, s.digits || 4);
  }
  toPosition(value) {
    const s = this.spec;
    const v = Math.min(Math.max(value, s.min), s.max);
    if (this.discrete) return v;
    const f = s.scale === "log" ? Math.log(v / s.min) / Math.log(s.max / s.min) : (v - s.min) / (s.max - s.min);
    return Math.round(f * this.positions);
  }
}

function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === "class") e.className = v;
    else if (k === "text") e.textContent = v;
    else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c);
  return e;
}

function tooltip(p) {
  // What its declaration says, then the key as the scenario file spells it.
  const parts = [p.description, `key: ${p.set}`, `valid: ${p.range}`, `default: ${p.default}`];
  if (p.read_only) parts.push("derived: computed by the simulator from the keys above it, unless the file gives it");
  else if (!p.in_file) parts.push("(not in the file: the default applies)");
  return parts.join("\n");
}

/** A typeset symbol: "σ_th" -> σ<sub>th</sub>, "T_c/J" -> T<sub>c</sub>/J (built as nodes, no markup parsed). */
export function symbolNode(symbol) {
  const out = el("span", { class: "sym" });
  const re = /_([A-Za-z0-9]+)/g;
  let last = 0;
  for (let m = re.exec(symbol); m; m = re.exec(symbol)) {
    out.append(symbol.slice(last, m.index), el("sub", { text: m[1] }));
    last = m.index + m[0].length;
  }
  out.append(symbol.slice(last));
  return out;
}

/** The label the page shows: "F — initial switching gain [rad/s²]", from the key's declared display fields. */
function labelNodes(p, id) {
  const label = el("label", { for: id });
  if (p.symbol) label.append(symbolNode(p.symbol), " — ");
  label.append(p.label || p.key);
  if (p.unit) label.append(el("span", { class: "unit", text: ` [${p.unit}]` }));
  return label;
}

/** The slider steps one key press moves: 1, or 10 with Shift. */
const NUDGE = { ArrowRight: 1, ArrowUp: 1, ArrowLeft: -1, ArrowDown: -1, PageUp: 10, PageDown: -10 };

export class Controls {
  /**
   * @param root      container element
   * @param onChange  (key, text, origin, tInput) when a value changes; text "" means "back to the file's value"
   */
  constructor(root, onChange, { onCommit = () => {}, onTune = () => {} } = {}) {
    this.root = root;
    this.onChange = onChange;
    this.onCommit = onCommit; // a change the undo history keeps (a released slider, a key press, a field)
    this.onTune = onTune; // (controller, omega, robustness, origin) from a group's tuner sliders
    this.rows = new Map();
    this.tuners = new Map(); // controller name -> {omega, rho, ...}
  }

  build(groups, colourOf) {
    this.root.replaceChildren();
    this.rows.clear();
    for (const g of groups) {
      const box = el("details", { class: `group group-${g.kind}`, "data-group": g.id });
      box.open = g.kind === "controller" || g.kind === "plant" || g.kind === "disturbance";
      const summary = el("summary", { title: `${g.section}\n${g.description}` }, g.title);
      if (g.kind === "controller") {
        const swatch = el("span", { class: "swatch" });
        swatch.style.background = colourOf(g.id.slice("controller.".length));  // CSSOM: allowed by the CSP
        summary.prepend(swatch);
      }
      box.append(summary);
      if (g.tuner) box.append(this.tuner(g.id.slice("controller.".length), g.tuner));
      for (const p of g.params) box.append(this.row(p));
      this.root.append(box);
    }
    this.refreshApplies();
  }

  /**
   * The response / robustness pair of one controller (POST /api/tuner maps it onto the law's gains,
   * docs/serve.md "The tuner"): ω on a log slider two decades wide around where the gains put it, ρ in [0, 1].
   */
  tuner(name, t) {
    const box = el("div", { class: "tuner", "data-tuner": name, title: "response time and robustness, mapped onto this law's gains by eostab (docs/serve.md, The tuner)" });
    const omega = new SliderMap({ min: t.omega_rad_s / 10, max: t.omega_rad_s * 10, scale: "log", digits: 4 });
    const rho = new SliderMap({ min: 0, max: 1, scale: "linear", digits: 3 });
    const ws = el("input", { type: "range", "aria-label": `${name} response slider`, ...omega.attrs() });
    const rs = el("input", { type: "range", "aria-label": `${name} robustness slider`, ...rho.attrs() });
    const wt = el("output", { class: "tuner-value" });
    const rt = el("output", { class: "tuner-value" });
    const entry = { name, ws, rs, omega, rho };
    const text = () => {
      const w = omega.toValue(ws.value);
      wt.textContent = `τ = 1/ω = ${Number((1 / w).toPrecision(3))} s (ω = ${w} rad/s)`;
      rt.textContent = `ρ = ${rho.toValue(rs.value)}`;
    };
    entry.set = (w, r) => {
      ws.value = String(omega.toPosition(w));
      rs.value = String(rho.toPosition(r));
      text();
    };
    entry.set(t.omega_rad_s, t.robustness);
    const send = (origin) => {
      text();
      this.onTune(name, omega.toValue(ws.value), rho.toValue(rs.value), origin);
    };
    for (const s of [ws, rs]) {
      s.addEventListener("input", () => send("slider"));
      s.addEventListener("change", () => send("commit"));
      this.nudgeable(s, s === ws ? omega : rho, () => send("commit"));
    }
    box.append(
      el("div", { class: "tuner-title", text: "tuner" }),
      el("span", { class: "tuner-end", text: "slower" }), ws, el("span", { class: "tuner-end", text: "faster" }), wt,
      el("span", { class: "tuner-end", text: "aggressive" }), rs, el("span", { class: "tuner-end", text: "robust" }), rt,
    );
    this.tuners.set(name, entry);
    return box;
  }

  /** Arrow keys on a focused slider step it by one position, ten with Shift (PageUp/PageDown: ten). */
  nudgeable(slider, map, commit) {
    slider.addEventListener("keydown", (ev) => {
      const n = NUDGE[ev.key];
      if (n === undefined || ev.ctrlKey || ev.metaKey || ev.altKey) return;
      ev.preventDefault();
      const step = map.discrete ? Number(map.spec.step) : 1;
      const pos = Number(slider.value) + n * (ev.shiftKey ? 10 : 1) * step;
      const clamped = Math.min(Math.max(pos, Number(slider.min)), Number(slider.max));
      if (clamped === Number(slider.value)) return;
      slider.value = String(clamped);
      slider.dispatchEvent(new Event("input"));
      commit();
    });
  }

  /** Hides the keys that do not apply: a static "applies": false, or the choice their declaration names. */
  refreshApplies() {
    for (const e of this.rows.values()) {
      const p = e.p;
      let on = p.applies !== false || !!p.applies_if;
      if (p.applies_if) {
        const c = this.rows.get(p.applies_if.set);
        on = c ? p.applies_if.values.includes(c.field.value) : p.applies !== false;
      }
      if (e.row.hidden === on) e.row.hidden = !on;
    }
  }

  /** Shows the derived values of an answer ("derived": {KEY: value}) in their read-only rows. */
  showDerived(values) {
    for (const [key, v] of Object.entries(values || {})) {
      const e = this.rows.get(key);
      if (e && e.p.read_only) {
        const text = String(Number(v.toPrecision(6)));
        if (e.field.value !== text) e.field.value = text;
        e.field.dataset.value = String(v);
      }
    }
  }

  row(p) {
    const id = "p-" + p.set.replace(/[^A-Za-z0-9_-]/g, "_");
    const row = el("div", { class: "param", "data-set": p.set, title: tooltip(p) });
    // The declared display fields (symbol, label, unit: the key's one declaration,
    // eostab list --format json); the description and the raw key in the tooltip.
    const label = labelNodes(p, id);
    const msg = el("div", { class: "msg", role: "alert", "data-msg-for": p.set });
    const reset = el("button", { class: "reset", type: "button", title: "back to the file's value", text: "↺" });
    const entry = { p, row, msg, reset, base: p.value };
    if (p.read_only) {
      // Derived (the plant's a and b from R, Km, Ce, Ku, J): the simulator's value, not an editable 0.
      row.classList.add("derived");
      const out = el("input", { id, type: "text", class: "num", readonly: "", tabindex: "-1", "aria-label": `${p.key} value (derived)` });
      entry.field = out;
      this.rows.set(p.set, entry);
      this.showDerived({ [p.set]: p.value });
      row.append(label, el("span", { class: "derived-note", text: "derived" }), out, msg);
      return row;
    }
    if (p.type === "choice") {
      const sel = el("select", { id, "aria-label": `${p.key} choice` });
      for (const c of p.choices) sel.append(el("option", { value: c, text: c }));
      sel.value = p.value;
      sel.addEventListener("change", () => {
        this.changed(entry, sel.value, "field");
        this.refreshApplies();
        this.onCommit();
      });
      entry.field = sel;
      row.append(label, sel, reset, msg);
    } else if (p.type === "bool") {
      const box = el("input", { id, type: "checkbox", "aria-label": `${p.key} switch` });
      box.checked = !!p.value;
      box.addEventListener("change", () => {
        this.changed(entry, String(box.checked), "field");
        this.onCommit();
      });
      entry.field = box;
      row.append(label, box, reset, msg);
    } else {
      const map = new SliderMap(p.slider);
      const slider = el("input", { type: "range", "aria-label": `${p.key} slider`, ...map.attrs() });
      slider.value = String(map.toPosition(p.value));
      const field = el("input", { id, type: "text", inputmode: "decimal", class: "num", "aria-label": `${p.key} value` });
      field.value = String(p.value);
      slider.addEventListener("input", () => {
        const t = performance.now();
        const text = String(map.toValue(slider.value));
        field.value = text;
        this.changed(entry, text, "slider", t);
      });
      slider.addEventListener("change", () => this.onCommit());
      this.nudgeable(slider, map, () => this.onCommit());
      field.addEventListener("change", () => {
        const text = field.value.trim();
        const v = Number(text);
        if (text !== "" && Number.isFinite(v)) slider.value = String(map.toPosition(v));
        this.changed(entry, text, "field", performance.now());
        this.onCommit();
      });
      Object.assign(entry, { field, slider, map });
      row.append(label, slider, field, reset, msg);
    }
    reset.addEventListener("click", () => {
      this.reset(entry.p.set, true);
      this.onCommit();
    });
    this.rows.set(p.set, entry);
    return row;
  }

  changed(entry, text, origin, t = performance.now()) {
    entry.row.classList.toggle("overridden", text !== "");
    this.clearError(entry.p.set);
    this.onChange(entry.p.set, text, origin, t);
  }

  /**
   * The values one arrow-key step below and above the key's slider (what the
   * look-ahead computes while the user pauses), as the texts the slider would
   * send; [] for a key without a slider.
   */
  neighbours(key) {
    const e = this.rows.get(key);
    if (!e || !e.slider) return [];
    const step = e.map.discrete ? Number(e.map.spec.step) : 1;
    const lo = Number(e.slider.min);
    const hi = Number(e.slider.max);
    const pos = Number(e.slider.value);
    const out = [];
    for (const p of [pos + step, pos - step]) {
      if (p < lo || p > hi) continue;
      const text = String(e.map.toValue(p));
      if (text !== e.field.value) out.push(text);
    }
    return out;
  }

  /** Shows `text` as the key's value (from a link or a loaded state) without sending anything. */
  show(key, text) {
    const e = this.rows.get(key);
    if (!e) return false;
    e.row.classList.add("overridden");
    if (e.p.type === "bool") e.field.checked = text === "true";
    else e.field.value = text;
    if (e.slider && Number.isFinite(Number(text))) e.slider.value = String(e.map.toPosition(Number(text)));
    if (e.p.type === "choice") this.refreshApplies();
    return true;
  }

  /** The text a key shows now (what an undo step compares). */
  value(key) {
    const e = this.rows.get(key);
    if (!e) return undefined;
    return e.p.type === "bool" ? String(e.field.checked) : e.field.value;
  }

  reset(key, notify) {
    const e = this.rows.get(key);
    if (!e) return;
    if (e.p.type === "bool") e.field.checked = !!e.base;
    else e.field.value = String(e.base);
    if (e.slider) e.slider.value = String(e.map.toPosition(e.base));
    e.row.classList.remove("overridden");
    this.clearError(key);
    if (e.p.type === "choice") this.refreshApplies();
    if (notify) this.onChange(key, "", "reset", performance.now());
  }

  showError(key, message) {
    const e = this.rows.get(key);
    if (!e) return false;
    e.msg.textContent = message;
    e.row.classList.add("invalid");
    e.row.closest("details").open = true;
    return true;
  }

  clearError(key) {
    const e = this.rows.get(key);
    if (!e) return;
    e.msg.textContent = "";
    e.row.classList.remove("invalid");
  }

  clearErrors() {
    for (const key of this.rows.keys()) this.clearError(key);
  }
}
