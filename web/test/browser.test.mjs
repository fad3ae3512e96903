// The page of `eostab serve` in a real browser: Debian's Chromium, headless,
// driven by Playwright (playwright-core; no browser is downloaded). Run by
// .ci/browser.sh; by hand:
//
//   EOSTAB_BIN=build/eostab node web/test/browser.test.mjs
//
// Environment: EOSTAB_BIN (the eostab binary, default build/eostab),
// EOSTAB_ARTIFACTS (screenshots, downloads, results.json; default
// build/browser-artifacts), CHROMIUM (default /usr/bin/chromium),
// EOSTAB_MOVES (slider moves timed, default 20), EOSTAB_DOCS_SCREENSHOT=1 (also
// write docs/images/serve.png).
//
// Steps (each one asserts; the first failure ends the run with exit status 1):
//  1. start `eostab serve --port 0`, read the URL it prints, open the page
//  2. move the I-NFTSMC's F slider one step at a time (arrow key), wait for
//     the plots to change after each, and time input -> painted plot
//  3. the same for the plant's inertia (every controller simulated again)
//  4. a burst of inputs without waiting: only the newest is drawn (coalescing)
//  5. the metrics table equals `eostab run --set controller.i-nftsmc.F=<value>`
//     (full precision in data-value, and the printed text)
//  6. export the state as TOML; `eostab run` of that file gives the same metrics
//  7. type a bad value: the message beside the field is the CLI's
//  8. the URL holds the state: a second tab opened with it shows the same metrics
//  9. load a scenario file from disk into the page
// 10. freeze a reference, change a parameter: grey curves stay; zoom into a
//     window by dragging across a plot; screenshots
import { spawn, spawnSync } from "node:child_process";
import { mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync, copyFileSync } from "node:fs";
import { tmpdir } from "node:os";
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

const median = (xs) => {
  const s = [...xs].sort((a, b) => a - b);
  return s.length % 2 ? s[(s.length - 1) / 2] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2;
};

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
  const sliders = await page.$$eval('[data-group="controller.i-nftsmc"] input[type=range]', (s) => s.length);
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

  step(`move the F slider ${moves} times, timing input -> painted plot`);
  const slider = page.locator(`[data-set="${F}"] input[type=range]`);
  const field = page.locator(`[data-set="${F}"] input.num`);
  await slider.focus();
  const latencies = [];
  for (let i = 0; i < moves; i++) {
    const before = await page.evaluate(() => ({ fp: window.eostab.fingerprint(), n: window.eostab.state.latencies.length }));
    await page.keyboard.press("ArrowRight");
    await page.waitForFunction(
      (b) => window.eostab.settled() && window.eostab.state.latencies.length > b.n && window.eostab.fingerprint() !== b.fp,
      before,
      { timeout: 30000 },
    );
    const last = await page.evaluate(() => window.eostab.state.latencies.at(-1));
    check(last.reused.length === 2, `move ${i}: only the I-NFTSMC simulated again (reused ${last.reused})`);
    latencies.push(last);
  }
  const ms = latencies.map((l) => l.ms);
  results.latency_ms = {
    moves,
    median: median(ms),
    max: Math.max(...ms),
    min: Math.min(...ms),
    simulate_median: median(latencies.map((l) => l.simulate_ms)),
    request_median: median(latencies.map((l) => l.request_ms)),
    draw_median: median(latencies.map((l) => l.draw_ms)),
    // The draw's parts: uPlot's setData and the table, the queued canvas redraws, the wait for the paint.
    setdata_median: median(latencies.map((l) => l.setdata_ms)),
    canvas_median: median(latencies.map((l) => l.canvas_ms)),
    frame_median: median(latencies.map((l) => l.frame_ms)),
    queued_median: median(latencies.map((l) => l.queued_ms)),
    all: ms.map((x) => Math.round(x * 10) / 10),
  };
  console.log(`   input -> plot: median ${results.latency_ms.median.toFixed(1)} ms, max ${results.latency_ms.max.toFixed(1)} ms ` +
    `(median: simulation ${results.latency_ms.simulate_median.toFixed(1)} ms, ` +
    `request ${results.latency_ms.request_median.toFixed(1)} ms, draw ${results.latency_ms.draw_median.toFixed(1)} ms)`);

  step("move the plant's inertia slider 5 times: every controller simulated again");
  const inertia = page.locator('[data-set="plant.inertia_kg_m2"] input[type=range]');
  await inertia.focus();
  const plantMoves = [];
  for (let i = 0; i < 5; i++) {
    const before = await page.evaluate(() => ({ fp: window.eostab.fingerprint(), n: window.eostab.state.latencies.length }));
    await page.keyboard.press("ArrowRight");
    await page.waitForFunction(
      (b) => window.eostab.settled() && window.eostab.state.latencies.length > b.n && window.eostab.fingerprint() !== b.fp,
      before,
      { timeout: 30000 },
    );
    const last = await page.evaluate(() => window.eostab.state.latencies.at(-1));
    check(last.reused.length === 0, `inertia move ${i}: all three simulated again`);
    plantMoves.push(last);
  }
  results.latency_plant_ms = {
    moves: plantMoves.length,
    median: median(plantMoves.map((l) => l.ms)),
    max: Math.max(...plantMoves.map((l) => l.ms)),
    simulate_median: median(plantMoves.map((l) => l.simulate_ms)),
    all: plantMoves.map((l) => Math.round(l.ms * 10) / 10),
  };
  console.log(`   input -> plot: median ${results.latency_plant_ms.median.toFixed(1)} ms, max ${results.latency_plant_ms.max.toFixed(1)} ms`);
  await page.click('[data-set="plant.inertia_kg_m2"] .reset');
  await settled(page);
  await slider.focus();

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
    ref: window.eostab.state.ref.window, t: window.eostab.state.last.t_s }));
  check(zoom.window[0] >= 0 && zoom.window[1] > 2 && zoom.window[1] < 4, `zoomed to ${zoom.window}`);
  check(JSON.stringify(zoom.shown) === JSON.stringify(zoom.window) && JSON.stringify(zoom.ref) === JSON.stringify(zoom.window),
    "the current run and the reference are shown for the window");
  check(zoom.t[0] >= zoom.window[0] && zoom.t.at(-1) <= zoom.window[1], "the traces cover the window only");
  await page.mouse.move(5, 5); // no cursor lines in the screenshot
  const refs = await page.$$eval("#metrics-table td .ref", (r) => r.length);
  check(refs > 0, "the table shows the reference's values");
  // Per plot: the reference's curves, then θd (tracking only), then the current ones.
  const series = await page.evaluate(() => window.eostab.seriesCount());
  check(JSON.stringify(series) === JSON.stringify([7, 6, 6, 12]), `the plots carry the reference series (${series})`);
  await page.screenshot({ path: join(artifacts, "2-reference.png"), fullPage: true });
  if (process.env.EOSTAB_DOCS_SCREENSHOT === "1") {
    mkdirSync(join(repo, "docs", "images"), { recursive: true });
    copyFileSync(join(artifacts, "2-reference.png"), join(repo, "docs", "images", "serve.png"));
  }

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
