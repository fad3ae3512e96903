// The metrics table: one row per metric column of GET /api/schema (key,
// label, unit, printed format, which way is better), one column per
// controller, the best ones marked as the server ranked them. Each cell keeps
// the full-precision value in data-value; the text is the printed precision.
import { colourOf } from "./plots.js";

/** A metric value as printed: fixed, sci or general with the column's digits; "–" when undefined. */
export function formatMetric(value, format) {
  if (value === null || value === undefined) return "–";
  if (!Number.isFinite(value)) return String(value);
  const d = format.digits;
  if (format.kind === "fixed") return value.toFixed(d);
  if (format.kind === "sci") return value.toExponential(d);
  return Number(value.toPrecision(d)).toString();
}

function cell(tag, text, attrs = {}) {
  const c = document.createElement(tag);
  c.textContent = text;
  for (const [k, v] of Object.entries(attrs)) c.setAttribute(k, v);
  return c;
}

function build(root, columns, names, withRef) {
  const table = document.createElement("table");
  table.id = "metrics-table";
  const head = document.createElement("tr");
  head.append(cell("th", "metric"));
  names.forEach((n) => {
    const th = cell("th", n, { "data-controller": n });
    th.style.borderBottomColor = colourOf(n); // CSSOM: allowed by the CSP
    head.append(th);
  });
  head.append(cell("th", "best"));
  const thead = document.createElement("thead");
  thead.append(head);
  table.append(thead);
  const body = document.createElement("tbody");
  const cells = new Map(); // "metric/controller" -> {td, value, ref}
  for (const m of [...columns, { key: "status", label: "status", unit: "" }]) {
    const tr = document.createElement("tr");
    tr.dataset.metric = m.key;
    tr.append(cell("th", m.unit ? `${m.label} [${m.unit}]` : m.label, { scope: "row" }));
    for (const n of names) {
      const td = cell("td", "", { "data-controller": n, "data-metric": m.key });
      const value = document.createTextNode("");
      td.append(value);
      let ref = null;
      if (withRef && m.key !== "status") {
        ref = cell("span", "", { class: "ref" });
        td.append(ref);
      }
      cells.set(`${m.key}/${n}`, { td, value, ref });
      tr.append(td);
    }
    const best = cell("td", "", { class: "best-name" });
    cells.set(`${m.key}/best`, { td: best });
    tr.append(best);
    body.append(tr);
  }
  table.append(body);
  root.replaceChildren(table);
  return { key: JSON.stringify([columns.map((c) => c.key), names, withRef]), cells };
}

let current = null;

function set(target, property, value) {
  if (target[property] !== value) target[property] = value;
}

/** Fills the table with an answer (and the frozen reference's values); the rows and columns are built once per layout. */
export function renderMetrics(root, columns, data, ref) {
  const names = data.controllers.map((c) => c.name);
  const key = JSON.stringify([columns.map((c) => c.key), names, !!ref]);
  if (!current || current.key !== key || !root.contains(current.cells.values().next().value.td))
    current = build(root, columns, names, !!ref);
  const refBy = new Map((ref ? ref.data.controllers : []).map((c) => [c.name, c]));
  for (const m of columns) {
    const best = (data.best && data.best[m.key]) || [];
    for (const c of data.controllers) {
      const v = c.metrics[m.key];
      const e = current.cells.get(`${m.key}/${c.name}`);
      // Only what changed is touched: a controller that was not simulated again keeps its cells as they are.
      set(e.value, "nodeValue", formatMetric(v, m.format));
      set(e.td.dataset, "value", v === null ? "null" : String(v));
      if (e.td.classList.contains("best") !== best.includes(c.name)) e.td.classList.toggle("best");
      const r = refBy.get(c.name);
      if (e.ref) set(e.ref, "textContent", r ? ` (ref ${formatMetric(r.metrics[m.key], m.format)})` : "");
    }
    set(current.cells.get(`${m.key}/best`).td, "textContent", m.better === "none" ? "" : best.join(", ") || "–");
  }
  for (const c of data.controllers) {
    const e = current.cells.get(`status/${c.name}`);
    set(e.value, "nodeValue", c.metrics.diverged ? `DIVERGED at ${c.metrics.diverged_time_s} s` : "ok");
    set(e.td, "title", c.metrics.message || "");
  }
}
