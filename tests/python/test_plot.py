"""eostab.plot: matplotlib figures with the CLI's fixed colour and dash per controller and the data drawn."""

import sys

import numpy as np
import pytest

import eostab
from conftest import ROOT, SCENARIOS

pytest.importorskip("matplotlib")
import eostab.plot  # noqa: E402

def test_the_styles_are_the_cli_table():
    # include/eostab/io/style.hpp kControllerStyles, hand-copied here as the expected values
    assert eostab.controller_style("i-nftsmc") == {"colour": "#0072b2", "dash": 1}
    assert eostab.controller_style("smc") == {"colour": "#d55e00", "dash": 2}
    assert eostab.controller_style("reference") == {"colour": "#000000", "dash": 2}
    # a name outside the table: a colour of kExtraColours, by the name alone (the same every call)
    other = eostab.controller_style("my-law")
    assert other == eostab.controller_style("my-law") and other["dash"] == 1
    assert eostab.plot.style("pid") == {"color": "#e69f00", "linestyle": ":"}
    assert eostab.plot.style("nftsmc-fixed") == {"color": "#009e73", "linestyle": "-."}


def test_matplotlib_is_imported_only_when_drawing():
    import subprocess

    code = ("import sys, eostab, eostab.plot; assert 'matplotlib' not in sys.modules; "
            "eostab.plot.style('smc'); assert 'matplotlib' not in sys.modules")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_step_comparison_draws_every_controller_in_its_colour():
    from matplotlib.colors import to_hex

    run = eostab.simulate(eostab.load(SCENARIOS / "step.toml", set={"duration_s": 1.0}), jobs=2)
    fig = eostab.plot.step(run)
    lines = fig.axes[0].get_lines()
    assert [ln.get_label() for ln in lines] == ["reference"] + run.controllers
    for ln in lines:
        assert to_hex(ln.get_color()) == eostab.controller_style(ln.get_label())["colour"]
    assert lines[0].get_linestyle() == "--"
    for ln, r in zip(lines[1:], run):
        np.testing.assert_array_equal(ln.get_xdata(), r.t_s)
        np.testing.assert_array_equal(ln.get_ydata(), r.theta_rad)


def test_bode_with_coherence_and_the_identification_fit():
    from matplotlib.colors import to_hex

    sweep = eostab.freq(SCENARIOS / "freq-paper.toml", controllers=["pid", "smc"], points=3, from_hz=1, to_hz=5,
                        jobs=2)
    fig = eostab.plot.bode(sweep)
    assert len(fig.axes) == 3
    gain, phase, coherence = (ax.get_lines() for ax in fig.axes)
    for lines, column in ((gain, "gain_db"), (phase, "phase_deg"), (coherence, "coherence")):
        assert [ln.get_label() for ln in lines] == ["smc", "pid"]
        for ln in lines:
            r = sweep[ln.get_label()]
            assert to_hex(ln.get_color()) == eostab.controller_style(r.controller)["colour"]
            np.testing.assert_array_equal(ln.get_xdata(), r.frequency_hz)
            np.testing.assert_array_equal(ln.get_ydata(), getattr(r, column))
    ident = eostab.identify(ROOT / "examples" / "logs" / "bench.csv")
    fig = eostab.plot.identification(ident)
    measured, model, split = fig.axes[0].get_lines()
    fit = ident.logs[0]
    assert (measured.get_label(), model.get_label()) == ("measured", "identified model")
    np.testing.assert_array_equal(split.get_xdata(), [fit.t_s[fit.split]] * 2)  # the validation part starts
    np.testing.assert_array_equal(measured.get_ydata(), fit.measured_rate_rad_s)
    np.testing.assert_array_equal(model.get_ydata(), fit.simulated_rate_rad_s)
    assert to_hex(measured.get_color()) == "#000000"


def test_pareto_fronts():
    from matplotlib.colors import to_hex

    p = eostab.pareto(SCENARIOS / "step.toml", peak_V=[0.4, 0.6], controllers=["smc"], add_laws=[], evaluations=8,
                      starts=1, set={"duration_s": 2}, jobs=2)
    fig = eostab.plot.pareto(p)
    (ax,) = fig.axes
    (line,) = ax.get_lines()
    assert line.get_label() == "smc" and to_hex(line.get_color()) == "#d55e00"
    np.testing.assert_array_equal(line.get_xdata(), [0.4, 0.6])
    np.testing.assert_array_equal(line.get_ydata(), p.fronts[0]["objective"])
