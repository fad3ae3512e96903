// The metrics table: one row per metric column of GET /api/schema (key,
// label, unit, printed format, which way is better), one column per
// controller, the best ones marked as the server ranked them. Each cell keeps
// the full-precision value in data-value; the text is the printed precision.
import { COLORS } from "./plots.js";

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

export function renderMetrics(root, columns, data, ref) {
  const table = document.createElement("table");
  table.id = "metrics-table";
  const head = document.createElement("tr");
  head.append(cell("th", "metric"));
  data.controllers.forEach((c, i) => {
    const th = cell("th", c.name, { "data-controller": c.name });
    th.style.borderBottomColor = COLORS[i % COLORS.length];
    head.append(th);
  });
  head.append(cell("th", "best"));
  const thead = document.createElement("thead");
  thead.append(head);
  table.append(thead);
  const body = document.createElement("tbody");
  const refBy = new Map((ref ? ref.data.controllers : []).map((c) => [c.name, c]));
  for (const m of columns) {
    const tr = document.createElement("tr");
    tr.dataset.metric = m.key;
    tr.append(cell("th", m.unit ? `${m.label} [${m.unit}]` : m.label, { scope: "row" }));
    const best = (data.best && data.best[m.key]) || [];
    for (const c of data.controllers) {
      const v = c.metrics[m.key];
      const td = cell("td", formatMetric(v, m.format), {
        "data-controller": c.name,
        "data-metric": m.key,
        "data-value": v === null ? "null" : String(v),
      });
      if (best.includes(c.name)) td.classList.add("best");
      const r = refBy.get(c.name);
      if (r) td.append(cell("span", ` (ref ${formatMetric(r.metrics[m.key], m.format)})`, { class: "ref" }));
      tr.append(td);
    }
    tr.append(cell("td", m.better === "none" ? "" : best.join(", ") || "–", { class: "best-name" }));
    body.append(tr);
  }
  const status = document.createElement("tr");
  status.append(cell("th", "status", { scope: "row" }));
  for (const c of data.controllers)
    status.append(cell("td", c.metrics.diverged ? `DIVERGED at ${c.metrics.diverged_time_s} s` : "ok", {
      "data-controller": c.name,
      "data-metric": "status",
      title: c.metrics.message || "",
    }));
  status.append(cell("td", ""));
  body.append(status);
  table.append(body);
  root.replaceChildren(table);
}
