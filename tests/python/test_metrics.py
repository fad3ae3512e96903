"""eostab.metrics on any arrays: the conventions of `eostab metrics`, closed forms, bad input."""

import json
import math

import numpy as np
import pytest

import eostab
from conftest import run_cli


@pytest.mark.parametrize("name, controller", [("step", "smc"), ("sine-disturbed", "i-nftsmc")])
def test_equals_eostab_metrics_on_a_trace_csv(name, controller, cli_runs):
    csv = cli_runs[name] / f"{controller}.csv"
    cli = json.loads(run_cli("metrics", csv, "--format", "json").stdout)["logs"][str(csv)]
    t = np.loadtxt(csv, delimiter=",", skiprows=1)  # the header is the first line
    got = eostab.metrics(t[:, 0], t[:, 1], t[:, 2], omega=t[:, 4], u=t[:, 5], d=t[:, 7], d_hat=t[:, 8])
    assert got == cli
    # the CLI's options, by their Python names
    cli = json.loads(run_cli("metrics", csv, "--format", "json", "--step", "on", "--settling-band", "0.05",
                             "--threshold", "1e-4", "--transient", "2").stdout)["logs"][str(csv)]
    got = eostab.metrics(t[:, 0], t[:, 1], t[:, 2], omega=t[:, 4], u=t[:, 5], d=t[:, 7], d_hat=t[:, 8],
                         step_response=True, settling_band=0.05, convergence_threshold_rad=1e-4, transient_s=2.0)
    assert got == cli


@pytest.mark.parametrize("convention", ["eostab", "python-control", "matlab"])
def test_every_step_option_of_the_cli_by_its_python_name(convention, cli_runs):
    csv = cli_runs["step"] / "smc.csv"
    t = np.loadtxt(csv, delimiter=",", skiprows=1)  # the header is the first line
    # python-control's step_info has no initial value: both refuse one
    y0 = {} if convention == "python-control" else {"initial_value": 0.01}
    flags = ["--convention", convention, "--rise-limits", "0.05,0.95", "--step-time", "0.5", "--final-value", "0.99"]
    flags += ["--initial-value", "0.01"] if y0 else []
    cli = json.loads(run_cli("metrics", csv, "--format", "json", *flags).stdout)["logs"][str(csv)]
    got = eostab.metrics(t[:, 0], t[:, 1], t[:, 2], omega=t[:, 4], u=t[:, 5], d=t[:, 7], d_hat=t[:, 8],
                         convention=convention, rise_limits=(0.05, 0.95), step_time_s=0.5, final_value=0.99, **y0)
    assert got == cli
    assert got["step_time_s"] == 0.5 and got["final_value_rad"] == 0.99
    if y0:
        assert got["initial_value_rad"] == 0.01
    else:
        p = run_cli("metrics", csv, "--convention", convention, "--initial-value", "0.01", check=False)
        assert p.returncode == 2 and "has no initial value" in p.stderr
        with pytest.raises(ValueError, match="initial_value: python-control's step_info has no initial value"):
            eostab.metrics(t[:, 0], t[:, 1], t[:, 2], convention=convention, initial_value=0.01)
    # the convention alone, as the CLI's --convention
    cli = json.loads(run_cli("metrics", csv, "--format", "json", "--convention", convention).stdout)["logs"][str(csv)]
    got = eostab.metrics(t[:, 0], t[:, 1], t[:, 2], omega=t[:, 4], u=t[:, 5], d=t[:, 7], d_hat=t[:, 8],
                         convention=convention)
    assert got == cli


def test_angle_unit_scales_the_angles_and_the_values_only():
    tau, dt = 0.5, 1e-3
    t = np.arange(6001) * dt
    y = 1.0 - np.exp(-t / tau)
    rad = eostab.metrics(t, y, 1.0, final_value=1.0)
    deg = eostab.metrics(t, np.degrees(y), math.degrees(1.0), final_value=math.degrees(1.0), angle_unit="deg")
    for k, v in rad.items():
        if isinstance(v, float):
            assert deg[k] == pytest.approx(v, rel=1e-9, abs=1e-15), k
        else:
            assert deg[k] == v, k


def test_bad_step_options_raise_value_error_naming_the_option():
    t = np.linspace(0.0, 1.0, 11)
    y = np.minimum(t * 2.0, 1.0)
    with pytest.raises(ValueError, match="convention: expected"):
        eostab.metrics(t, y, 1.0, convention="octave")
    with pytest.raises(ValueError, match=r"rise_limits: expected 0 <= LOW < HIGH <= 1 \(got \(0.9, 0.1\)\)"):
        eostab.metrics(t, y, 1.0, rise_limits=(0.9, 0.1))
    with pytest.raises(ValueError, match="rise_limits: expected \\(LOW, HIGH\\)"):
        eostab.metrics(t, y, 1.0, rise_limits=(0.1,))
    with pytest.raises(ValueError, match=r"step_time_s: expected a time within t \(0.0 to 1.0 s\) \(got 2.0\)"):
        eostab.metrics(t, y, 1.0, step_time_s=2.0)
    with pytest.raises(ValueError, match="final_value: expected a finite angle"):
        eostab.metrics(t, y, 1.0, final_value=float("nan"))
    with pytest.raises(ValueError, match="angle_unit"):
        eostab.metrics(t, y, 1.0, angle_unit="gon")


def test_first_order_step_against_its_closed_form():
    # y = 1 - exp(-t/tau): rise 10-90 % = tau ln 9, 2 % settling = tau ln 50, no overshoot,
    # IAE = tau (1 - exp(-T/tau)); sampled every 1 ms, so times are exact to one sample.
    tau, dt, T = 0.5, 1e-3, 6.0
    t = np.arange(int(round(T / dt)) + 1) * dt
    y = 1.0 - np.exp(-t / tau)
    m = eostab.metrics(t, y, 1.0, transient_s=5.0)
    assert abs(m["rise_time_s"] - tau * math.log(9.0)) <= dt
    assert abs(m["settling_time_s"] - tau * math.log(50.0)) <= dt
    assert m["overshoot_pct"] == 0.0
    assert m["peak_rad"] == y[-1] and m["peak_time_s"] == pytest.approx(T, abs=1e-12)
    # trapezoid error of a convex integrand: below dt^2/12 * max|e''| * T
    assert abs(m["iae_rad_s"] - tau * (1 - math.exp(-T / tau))) < dt * dt / 12 / tau**2 * T
    # steady state after 5 s: |e| = exp(-t/tau), largest at t = 5
    assert m["max_abs_error_rad"] == pytest.approx(math.exp(-5.0 / tau), rel=1e-12)
    assert m["samples"] == len(t)
    # a constant reference given as an array gives the same numbers
    assert eostab.metrics(t, y, np.ones_like(t), transient_s=5.0) == m
    # integer arrays are real numbers too
    assert eostab.metrics(np.arange(5), np.zeros(5, dtype=np.int32), 0.0)["iae_rad_s"] == 0.0


def test_step_response_auto_on_off():
    t = np.linspace(0.0, 10.0, 1001)
    y = np.sin(t)
    m = eostab.metrics(t, y, np.sin(t + 0.1))  # not a step: no step metrics
    assert m["rise_time_s"] is None and m["settling_time_s"] is None and m["overshoot_pct"] is None
    assert eostab.metrics(t, y, 1.0, step_response=False)["rise_time_s"] is None
    assert eostab.metrics(t, y, np.sin(t + 0.1), step_response=True)["peak_rad"] is not None


def test_bad_arrays_raise_value_error_naming_the_argument():
    t = np.linspace(0.0, 1.0, 11)
    with pytest.raises(ValueError, match=r"^y: expected 11 samples like t \(got 10\)$"):
        eostab.metrics(t, np.zeros(10), 0.0)
    with pytest.raises(ValueError, match=r"^u: expected 11 samples like t \(got 12\)$"):
        eostab.metrics(t, np.zeros(11), 0.0, u=np.zeros(12))
    y = np.zeros(11)
    y[3] = np.nan
    with pytest.raises(ValueError, match=r"^y\[3\]: expected a finite number \(got nan\)$"):
        eostab.metrics(t, y, 0.0)
    with pytest.raises(ValueError, match=r"^reference: expected a finite number \(got inf\)$"):
        eostab.metrics(t, np.zeros(11), math.inf)
    bad_t = t.copy()
    bad_t[5] = bad_t[4]
    with pytest.raises(ValueError, match=r"^t\[5\]: t must increase from sample to sample \(got 0\.4 after 0\.4\)$"):
        eostab.metrics(bad_t, np.zeros(11), 0.0)
    with pytest.raises(ValueError, match=r"^t: expected at least two samples \(got 1\)$"):
        eostab.metrics([0.0], [0.0], 0.0)
    with pytest.raises(ValueError, match=r"^y: expected a 1-D array \(got shape \(11, 1\)\)$"):
        eostab.metrics(t, np.zeros((11, 1)), 0.0)
    with pytest.raises(TypeError, match=r"^y: expected real numbers .* \(got dtype complex128\)$"):
        eostab.metrics(t, np.zeros(11, dtype=complex), 0.0)
    with pytest.raises(TypeError, match=r"^y: expected real numbers .* \(got dtype bool\)$"):
        eostab.metrics(t, np.zeros(11, dtype=bool), 0.0)
    with pytest.raises(TypeError, match=r"^y: expected real numbers .* \(got dtype <U1\)$"):
        eostab.metrics(t, ["a"] * 11, 0.0)
    with pytest.raises(ValueError, match=r"^settling_band: expected a fraction in \(0, 1\) \(got 1\.5\)$"):
        eostab.metrics(t, np.zeros(11), 0.0, settling_band=1.5)
    with pytest.raises(ValueError, match=r"^step_response: expected True, False or \"auto\" \(got 'yes'\)$"):
        eostab.metrics(t, np.zeros(11), 0.0, step_response="yes")
    with pytest.raises(TypeError):
        eostab.metrics(t, np.zeros(11), 0.0, threshold=1e-3)  # the Python name is convergence_threshold_rad
