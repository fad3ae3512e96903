// The page of `eostab serve` in a real browser: Debian's Chromium, headless,
// driven by Playwright (playwright-core; no browser is downloaded). Run by
// .ci/browser.sh; by hand:
//
//   EOSTAB_BIN=build/eostab node web/test/browser.test.mjs
//
// Environment: EOSTAB_BIN (the eostab binary, default build/eostab),
// EOSTAB_ARTIFACTS (screenshots, downloads, results.json; default
// build/browser-artifacts), CHROMIUM (default /usr/bin/chromium),
// EOSTAB_MOVES (moves timed per slider kind, default 20, at least 20 for the
// latency table), EOSTAB_LATENCY_ASSERT (report, the default: the latency
// targets are measured, printed and recorded, met or missed, and never fail
// the run; idle: asserted when the machine was idle during the timed moves,
// see below; strict: always), EOSTAB_DOCS_SCREENSHOT=1 (also write
// docs/images/serve.png).
//
// The latency targets (issue 24; docs/serve.md, "Latency"), input to painted
// plot: a controller slider p50 < 50 ms and p99 < 80 ms, a plant slider p50 <
// 60 ms. They hold on this machine when it is idle; other engineers' compilers
// on its 2 cores can double them. So the test measures what else ran during its
// timed moves: the CPU time of the whole machine (/proc/stat) minus that of
// this test's own process tree (node, Chromium, eostab serve). "Idle" is other
// load below 0.3 of a core on average; then the targets are asserted as they
// are (EOSTAB_LATENCY_ASSERT=idle). Otherwise they are printed, with the load,
// and not asserted. A target missed on an idle machine is measured once more
// and fails only if missed again (the p99 of 20 moves is the slowest one).
// .ci/run reports them and does not assert them: on an idle machine two CI
// runs of one build gave 38.9 and 57.0 ms for the controller slider's p50,
// around the 50 ms target, so an assertion there would fail or pass by chance,
// and the CI machine is not this one. What is always asserted is the
// protocol: every move draws a provisional preview first, then the exact run.
//
// Steps (each one asserts; the first failure ends the run with exit status 1):
//  1. start `eostab serve --port 0`, read the URL it prints, open the page
//  2. move the I-NFTSMC's F slider one step at a time (arrow key), wait for
//     the plots to change after each, and time input -> painted preview and
//     input -> painted exact run (the preview's θ within 1 px of the exact one)
//  3. the same for the plant's inertia (every controller simulated again);
//     the latency table (p50, p99 and the breakdown per slider kind)
//  3b. the draw path reads no layout; a redraw of unchanged data draws no plot;
//     the binary answer carries the JSON answer's numbers
//  3c. the look-ahead: after a pause, a step to a neighbour simulates nothing
//  4. a burst of inputs without waiting: only the newest is drawn (coalescing)
//  5. the metrics table equals `eostab run --set controller.i-nftsmc.F=<value>`
//     (full precision in data-value, and the printed text)
//  6. export the state as TOML; `eostab run` of that file gives the same metrics
//  7. type a bad value: the message beside the field is the CLI's
//  8. the URL holds the state: a second tab opened with it shows the same metrics
//  9. load a scenario file from disk into the page
// 10. freeze a reference, change a parameter: grey curves stay; zoom into a
//     window by dragging across a plot; screenshots
// 11. readable (issue 24): labels from the declarations, the keys that do not
//     apply hidden, a and b derived; undo/redo restore the values and the
//     plots, Shift+arrow moves ten steps; the tuner's response slider; the
//     frequency tab (every point, the margins, cancel)
import { spawn, spawnSync } from "node:child_process";
import { mkdirSync, mkdtempSync, readFileSync, readdirSync, rmSync, writeFileSync, copyFileSync } from "node:fs";
import { cpus, tmpdir } from "node:os";
import { dirname, join, resolve } from "node:path";
import { fileURLToPath } from "node:url";
import { chromium } from "playwright-core";

const repo = resolve(dirname(fileURLToPath(import.meta.url)), "..", "..");
const bin = resolve(process.env.EOSTAB_BIN || join(repo, "build", "eostab"));
const artifacts = resolve(process.env.EOSTAB_ARTIFACTS || join(repo, "build", "browser-artifacts"));
const chromiumPath = process.env.CHROMIUM || "/usr/bin/chromium";
const moves = Number(process.env.EOSTAB_MOVES || 20);
const scenarioFile = join(repo, "scenarios", "sine-disturbed.toml");
const F = "controller.i-nftsmc.F";
mkdirSync(artifacts, { recursive: true });

const t0 = Date.now();
const steps = [];
let stepStart = Date.now();
function step(name) {
  const now = Date.now();
  if (steps.length) steps[steps.length - 1].ms = now - stepStart;
  steps.push({ name, ms: 0 });
  stepStart = now;
  console.log(`-- ${name}`);
}
function check(ok, what) {
  if (!ok) throw new Error(`check failed: ${what}`);
}

function eostabRun(args) {
  const out = mkdtempSync(join(tmpdir(), "eostab-browser-run-"));
  const r = spawnSync(bin, ["run", ...args, "--out", out], { encoding: "utf8" });
  const result = { status: r.status, stderr: r.stderr, stdout: r.stdout };
  if (r.status === 0) result.metrics = JSON.parse(readFileSync(join(out, "metrics.json"), "utf8"));
  rmSync(out, { recursive: true, force: true });
  return result;
}

function startServer() {
  const child = spawn(bin, ["serve", "--port", "0"], { stdio: ["ignore", "pipe", "pipe"] });
  return new Promise((ok, fail) => {
    let out = "";
    const timer = setTimeout(() => fail(new Error(`eostab serve printed no URL: ${out}`)), 10000);
    child.stdout.on("data", (d) => {
      out += d;
      const m = out.match(/http:\/\/\S+\//);
      if (m) {
        clearTimeout(timer);
        ok({ child, url: m[0] });
      }
    });
    child.stderr.on("data", (d) => process.stderr.write(`[eostab serve] ${d}`));
    child.on("exit", (code) => fail(new Error(`eostab serve exited (${code}): ${out}`)));
  });
}

async function settled(page, timeout = 30000) {
  await page.waitForFunction(() => window.eostab && window.eostab.settled() && document.querySelector("#metrics-table"), null, {
    timeout,
  });
}

/** Every metric cell of the table: {controller: {metric: {value, text}}}. */
async function readTable(page) {
  return page.$$eval("#metrics-table td[data-metric]", (cells) => {
    const out = {};
    for (const c of cells) {
      if (c.dataset.metric === "status") continue;
      const own = c.firstChild ? c.firstChild.textContent : "";
      (out[c.dataset.controller] ||= {})[c.dataset.metric] = {
        value: c.dataset.value === "null" ? null : Number(c.dataset.value),
        text: own,
      };
    }
    return out;
  });
}

/** The page's table against metrics.json of `eostab run`: the same numbers, printed the same. */
async function compareWithCli(page, table, cli, what) {
  const columns = await page.evaluate(() => window.eostab.state.schema.metrics);
  let compared = 0;
  for (const [controller, row] of Object.entries(table)) {
    const ref = cli.controllers[controller];
    check(ref, `${what}: eostab run has controller ${controller}`);
    for (const col of columns) {
      const want = ref[col.key];
      const got = row[col.key];
      check(got, `${what}: the table has ${controller}/${col.key}`);
      check(got.value === want, `${what}: ${controller}/${col.key} = ${got.value} on the page, ${want} from eostab run`);
      const printed = await page.evaluate(([v, f]) => window.eostab.formatMetric(v, f), [want, col.format]);
      check(got.text === printed, `${what}: ${controller}/${col.key} printed "${got.text}", expected "${printed}"`);
      compared++;
    }
  }
  check(compared === Object.keys(cli.controllers).length * columns.length, `${what}: every metric compared`);
  return compared;
}

/** Nearest-rank percentile (p99 of 20 moves is the slowest one). */
const percentile = (xs, p) => {
  const s = [...xs].sort((a, b) => a - b);
  return s[Math.min(s.length - 1, Math.max(0, Math.ceil((p / 100) * s.length) - 1))];
};

/** CPU jiffies: the machine's busy time and that of this test's process tree (node and its descendants). */
function cpuSnapshot() {
  const line = readFileSync("/proc/stat", "utf8").split("\n")[0].trim().split(/\s+/).slice(1).map(Number);
  const total = line.reduce((a, b) => a + b, 0);
  const busy = total - line[3] - (line[4] || 0); // minus idle and iowait
  const stats = new Map();
  for (const d of readdirSync("/proc")) {
    if (!/^\d+$/.test(d)) continue;
    try {
      const t = readFileSync(`/proc/${d}/stat`, "utf8");
      const f = t.slice(t.lastIndexOf(")") + 2).split(" ");
      stats.set(Number(d), { ppid: Number(f[1]), jiffies: Number(f[11]) + Number(f[12]) });
    } catch {
      // gone meanwhile
    }
  }
  let ours = 0;
  for (const [pid, st] of stats) {
    let p = pid;
    for (let hops = 0; p > 1 && hops < 64; hops++) {
      if (p === process.pid) {
        ours += st.jiffies;
        break;
      }
      p = stats.get(p)?.ppid ?? 0;
    }
  }
  return { total, busy, ours, at: Date.now() };
}

/** Other load during [a, b]: cores busy with what is not this test (0 = idle, 2 = both cores taken). */
function otherLoad(a, b) {
  const elapsed = (b.total - a.total) / cpus().length; // jiffies of one core
  return elapsed > 0 ? Math.max(0, (b.busy - a.busy - (b.ours - a.ours)) / elapsed) : 0;
}

/** p50/p99 and the breakdown of a list of latency entries. */
function summary(entries) {
  const col = (f) => entries.map(f);
  const row = (xs) => ({ p50: percentile(xs, 50), p99: percentile(xs, 99) });
  return {
    n: entries.length,
    total: row(col((l) => l.ms)),
    simulate: row(col((l) => l.simulate_ms)),
    wait: row(col((l) => l.wait_ms)),
    // Everything from the request sent to the answer decoded but the simulation: the request's
    // parsing and checks (the server's "wait"), decimation, the answer's header, HTTP and decoding.
    transfer_decode: row(col((l) => l.request_ms - l.simulate_ms)),
    decode: row(col((l) => l.decode_ms)),
    draw: row(col((l) => l.draw_ms)),
    queued: row(col((l) => l.queued_ms)),
  };
}

/** Times `n` arrow-key moves of the focused slider: each one's preview and exact entries. */
async function timeMoves(page, n, reusedExpected, what) {
  const out = [];
  for (let i = 0; i < n; i++) {
    const before = await page.evaluate(() => ({ fp: window.eostab.fingerprint(), seq: window.eostab.state.seq }));
    await page.keyboard.press("ArrowRight");
    await page.waitForFunction(
      (b) => window.eostab.settled() && window.eostab.state.applied > b.seq && window.eostab.fingerprint() !== b.fp,
      before,
      { timeout: 30000 },
    );
    const m = await page.evaluate((s0) => {
      const st = window.eostab.state;
      const seq = st.applied;
      const entries = st.latencies.filter((l) => l.seq === seq);
      // The preview's θ against the exact run's, in pixels of the 210 px plot (both log every 1 ms).
      let px = null;
      const p = st.lastPreview;
      const e = st.lastExact;
      if (p && p.seq === seq && p.t_s.length === e.t_s.length) {
        px = 0;
        for (let c = 0; c < e.controllers.length; c++) {
          const a = e.controllers[c].theta_rad;
          const b = p.controllers[c].theta_rad;
          let lo = Infinity;
          let hi = -Infinity;
          let worst = 0;
          for (let i = 0; i < a.length; i++) {
            lo = Math.min(lo, a[i]);
            hi = Math.max(hi, a[i]);
            worst = Math.max(worst, Math.abs(a[i] - b[i]));
          }
          px = Math.max(px, (worst / (hi - lo)) * 210);
        }
      }
      return { seq, sent: seq - s0, preview: entries.find((l) => l.kind === "preview"), exact: entries.find((l) => l.kind === "exact"),
        previewAnswer: p && p.seq === seq ? { preview: p.preview, metrics: p.controllers.some((c) => "metrics" in c), best: "best" in p } : null, px };
    }, before.seq);
    check(m.sent === 1, `${what} move ${i}: one input (${m.sent})`);
    check(m.exact && m.exact.reused.length === reusedExpected, `${what} move ${i}: exact run reused ${m.exact && m.exact.reused} (expected ${reusedExpected})`);
    check(m.preview, `${what} move ${i}: a preview was drawn before the exact run`);
    check(m.preview.provisional && !m.exact.provisional, `${what} move ${i}: the preview drawn provisional, the exact run not`);
    check(m.preview.ms < m.exact.ms, `${what} move ${i}: the preview painted first (${m.preview.ms.toFixed(1)} < ${m.exact.ms.toFixed(1)} ms)`);
    check(m.previewAnswer && m.previewAnswer.preview === true && !m.previewAnswer.metrics && !m.previewAnswer.best,
      `${what} move ${i}: the preview answer is labelled and has no metrics`);
    check(m.px !== null && m.px < 1, `${what} move ${i}: the preview's θ within 1 px of the exact run's (${m.px})`);
    out.push(m);
  }
  return out;
}


const results = { started: new Date().toISOString() };
let server = null;
let context = null;
const profile = mkdtempSync(join(tmpdir(), "eostab-chromium-"));
try {
  step("start eostab serve --port 0 and open the page");
  server = await startServer();
  results.url = server.url;
  context = await chromium.launchPersistentContext(profile, {
    executablePath: chromiumPath,
    headless: true,
    acceptDownloads: true,
    viewport: { width: 1400, height: 1000 },
    args: [
      "--headless",
      "--no-sandbox",
      "--disable-gpu",
      "--disable-quic",
      "--no-first-run",
      "--disable-background-networking",
      "--disable-component-update",
      "--disable-sync",
    ],
  });
  const page = await context.newPage();
  const consoleErrors = [];
  page.on("console", (m) => m.type() === "error" && !/409|400/.test(m.text()) && consoleErrors.push(m.text()));
  page.on("pageerror", (e) => consoleErrors.push(String(e)));
  await page.goto(server.url);
  await settled(page);
  const names = await page.$$eval("#metrics-table thead th[data-controller]", (t) => t.map((x) => x.dataset.controller));
  check(JSON.stringify(names) === JSON.stringify(["i-nftsmc", "nftsmc-fixed", "smc"]), `controllers shown: ${names}`);
  // The sliders come from the key table: every numeric key of the I-NFTSMC section has one.
  const sliders = await page.$$eval('[data-group="controller.i-nftsmc"] .param input[type=range]', (s) => s.length);
  const schema = await page.evaluate(() => window.eostab.state.schema);
  const numeric = schema.sections
    .find((s) => s.path === "controller.i-nftsmc")
    .params.filter((p) => ["real", "integer", "odd"].includes(p.type)).length;
  check(sliders === numeric, `I-NFTSMC sliders ${sliders} = numeric keys in the key table ${numeric}`);
  const seqBefore = await page.evaluate(() => window.eostab.state.seq);
  // A full-page screenshot resizes the viewport to the page's height and back: the page must
  // wait out that resize without simulating again, as the plots' width has not changed.
  await page.screenshot({ path: join(artifacts, "1-opened.png"), fullPage: true });
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  await settled(page);
  const seqAfter = await page.evaluate(() => window.eostab.state.seq);
  check(seqAfter === seqBefore, `a resize that keeps the plots' width simulates nothing (requests ${seqBefore} -> ${seqAfter})`);

  step(`move the F slider ${moves} times, timing input -> painted preview and exact plot`);
  const slider = page.locator(`[data-set="${F}"] input[type=range]`);
  const field = page.locator(`[data-set="${F}"] input.num`);
  // The timed moves are cold: no look-ahead, every value new (the look-ahead has its own step below).
  await page.evaluate(() => window.eostab.lookahead(false));
  const inertia = page.locator('[data-set="plant.inertia_kg_m2"] input[type=range]');
  const mode = process.env.EOSTAB_LATENCY_ASSERT || "report";
  if (!["report", "idle", "strict"].includes(mode)) throw new Error(`EOSTAB_LATENCY_ASSERT=${mode}: expected report, idle or strict`);
  const f = (x) => x.toFixed(1).padStart(6);
  /** One measurement: `moves` moves of each slider kind, the table, the other load meanwhile, the targets. */
  const measure = async (round) => {
    await slider.focus();
    const cpu0 = cpuSnapshot();
    const ctrlMoves = await timeMoves(page, moves, 2, "F");
    if (round === 0) step(`move the plant's inertia slider ${moves} times: every controller simulated again`);
    await inertia.focus();
    const plantMoves = await timeMoves(page, moves, 0, "inertia");
    const load = otherLoad(cpu0, cpuSnapshot());
    const latTable = {};
    for (const [kind, ms] of [["controller", ctrlMoves], ["plant", plantMoves]]) {
      latTable[kind] = { preview: summary(ms.map((m) => m.preview)), exact: summary(ms.map((m) => m.exact)),
        preview_theta_px_max: Math.max(...ms.map((m) => m.px)) };
    }
    const idle = load < 0.3;
    const asserted = mode === "strict" || (mode === "idle" && idle);
    const uptime = readFileSync("/proc/loadavg", "utf8").trim();
    console.log(`   latency over ${moves} moves per slider kind [ms] (other load ${load.toFixed(2)} cores; /proc/loadavg ${uptime})`);
    console.log("   slider      answer   | input->painted p50   p99 | server sim p50   p99 | transfer+decode p50 p99 | decode p50 | draw p50   p99 | input->sent p50");
    for (const kind of ["controller", "plant"])
      for (const a of ["preview", "exact"]) {
        const t = latTable[kind][a];
        console.log(`   ${kind.padEnd(11)} ${a.padEnd(8)} |           ${f(t.total.p50)} ${f(t.total.p99)} |      ${f(t.simulate.p50)} ${f(t.simulate.p99)} |` +
          `        ${f(t.transfer_decode.p50)} ${f(t.transfer_decode.p99)} |   ${f(t.decode.p50)} | ${f(t.draw.p50)} ${f(t.draw.p99)} |  ${f(t.queued.p50)}`);
      }
    console.log(`   preview θ within ${Math.max(latTable.controller.preview_theta_px_max, latTable.plant.preview_theta_px_max).toFixed(3)} px of the exact run (210 px plot)`);
    // The targets: input -> painted plot, which is the preview's paint; the exact run follows it.
    const targets = [
      ["controller slider p50", latTable.controller.preview.total.p50, 50],
      ["controller slider p99", latTable.controller.preview.total.p99, 80],
      ["plant slider p50", latTable.plant.preview.total.p50, 60],
    ];
    const missed = [];
    for (const [what, got, limit] of targets) {
      const ok = got < limit;
      if (!ok) missed.push(`${what}: ${got.toFixed(1)} ms, not < ${limit} ms`);
      console.log(`   target ${what} < ${limit} ms: ${got.toFixed(1)} ms ${ok ? "met" : "MISSED"}${asserted ? "" : " (not asserted: " + (mode === "report" ? "EOSTAB_LATENCY_ASSERT=report" : `the machine was busy, ${load.toFixed(2)} cores of other load`) + ")"}`);
    }
    return { round, moves, other_load_cores: load, idle, asserted, mode, uptime, table: latTable, missed,
      all: { controller: ctrlMoves.map((m) => [m.preview.ms, m.exact.ms]), plant: plantMoves.map((m) => [m.preview.ms, m.exact.ms]) } };
  };
  // The margin policy: a target missed on an idle machine is measured once more (a p99 of 20 moves is
  // the slowest one, and one stray pause of the browser is not a regression); missed twice, it fails.
  results.latency = [await measure(0)];
  if (results.latency[0].asserted && results.latency[0].missed.length) {
    console.log(`   missed on an idle machine (${results.latency[0].missed.join("; ")}): measuring once more`);
    results.latency.push(await measure(1));
  }
  const last = results.latency.at(-1);
  if (last.asserted) check(last.missed.length === 0, `latency targets (other load ${last.other_load_cores.toFixed(2)} cores): ${last.missed.join("; ")}`);
  await page.click('[data-set="plant.inertia_kg_m2"] .reset');
  await settled(page);

  step("the draw path reads no layout; unchanged data draws nothing; binary = JSON");
  // Every layout read the page could make, counted while a move is drawn (preview, then exact run and table).
  await page.evaluate(() => {
    const reads = (window.__layoutReads = []);
    const wrapGetter = (proto, name) => {
      const d = Object.getOwnPropertyDescriptor(proto, name);
      if (!d || !d.get) return;
      Object.defineProperty(proto, name, { ...d, get() { reads.push(name); return d.get.call(this); } });
    };
    for (const n of ["offsetWidth", "offsetHeight", "offsetTop", "offsetLeft", "innerText"]) wrapGetter(HTMLElement.prototype, n);
    for (const n of ["clientWidth", "clientHeight", "scrollWidth", "scrollHeight", "scrollTop", "scrollLeft"]) wrapGetter(Element.prototype, n);
    for (const n of ["getBoundingClientRect", "getClientRects"]) {
      const f = Element.prototype[n];
      Element.prototype[n] = function (...a) { reads.push(n); return f.apply(this, a); };
    }
    const gcs = window.getComputedStyle;
    window.getComputedStyle = function (...a) { reads.push("getComputedStyle"); return gcs.apply(this, a); };
  });
  await slider.focus();
  const seqNow = await page.evaluate(() => window.eostab.state.seq);
  await page.evaluate(() => (window.__layoutReads.length = 0));
  await page.keyboard.press("ArrowRight");
  await page.waitForFunction((s) => window.eostab.settled() && window.eostab.state.applied > s, seqNow, { timeout: 30000 });
  const reads = await page.evaluate(() => [...window.__layoutReads]);
  check(reads.length === 0, `no layout read while a move is drawn (got ${reads.join(", ")})`);
  const moved = await page.evaluate(() => window.eostab.state.latencies.filter((l) => l.seq === window.eostab.state.applied));
  check(moved.length === 2 && moved.every((l) => l.redrawn === 4), `the preview and the exact run each redraw the 4 plots (${moved.map((l) => l.redrawn)})`);
  await page.evaluate(() => window.eostab.redraw());
  check((await page.evaluate(() => window.eostab.redrawn())) === 0, "a redraw of unchanged data gives no plot new data");
  // The binary answer the page decoded against the JSON answer of the same state: JSON prints 6
  // significant digits of the float64 values the binary answer carries.
  const cmp = await page.evaluate(async () => {
    const st = window.eostab.state;
    const res = await fetch("/api/simulate", { method: "POST", headers: { "Content-Type": "application/json" },
      body: JSON.stringify({ scenario: st.text, source: st.source, overrides: [...st.good].map(([k, v]) => `${k}=${v}`), points: st.plotWidth, window: st.window }) });
    const j = await res.json();
    const b = st.lastExact;
    let n = 0, bad = [];
    const same = (x, y, what) => {
      if (x.length !== y.length) bad.push(`${what}: length ${x.length} vs ${y.length}`);
      for (let i = 0; i < x.length; i++, n++) {
        const want = y[i] === null ? null : y[i];
        const got = x[i] === null || Number.isNaN(x[i]) ? null : Number(x[i].toPrecision(6));
        if (got !== want && bad.length < 5) bad.push(`${what}[${i}]: ${x[i]} vs ${y[i]}`);
      }
    };
    same(b.t_s, j.t_s, "t_s");
    same(b.reference_rad, j.reference_rad, "reference_rad");
    j.controllers.forEach((c, k) => {
      for (const col of ["theta_rad", "error_rad", "u_V", "d", "d_hat", "u_rms_V"]) same(b.controllers[k][col], c[col], `${c.name}.${col}`);
      if (JSON.stringify(b.controllers[k].metrics) !== JSON.stringify(c.metrics)) bad.push(`${c.name}: metrics differ`);
    });
    return { n, bad, typed: b.t_s instanceof Float64Array };
  });
  check(cmp.typed, "the page's arrays came as Float64Array (the binary answer)");
  check(cmp.bad.length === 0 && cmp.n > 1000, `binary and JSON answers carry the same numbers (${cmp.n} compared): ${cmp.bad.join("; ")}`);
  console.log(`   no layout read in the draw path; a redraw of the same data draws 0 plots; ${cmp.n} values binary = JSON`);

  step("the look-ahead: after a pause, a step to a neighbour simulates nothing");
  await page.evaluate(() => window.eostab.lookahead(true));
  await page.waitForFunction(() => window.eostab.aheadReady(), null, { timeout: 15000 });
  const seqAhead = await page.evaluate(() => window.eostab.state.seq);
  await page.keyboard.press("ArrowRight");
  await page.waitForFunction((s) => window.eostab.settled() && window.eostab.state.applied > s, seqAhead, { timeout: 30000 });
  const hit = await page.evaluate(() => window.eostab.state.latencies.filter((l) => l.seq === window.eostab.state.applied));
  check(hit.length === 1 && hit[0].kind === "exact" && hit[0].from_store, `a revisit goes straight to the exact answer (${JSON.stringify(hit.map((l) => l.kind))})`);
  check(hit[0].reused.length === 3, `the revisit simulates nothing: reused ${hit[0].reused}`);
  // And back down: the value before, also from the server's store.
  await page.waitForFunction(() => window.eostab.aheadReady(), null, { timeout: 15000 });
  await page.keyboard.press("ArrowLeft");
  await page.waitForFunction((s) => window.eostab.settled() && window.eostab.state.applied > s + 1, seqAhead, { timeout: 30000 });
  const back = await page.evaluate(() => window.eostab.state.latencies.at(-1));
  check(back.kind === "exact" && back.reused.length === 3, `stepping back is a revisit too: reused ${back.reused}`);
  results.lookahead = { revisit_ms: hit[0].ms, back_ms: back.ms, simulate_ms: hit[0].simulate_ms };
  console.log(`   a revisit: input -> painted exact plot ${hit[0].ms.toFixed(1)} ms (server: ${hit[0].simulate_ms.toFixed(2)} ms, nothing simulated)`);
  await page.evaluate(() => window.eostab.lookahead(false));

  step("a burst of 15 inputs without waiting: only the newest is drawn");
  const statsBefore = await page.evaluate(() => ({ ...window.eostab.state.stats }));
  for (let i = 0; i < 15; i++) await page.keyboard.press("ArrowRight", { delay: 0 });
  await settled(page);
  const burst = await page.evaluate((b) => {
    const s = window.eostab.state.stats;
    return { sent: s.sent - b.sent, applied: s.applied - b.applied, superseded: s.superseded - b.superseded, dropped: s.dropped - b.dropped };
  }, statsBefore);
  const lastSent = await page.evaluate(() => window.eostab.state.overrides.get("controller.i-nftsmc.F"));
  check(burst.sent === 15, `15 requests sent (got ${burst.sent})`);
  check(burst.applied < burst.sent, `fewer drawn than sent (${burst.applied} of ${burst.sent}): coalesced`);
  check((await field.inputValue()) === lastSent, "the field shows the newest value");
  results.burst = burst;
  console.log(`   sent ${burst.sent}, superseded on the server ${burst.superseded}, dropped ${burst.dropped}, drawn ${burst.applied}`);

  step("the metrics table equals eostab run --set of the same value");
  const value = await field.inputValue();
  const table = await readTable(page);
  const cli = eostabRun([scenarioFile, "--set", `${F}=${value}`]);
  check(cli.status === 0, `eostab run exit ${cli.status}: ${cli.stderr}`);
  const compared = await compareWithCli(page, table, cli.metrics, `F = ${value}`);
  results.cli_comparison = { F: value, metrics_compared: compared };
  console.log(`   F = ${value}: ${compared} metric values equal (full precision and printed)`);

  step("export the state as TOML and run it with the CLI");
  const [download] = await Promise.all([page.waitForEvent("download"), page.click("#export")]);
  const exported = join(artifacts, download.suggestedFilename());
  await download.saveAs(exported);
  const text = readFileSync(exported, "utf8");
  check(text.includes(`--set ${F}=${value}`), "the export records its overrides");
  const fromFile = eostabRun([exported]);
  check(fromFile.status === 0, `eostab run ${exported}: exit ${fromFile.status}: ${fromFile.stderr}`);
  await compareWithCli(page, table, fromFile.metrics, "exported scenario");
  console.log(`   ${download.suggestedFilename()}: eostab run gives the page's metrics`);

  step("type a bad value: the CLI's message beside the field");
  const drawn = await page.evaluate(() => window.eostab.fingerprint());
  await field.fill("-1");
  await field.press("Enter");
  const msg = page.locator(`[data-msg-for="${F}"]`);
  await msg.waitFor({ state: "visible" });
  await page.waitForFunction(() => window.eostab.idle());
  const shown = await msg.textContent();
  const bad = spawnSync(bin, ["run", scenarioFile, "--set", `${F}=-1`, "--out", join(artifacts, "never-written")], {
    encoding: "utf8",
  });
  check(bad.status === 2, `eostab run with F=-1 exits 2 (got ${bad.status})`);
  const cliMessage = bad.stderr.trim().replace(/^eostab: /, "");
  check(shown === cliMessage, `page says "${shown}", the CLI says "${cliMessage}"`);
  check((await page.evaluate(() => window.eostab.fingerprint())) === drawn, "the plots keep the last good run");
  await page.locator(`[data-set="${F}"]`).screenshot({ path: join(artifacts, "3-bad-value.png") });
  console.log(`   "${shown}"`);
  await field.fill(value);
  await field.press("Enter");
  await settled(page);
  check((await msg.textContent()) === "", "the message goes when the value is fixed");

  step("the URL holds the state: a second tab shows the same view");
  await page.waitForFunction((v) => location.hash.includes(encodeURIComponent(`controller.i-nftsmc.F=${v}`)), value);
  const link = page.url();
  const tab = await context.newPage();
  await tab.goto(link);
  await settled(tab);
  check((await tab.locator(`[data-set="${F}"] input.num`).inputValue()) === value, "the link restores F");
  const tabTable = await readTable(tab);
  check(JSON.stringify(tabTable) === JSON.stringify(table), "the link shows the same metrics");
  await tab.close();
  results.link_length = link.length;
  console.log(`   ${link.length} characters`);

  step("load a scenario file from disk into the page");
  await page.setInputFiles("#file", join(repo, "scenarios", "step.toml"));
  await page.waitForFunction(() => document.querySelector("#scenario-name").textContent === "step");
  await settled(page);
  const stepTable = await readTable(page);
  const stepCli = eostabRun([join(repo, "scenarios", "step.toml")]);
  await compareWithCli(page, stepTable, stepCli.metrics, "step.toml loaded from disk");
  console.log("   step.toml: its metrics as eostab run prints them");

  step("freeze a reference, change a parameter, zoom: the grey curves stay");
  await page.selectOption("#examples", "sine-disturbed.toml");
  await page.waitForFunction(() => document.querySelector("#scenario-name").textContent === "sine-disturbed");
  await settled(page);
  await page.click("#freeze");
  const observer = page.locator('[data-set="controller.i-nftsmc.observer_gain"] input.num');
  await observer.fill("5");
  await observer.press("Enter");
  await settled(page);
  // Zoom: drag across the first 15 % of the error plot; the server sends that
  // window at full resolution (and the reference for it).
  const over = await page.locator('.plot[data-plot="error"] .u-over').boundingBox();
  await page.mouse.move(over.x + 1, over.y + over.height / 2);
  await page.mouse.down();
  await page.mouse.move(over.x + over.width * 0.15, over.y + over.height / 2, { steps: 5 });
  await page.mouse.up();
  await page.waitForFunction(() => window.eostab.state.window !== null);
  await settled(page);
  const zoom = await page.evaluate(() => ({ window: window.eostab.state.window, shown: window.eostab.state.last.window,
    ref: window.eostab.state.ref.window, t: Array.from(window.eostab.state.last.t_s) }));
  check(zoom.window[0] >= 0 && zoom.window[1] > 2 && zoom.window[1] < 4, `zoomed to ${zoom.window}`);
  check(JSON.stringify(zoom.shown) === JSON.stringify(zoom.window) && JSON.stringify(zoom.ref) === JSON.stringify(zoom.window),
    "the current run and the reference are shown for the window");
  check(zoom.t[0] >= zoom.window[0] && zoom.t.at(-1) <= zoom.window[1], "the traces cover the window only");
  await page.mouse.move(5, 5); // no cursor lines in the screenshot
  const refs = await page.$$eval("#metrics-table td .ref", (r) => r.length);
  check(refs > 0, "the table shows the reference's values");
  // Per plot: the reference's curves, then θd (tracking only), then the current ones; the command
  // and disturbance plots two per controller (u and its moving RMS; D and D̂).
  const series = await page.evaluate(() => window.eostab.seriesCount());
  check(JSON.stringify(series) === JSON.stringify([7, 6, 12, 12]), `the plots carry the reference series (${series})`);
  await page.screenshot({ path: join(artifacts, "2-reference.png"), fullPage: true });
  if (process.env.EOSTAB_DOCS_SCREENSHOT === "1") {
    mkdirSync(join(repo, "docs", "images"), { recursive: true });
    copyFileSync(join(artifacts, "2-reference.png"), join(repo, "docs", "images", "serve.png"));
  }

  step("readable: labels from the declarations, keys that do not apply hidden, a and b derived");
  const rp = await context.newPage();
  rp.on("pageerror", (e) => consoleErrors.push(String(e)));
  await rp.setViewportSize({ width: 1200, height: 700 }); // docs/images/serve-after.png: under 150 kB
  await rp.goto(server.url);
  await settled(rp);
  const fRow = rp.locator(`[data-set="${F}"]`);
  const fLabel = await fRow.locator("label").textContent();
  check(fLabel === "F — initial switching gain [rad/s²]", `F's label: "${fLabel}"`);
  check(await fRow.locator("label").isVisible(), "F's label is visible");
  check((await fRow.getAttribute("title")).startsWith("initial gain γ(0) = F"), "the description is the tooltip");
  const cut = await rp.$$eval(".param:not([hidden]) label", (ls) => ls.filter((l) => l.scrollWidth > l.clientWidth + 1).length);
  check(cut === 0, `no label is cut (${cut})`);
  const rLabel = await rp.locator('[data-set="plant.resistance_ohm"] label').textContent();
  check(rLabel === "R — armature resistance [ohm]", `R's label: "${rLabel}"`);
  // sine-disturbed.toml: Coulomb-viscous friction, sign switching, from-start gain schedule
  for (const k of ["friction.lugre_stiffness_Nm_per_rad", "friction.lugre_damping_Nm_s_per_rad", "friction.static_Nm",
    "controller.i-nftsmc.boundary_layer", "controller.i-nftsmc.rearm_surface"])
    check(await rp.locator(`[data-set="${k}"]`).isHidden(), `${k} is hidden`);
  for (const k of ["friction.coulomb_Nm", "friction.viscous_Nm_s_per_rad", "controller.i-nftsmc.observer_gain"])
    check(await rp.locator(`[data-set="${k}"]`).isVisible(), `${k} is shown`);
  const aRow = rp.locator('[data-set="plant.a_per_s"]');
  const aValue = Number(await aRow.locator("input.num").inputValue());
  check(Math.abs(aValue - -7.2 / 4.662) < 1e-5, `a is derived: ${aValue} = -Km Ce/(J R) = ${-7.2 / 4.662}`);
  check((await aRow.locator("input.num").getAttribute("readonly")) !== null && (await aRow.locator("input[type=range]").count()) === 0,
    "a is read-only, without a slider");
  console.log(`   "${fLabel}", "${rLabel}"; a = ${aValue} (derived); LuGre keys hidden`);

  step("undo and redo restore the values and the plots; Shift+arrow moves ten steps");
  const fSlider = fRow.locator("input[type=range]");
  const fField = fRow.locator("input.num");
  const snap = async () => rp.evaluate(() => ({ fp: window.eostab.fingerprint(), seq: window.eostab.state.seq }));
  const waitDrawn = async (b) => rp.waitForFunction((x) => window.eostab.settled() && window.eostab.state.applied > x.seq, b, { timeout: 30000 });
  const s0 = await snap();
  const v0 = await fField.inputValue();
  await fSlider.focus();
  const pos0 = Number(await fSlider.inputValue());
  await rp.keyboard.press("ArrowRight");
  await waitDrawn(s0);
  const s1 = await snap();
  const v1 = await fField.inputValue();
  check(v1 !== v0 && s1.fp !== s0.fp, `F moved ${v0} -> ${v1} and the plots changed`);
  await rp.keyboard.press("Shift+ArrowRight");
  await waitDrawn(s1);
  const pos2 = Number(await fSlider.inputValue());
  check(pos2 === pos0 + 11, `Shift+ArrowRight moves ten positions (${pos0} -> ${pos2})`);
  const s2 = await snap();
  check((await rp.evaluate(() => window.eostab.history())).length === 3, "each key press is one step of the history");
  await rp.click("#undo");
  await waitDrawn(s2);
  const s3 = await snap();
  check((await fField.inputValue()) === v1 && s3.fp === s1.fp, "undo: F and the plots as after the first press");
  await fSlider.focus();
  await rp.keyboard.press("Control+z");
  await waitDrawn(s3);
  const s4 = await snap();
  check((await fField.inputValue()) === v0 && s4.fp === s0.fp, `Ctrl+Z: F back to ${v0}, the plots back to the first run`);
  check(await rp.isDisabled("#undo"), "nothing left to undo");
  await rp.keyboard.press("Control+Shift+z");
  await waitDrawn(s4);
  const s5 = await snap();
  check((await fField.inputValue()) === v1 && s5.fp === s1.fp, "Ctrl+Shift+Z: redo");
  // A list is a step too, and a key it governs appears and goes with it.
  await rp.selectOption('[data-set="controller.i-nftsmc.switching"] select', "tanh");
  check(await rp.locator('[data-set="controller.i-nftsmc.boundary_layer"]').isVisible(), "tanh switching shows φ");
  await waitDrawn(s5);
  const s6 = await snap();
  await rp.click("#undo");
  await waitDrawn(s6);
  check(await rp.locator('[data-set="controller.i-nftsmc.boundary_layer"]').isHidden(), "undo: sign switching again, φ hidden");
  console.log(`   F ${v0} -> ${v1}, undo/redo restore the fingerprints; Shift moves 10 positions`);

  step("the tuner: the SMC's response slider sets c = λ = ω and l = m(ρ) ω");
  const s7 = await snap();
  const resp = rp.locator('[data-tuner="smc"] input[aria-label="smc response slider"]');
  await resp.focus();
  await rp.keyboard.press("Shift+ArrowRight");
  await rp.waitForFunction(() => window.eostab.state.overrides.has("controller.smc.c"), null, { timeout: 30000 });
  await waitDrawn(s7);
  const tuned = await rp.evaluate(() => Object.fromEntries(window.eostab.state.overrides));
  const rhoText = await rp.locator('[data-tuner="smc"] output').nth(1).textContent();
  const rho = Number(rhoText.replace(/^ρ = /, ""));
  const c = Number(tuned["controller.smc.c"]);
  check(c > 4.5 && tuned["controller.smc.reaching_rate"] === tuned["controller.smc.c"], `c = λ = ω (${c})`);
  const l = Number(tuned["controller.smc.observer_gain"]);
  check(Math.abs(l - (10 - 7 * rho) * c) < 1e-5 * l, `l = (10 - 7ρ) ω: ${l} with ρ = ${rho}`);
  check((await rp.locator('[data-set="controller.smc.c"] input.num').inputValue()) === tuned["controller.smc.c"], "the c field shows it");
  // The derived a follows R: each answer carries the simulator's a and b for its overrides.
  const s8 = await snap();
  const rField = rp.locator('[data-set="plant.resistance_ohm"] input.num');
  await rField.fill("3.885");
  await rField.press("Enter");
  await waitDrawn(s8);
  const a2 = Number(await aRow.locator("input.num").inputValue());
  check(Math.abs(a2 - -7.2 / (0.6 * 3.885)) < 1e-5, `R = 3.885 ohm: a = ${a2} = -Km Ce/(J R) = ${-7.2 / (0.6 * 3.885)}`);
  const s9 = await snap();
  await rp.click("#undo");
  await waitDrawn(s9);
  await rp.mouse.move(5, 5);
  await rp.screenshot({ path: join(artifacts, "4-readable.png") });
  if (process.env.EOSTAB_DOCS_SCREENSHOT === "1") copyFileSync(join(artifacts, "4-readable.png"), join(repo, "docs", "images", "serve-after.png"));
  console.log(`   ω = c = ${c} rad/s, ρ = ${rho}, l = ${l}`);

  step("the frequency tab: Bode of the closed and the broken loop, coherence, margins; cancel");
  await rp.click("#tab-freq");
  check(await rp.locator("#plots").isHidden(), "the time plots hide behind the frequency tab");
  await rp.selectOption("#freq-controller", "smc");
  await rp.click("#freq-run");
  await rp.waitForFunction(() => !window.eostab.frequency().running && document.querySelector("#freq-margins").textContent !== "",
    null, { timeout: 120000 });
  const fr = await rp.evaluate(() => {
    const f = window.eostab.frequency();
    const bar = document.querySelector("#freq-progress");
    return { closed: f.points.closed.length, broken: f.points.broken.length, value: bar.value, max: bar.max,
      margins: document.querySelector("#freq-margins").textContent, status: document.querySelector("#freq-status").textContent,
      coherence: f.points.broken.map((p) => p.coherence) };
  });
  check(fr.closed === 16 && fr.broken === 16 && fr.value === fr.max && fr.max === 32, `every point measured (${fr.closed} + ${fr.broken}, bar ${fr.value}/${fr.max})`);
  check(/phase margin/.test(fr.margins), `the margins: "${fr.margins}"`);
  check(fr.coherence.every((x) => x >= 0 && x <= 1), "coherence in [0, 1]");
  await rp.locator("#results").screenshot({ path: join(artifacts, "5-frequency.png") });
  if (process.env.EOSTAB_DOCS_SCREENSHOT === "1") copyFileSync(join(artifacts, "5-frequency.png"), join(repo, "docs", "images", "serve-frequency.png"));
  results.frequency = { status: fr.status, margins: fr.margins };
  console.log(`   ${fr.status}: ${fr.margins}`);
  await rp.click("#freq-run");
  await rp.waitForFunction(() => document.querySelector("#freq-progress").value >= 2, null, { timeout: 60000 });
  await rp.click("#freq-cancel");
  await rp.waitForFunction(() => !window.eostab.frequency().running, null, { timeout: 60000 });
  const cancelled = await rp.evaluate(() => ({ value: document.querySelector("#freq-progress").value,
    status: document.querySelector("#freq-status").textContent }));
  check(cancelled.value < 32 && /cancelled after/.test(cancelled.status), `cancel stops between points (${cancelled.status})`);
  await rp.click("#tab-time");
  check(await rp.locator("#plots").isVisible(), "back to the time plots");
  await rp.close();

  step("a narrower window: the plots ask for points at their new width, from the cached runs");
  const wide = await page.evaluate(() => ({ seq: window.eostab.state.seq, width: window.eostab.state.plotWidth }));
  await page.setViewportSize({ width: 1100, height: 1000 });
  await page.waitForFunction((s) => window.eostab.state.seq > s, wide.seq, { timeout: 30000 });
  await settled(page);
  const narrow = await page.evaluate(() => ({ seq: window.eostab.state.seq, width: window.eostab.state.plotWidth,
    reused: window.eostab.state.latencies.at(-1).reused }));
  check(narrow.width < wide.width && narrow.seq === wide.seq + 1,
    `one request for the new width (${wide.width} -> ${narrow.width} px, requests ${wide.seq} -> ${narrow.seq})`);
  check(narrow.reused.length === 3, `a resize simulates nothing again (reused ${narrow.reused})`);
  check(consoleErrors.length === 0, `no errors in the page's console: ${consoleErrors.join("; ")}`);
  step("done");
  results.steps = steps.slice(0, -1);
  results.total_s = (Date.now() - t0) / 1000;
  results.ok = true;
  console.log(`browser test passed in ${results.total_s.toFixed(1)} s; artifacts in ${artifacts}`);
} catch (e) {
  results.ok = false;
  results.error = String(e && e.stack ? e.stack : e);
  console.error(`browser test FAILED: ${results.error}`);
  process.exitCode = 1;
  if (context) {
    for (const [i, p] of context.pages().entries())
      await p.screenshot({ path: join(artifacts, `failure-${i}.png`), fullPage: true }).catch(() => {});
  }
} finally {
  writeFileSync(join(artifacts, "results.json"), JSON.stringify(results, null, 2) + "\n");
  if (context) await context.close().catch(() => {});
  if (server) server.child.kill("SIGTERM");
  rmSync(profile, { recursive: true, force: true });
}
