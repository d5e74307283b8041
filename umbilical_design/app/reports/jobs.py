"""The figures of the commands' results as :class:`~.figure_job.FigureJob` s: which file, which
builder, which data. ``design`` and the single-purpose commands draw the same figures from
the same results; the stability maps are computed inside their job (they are the figure's
data only, never a verdict), so a worker computes and draws them while the command goes on.
"""

from __future__ import annotations

from typing import Any

from .figure_job import FigureJob


def place_poles_jobs(place: Any) -> list[FigureJob]:
    """servo_bode.png and servo_step.png of a place-poles result."""
    d, pid, lim = place.design, place.pid, place.limits
    return [FigureJob("servo_bode.png", "umbilical_design.app.reports.servo_plots:servo_bode_figure", (d, pid),
                      {"limits": lim}),
            FigureJob("servo_step.png", "umbilical_design.app.reports.servo_plots:servo_step_figure", (d, pid),
                      {"input_max_v": lim.input_max_v})]


def impedance_jobs(result: Any, servo: Any | None) -> list[FigureJob]:
    """One stability_map_<axis>.png per distinct axis (the others named on it) through
    ``servo`` (None: ideal servo only), and force_error_map.png of the insertion axis."""
    from ...design.impedance.check import distinct_axes

    jobs = [FigureJob(f"stability_map_{spec.axis}.png", "umbilical_design.app.reports.jobs:stability_map_figure_of",
                      (spec, servo), {"same_as": same}) for spec, same in distinct_axes(result.axes)]
    x = result.axes[0].spec
    jobs.append(FigureJob("force_error_map.png", "umbilical_design.app.reports.jobs:force_error_map_figure_of",
                          (x,)))
    return jobs


def adaptive_jobs(run: Any) -> list[FigureJob]:
    """adaptive_<scenario>.png of a simulate-adaptive run."""
    return [FigureJob(f"adaptive_{run.scenario.name}.png", "umbilical_design.app.reports.adaptive_plots:adaptive_figure",
                      (run,))]


def docking_jobs(run: Any) -> list[FigureJob]:
    """docking_<scenario>_{position,error,force}.png of a simulate-docking run (Figs. 19-20 analogues)."""
    return [FigureJob(f"docking_{run.scenario.name}_{what}.png",
                      f"umbilical_design.app.reports.docking_plots:docking_{what}_figure", (run,))
            for what in ("position", "error", "force")]


def stability_map_figure_of(spec: Any, servo: Any | None, *, same_as: tuple[str, ...] = ()) -> Any:
    """The stability map of one axis (``impedance.check.stability_map``), computed and drawn."""
    from ...design.impedance.check import stability_map
    from .impedance_plots import stability_map_figure

    return stability_map_figure(stability_map(spec, servo), same_as=same_as)


def force_error_map_figure_of(spec: Any) -> Any:
    """The eq. 63 force-error map of one axis at its nominal k_e and f_r (1 N where f_r is 0),
    with the axis's stated estimate errors."""
    from ...laws.impedance.force_error import force_error_map
    from .impedance_plots import force_error_map_figure

    fmap = force_error_map(spec.k_e_nominal, spec.k_d, spec.f_r if spec.f_r else 1.0)
    return force_error_map_figure(fmap, stated=(spec.dx_e, spec.dk_e))
