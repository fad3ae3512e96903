// A bounded load test of `eostab serve` on loopback: N clients post
// simulations back to back for a fixed time (or a fixed number of requests),
// then it stops by itself and reports throughput, latency percentiles, the
// answers by status and the server's resident memory over the run.
//
//   node web/test/load.mjs [--clients 4] [--seconds 30] [--requests 0] [--vary plant|controller]
//                          [--max-simulations 0] [--json out.json]
//
// EOSTAB_BIN names the binary (default build/eostab). Each request changes a
// parameter, so every one is a real simulation of the paper's 20 s, 10 kHz
// sine scenario: --vary plant (default) changes the inertia and all three
// controllers run again; --vary controller changes the I-NFTSMC's F, as a
// dragged slider does, and only that controller runs again. A client sends its
// next request when the previous one is answered; a 503 (busy) is the
// documented answer beyond --max-simulations, and the client tries again after
// 50 ms. Any other status, a malformed answer or a network error is a failure
// (exit status 1), and so is a resident set that grows by more than 10 % (and
// 16 MiB) over the second half of the run (the first half fills each client's
// cache of its last run, a bounded amount).
import { spawn } from "node:child_process";
import { readFileSync, writeFileSync } from "node:fs";
import { dirname, join, resolve } from "node:path";
import { fileURLToPath } from "node:url";

const repo = resolve(dirname(fileURLToPath(import.meta.url)), "..", "..");
const arg = (name, fallback) => {
  const i = process.argv.indexOf(`--${name}`);
  return i > 0 ? process.argv[i + 1] : fallback;
};
const clients = Number(arg("clients", 4));
const seconds = Number(arg("seconds", 30));
const maxRequests = Number(arg("requests", 0)); // per client; 0 = until the time is up
const vary = arg("vary", "plant");
const maxSimulations = String(arg("max-simulations", 0));
const jsonOut = arg("json", "");
const bin = resolve(process.env.EOSTAB_BIN || join(repo, "build", "eostab"));
if (!(clients >= 1 && clients <= 64 && seconds > 0 && seconds <= 600)) throw new Error("--clients 1..64, --seconds (0, 600]");
if (!["plant", "controller"].includes(vary)) throw new Error("--vary plant|controller");

const server = spawn(bin, ["serve", "--port", "0", "--max-simulations", maxSimulations], {
  stdio: ["ignore", "pipe", "inherit"],
});
const url = await new Promise((ok, fail) => {
  let out = "";
  const t = setTimeout(() => fail(new Error("eostab serve printed no URL")), 10000);
  server.stdout.on("data", (d) => {
    out += d;
    const m = out.match(/http:\/\/\S+\//);
    if (m) {
      clearTimeout(t);
      ok(m[0]);
    }
  });
  server.on("exit", (c) => fail(new Error(`eostab serve exited (${c})`)));
});
const rssKiB = () => Number(/VmRSS:\s+(\d+)/.exec(readFileSync(`/proc/${server.pid}/status`, "utf8"))[1]);

const startup = (await (await fetch(url + "api/scenarios")).json()).startup;
const status = await (await fetch(url + "api/status")).json();
const latencies = [];
const counts = new Map();
const failures = [];
const rss = [];
let sent = 0;
const t0 = performance.now();
const deadline = t0 + seconds * 1000;
const sampler = setInterval(() => rss.push({ t_s: (performance.now() - t0) / 1000, kib: rssKiB() }), 250);
rss.push({ t_s: 0, kib: rssKiB() });

async function client(i) {
  let seq = 0;
  let done = 0;
  while (performance.now() < deadline && (maxRequests === 0 || done < maxRequests)) {
    seq++;
    const k = i * 1000000 + seq; // a different value every request
    const override =
      vary === "plant" ? `plant.inertia_kg_m2=${(0.6 + 1e-6 * k).toFixed(7)}` : `controller.i-nftsmc.F=${(4 + 1e-6 * k).toFixed(7)}`;
    const body = JSON.stringify({
      client: `load-${i}`,
      seq,
      scenario: startup.text,
      source: startup.source,
      overrides: [override],
      points: 1000,
    });
    const t = performance.now();
    sent++;
    let res, text;
    try {
      res = await fetch(url + "api/simulate", { method: "POST", headers: { "Content-Type": "application/json" }, body });
      text = await res.text();
    } catch (e) {
      failures.push(`client ${i} seq ${seq}: ${e.message}`);
      continue;
    }
    const ms = performance.now() - t;
    counts.set(res.status, (counts.get(res.status) || 0) + 1);
    if (res.status === 503) {
      await new Promise((r) => setTimeout(r, 50));
      continue;
    }
    if (res.status !== 200) {
      failures.push(`client ${i} seq ${seq}: ${res.status} ${text.slice(0, 200)}`);
      continue;
    }
    const j = JSON.parse(text);
    const ok =
      j.seq === seq &&
      j.controllers.length === 3 &&
      j.controllers.every((c) => Number.isFinite(c.metrics.iae_rad_s) && !c.metrics.diverged) &&
      // --vary controller: the other two controllers come from the client's cache, but on its first answer
      j.reused.length === (vary === "plant" || done === 0 ? 0 : 2);
    if (!ok) failures.push(`client ${i} seq ${seq}: unexpected answer ${text.slice(0, 200)}`);
    latencies.push(ms);
    done++;
  }
}

await Promise.all(Array.from({ length: clients }, (_, i) => client(i)));
const elapsed = (performance.now() - t0) / 1000;
clearInterval(sampler);
rss.push({ t_s: elapsed, kib: rssKiB() });
server.kill("SIGTERM");
await new Promise((r) => server.on("exit", r));

const sorted = [...latencies].sort((a, b) => a - b);
const pct = (p) => (sorted.length ? sorted[Math.min(sorted.length - 1, Math.floor((p / 100) * sorted.length))] : NaN);
const warm = rss.find((s) => s.t_s >= elapsed / 2) || rss[0];
const end = rss[rss.length - 1];
const peak = Math.max(...rss.map((s) => s.kib));
const growth = end.kib - warm.kib;
const flat = growth <= Math.max(16 * 1024, 0.1 * warm.kib);
const report = {
  clients,
  seconds: Math.round(elapsed * 100) / 100,
  vary,
  max_simulations: status.max_simulations,
  sent,
  ok: latencies.length,
  by_status: Object.fromEntries(counts),
  failures: failures.length,
  throughput_per_s: Math.round((latencies.length / elapsed) * 100) / 100,
  latency_ms: { p50: pct(50), p90: pct(90), p99: pct(99), max: sorted[sorted.length - 1] },
  rss_mib: {
    start: Math.round(rss[0].kib / 102.4) / 10,
    at_half_time: Math.round(warm.kib / 102.4) / 10,
    end: Math.round(end.kib / 102.4) / 10,
    peak: Math.round(peak / 102.4) / 10,
    flat,
  },
};
for (const k of ["p50", "p90", "p99", "max"]) report.latency_ms[k] = Math.round(report.latency_ms[k] * 10) / 10;
console.log(JSON.stringify(report, null, 2));
if (jsonOut) writeFileSync(jsonOut, JSON.stringify({ ...report, rss_samples: rss, failure_list: failures }, null, 2) + "\n");
for (const f of failures.slice(0, 10)) console.error(`failure: ${f}`);
if (failures.length || !flat || latencies.length === 0) {
  console.error(`load test FAILED: ${failures.length} failures, RSS ${flat ? "flat" : `grew by ${growth} KiB`}`);
  process.exit(1);
}
console.log(
  `load test passed: ${clients} clients, ${latencies.length} simulations in ${report.seconds} s ` +
    `(${report.throughput_per_s}/s), p50 ${report.latency_ms.p50} ms, p99 ${report.latency_ms.p99} ms, ` +
    `${counts.get(503) || 0} busy (503), RSS ${report.rss_mib.at_half_time} MiB at half time -> ${report.rss_mib.end} MiB at the end`,
);
