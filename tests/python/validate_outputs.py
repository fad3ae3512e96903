#!/usr/bin/python3
"""Real eostab outputs against the JSON Schemas of docs/schema/ and the
provenance rules of docs/output-format.md.

Runs the built binary (run, compare, metrics, sweep, paper, excite, identify)
in WORKDIR, validates every JSON file (and every results.jsonl line) with
python3-jsonschema (Draft 2020-12), reads every CSV with pandas' read_csv and
numpy's genfromtxt(names=True) with their defaults and checks the column names,
validates the NAME.provenance.json beside each CSV, and checks that the
provenance of each file names the format, this build, the scenario's hash and
every --set.

Usage: validate_outputs.py EOSTAB_BINARY SCENARIO_DIR SCHEMA_DIR WORKDIR
"""
import glob
import json
import os
import shutil
import subprocess
import sys

import jsonschema
import numpy as np
import pandas as pd

TRACE_COLUMNS = ["t_s", "theta_rad", "theta_ref_rad", "error_rad", "omega_rad_s", "u_V", "s_rad", "d_rad_s2",
                 "d_hat_rad_s2", "gamma_rad_s2"]
CHECKS = 0


def ok(cond, what):
    global CHECKS
    CHECKS += 1
    if not cond:
        raise SystemExit(f"FAILED: {what}")


def load_schemas(schema_dir):
    store = {}
    for path in glob.glob(os.path.join(schema_dir, "*.schema.json")):
        with open(path) as f:
            s = json.load(f)
        jsonschema.Draft202012Validator.check_schema(s)
        store[s["$id"]] = s
    return store


def validate(store, name, doc, what):
    schema = store["urn:eostab:schema:" + name]
    resolver = jsonschema.RefResolver(schema["$id"], schema, store=store)
    errors = sorted(jsonschema.Draft202012Validator(schema, resolver=resolver).iter_errors(doc), key=str)
    ok(not errors, f"{what} against {name}.schema.json: " + "; ".join(
        f"{'/'.join(map(str, e.absolute_path))}: {e.message}" for e in errors[:5]))
    print(f"  valid: {what} ({name}.schema.json)")


def rejects(store, name, doc, what):
    """The schema is not a blank cheque: a broken document fails it."""
    schema = store["urn:eostab:schema:" + name]
    resolver = jsonschema.RefResolver(schema["$id"], schema, store=store)
    ok(any(True for _ in jsonschema.Draft202012Validator(schema, resolver=resolver).iter_errors(doc)),
       f"{name}.schema.json accepts a document with {what}")


def run(binary, cwd, *args, status=0):
    r = subprocess.run([binary, *args], cwd=cwd, capture_output=True, text=True)
    ok(r.returncode == status, f"eostab {' '.join(args)} exited {r.returncode}: {r.stderr}")
    return r.stdout


def csv_provenance(store, path):
    """The block of NAME.provenance.json beside NAME.csv, validated; the CSV
    itself read by the default readers (its header is its first line)."""
    side = path[:-len(".csv")] + ".provenance.json"
    doc = read_json(side)
    validate(store, "provenance-file", doc, side)
    ok(doc["file"] == os.path.basename(path), f"{side} names {os.path.basename(path)}")
    with open(path) as f:
        header = f.readline().rstrip("\n").split(",")
    ok(list(pd.read_csv(path).columns) == header, f"{path}: pandas' read_csv with no option reads its header")
    names = np.genfromtxt(path, delimiter=",", names=True, max_rows=2).dtype.names
    # genfromtxt drops the characters a field name cannot hold: the dots of a sweep's varied keys.
    ok(list(names) == [h.replace(".", "") for h in header],
       f"{path}: numpy's genfromtxt(names=True) reads its header (got {names})")
    return doc["provenance"]


def read_json(path):
    with open(path) as f:
        return json.load(f)


def main():
    binary, scenario_dir, schema_dir, work = sys.argv[1:5]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    store = load_schemas(schema_dir)
    version = run(binary, work, "--version").split()[1]
    step = os.path.join(scenario_dir, "step.toml")
    sets = ["duration_s=2", "plant.inertia_kg_m2=0.7"]
    set_args = [a for s in sets for a in ("--set", s)]

    # eostab run: metrics.json and the trace CSVs.
    run(binary, work, "run", step, "--out", "run", *set_args)
    m = read_json(os.path.join(work, "run/metrics.json"))
    validate(store, "metrics", m, "run/metrics.json")
    p = m["provenance"]
    import copy
    for what, mutate in [
            ("no provenance", lambda d: d.pop("provenance")),
            ("an unknown metric", lambda d: next(iter(d["controllers"].values())).update(rise_s=1.0)),
            ("a metric missing", lambda d: next(iter(d["controllers"].values())).pop("undershoot_pct")),
            ("a string for a number", lambda d: next(iter(d["controllers"].values())).update(iae_rad_s="1")),
            ("a negative overshoot", lambda d: next(iter(d["controllers"].values())).update(overshoot_pct=-1.0)),
            ("a bad scenario hash", lambda d: d["provenance"].update(scenario_hash="sha1:00")),
            ("another format", lambda d: d["provenance"].update(format="eostab.trace"))]:
        bad = copy.deepcopy(m)
        mutate(bad)
        rejects(store, "metrics", bad, what)
    ok(p["eostab_version"] == version, "metrics.json names this build's version")
    ok(p["set"] == sets, f"metrics.json lists every --set in order (got {p['set']})")
    for c in m["controllers"]:
        path = os.path.join(work, "run", c + ".csv")
        frame = pd.read_csv(path)
        ok(list(frame.columns) == TRACE_COLUMNS, f"{path}: columns {list(frame.columns)}")
        ok(len(frame) == m["controllers"][c]["samples"], f"{path}: one row per sample")
        com = csv_provenance(store, path)
        ok(com["format"] == "eostab.trace" and com["format_version"] == 3, f"{path}: format")
        ok(com["scenario_hash"] == p["scenario_hash"] and com["set"] == sets and com["eostab_version"] == version,
           f"{path}: the trace's provenance matches metrics.json's")
    print(f"  read: {len(m['controllers'])} trace CSVs with pandas' and numpy's defaults")

    # The same scenario reached with the overrides in another order (same keys) has the same hash.
    run(binary, work, "run", step, "--out", "run2", "--set", sets[1], "--set", sets[0])
    ok(read_json(os.path.join(work, "run2/metrics.json"))["provenance"]["scenario_hash"] == p["scenario_hash"],
       "the scenario hash is of the scenario after the overrides, not of their order")
    run(binary, work, "run", step, "--out", "run3", "--set", "duration_s=3")
    ok(read_json(os.path.join(work, "run3/metrics.json"))["provenance"]["scenario_hash"] != p["scenario_hash"],
       "another scenario has another hash")

    # compare --format json: the same document as metrics.json.
    cj = json.loads(run(binary, work, "compare", step, "--format", "json", *set_args))
    validate(store, "metrics", cj, "compare --format json")
    ok(cj["controllers"] == m["controllers"], "compare --format json has the metrics of run's metrics.json")

    # metrics --format json of the traces: the same metric shape, and the same numbers.
    traces = [os.path.join("run", c + ".csv") for c in m["controllers"]]
    lj = json.loads(run(binary, work, "metrics", *traces, "--format", "json"))
    validate(store, "log-metrics", lj, "metrics --format json")
    for c, t in zip(m["controllers"], traces):
        ours, sim = lj["logs"][t], m["controllers"][c]
        ok(set(ours) == set(sim), f"metrics of {t}: the keys of metrics.json")
        for k in ("rise_time_s", "settling_time_s", "overshoot_pct", "iae_rad_s", "rms_error_rad"):
            ok(ours[k] == sim[k], f"metrics of {t}: {k} {ours[k]} equals the simulation's {sim[k]}")

    # eostab sweep: the manifest, every results.jsonl line, the summary, results.csv.
    with open(os.path.join(work, "sweep.toml"), "w") as f:
        f.write(f'[sweep]\nname = "tiny"\nscenario = "{step}"\nruns = 4\nseed = 7\nset = ["duration_s = 1.0"]\n'
                'envelope_points = 5\n[[vary]]\nkey = "plant.actual.inertia_kg_m2"\ndistribution = "uniform"\n'
                'relative = 0.2\n')
    run(binary, work, "sweep", "sweep.toml", "--out", "sw", "--no-figures", "--jobs", "1")
    man = read_json(os.path.join(work, "sw/sweep.json"))
    validate(store, "sweep-manifest", man, "sw/sweep.json")
    ok(man["provenance"]["set"] == ["duration_s=1.0"], "the manifest's provenance lists the sweep's set")
    with open(os.path.join(work, "sw/results.jsonl")) as f:
        lines = [json.loads(x) for x in f if x.strip()]
    ok(len(lines) == 4, "one results.jsonl line per run")
    for i, rec in enumerate(lines):
        validate(store, "sweep-record", rec, f"sw/results.jsonl line {i + 1}")
    summary = read_json(os.path.join(work, "sw/summary.json"))
    validate(store, "sweep-summary", summary, "sw/summary.json")
    ok(summary["provenance"]["scenario_hash"] == man["provenance"]["scenario_hash"],
       "summary.json carries the manifest's scenario hash")
    frame = pd.read_csv(os.path.join(work, "sw/results.csv"))
    ok(len(frame) == 4 * len(man["controllers"]), "results.csv: one row per run and controller")
    rp = csv_provenance(store, os.path.join(work, "sw/results.csv"))
    ok(rp["format"] == "eostab.sweep-results" and rp["format_version"] == 2, "results.csv format")
    ok(rp["scenario_hash"] == man["provenance"]["scenario_hash"], "results.csv carries the manifest's scenario hash")

    # eostab paper: metrics.json and report.md.
    run(binary, work, "paper", "--out", "paper", "--set", "controller.i-nftsmc.k=1.0")
    pm = read_json(os.path.join(work, "paper/metrics.json"))
    validate(store, "paper-metrics", pm, "paper/metrics.json")
    ok(pm["provenance"]["set"] == ["controller.i-nftsmc.k=1.0"], "paper/metrics.json lists the --set")
    with open(os.path.join(work, "paper/report.md")) as f:
        report = f.read()
    ok("- format: `eostab.paper`" in report and f"- eostab_version: `{version}`" in report and
       "- set: `controller.i-nftsmc.k=1.0`" in report, "report.md opens with the provenance")
    for path in glob.glob(os.path.join(work, "paper/*/*.csv")):
        ok(list(pd.read_csv(path).columns) == TRACE_COLUMNS, f"{path}: columns")
        ok(csv_provenance(store, path)["set"] == ["controller.i-nftsmc.k=1.0"], f"{path}: the --set")

    # excite -> a replay bench run with a measured log -> identify: identification.json.
    run(binary, work, "excite", "--out", "ex.csv", "--amplitude", "0.5", "--band", "0.25:20", "--duration", "8",
        "--seed", "3")
    ok(csv_provenance(store, os.path.join(work, "ex.csv"))["format"] == "eostab.excitation", "ex.csv format")
    ok(list(pd.read_csv(os.path.join(work, "ex.csv")).columns) == ["t_s", "u_V"], "ex.csv columns")
    with open(os.path.join(work, "bench.toml"), "w") as f:
        f.write('name = "bench"\nduration_s = 8.0\nseed = 21\n[sensors]\ngyro_noise_density_rad_s_rtHz = 1e-4\n'
                'encoder_bits = 16\n[simulation]\ndt_s = 1e-4\ncontrol_period_s = 1e-3\nlog_period_s = 1e-3\n'
                'measured_log = true\n[[controller]]\ntype = "replay"\nfile = "ex.csv"\n')
    run(binary, work, "run", "bench.toml", "--out", "bench")
    measured = os.path.join(work, "bench/replay.measured.csv")
    ok(csv_provenance(store, measured)["format"] == "eostab.measured", "measured log format")
    ok(list(pd.read_csv(measured).columns) == ["t_s", "theta_ref_rad", "theta_rad", "omega_rad_s", "u_V"],
       "measured log columns")
    run(binary, work, "identify", "bench/replay.measured.csv", "--out", "id")
    validate(store, "identification", read_json(os.path.join(work, "id/identification.json")),
             "id/identification.json")
    print(f"all {CHECKS} checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
