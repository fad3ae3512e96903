#!/usr/bin/python3
"""What eostab.simulate costs from Python over the C++ run, on the 20 s sine scenario.

Run by hand (not a test; docs/performance.md reports the figures):

    PYTHONPATH=build/python /usr/bin/python3 python/bench/overhead.py build/bench/bench_run

It alternates blocks of the two measurements so that a load swing on a shared
machine hits both alike: ROUNDS times, REPS runs of eostab.simulate(sc,
jobs=1) timed in this process (wall and process CPU time), then REPS
repetitions of the Google Benchmark BM_RunScenario (run_scenario(sc, 1), the
call `eostab run --jobs 1` makes) in its own process. The minimum over all
runs is the least load-disturbed figure; the medians are printed too.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import eostab

ROOT = Path(__file__).resolve().parents[2]


def python_runs(sc, reps):
    out = []
    for _ in range(reps):
        w0, c0 = time.perf_counter(), time.process_time()
        eostab.simulate(sc, jobs=1)
        out.append((time.perf_counter() - w0, time.process_time() - c0))
    return out


def cpp_runs(bench, reps):
    p = subprocess.run([bench, "--benchmark_filter=^BM_RunScenario/", f"--benchmark_repetitions={reps}",
                        "--benchmark_min_time=0.01", "--benchmark_format=json"],
                       capture_output=True, text=True, check=True)
    rows = [b for b in json.loads(p.stdout)["benchmarks"] if b.get("run_type") == "iteration"]
    scale = {"ms": 1e-3, "us": 1e-6, "ns": 1e-9, "s": 1.0}
    return [(b["real_time"] * scale[b["time_unit"]], b["cpu_time"] * scale[b["time_unit"]]) for b in rows]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("bench", help="the bench_run binary (Google Benchmark)")
    ap.add_argument("--scenario", default=str(ROOT / "scenarios" / "sine-disturbed.toml"))
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--reps", type=int, default=10)
    a = ap.parse_args()
    sc = eostab.load(a.scenario)
    eostab.simulate(sc, jobs=1)  # warm-up: page in the library and the trace memory
    py, cpp = [], []
    for _ in range(a.rounds):
        py += python_runs(sc, a.reps)
        cpp += cpp_runs(a.bench, a.reps)
    load = os.getloadavg()
    print(f"scenario {sc.name}: {len(sc.controllers)} controllers, {sc.duration_s:g} s at dt = {sc.dt_s:g} s, one thread")
    print(f"{a.rounds} rounds x {a.reps} runs each, load average {load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f}")
    print(f"{'':28s} {'min wall':>10s} {'median wall':>12s} {'min CPU':>10s} {'median CPU':>11s}")
    for label, xs in (("eostab.simulate (Python)", py), ("BM_RunScenario (C++)", cpp)):
        w = [x[0] * 1e3 for x in xs]
        c = [x[1] * 1e3 for x in xs]
        print(f"{label:28s} {min(w):8.2f} ms {statistics.median(w):10.2f} ms {min(c):8.2f} ms {statistics.median(c):9.2f} ms")
    rw = min(x[0] for x in py) / min(x[0] for x in cpp)
    rc = min(x[1] for x in py) / min(x[1] for x in cpp)
    mw = statistics.median(x[0] for x in py) / statistics.median(x[0] for x in cpp)
    mc = statistics.median(x[1] for x in py) / statistics.median(x[1] for x in cpp)
    print(f"Python / C++: min wall {100 * (rw - 1):+.1f} %, min CPU {100 * (rc - 1):+.1f} %, "
          f"median wall {100 * (mw - 1):+.1f} %, median CPU {100 * (mc - 1):+.1f} %")
    return 0


if __name__ == "__main__":
    sys.exit(main())
