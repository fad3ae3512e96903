"""eostab.plot: the CLI's figures as matplotlib figures (docs/python.md#plots).

matplotlib is imported inside each function, so ``import eostab.plot`` needs
none. Every controller is drawn with the colour and dash it has in the CLI's
gnuplot figures and on the page (include/eostab/io/style.hpp, read through
:func:`eostab.controller_style`: the colours are not spelled a second time
here); the reference is black and dashed. Each function returns a
``matplotlib.figure.Figure`` (made without pyplot, so no window opens; in a
notebook it displays itself), or draws into the axes given.

    import eostab, eostab.plot
    run = eostab.simulate("scenarios/step.toml")
    eostab.plot.step(run).savefig("step.png")
"""

from typing import Any, Dict, Optional, Sequence

from . import _eostab

__all__ = ["style", "step", "bode", "pareto", "identification"]

# gnuplot's dashtypes (the style table's `dash`) as matplotlib line styles.
_DASHES: Dict[int, Any] = {1: "-", 2: "--", 3: ":", 4: "-.", 5: (0, (6, 2, 1, 2, 1, 2))}


def style(name: str) -> Dict[str, Any]:
    """matplotlib keywords (color, linestyle) of a controller name, as the CLI draws it; "reference"
    gives the reference's."""
    s = _eostab.controller_style(name)
    return {"color": s["colour"], "linestyle": _DASHES.get(s["dash"], "-")}


def _figure(rows: int = 1, cols: int = 1, sharex: bool = False, height: float = 4.0) -> Any:
    try:
        from matplotlib.figure import Figure
    except ImportError as e:
        import sys

        raise ImportError(
            f"eostab.plot needs matplotlib, which this interpreter ({sys.executable}) cannot import: install it "
            f"with `{sys.executable} -m pip install matplotlib` (Debian's python3: `apt-get install "
            f"python3-matplotlib`)") from e
    fig = Figure(figsize=(7.0, height * rows), constrained_layout=True)
    axes = fig.subplots(rows, cols, sharex=sharex, squeeze=False)
    return fig, [a for row in axes for a in row]


def step(run: Any, *, column: str = "theta_rad", reference: bool = True, ax: Any = None) -> Any:
    """The step comparison of a Run (eostab.simulate): `column` of every controller against t_s, with the
    reference theta_ref_rad (for an angle column). Returns the Figure."""
    if ax is None:
        fig, (ax,) = _figure()
    else:
        fig = ax.figure
    results = list(run)
    if reference and results and column in ("theta_rad", "theta_ref_rad"):
        ax.plot(results[0].t_s, results[0].theta_ref_rad, label="reference", **style("reference"))
    for r in results:
        ax.plot(r.t_s, r[column], label=r.controller, **style(r.controller))
    ax.set_xlabel("t [s]")
    ax.set_ylabel(column)
    ax.grid(True, alpha=0.3)
    ax.legend()
    return fig


def bode(sweep: Any, *, coherence: bool = True) -> Any:
    """The Bode plot of eostab.freq's result (a FrequencySweep or one FrequencyResponse): gain [dB] and
    phase [deg] against frequency [Hz], and with `coherence` a third panel of the coherence. One line
    per controller (and amplitude, labelled A=... when there are several)."""
    responses = list(getattr(sweep, "responses", [sweep]))
    several = len({r.amplitude for r in responses}) > 1
    fig, axes = _figure(3 if coherence else 2, 1, sharex=True, height=2.6)
    for r in responses:
        label = r.controller + (f" A={r.amplitude:g}" if several else "")
        kw = style(r.controller)
        axes[0].semilogx(r.frequency_hz, r.gain_db, label=label, **kw)
        axes[1].semilogx(r.frequency_hz, r.phase_deg, label=label, **kw)
        if coherence:
            axes[2].semilogx(r.frequency_hz, r.coherence, label=label, **kw)
    if responses:
        axes[0].set_title(f"{responses[0].input} -> {responses[0].output}")
    axes[0].set_ylabel("gain [dB]")
    axes[1].set_ylabel("phase [deg]")
    if coherence:
        axes[2].set_ylabel("coherence")
        axes[2].set_ylim(0.0, 1.05)
    axes[-1].set_xlabel("f [Hz]")
    for a in axes:
        a.grid(True, which="both", alpha=0.3)
    axes[0].legend()
    return fig


def pareto(result: Any, *, efforts: Optional[Sequence[str]] = None) -> Any:
    """The fronts of eostab.pareto: per effort (peak, rms, chattering, joint: one panel each, or those
    named in `efforts`), the objective against the effort bound, one line per controller with markers
    at the feasible points. Returns the Figure."""
    fronts = result.fronts
    kinds = list(efforts) if efforts is not None else list(dict.fromkeys(f["effort"] for f in fronts))
    fig, axes = _figure(len(kinds), 1, height=3.2)
    for ax, kind in zip(axes, kinds):
        for f in (f for f in fronts if f["effort"] == kind):
            ax.plot(f["bound"], f["objective"], marker="o", label=f["controller"], **style(f["controller"]))
        ax.set_title(kind)
        ax.set_xlabel(f"bound on {fronts[0]['metric'] if kind != 'joint' else 'peak |u| (joint)'}"
                      if fronts else "bound")
        ax.set_ylabel(result.objective)
        ax.grid(True, alpha=0.3)
        ax.legend()
    return fig


def identification(ident: Any, *, log: int = 0) -> Any:
    """The fit of an identification (eostab.identify) on log `log`: the measured rate (and angle, when
    fitted) against the identified model's simulation, the validation part marked by a vertical line.
    The measured series is drawn in the reference's style, the model in the style of "identified"."""
    fit = ident.logs[log]
    channels = [(n, u) for n, u in (("rate", "rad/s"), ("angle", "rad"))
                if len(getattr(fit, f"measured_{n}_{'rad_s' if n == 'rate' else 'rad'}"))]
    fig, axes = _figure(len(channels), 1, sharex=True, height=3.0)
    split_t = fit.t_s[fit.split] if fit.split < len(fit.t_s) else None
    for ax, (name, unit) in zip(axes, channels):
        suffix = "rad_s" if name == "rate" else "rad"
        ax.plot(fit.t_s, getattr(fit, f"measured_{name}_{suffix}"), label="measured", **style("reference"))
        ax.plot(fit.t_s, getattr(fit, f"simulated_{name}_{suffix}"), label="identified model", **style("identified"))
        if split_t is not None:
            ax.axvline(split_t, color="#7f7f7f", linewidth=0.8)
        ax.set_ylabel(f"{name} [{unit}]")
        ax.grid(True, alpha=0.3)
        ax.legend()
    axes[0].set_title(f"{fit.source}: fit {ident.fitted}")
    axes[-1].set_xlabel("t [s]")
    return fig
