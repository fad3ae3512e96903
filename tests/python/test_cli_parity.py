"""identify, excite, freq, margins, jitter, tune, theory and robustness: the same numbers as the CLI
for the same inputs, the identified plant as scipy's transfer function, the FRF as complex arrays,
progress callbacks and KeyboardInterrupt (docs/python.md#cli-parity)."""

import json
import math
import signal
import time

import numpy as np
import pytest

import eostab
from conftest import ROOT, SCENARIOS, run_cli

BENCH = ROOT / "examples" / "logs" / "bench.csv"
FREQ = SCENARIOS / "freq-paper.toml"


def provenance_then(text, body):
    """The CLI's file is the text of the Python call after the file's provenance comments."""
    head = text[:len(text) - len(body)]
    return text.endswith(body) and all(line.startswith("#") for line in head.splitlines())


@pytest.fixture(scope="module")
def ident_cli(tmp_path_factory):
    d = tmp_path_factory.mktemp("ident")
    run_cli("identify", BENCH, "--out", d, "--no-figures", "--offset")
    return d


@pytest.fixture(scope="module")
def ident_py():
    return eostab.identify(str(BENCH), offset=True)


def test_identify_equals_the_cli(ident_cli, ident_py, tmp_path):
    assert ident_py.to_dict() == json.loads((ident_cli / "identification.json").read_text())
    assert provenance_then((ident_cli / "identified.toml").read_text(), ident_py.to_toml())
    # out= writes the command's files, the same bytes
    eostab.identify(BENCH, offset=True, out=tmp_path / "o")
    assert (tmp_path / "o" / "identification.json").read_text() == (ident_cli / "identification.json").read_text()
    j = ident_py.to_dict()
    assert ident_py.parameters == {k: v["value"] for k, v in j["parameters"].items()}
    assert set(ident_py.parameters) == {"a_per_s", "b_rad_s2_per_V", "coulomb_rad_s2", "offset_rad_s2"}
    assert ident_py.a_per_s == j["parameters"]["a_per_s"]["value"]


def test_identify_takes_every_option_by_its_python_name(tmp_path):
    cli = tmp_path / "cli"
    run_cli("identify", BENCH, "--out", cli, "--no-figures", "--friction", "none", "--fit", "angle",
            "--estimation-fraction", "0.5", "--inertia", "0.72", "--max-iterations", "30", "--angle", "theta_rad",
            "--time-unit", "s")
    py = eostab.identify(BENCH, friction="none", fit="angle", estimation_fraction=0.5, inertia_kg_m2=0.72,
                         max_iterations=30, angle_column="theta_rad", time_unit="s")
    assert py.to_dict() == json.loads((cli / "identification.json").read_text())
    assert py.fitted == "angle"


def test_to_lti_is_the_identified_closed_form(ident_py):
    signal_ = pytest.importorskip("scipy.signal")
    a, b = ident_py.a_per_s, ident_py.b_rad_s2_per_V
    g = ident_py.to_lti()
    assert isinstance(g, signal_.lti)
    np.testing.assert_allclose(g.poles, [a], rtol=1e-15)
    assert g.num[-1] / g.den[-1] == pytest.approx(-b / a, rel=1e-15)  # DC gain of b/(s - a)
    w = np.array([0.1, 1.0, 10.0])
    _, h = signal_.freqresp(g, w)
    np.testing.assert_allclose(h, b / (1j * w - a), rtol=1e-12)
    theta = ident_py.to_lti(output="angle")
    np.testing.assert_allclose(sorted(theta.poles.real), sorted([a, 0.0]), atol=1e-15)
    with pytest.raises(ValueError, match="output"):
        ident_py.to_lti(output="torque")


def test_identification_tables_and_log_fit(ident_py):
    pd = pytest.importorskip("pandas")
    df = ident_py.to_dataframe()
    assert isinstance(df, pd.DataFrame)
    assert df.loc["a_per_s", "value"] == ident_py.a_per_s
    assert df.loc["b_rad_s2_per_V", "std"] == ident_py.std["b_rad_s2_per_V"]
    fit = ident_py.logs[0]
    assert fit.simulated_rate_rad_s.base is not None  # a view of the result, not a copy
    y, yhat = fit.measured_rate_rad_s, fit.simulated_rate_rad_s
    est = slice(0, fit.split)
    # the fit percentage 100 (1 - |y - yhat| / |y - mean y|) over the estimation part, from the arrays
    pct = 100 * (1 - np.linalg.norm(y[est] - yhat[est]) / np.linalg.norm(y[est] - y[est].mean()))
    assert pct == pytest.approx(fit.estimation_rate_pct, rel=1e-9)
    frame = fit.to_dataframe()
    assert list(frame.columns[:3]) == ["t_s", "measured_rate_rad_s", "simulated_rate_rad_s"]
    assert (frame["part"] == "estimation").sum() == fit.split


def test_excite_equals_the_cli(tmp_path):
    out = tmp_path / "x.csv"
    run_cli("excite", "--out", out, "--signal", "multisine", "--amplitude", "0.3", "--band", "0.5:20", "--duration",
            "4", "--sample-rate", "500", "--lines", "12", "--seed", "3")
    x = eostab.excite(signal="multisine", amplitude_V=0.3, band_hz=(0.5, 20), duration_s=4, sample_rate_hz=500,
                      lines=12, seed=3)
    assert out.read_text() == x.to_csv()  # the header first; the provenance beside it
    side = json.loads((tmp_path / "x.provenance.json").read_text())
    assert side["file"] == "x.csv" and side["provenance"]["format"] == "eostab.excitation"
    t = np.loadtxt(out, delimiter=",", skiprows=1)
    np.testing.assert_array_equal(t[:, 1], x.u_V)
    assert x.rms_V == pytest.approx(np.sqrt(np.mean((x.u_V - x.u_V.mean()) ** 2)), rel=1e-9)
    with pytest.raises(ValueError, match=r"^band_hz: .*lengthen duration_s"):
        eostab.excite(band_hz=(1e-4, 20), duration_s=5)


@pytest.fixture(scope="module")
def frf_cli(tmp_path_factory):
    d = tmp_path_factory.mktemp("frf")
    run_cli("freq", FREQ, "--out", d, "--controller", "pid", "--controller", "smc", "--points", "4", "--from-hz", "1",
            "--to-hz", "10", "--no-figures", "--jobs", "2")
    return d


@pytest.fixture(scope="module")
def frf_py():
    return eostab.freq(FREQ, controllers=["pid", "smc"], points=4, from_hz=1, to_hz=10, jobs=2)


def test_freq_equals_the_cli(frf_cli, frf_py):
    assert frf_py.to_dict() == json.loads((frf_cli / "frf.json").read_text())
    assert frf_py.controllers == ["smc", "pid"]  # the scenario's order
    for name in frf_py.controllers:
        text = (frf_cli / f"{name}.frf.csv").read_text()
        comments = sum(1 for line in text.splitlines() if line.startswith("#"))
        csv = np.loadtxt(frf_cli / f"{name}.frf.csv", delimiter=",", skiprows=comments + 1)  # after the header
        r = frf_py[name]
        for i, column in enumerate(["frequency_hz", "gain_db", "phase_deg", "coherence", "thd"]):
            # the CSV's 12 significant digits
            np.testing.assert_allclose(getattr(r, column), csv[:, i], rtol=1e-11, atol=1e-15, err_msg=column)


def test_the_frf_is_complex_and_agrees_with_gain_and_phase(frf_py):
    r = frf_py["pid"]
    assert r.response.dtype == np.complex128
    np.testing.assert_allclose(np.abs(r.response), 10 ** (r.gain_db / 20), rtol=1e-12)
    # phase_deg is unwrapped across frequency: equal to the angle modulo 360 degrees
    d = (np.degrees(np.angle(r.response)) - r.phase_deg) % 360.0
    np.testing.assert_allclose(np.minimum(d, 360.0 - d), 0.0, atol=1e-9)
    np.testing.assert_allclose(r.response, r.output_phasor / r.input_phasor, rtol=1e-15)
    pd = pytest.importorskip("pandas")
    df = frf_py.to_dataframe()
    assert isinstance(df, pd.DataFrame) and len(df) == 8
    assert list(df["controller"].unique()) == ["smc", "pid"]
    np.testing.assert_array_equal(df[df.controller == "pid"]["gain_db"], r.gain_db)


def test_margins_jitter_theory_robustness_equal_the_cli():
    m = eostab.margins(FREQ, controllers="pid", loop=False, max_gain=200)
    cli = json.loads(run_cli("margins", FREQ, "--controller", "pid", "--no-loop", "--max-gain", "200", "--format",
                             "json").stdout)
    assert m.to_dict() == cli
    assert m["pid"]["gain_margin_factor"] == cli["controllers"]["pid"]["gain_margin"]["factor"]
    assert m["pid"]["delay_at_limit_cycle_s"] == cli["controllers"]["pid"]["delay_at_limit_cycle_s"]
    j = eostab.jitter(SCENARIOS / "jitter.toml", controllers="pid", segment_s=1.0)
    assert j.to_dict() == json.loads(run_cli("jitter", SCENARIOS / "jitter.toml", "--controller", "pid",
                                             "--segment-s", "1", "--format", "json").stdout)
    p = j["pid"]
    # the cumulative RMS ends at the RMS of the PSD's integral (trapezoids over the bins)
    assert p["cumulative_rms_urad"][-1] == pytest.approx(math.sqrt(np.trapz(p["psd_urad2_per_hz"],
                                                                           p["frequency_hz"])), rel=1e-6)
    t = eostab.theory(SCENARIOS / "step.toml", errors_rad=[-0.5, 0.5])
    assert t.to_dict() == json.loads(run_cli("theory", SCENARIOS / "step.toml", "--errors", "-0.5,0.5", "--format",
                                             "json").stdout)
    seen = []
    r = eostab.robustness(SCENARIOS / "step-disturbed.toml", delay_max_s=0.005, rate_filter_hz=20,
                          progress=seen.append)
    assert seen and seen[-1]["elapsed_s"] > 0  # at least the call once the work is done
    assert r.to_dict() == json.loads(run_cli("robustness", SCENARIOS / "step-disturbed.toml", "--delay-max", "0.005",
                                             "--rate-filter-hz", "20", "--format", "json").stdout)


def test_tune_equals_the_cli(tmp_path):
    args = dict(controller="smc", params=["c=0.5:5:log"], objective="iae_rad_s", constraints=["overshoot_pct<=5"],
                evaluations=12, starts=2, jobs=2, set={"duration_s": 2})
    run_cli("tune", SCENARIOS / "step.toml", "--out", tmp_path, "--controller", "smc", "--param", "c=0.5:5:log",
            "--objective", "iae_rad_s", "--constraint", "overshoot_pct<=5", "--evaluations", "12", "--starts", "2",
            "--jobs", "2", "--set", "duration_s=2", "--no-figures")
    seen = []
    t = eostab.tune(SCENARIOS / "step.toml", progress=seen.append, **args)
    cli = json.loads((tmp_path / "tune.json").read_text())
    got = t.to_dict()
    assert got.pop("seconds") > 0 and cli.pop("seconds") > 0  # the wall-clock time, the only difference
    assert got == cli
    assert t.best == cli["best"] and t.status == cli["status"] == "feasible"
    assert provenance_then((tmp_path / "tuned.toml").read_text(), t.to_toml())
    assert seen and seen[-1]["evaluations"] == 12 and seen[-1]["budget"] == 12  # the last call: the final count
    assert t.to_dataframe()["objective"].min() <= t.original_objective


def test_messages_name_python_arguments():
    with pytest.raises(TypeError, match=r"^identify\(\) got an unexpected keyword argument 'rate_col'$"):
        eostab.identify(BENCH, rate_col="x")
    with pytest.raises(ValueError, match=r"^delay_max_s: "):
        eostab.identify(BENCH, delay=True, delay_max_s=-1)
    with pytest.raises(eostab.ScenarioError, match="choose it with rate_column"):
        eostab.identify(BENCH, rate_column="gyro")
    with pytest.raises(ValueError, match=r"^points: expected 1\.\.1000 \(got 0\)$"):
        eostab.freq(FREQ, points=0)
    with pytest.raises(ValueError, match=r"^gain_tolerance: "):
        eostab.margins(FREQ, gain_tolerance=-1)
    with pytest.raises(ValueError, match=r"^evaluations: "):
        eostab.tune(SCENARIOS / "step.toml", controller="smc", params="c", objective="iae_rad_s", evaluations=0)
    with pytest.raises(TypeError, match=r"^progress: expected a callable"):
        eostab.freq(FREQ, progress=3)


def _stop(status):
    raise KeyboardInterrupt


def test_a_progress_callback_raising_keyboardinterrupt_stops_freq_tune_margins_and_identify():
    calls = []

    def stop(status):
        calls.append(status)
        raise KeyboardInterrupt

    t0 = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        eostab.freq(FREQ, points=60, jobs=2, progress=stop)  # 240 points: many seconds in full
    assert time.monotonic() - t0 < 3.0
    assert len(calls) == 1 and calls[0]["done"] < calls[0]["total"] == 240
    t0 = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        eostab.tune(SCENARIOS / "step.toml", controller="smc", params="c", objective="iae_rad_s",
                    evaluations=100000, jobs=2, progress=_stop)
    assert time.monotonic() - t0 < 3.0
    t0 = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        eostab.margins(FREQ, jobs=2, progress=_stop)  # every controller, the loop sweep: many seconds in full
    assert time.monotonic() - t0 < 3.0
    t0 = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        eostab.identify(BENCH, delay=True, progress=_stop)  # the delay profile: 51 fits
    assert time.monotonic() - t0 < 3.0


def test_ctrl_c_stops_freq():
    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    previous_alarm = signal.signal(signal.SIGALRM, lambda *_: signal.raise_signal(signal.SIGINT))  # Ctrl-C in 0.3 s
    signal.setitimer(signal.ITIMER_REAL, 0.3)
    t0 = time.monotonic()
    try:
        with pytest.raises(KeyboardInterrupt):
            eostab.freq(FREQ, points=60, jobs=2)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous_alarm)
        signal.signal(signal.SIGINT, old)
    assert time.monotonic() - t0 < 3.0


def test_pareto_equals_the_cli(tmp_path):
    run_cli("pareto", SCENARIOS / "step.toml", "--out", tmp_path, "--peak", "0.4,0.6", "--controller", "smc",
            "--controller", "pid", "--add-law", "pid", "--evaluations", "8", "--starts", "1", "--no-figures", "--set",
            "duration_s=2", "--jobs", "2")
    p = eostab.pareto(SCENARIOS / "step.toml", peak_V=[0.4, 0.6], controllers=["smc", "pid"], add_laws=["pid"],
                      evaluations=8, starts=1, set={"duration_s": 2}, jobs=2)
    cli = json.loads((tmp_path / "pareto.json").read_text())
    got = p.to_dict()
    assert got.pop("seconds") > 0 and cli.pop("seconds") > 0
    assert got == cli
    assert provenance_then((tmp_path / "pareto.csv").read_text(), p.to_csv())
    fronts = {f["controller"]: f for f in p.fronts}
    assert set(fronts) == {"smc", "pid"} and p.added_laws == ["pid"]
    np.testing.assert_array_equal(fronts["smc"]["bound"], [0.4, 0.6])
    # a feasible optimum respects its bound on max |u|
    f = fronts["smc"]
    assert all(e <= b for e, b, ok in zip(f["effort_value"], f["bound"], f["feasible"]) if ok)
    df = p.to_dataframe()
    assert len(df) == 4 and set(df["effort"]) == {"peak"}
