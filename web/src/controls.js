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
  // The key as the scenario file spells it, then what its declaration says.
  const parts = [`${p.set}${p.symbol ? ` (${p.symbol})` : ""}`, p.description, `valid: ${p.range}`, `default: ${p.default}`];
  if (!p.in_file) parts.push("(not in the file: the default applies)");
  return parts.join("\n");
}

export class Controls {
  /**
   * @param root      container element
   * @param onChange  (key, text, origin, tInput) when a value changes; text "" means "back to the file's value"
   */
  constructor(root, onChange) {
    this.root = root;
    this.onChange = onChange;
    this.rows = new Map();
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
      for (const p of g.params) box.append(this.row(p));
      this.root.append(box);
    }
  }

  row(p) {
    const id = "p-" + p.set.replace(/[^A-Za-z0-9_-]/g, "_");
    const row = el("div", { class: "param", "data-set": p.set, title: tooltip(p) });
    // The declared display label ("switching gain F"), derived from the key's
    // one declaration (eostab list --format json); the raw key in the tooltip.
    const label = el("label", { for: id }, p.label || p.key);
    if (p.unit) label.append(el("span", { class: "unit", text: ` [${p.unit}]` }));
    const msg = el("div", { class: "msg", role: "alert", "data-msg-for": p.set });
    const reset = el("button", { class: "reset", type: "button", title: "back to the file's value", text: "↺" });
    const entry = { p, row, msg, reset, base: p.value };
    if (p.type === "choice") {
      const sel = el("select", { id, "aria-label": `${p.key} choice` });
      for (const c of p.choices) sel.append(el("option", { value: c, text: c }));
      sel.value = p.value;
      sel.addEventListener("change", () => this.changed(entry, sel.value, "field"));
      entry.field = sel;
      row.append(label, sel, reset, msg);
    } else if (p.type === "bool") {
      const box = el("input", { id, type: "checkbox", "aria-label": `${p.key} switch` });
      box.checked = !!p.value;
      box.addEventListener("change", () => this.changed(entry, String(box.checked), "field"));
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
      field.addEventListener("change", () => {
        const text = field.value.trim();
        const v = Number(text);
        if (text !== "" && Number.isFinite(v)) slider.value = String(map.toPosition(v));
        this.changed(entry, text, "field", performance.now());
      });
      Object.assign(entry, { field, slider, map });
      row.append(label, slider, field, reset, msg);
    }
    reset.addEventListener("click", () => this.reset(entry.p.set, true));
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
    return true;
  }

  reset(key, notify) {
    const e = this.rows.get(key);
    if (!e) return;
    if (e.p.type === "bool") e.field.checked = !!e.base;
    else e.field.value = String(e.base);
    if (e.slider) e.slider.value = String(e.map.toPosition(e.base));
    e.row.classList.remove("overridden");
    this.clearError(key);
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
