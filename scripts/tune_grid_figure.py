#!/usr/bin/python3
"""Compare an `eostab tune` result with a grid search over the same bounds.

  scripts/tune_grid_figure.py grid  OUT/tune.json N grid.toml   # write an N x N grid sweep file
  eostab sweep grid.toml --out GRID --no-figures                 # run it
  scripts/tune_grid_figure.py figure OUT/tune.json GRID/results.jsonl PREFIX

`grid` spaces each of the two tuned parameters as the tuner searched it
(linear, or uniformly in log for `:log`). `figure` writes PREFIX-map.png (the
grid's feasible points coloured by the objective, infeasible ones grey, the
tuner's candidates, both optima) and PREFIX-convergence.png (the tuner's best
feasible objective against evaluations, with the grid's best and its count),
and prints both optima. Objective and constraints are read from tune.json and
evaluated with the same grammar (+ - * / min max abs sqrt over metric names).
Needs Debian's python3-matplotlib and python3-numpy (use /usr/bin/python3).
"""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def value(expr, metrics):
    env = {k: v for k, v in metrics.items() if isinstance(v, (int, float)) and not isinstance(v, bool)}
    env.update({"min": min, "max": max, "abs": abs, "sqrt": math.sqrt})
    try:
        return float(eval(expr, {"__builtins__": {}}, env))  # the tune grammar is a subset of Python's
    except (NameError, TypeError, ZeroDivisionError, ValueError):
        return None  # a null metric or undefined arithmetic: not scorable


def holds(constraint, metrics):
    rel = "<=" if "<=" in constraint else ">="
    lhs, rhs = constraint.split(rel)
    v = value(lhs, metrics)
    return v is not None and (v <= float(rhs) if rel == "<=" else v >= float(rhs))


def grid(tune_path, n, out_path):
    t = json.load(open(tune_path))
    params = t["parameters"]
    if len(params) != 2:
        sys.exit("grid: the tuning must have exactly two parameters (it has %d)" % len(params))
    ctrl = t["controller"]["name"]
    # The scenario path as `eostab tune` was given it, made absolute (run this where tune ran).
    lines = ["[sweep]", 'name = "grid"', 'scenario = "%s"' % os.path.abspath(t["scenario"]["source"]), 'mode = "grid"',
             "envelope_points = 0"]
    if t["scenario"]["set"]:
        lines.append("set = [%s]" % ", ".join(json.dumps(s) for s in t["scenario"]["set"]))
    for p in params:
        u = np.linspace(0.0, 1.0, n)
        v = p["low"] * (p["high"] / p["low"]) ** u if p["scale"] == "log" else p["low"] + u * (p["high"] - p["low"])
        lines += ["[[vary]]", 'key = "controller.%s.%s"' % (ctrl, p["key"]),
                  "values = [%s]" % ", ".join(repr(float(x)) for x in v)]
    open(out_path, "w").write("\n".join(lines) + "\n")


def figure(tune_path, results_path, prefix):
    t = json.load(open(tune_path))
    ctrl = t["controller"]["name"]
    keys = [p["key"] for p in t["parameters"]]
    objective = t["objective"]["expression"]
    constraints = [c["constraint"] for c in t["constraints"]]
    gx, gy, gf, bad_x, bad_y = [], [], [], [], []
    for line in open(results_path):
        rec = json.loads(line)
        m = rec["controllers"][ctrl]
        x, y = (rec["params"]["controller.%s.%s" % (ctrl, k)] for k in keys)
        f = None if m["diverged"] else value(objective, m)
        if f is not None and all(holds(c, m) for c in constraints):
            gx.append(x), gy.append(y), gf.append(f)
        else:
            bad_x.append(x), bad_y.append(y)
    n_grid = len(gx) + len(bad_x)
    gi = int(np.argmin(gf))
    hist = t["history"]
    tx = [h["values"][keys[0]] for h in hist]
    ty = [h["values"][keys[1]] for h in hist]
    best = t["best"]

    fig, ax = plt.subplots(figsize=(8.5, 6.2))
    sc = ax.scatter(gx, gy, c=gf, cmap="viridis", s=28, marker="s", label="grid, feasible (%d)" % len(gx))
    ax.scatter(bad_x, bad_y, c="0.8", s=14, marker="x", label="grid, infeasible (%d)" % len(bad_x))
    ax.scatter(tx, ty, c="k", s=6, label="tuner candidates (%d)" % len(hist))
    ax.scatter([gx[gi]], [gy[gi]], c="orange", s=220, marker="*", edgecolors="k",
               label="grid best %.6g" % gf[gi])
    ax.scatter([best[keys[0]]], [best[keys[1]]], c="red", s=220, marker="*", edgecolors="k",
               label="tuner best %.6g" % t["objective"]["best"])
    for axis, p in zip("xy", t["parameters"]):
        if p["scale"] == "log":
            (ax.set_xscale if axis == "x" else ax.set_yscale)("log")
    ax.set_xlabel(keys[0])
    ax.set_ylabel(keys[1])
    ax.set_title("%s: %s %s s.t. %s" % (t["scenario"]["name"], ctrl, objective, ", ".join(constraints) or "-"))
    fig.colorbar(sc, ax=ax, label=objective)
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    fig.savefig(prefix + "-map.png", dpi=110)

    fig, ax = plt.subplots(figsize=(8.5, 4.8))
    run, ys = None, []
    for h in hist:
        if h["feasible"] and (run is None or h["objective"] < run):
            run = h["objective"]
        ys.append(np.nan if run is None else run)
    ax.step(np.arange(1, len(ys) + 1), ys, where="post", lw=2, label="tuner, best so far (all starts in order)")
    ax.axhline(gf[gi], color="orange", lw=2, ls="--", label="%d-point grid best" % n_grid)
    if t["objective"]["original"] is not None:
        ax.axhline(t["objective"]["original"], color="k", lw=1, ls=":", label="original parameters")
    ax.set_xlabel("candidates evaluated")
    ax.set_ylabel("best feasible " + objective)
    ax.set_title("%s: tuner (%d candidates) against a %d-point grid" % (ctrl, len(hist), n_grid))
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(prefix + "-convergence.png", dpi=110)
    print("grid: best %.9g at %s = %.6g, %s = %.6g (%d points, %d feasible)" %
          (gf[gi], keys[0], gx[gi], keys[1], gy[gi], n_grid, len(gx)))
    print("tuner: best %.9g at %s = %.6g, %s = %.6g (%d candidates)" %
          (t["objective"]["best"], keys[0], best[keys[0]], keys[1], best[keys[1]], len(hist)))


if __name__ == "__main__":
    if len(sys.argv) == 5 and sys.argv[1] == "grid":
        grid(sys.argv[2], int(sys.argv[3]), sys.argv[4])
    elif len(sys.argv) == 5 and sys.argv[1] == "figure":
        figure(sys.argv[2], sys.argv[3], sys.argv[4])
    else:
        sys.exit(__doc__)
