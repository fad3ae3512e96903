// The page of `eostab serve` (docs/serve.md). It holds the scenario as text
// plus the overrides ("KEY=VALUE", as `--set` takes them), sends them with
// every request and draws the answers: the server validates, simulates,
// decimates and ranks. Every slider input is sent at once with a sequence
// number; the server runs only a client's newest request (older waiting ones
// are answered 409) and the page drops any answer older than the one drawn.
// A parameter change asks first for a preview (simulated at the control
// period, no metrics), drawn as provisional, then for the exact run, which
// replaces it; while the user pauses, the neighbours of the last slider moved
// are computed ahead, so stepping to one is answered from the server's store.
// Answers come as binary arrays (web/src/binary.js).
import "uplot/dist/uPlot.min.css";
import "./style.css";
import { Controls } from "./controls.js";
import { Plots, colourOf, setStyles } from "./plots.js";
import { formatMetric, renderMetrics } from "./metrics.js";
import { decodeView, encodeView } from "./url-state.js";
import { decodeAnswer } from "./binary.js";
import { FrequencyTab } from "./freq.js";

const $ = (id) => document.getElementById(id);
const client = "page-" + crypto.randomUUID();
const refClient = client + "-ref";
/** A pause this long after the last exact answer starts the look-ahead [ms]. */
const AHEAD_MS = 250;
/** Override lists the page remembers as computed ahead (the server keeps 6 controller runs per page besides the last). */
const AHEAD_KEEP = 2; // the two neighbours of the current state: what the store surely still holds

const state = {
  schema: null,
  examples: [],
  startup: null,
  source: "",
  text: "",
  overrides: new Map(), // key -> value text, in the order they were first set
  good: new Map(), // the overrides of the last request that simulated
  window: null, // [t0, t1] or null (the whole run)
  seq: 0, // last sent
  applied: 0, // last drawn exact answer
  previewed: 0, // last drawn preview
  errorSeq: 0, // last answered with a 400
  inFlight: 0,
  inputTime: new Map(), // seq -> performance.now() of the input that caused it
  last: null, // last drawn response (a preview or an exact one)
  lastExact: null, // last drawn exact response
  lastPreview: null, // last drawn preview
  ref: null, // frozen reference: {data, input, window}
  refSeq: 0,
  stats: { sent: 0, applied: 0, previews: 0, dropped: 0, superseded: 0, busy: 0, rejected: 0 },
  latencies: [], // {kind: "preview" | "exact", seq, ms, simulate_ms, request_ms, decode_ms, draw_ms, reused, ...}
  lastKey: null, // the key the last parameter change was of
  ahead: { enabled: true, timer: 0, seq: 0, sent: 0, done: 0, ready: new Set(), running: false },
  history: { states: [[]], at: 0 }, // the undo history: override lists, the current one at `at`
  tuner: { seq: 0 }, // the last /api/tuner request sent
  plotWidth: 0, // the points asked for in the last request
  resizePending: false, // a window resize waits out its 200 ms
};

const controls = new Controls($("controls"), onParamChange, { onCommit: commit, onTune: tune });
const plots = new Plots($("plots"), onWindow);
const freqTab = new FrequencyTab($("freq"), (path, body) => post(path, body), () => ({
  scenario: state.text,
  source: state.source,
  overrides: overrideList(state.good),
}));

/** Shows the time plots or the frequency tab; the plots' width is measured again on the way back. */
function showTab(which) {
  const freq = which === "freq";
  $("freq").hidden = !freq;
  $("plots").hidden = freq;
  document.querySelector("#results .hint").hidden = freq;
  $("tab-time").classList.toggle("active", !freq);
  $("tab-freq").classList.toggle("active", freq);
  $("tab-time").setAttribute("aria-selected", String(!freq));
  $("tab-freq").setAttribute("aria-selected", String(freq));
  if (freq) freqTab.draw();
  else {
    plots.measure();
    if (plots.width() !== state.plotWidth) {
      plots.resize();
      simulate();
    }
  }
}

function overrideList(map = state.overrides) {
  return [...map].map(([k, v]) => `${k}=${v}`);
}

function isExample() {
  return state.examples.some((e) => e.source === state.source && e.text === state.text);
}

async function post(path, body) {
  const t = performance.now();
  const res = await fetch(path, {
    method: "POST",
    headers: { "Content-Type": "application/json" },
    body: JSON.stringify(body),
  });
  let json = null;
  try {
    json = await res.json();
  } catch {
    json = { error: `${res.status} ${res.statusText}` };
  }
  return {
    status: res.status,
    json,
    retryAfter: Number(res.headers.get("Retry-After") || 1),
    sent: t, // performance.now() when the request left
    received: performance.now(), // ... and when its JSON was parsed
  };
}

function banner(message) {
  const b = $("banner");
  b.querySelector(".text").textContent = message || "";
  b.hidden = !message;
}

function status(text) {
  $("status").textContent = text;
}

// ---- simulation --------------------------------------------------------------

/** POST /api/simulate asking for the binary answer; the JSON one for errors and look-aheads. */
async function postSimulate(body) {
  const t = performance.now();
  const res = await fetch("/api/simulate", {
    method: "POST",
    headers: { "Content-Type": "application/json", Accept: "application/octet-stream" },
    body: JSON.stringify({ ...body, format: "binary", dtype: "float64" }),
  });
  let json = null;
  let tBody = 0;
  try {
    if (res.status === 200 && (res.headers.get("Content-Type") || "").startsWith("application/octet-stream")) {
      const buf = await res.arrayBuffer();
      tBody = performance.now();
      json = decodeAnswer(buf);
    } else {
      json = await res.json();
      tBody = performance.now();
    }
  } catch (e) {
    json = { error: `${res.status} ${res.statusText}: ${e.message}` };
  }
  const received = performance.now();
  return {
    status: res.status,
    json,
    retryAfter: Number(res.headers.get("Retry-After") || 1),
    sent: t, // performance.now() when the request left
    received, // ... and when its answer was decoded
    decode_ms: received - tBody,
  };
}

function simulateBody(seq, overrides, extra = {}) {
  return {
    client,
    seq,
    scenario: state.text,
    source: state.source,
    overrides,
    points: (state.plotWidth = plots.width()),
    window: state.window,
    ...extra,
  };
}

/** true for a 200 the page may draw; otherwise it counts and handles the answer. */
function usable(res, seq, retry) {
  if (res.status === 409) {
    state.stats.superseded++; // a newer input of this page replaced it on the server
    return false;
  }
  if (res.status === 503) {
    state.stats.busy++;
    if (seq === state.seq) setTimeout(() => seq === state.seq && retry(), 1000 * res.retryAfter);
    return false;
  }
  if (seq < Math.max(state.applied, state.previewed)) {
    state.stats.dropped++; // older than what is drawn
    return false;
  }
  if (res.status !== 200) {
    state.stats.rejected++;
    state.errorSeq = Math.max(state.errorSeq, seq);
    showError(res.json);
    return false;
  }
  return true;
}

/**
 * Sends the current state. With `preview` (a parameter change), a preview first, unless the
 * exact answer is a revisit of a state computed ahead; then the exact run, which replaces it.
 */
async function simulate(tInput = performance.now(), { preview = false } = {}) {
  const seq = ++state.seq;
  cancelAhead();
  state.inputTime.set(seq, tInput);
  const sent = new Map(state.overrides);
  const overrides = overrideList(sent);
  const fromStore = state.ahead.ready.has(JSON.stringify(overrides));
  const retry = () => simulate(tInput, { preview });
  state.stats.sent++;
  state.inFlight++;
  try {
    let exact;
    if (preview && !fromStore) {
      const p = await postSimulate(simulateBody(seq, overrides, { preview: true }));
      if (!usable(p, seq, retry)) return;
      if (seq !== state.seq) return; // a newer input: its own preview and exact run follow
      // The exact run starts on the server while the preview is drawn.
      exact = postSimulate(simulateBody(seq, overrides));
      await show(p, seq, sent, tInput, "preview");
    } else {
      exact = postSimulate(simulateBody(seq, overrides));
    }
    const res = await exact;
    if (!usable(res, seq, retry)) return;
    await show(res, seq, sent, tInput, "exact", fromStore);
    scheduleAhead();
  } catch (e) {
    banner(`no answer from eostab serve (${e.message}); is it still running?`);
  } finally {
    state.inFlight--;
  }
}

/** Draws an answer and records where its time went. */
async function show(res, seq, sent, tInput, kind, fromStore = false) {
  if (kind === "exact") {
    state.applied = seq;
    state.stats.applied++;
    state.good = sent;
    state.lastExact = res.json;
  } else {
    state.previewed = seq;
    state.stats.previews++;
    state.lastPreview = res.json;
  }
  state.last = res.json;
  controls.showDerived(res.json.derived);
  if (seq > state.errorSeq) {
    controls.clearErrors();
    banner("");
  }
  const tDraw = performance.now();
  const parts = await draw();
  const tPainted = performance.now();
  const ms = tPainted - tInput;
  const t = res.json.timing_ms;
  state.latencies.push({
    kind,
    seq,
    ms,
    simulate_ms: t.simulate,
    wait_ms: t.wait,
    request_ms: res.received - res.sent, // sent -> answer decoded (server work + transfer + decoding)
    decode_ms: res.decode_ms, // the body's bytes to arrays (binary) or objects (JSON)
    draw_ms: tPainted - tDraw, // the plots (and the table for an exact answer), until painted
    ...parts,
    queued_ms: res.sent - tInput, // input -> request sent
    reused: res.json.reused,
    from_store: fromStore,
    provisional: $("plots").classList.contains("provisional"), // drawn greyed, with the badge
    redrawn: plots.redrawnCount(), // plots given new data
  });
  if (kind !== "exact") {
    status(`preview (dt = ${res.json.dt_s} s) in ${t.simulate.toFixed(0)} ms · input → preview ${ms.toFixed(0)} ms; the exact run follows`);
    return;
  }
  for (const s of state.inputTime.keys()) if (s <= seq) state.inputTime.delete(s);
  const n = res.json.controllers.length;
  const reused = res.json.reused.length ? `, ${res.json.reused.length} reused` : "";
  status(`${n} controllers: simulated in ${t.simulate.toFixed(0)} ms${reused} · input → plot ${ms.toFixed(0)} ms`);
  updateUrl();
}

// ---- the look-ahead: the neighbours of the last slider moved -------------------

function cancelAhead() {
  clearTimeout(state.ahead.timer);
  state.ahead.timer = 0;
}

function scheduleAhead() {
  cancelAhead();
  if (!state.ahead.enabled || !state.lastKey || state.seq !== state.applied) return;
  state.ahead.timer = setTimeout(runAhead, AHEAD_MS);
}

/** The override lists one arrow-key step from the current state. */
function neighbourLists() {
  const key = state.lastKey;
  return controls.neighbours(key).map((v) => {
    const m = new Map(state.overrides);
    m.set(key, v);
    return overrideList(m);
  });
}

/** Computes the neighbours on the server (kept in its store, no answer to draw), one at a time. */
async function runAhead() {
  const seqAt = state.seq;
  if (state.ahead.running) return;
  state.ahead.running = true;
  try {
    for (const overrides of neighbourLists()) {
      if (state.seq !== seqAt || !state.ahead.enabled) return; // an input: the look-ahead stops
      const key = JSON.stringify(overrides);
      if (state.ahead.ready.has(key)) continue;
      state.ahead.sent++;
      const res = await postSimulate(simulateBody(++state.ahead.seq, overrides, { lookahead: true }));
      if (res.status === 503) {
        // The server is busy: try again once it may not be (the look-ahead still stops at an input).
        setTimeout(() => state.seq === seqAt && !state.ahead.timer && scheduleAhead(), 1000 * res.retryAfter);
        return;
      }
      if (res.status !== 200) return; // a problem a real input will show
      state.ahead.done++;
      state.ahead.ready.delete(key);
      state.ahead.ready.add(key);
      while (state.ahead.ready.size > AHEAD_KEEP) state.ahead.ready.delete(state.ahead.ready.values().next().value);
    }
  } catch {
    // the look-ahead is an optimisation: a failure costs the revisit a simulation, nothing else
  } finally {
    state.ahead.running = false;
  }
}

function showError(body) {
  const message = body.error || "error";
  if (body.set_key && controls.showError(body.set_key, message)) {
    // Keep the last value that worked, so the other sliders go on working.
    if (state.good.has(body.set_key)) state.overrides.set(body.set_key, state.good.get(body.set_key));
    else state.overrides.delete(body.set_key);
    banner("");
  } else {
    banner(message);
  }
}

/** After the next frame has been painted: a task queued from requestAnimationFrame runs after that frame's paint. */
const afterPaint = () => new Promise((resolve) => requestAnimationFrame(() => setTimeout(resolve, 0)));

/**
 * Draws the last response; resolves once it is on the screen, with where the time went. A preview is
 * drawn as provisional (greyed, a "preview" badge) and leaves the table as it was, marked stale; the
 * draw path only writes to the page (no layout is read between the writes).
 */
async function draw() {
  if (!state.last) return {};
  const t0 = performance.now();
  const provisional = !!state.last.preview;
  plots.draw(state.last, state.ref, provisional);
  const table = $("metrics");
  table.classList.toggle("stale", provisional);
  if (!provisional) renderMetrics(table, state.schema.metrics, state.last, state.ref);
  const t1 = performance.now();
  await null; // uPlot's redraws were queued as microtasks before this one
  const t2 = performance.now();
  await afterPaint();
  return { setdata_ms: t1 - t0, canvas_ms: t2 - t1, frame_ms: performance.now() - t2 };
}

function onParamChange(key, text, origin, tInput) {
  if (text === "") state.overrides.delete(key);
  else state.overrides.set(key, text);
  state.lastKey = key;
  simulate(tInput, { preview: true });
}

// ---- undo / redo: the history of the overrides -------------------------------

function historyButtons() {
  const h = state.history;
  $("undo").disabled = h.at === 0;
  $("redo").disabled = h.at === h.states.length - 1;
}

/** Records the current overrides as one step of the history (a released slider, a key press, a field, a tuner move). */
function commit() {
  const h = state.history;
  const now = overrideList();
  if (JSON.stringify(now) === JSON.stringify(h.states[h.at])) return;
  h.states.splice(h.at + 1);
  h.states.push(now);
  h.at = h.states.length - 1;
  historyButtons();
}

/** Shows and simulates the history's step `at`. */
function travel(at) {
  const h = state.history;
  if (at < 0 || at >= h.states.length || at === h.at) return;
  h.at = at;
  const target = new Map(h.states[at].map((o) => [o.slice(0, o.indexOf("=")), o.slice(o.indexOf("=") + 1)]));
  for (const key of new Set([...state.overrides.keys(), ...target.keys()])) {
    if (target.has(key)) controls.show(key, target.get(key));
    else controls.reset(key, false);
  }
  state.overrides = target;
  state.lastKey = null;
  syncTuners();
  historyButtons();
  simulate(performance.now(), { preview: true });
}

const undo = () => travel(state.history.at - 1);
const redo = () => travel(state.history.at + 1);

// ---- the tuner: response / robustness, mapped onto a law's gains by the server ---------

/** Asks the server for the gains of (ω, ρ) and applies them as overrides (docs/serve.md, "The tuner"). */
async function tune(name, omega, robustness, origin) {
  const seq = ++state.tuner.seq;
  const res = await post("/api/tuner", {
    scenario: state.text,
    source: state.source,
    overrides: overrideList(),
    controller: name,
    omega_rad_s: omega,
    robustness,
  });
  if (seq !== state.tuner.seq && origin !== "commit") return; // a newer position of the slider follows
  if (res.status !== 200) {
    banner(res.json.error);
    return;
  }
  for (const o of res.json.overrides) {
    const eq = o.indexOf("=");
    const key = o.slice(0, eq);
    state.overrides.set(key, o.slice(eq + 1));
    controls.show(key, o.slice(eq + 1));
  }
  state.lastKey = null;
  if (origin === "commit") commit();
  simulate(performance.now(), { preview: true });
}

/** After an undo or a load: the tuner sliders where the current gains put them. */
async function syncTuners() {
  const res = await post("/api/parameters", { scenario: state.text, source: state.source, overrides: overrideList() });
  if (res.status !== 200) return;
  for (const g of res.json.groups) {
    const t = g.tuner && controls.tuners.get(g.id.slice("controller.".length));
    if (t) t.set(g.tuner.omega_rad_s, g.tuner.robustness);
  }
}

async function onWindow(window) {
  state.window = window;
  await refreshReference();
  simulate();
}

// ---- the frozen reference ----------------------------------------------------

async function refreshReference() {
  const ref = state.ref;
  if (!ref || JSON.stringify(ref.window) === JSON.stringify(state.window)) return;
  const seq = ++state.refSeq;
  state.inFlight++;
  let res;
  try {
    res = await post("/api/simulate", {
      client: refClient,
      seq,
      ...ref.input,
      points: (state.plotWidth = plots.width()),
      window: state.window,
    });
  } finally {
    state.inFlight--;
  }
  if (res.status === 200 && seq === state.refSeq && state.ref === ref) {
    ref.data = res.json;
    ref.window = state.window;
  }
}

function freeze() {
  if (!state.lastExact) return;
  state.ref = {
    data: state.lastExact,
    window: state.window,
    input: { scenario: state.text, source: state.source, overrides: overrideList(state.good) },
  };
  $("clear-ref").disabled = false;
  draw();
}

function clearReference() {
  state.ref = null;
  $("clear-ref").disabled = true;
  draw();
}

// ---- scenarios: built-in, loaded from disk, from a link -----------------------

async function loadScenario({ text, source, overrides = [], window = null }) {
  const res = await post("/api/parameters", { scenario: text, source });
  if (res.status !== 200) {
    banner(res.json.error);
    return false;
  }
  state.text = text;
  state.source = source;
  state.overrides = new Map();
  state.good = new Map();
  state.window = window;
  state.lastKey = null;
  state.ahead.ready.clear();
  cancelAhead();
  setStyles(res.json.styles);
  controls.build(res.json.groups, colourOf);
  freqTab.setControllers(res.json.groups.filter((g) => g.kind === "controller").map((g) => g.title));
  state.history = { states: [[...overrides]], at: 0 };
  historyButtons();
  for (const o of overrides) {
    const eq = o.indexOf("=");
    if (eq <= 0) continue;
    const key = o.slice(0, eq);
    state.overrides.set(key, o.slice(eq + 1));
    controls.show(key, o.slice(eq + 1));
  }
  $("scenario-name").textContent = res.json.scenario;
  $("scenario-name").title = res.json.description;
  $("examples").value = isExample() ? source : "";
  banner("");
  await simulate();
  warmPreview();
  return true;
}

/**
 * After a load, the preview lane's last run becomes the state shown (its answer is not drawn), so
 * the first move's preview simulates only the controller it changes, not all of them.
 */
function warmPreview() {
  if (state.applied !== state.seq) return;
  postSimulate(simulateBody(state.seq, overrideList(state.overrides), { preview: true })).catch(() => {});
}

async function loadFile(file) {
  if (file.size > state.schema.limits.max_body_bytes) {
    banner(`${file.name}: larger than the server's limit of ${state.schema.limits.max_body_bytes} bytes`);
    return;
  }
  await loadScenario({ text: await file.text(), source: file.name });
}

async function updateUrl() {
  const hash = await encodeView({
    example: isExample(),
    source: state.source,
    text: state.text,
    overrides: overrideList(state.good),
    window: state.window,
  });
  history.replaceState(null, "", hash);
}

async function copyLink() {
  await updateUrl();
  const field = $("link");
  field.value = location.href;
  field.hidden = false;
  field.select();
  try {
    await navigator.clipboard.writeText(location.href);
    status("link copied: it holds the scenario, the overrides and the window");
  } catch {
    status("the link is selected above: copy it with Ctrl+C");
  }
}

async function exportToml() {
  const res = await post("/api/export", { scenario: state.text, source: state.source, overrides: overrideList(state.good) });
  if (res.status !== 200) {
    banner(res.json.error);
    return;
  }
  const url = URL.createObjectURL(new Blob([res.json.toml], { type: "application/toml" }));
  const a = document.createElement("a");
  a.href = url;
  a.download = res.json.filename;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10000);
  status(`exported ${res.json.filename}: \`eostab run ${res.json.filename} --out DIR\` gives these metrics`);
}

// ---- start -------------------------------------------------------------------

async function boot() {
  const [schema, scenarios] = await Promise.all([
    fetch("/api/schema").then((r) => r.json()),
    fetch("/api/scenarios").then((r) => r.json()),
  ]);
  state.schema = schema;
  state.examples = scenarios.examples;
  state.startup = scenarios.startup;
  const sel = $("examples");
  sel.append(new Option("(loaded scenario)", ""));
  for (const e of state.examples) sel.append(new Option(e.source, e.source));
  sel.addEventListener("change", () => {
    const e = state.examples.find((x) => x.source === sel.value);
    if (e) loadScenario({ text: e.text, source: e.source });
  });
  $("file").addEventListener("change", (ev) => ev.target.files[0] && loadFile(ev.target.files[0]));
  $("export").addEventListener("click", exportToml);
  $("copy-link").addEventListener("click", copyLink);
  $("freeze").addEventListener("click", freeze);
  $("clear-ref").addEventListener("click", clearReference);
  $("reset").addEventListener("click", () =>
    loadScenario({ text: state.text, source: state.source, window: null }),
  );
  $("banner").querySelector("button").addEventListener("click", () => banner(""));
  $("tab-time").addEventListener("click", () => showTab("time"));
  $("tab-freq").addEventListener("click", () => showTab("freq"));
  $("freq-run").addEventListener("click", () => freqTab.compute());
  $("freq-cancel").addEventListener("click", () => freqTab.cancel());
  $("freq-controller").addEventListener("change", () => freqTab.clear());
  $("undo").addEventListener("click", undo);
  $("redo").addEventListener("click", redo);
  // Ctrl+Z / Ctrl+Shift+Z (and Ctrl+Y); a text field keeps its own undo.
  document.addEventListener("keydown", (ev) => {
    if (!(ev.ctrlKey || ev.metaKey) || ev.altKey) return;
    const t = ev.target;
    if (t && t.tagName === "INPUT" && t.type === "text" && !t.readOnly) return;
    const k = ev.key.toLowerCase();
    if (k === "z" && !ev.shiftKey) undo();
    else if ((k === "z" && ev.shiftKey) || k === "y") redo();
    else return;
    ev.preventDefault();
  });
  // Only a change of the plots' width asks for new points: a window that grows taller (or a
  // full-page screenshot, which resizes the viewport to the page's height) re-simulates nothing.
  let resizeTimer = 0;
  window.addEventListener("resize", () => {
    clearTimeout(resizeTimer);
    state.resizePending = true;
    resizeTimer = setTimeout(() => {
      state.resizePending = false;
      plots.measure(); // the one layout read: the plots' width, on a resize only
      if (plots.width() === state.plotWidth) return;
      plots.resize();
      simulate();
    }, 200);
  });

  let view = null;
  try {
    view = await decodeView(location.hash);
  } catch (e) {
    banner(`the link's state cannot be read (${e.message}); showing the server's scenario`);
  }
  if (view && view.example) {
    const e = state.examples.find((x) => x.source === view.example);
    if (e) view = { ...view, text: e.text, source: e.source };
    else {
      banner(`this eostab has no example "${view.example}"; showing the server's scenario`);
      view = null;
    }
  }
  if (view && view.text === undefined) view = { ...view, text: state.startup.text, source: state.startup.source };
  if (!view) view = { ...state.startup, window: null };
  await loadScenario(view);
}

// What the browser test reads (web/test/browser.test.mjs).
window.eostab = {
  state,
  fingerprint: () => plots.fingerprint(),
  seriesCount: () => plots.seriesCount(),
  formatMetric,
  idle: () => state.inFlight === 0,
  settled: () => state.inFlight === 0 && state.applied === state.seq && !state.resizePending,
  redrawn: () => plots.redrawnCount(),
  redraw: () => draw(), // draws the last answer again, until painted (timing it without the server)
  history: () => ({ at: state.history.at, length: state.history.states.length }),
  frequency: () => ({ points: freqTab.points, running: !!freqTab.run }),
  lookahead: (on) => {
    state.ahead.enabled = on;
    if (on) scheduleAhead();
    else cancelAhead();
  },
  // The neighbours of the last slider moved are in the server's store (computed ahead).
  aheadReady: () => {
    const lists = neighbourLists();
    return !state.ahead.running && lists.length > 0 && lists.every((l) => state.ahead.ready.has(JSON.stringify(l)));
  },
};

boot().catch((e) => banner(`the page could not start: ${e.message}`));
