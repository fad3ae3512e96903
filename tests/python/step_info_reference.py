#!/usr/bin/python3
"""`eostab metrics` against python-control's `step_info` definitions.

python-control is not installable here (no pip, not in Debian 12), so this is
an independent implementation of the definitions its documentation gives
(control.step_info: RiseTime, SettlingTime, SettlingMin, SettlingMax,
Overshoot, Undershoot, Peak, PeakTime, SteadyStateValue), written in numpy
from those definitions, applied to the response relative to the step:
times t - t_step, values y - y0, steady-state value yf - y0. It is compared
with the C++ implementation on closed-form step responses (partial fractions
of G(s)/s, exact at the samples): times within one sample (python-control
takes the first sample past a level; eostab interpolates between samples),
values within 1e-9 relative.

Usage: step_info_reference.py EOSTAB_BINARY WORKDIR
"""
import json
import math
import os
import subprocess
import sys

import numpy as np


def step_response(num, den, t):
    """y(t) of G = num/den to a unit step at t = 0 (distinct poles, strictly proper):
    y = G(0) + sum_k N(p_k) / (p_k D'(p_k)) e^(p_k t)."""
    num = np.asarray(num, dtype=float)
    den = np.asarray(den, dtype=float)
    poles = np.roots(den)
    dden = np.polyder(den)
    y = np.full_like(t, np.polyval(num, 0.0) / np.polyval(den, 0.0), dtype=complex)
    for p in poles:
        y += np.polyval(num, p) / (p * np.polyval(dden, p)) * np.exp(p * t)
    return y.real


def step_info(t, y, yfinal, settling=0.02, rise=(0.1, 0.9)):
    """python-control's step_info definitions for a response that starts at 0 at t[0]."""
    inf = yfinal
    sgn = math.copysign(1.0, inf)
    above_lo = np.where(sgn * y >= rise[0] * abs(inf))[0]
    above_hi = np.where(sgn * y >= rise[1] * abs(inf))[0]
    out = {}
    if len(above_lo) and len(above_hi):
        out["RiseTime"] = t[above_hi[0]] - t[above_lo[0]]
        out["SettlingMin"] = y[above_hi[0]:].min()
        out["SettlingMax"] = y[above_hi[0]:].max()
    outside = np.where(np.abs(y - inf) >= settling * abs(inf))[0]
    out["SettlingTime"] = 0.0 if len(outside) == 0 else t[outside[-1] + 1] - t[0]
    peak = np.abs(y).argmax()
    out["Peak"] = abs(y[peak])
    out["PeakTime"] = t[peak] - t[0]
    over = (sgn * y).max() - abs(inf)
    out["Overshoot"] = 100.0 * over / abs(inf) if over > 0 else 0.0
    under = (sgn * y).min()
    out["Undershoot"] = -100.0 * under / abs(inf) if under < 0 else 0.0
    out["SteadyStateValue"] = inf
    return out


FAILURES = []


def check(case, key, ours, ref, tol_abs=0.0, rel=1e-9):
    ok = ours is not None and (abs(ours - ref) <= tol_abs + 1e-12 or math.isclose(ours, ref, rel_tol=rel, abs_tol=1e-12))
    print(f"  {case:>18} {key:<22} eostab {ours!r:<24} step_info {ref!r:<24} {'ok' if ok else 'FAIL'}")
    if not ok:
        FAILURES.append(f"{case} {key}: eostab {ours} vs step_info {ref}")


def write_csv(path, header, cols):
    with open(path, "w") as f:
        f.write("# a recorded log; comment lines are skipped\n")
        f.write(",".join(header) + "\n")
        for row in zip(*cols):
            f.write(",".join(repr(float(v)) for v in row) + "\n")


def run_metrics(binary, workdir, csv, args):
    r = subprocess.run([binary, "metrics", csv, "--format", "json", *args], cwd=workdir, capture_output=True,
                       text=True)
    if r.returncode != 0:
        raise SystemExit(f"eostab metrics {csv} {' '.join(args)} failed ({r.returncode}): {r.stderr}")
    doc = json.loads(r.stdout)
    assert doc["provenance"]["format"] == "eostab.log-metrics", doc["provenance"]
    return doc["logs"][csv]


def main():
    binary, workdir = sys.argv[1], sys.argv[2]
    os.makedirs(workdir, exist_ok=True)
    h = 0.002
    t = np.arange(0, 10001) * h  # 0 .. 20 s
    cases = []

    # 1. Second order, underdamped: wn = 2 rad/s, zeta = 0.3; 0 -> 1 rad at t = 0.
    y = step_response([4.0], [1.0, 1.2, 4.0], t)
    write_csv(os.path.join(workdir, "underdamped.csv"), ["t_s", "theta_rad", "theta_ref_rad"],
              [t, y, np.ones_like(t)])
    cases.append(("underdamped", "underdamped.csv", ["--output", "theta_rad"], 0.0, 0.0, 1.0, 1.0, t, y, h,
                  0.02, (0.1, 0.9)))
    # 1b. The same with other rise limits and settling band (the options reach the definitions).
    cases.append(("underdamped-5%", "underdamped.csv",
                  ["--output", "theta_rad", "--rise-limits", "0.05,0.95", "--settling-band", "0.05"], 0.0, 0.0, 1.0,
                  1.0, t, y, h, 0.05, (0.05, 0.95)))

    # 2. Non-minimum phase (-s + 1)/(s^2 + s + 1): a 10 deg step at t = 0.5 s found in the
    #    reference column; time in ms, angles in degrees, an extra column.
    t_step = 0.5
    g = np.where(t >= t_step, step_response([-1.0, 1.0], [1.0, 1.0, 1.0], np.maximum(t - t_step, 0.0)), 0.0)
    write_csv(os.path.join(workdir, "nmp.csv"), ["time_ms", "temperature_C", "pitch_deg", "cmd_deg"],
              [t * 1000.0, 25.0 + 0 * t, 10.0 * g, np.where(t >= t_step, 10.0, 0.0)])
    deg = math.pi / 180.0
    cases.append(("non-minimum-phase", "nmp.csv",
                  ["--time", "time_ms", "--time-unit", "ms", "--output", "pitch_deg", "--reference", "cmd_deg",
                   "--angle-unit", "deg"], t_step, 0.0, 10.0 * deg, deg, t, 10.0 * g, h, 0.02, (0.1, 0.9)))

    # 3. From a non-zero start: 0.3 -> 1.1 rad at t = 1 s, wn = 3 rad/s, zeta = 0.5.
    t_step = 1.0
    g = np.where(t >= t_step, step_response([9.0], [1.0, 3.0, 9.0], np.maximum(t - t_step, 0.0)), 0.0)
    y = 0.3 + 0.8 * g
    write_csv(os.path.join(workdir, "offset.csv"), ["t_s", "theta_rad", "theta_ref_rad", "u_V"],
              [t, y, np.where(t >= t_step, 1.1, 0.3), 0 * t])
    cases.append(("non-zero-start", "offset.csv", ["--output", "theta_rad", "--command", "u_V"], t_step, 0.3, 1.1,
                  1.0, t, y, h, 0.02, (0.1, 0.9)))

    # 4. A negative step: 0.2 -> -0.6 rad, wn = 1.5 rad/s, zeta = 0.3, the set point given as a value
    #    and the step instant and initial value given on the command line.
    y = 0.2 - 0.8 * step_response([2.25], [1.0, 0.9, 2.25], t)
    write_csv(os.path.join(workdir, "negative.csv"), ["t_s", "theta_rad"], [t, y])
    cases.append(("negative-step", "negative.csv",
                  ["--output", "theta_rad", "--reference-value", "-0.6", "--step-time", "0", "--initial-value",
                   "0.2"], 0.0, 0.2, -0.6, 1.0, t, y, h, 0.02, (0.1, 0.9)))

    # Each case: y0, yf and y in the file's angle unit; `unit` converts them to rad.
    for name, csv, args, t_step, y0, yf, unit, tt, yy, hh, band, limits in cases:
        print(name)
        ours = run_metrics(binary, workdir, csv, args)
        y0_file, yf_file = y0 / unit, yf / unit
        k0 = int(np.searchsorted(tt, t_step + 1e-12) - 1)  # the last sample at or before the step
        ts, dy = tt[k0:] - t_step, yy[k0:] - y0_file  # relative to the step, as step_info expects
        ref = step_info(ts, dy, yf_file - y0_file, band, limits)
        check(name, "step_time_s", ours["step_time_s"], t_step)
        check(name, "initial_value_rad", ours["initial_value_rad"], y0)
        check(name, "final_value_rad", ours["final_value_rad"], yf)
        check(name, "rise_time_s", ours["rise_time_s"], ref["RiseTime"], tol_abs=hh)
        check(name, "settling_time_s", ours["settling_time_s"], ref["SettlingTime"], tol_abs=hh)
        # step_info's values are of y - y0 in the file's unit; ours are angles in rad.
        check(name, "settling_min_rad", ours["settling_min_rad"], (ref["SettlingMin"] + y0_file) * unit)
        check(name, "settling_max_rad", ours["settling_max_rad"], (ref["SettlingMax"] + y0_file) * unit)
        check(name, "overshoot_pct", ours["overshoot_pct"], ref["Overshoot"])
        check(name, "undershoot_pct", ours["undershoot_pct"], ref["Undershoot"])
        check(name, "peak_rad", ours["peak_rad"], ref["Peak"] * unit)
        check(name, "peak_time_s", ours["peak_time_s"], ref["PeakTime"])
        check(name, "steady_state_error_rad", ours["steady_state_error_rad"],
              (dy[-1] - ref["SteadyStateValue"]) * unit)
    # The systems were chosen so that every metric is defined and not trivial.
    if FAILURES:
        print("\n".join(["FAILED:"] + FAILURES))
        return 1
    print(f"all {len(cases)} cases agree with the step_info definitions")
    return 0


if __name__ == "__main__":
    sys.exit(main())
