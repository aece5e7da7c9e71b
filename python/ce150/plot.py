"""matplotlib figures in the style of the paper's Fig. 5–6: references against responses and
tracking errors per axis for several presets, the commands, the disturbance against its
estimate, and a sweep's metric distributions. Angles are drawn in degrees."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Callable, Dict, Mapping, Sequence, Tuple

import numpy as np

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ce150._api import IdentificationResult, LogLike, SimulationResult, SweepResult

# The arrays drawn: per axis `{axis}`, `{axis}_reference`, `{axis}_disturbance` and
# `{axis}_disturbance_estimate`, and `u1`, `u2`; the axis names are those of `metrics`.
_AXES = (("elevation", "elevation ψ"), ("azimuth", "azimuth φ"))


def _figure(rows: int, cols: int, **kw: Any) -> "Tuple[Figure, Any]":
    """A figure and its rows × cols grid of axes (a 2-D array), drawn without a display."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    fig = Figure(**kw)
    axs = fig.subplots(rows, cols, squeeze=False, sharex=True)
    return fig, axs


def responses(results: "Mapping[str, SimulationResult]", *, title: str = "") -> "Figure":
    """Per axis: the raw reference and each preset's response (left), its tracking error (right)."""
    fig, axs = _figure(2, 2, figsize=(12, 7), layout="constrained")
    first = next(iter(results.values()))
    for row, (k, label) in enumerate(_AXES):
        ax, ex = axs[row]
        ref = first.arrays[f"{k}_reference"]
        ax.plot(first.t, np.degrees(ref), "k--", lw=1, label="reference")
        for name, r in results.items():
            ax.plot(r.t, np.degrees(r.arrays[k]), lw=1, label=name)
            ex.plot(r.t, np.degrees(r.arrays[k] - r.arrays[f"{k}_reference"]), lw=1, label=name)
        ax.set_ylabel(f"{label} [°]")
        ex.set_ylabel(f"error {label} [°]")
        ax.grid(alpha=0.3)
        ex.grid(alpha=0.3)
    axs[0][0].legend(loc="upper right", fontsize="small")
    for ax in axs[1]:
        ax.set_xlabel("t [s]")
    fig.suptitle(title or f"{first.scenario.name}: reference and response")
    return fig


def commands(results: "Mapping[str, SimulationResult]", *, title: str = "") -> "Figure":
    """u₁ and u₂ of each preset."""
    fig, axs = _figure(2, 1, figsize=(12, 6), layout="constrained")
    for name, r in results.items():
        axs[0][0].plot(r.t, r.arrays["u1"], lw=0.8, label=name)
        axs[1][0].plot(r.t, r.arrays["u2"], lw=0.8, label=name)
    axs[0][0].set_ylabel("u₁ (main) [MU]")
    axs[1][0].set_ylabel("u₂ (tail) [MU]")
    axs[1][0].set_xlabel("t [s]")
    axs[0][0].legend(loc="upper right", fontsize="small")
    for a in axs[:, 0]:
        a.grid(alpha=0.3)
    first = next(iter(results.values()))
    fig.suptitle(title or f"{first.scenario.name}: commands")
    return fig


def disturbance(result: "SimulationResult", *, title: str = "") -> "Figure":
    """Per axis: the external disturbance applied and the observer's estimate. The estimate
    is of the whole generalised disturbance (model error, coupling, friction as well), drawn
    with the sign that makes it comparable: −τ̂_dis/a_N."""
    fig, axs = _figure(2, 1, figsize=(12, 6), layout="constrained")
    for row, (k, label) in enumerate(_AXES):
        ax = axs[row][0]
        ax.plot(result.t, result.arrays[f"{k}_disturbance"], lw=0.8, label="applied")
        ax.plot(
            result.t,
            -result.arrays[f"{k}_disturbance_estimate"],
            lw=0.8,
            label="estimate, −τ̂_dis/a_N (all of the generalised disturbance: gravity, coupling, "
            "model error)",
        )
        ax.set_ylabel(f"{label} [rad/s²]")
        ax.grid(alpha=0.3)
    axs[0][0].legend(loc="upper right", fontsize="small")
    axs[1][0].set_xlabel("t [s]")
    fig.suptitle(title or f"{result.scenario.name} ({result.preset}): disturbance and estimate")
    return fig


def sweep_distribution(
    result: "SweepResult",
    metrics: Sequence[str] = ("iae", "sse_max", "overshoot_percent"),
    *,
    title: str = "",
) -> "Figure":
    """Histograms of metrics over a sweep's draws, per axis, with median and 95th percentile."""
    fig, axs = _figure(2, len(metrics), figsize=(4 * len(metrics), 6), layout="constrained")
    units: Dict[str, Tuple[str, Callable[[Any], Any]]] = {
        "iae": ("°·s", np.degrees),
        "sse_max": ("°", np.degrees),
        "sse_mean": ("°", np.degrees),
    }
    for row, (axis, _label) in enumerate(_AXES):
        for col, m in enumerate(metrics):
            ax = axs[row][col]
            unit, conv = units.get(m, ("", lambda v: v))
            v = conv(result.values(axis, m))
            ax.hist(v, bins=30)
            d = result.distribution(axis, m)
            for q, style in (("median", "-"), ("p95", "--")):
                ax.axvline(conv(d[q]), color="k", ls=style, lw=1, label=q)
            ax.set_title(f"{axis}: {m}" + (f" [{unit}]" if unit else ""), fontsize="medium")
    axs[0][0].legend(fontsize="small")
    fig.suptitle(
        title
        or f"{result.scenario.name} ({result.preset}): {len(result.draws)} draws, "
        f"±{100 * result.uncertainty:.0f} %"
    )
    return fig


def identification(
    result: "IdentificationResult", log: "LogLike | None" = None, *, title: str = ""
) -> "Figure":
    """Per axis: the measured angle against the fitted model's simulation (each segment from
    its fitted state) on ``log`` (default: the first fitting log), and the residual."""
    sim = result.simulate(log)
    fig, axs = _figure(2, 2, figsize=(12, 7), layout="constrained")
    for row, (k, label) in enumerate(_AXES):
        ax, ex = axs[row]
        measured = sim[f"{k}_measured"]
        ax.plot(sim["t"], np.degrees(measured), "k", lw=0.8, label="measured")
        ax.plot(sim["t"], np.degrees(sim[k]), lw=0.8, label="fitted model")
        ex.plot(sim["t"], np.degrees(measured - sim[k]), lw=0.6)
        ax.set_ylabel(f"{label} [°]")
        ex.set_ylabel(f"residual {label} [°]")
        ax.grid(alpha=0.3)
        ex.grid(alpha=0.3)
    axs[0][0].legend(loc="upper right", fontsize="small")
    for ax in axs[1]:
        ax.set_xlabel("t [s]")
    fit = sim["fit"]
    fig.suptitle(
        title or f"identification: fit {fit[0]:.2f} % (elevation), {fit[1]:.2f} % (azimuth)"
    )
    return fig
