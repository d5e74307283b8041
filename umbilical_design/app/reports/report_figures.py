"""The sign-off report's figures as inline SVG: each figure's data from its pure function, drawn by
its ``*_plot`` on an axes of a ``matplotlib.figure.Figure`` (no pyplot state), serialised to SVG
text with the glyphs as paths (no font needed to view it)."""

from __future__ import annotations

import io
import re
import warnings
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

__all__ = ["ReportFigure", "figure_svg", "report_figures"]


@dataclass(frozen=True)
class ReportFigure:
    """One figure of the report: a key, its caption, the SVG, and its data (for the tests)."""

    key: str
    section: str            # the report section it belongs to
    caption: str
    svg: str
    data: Any


def figure_svg(draw: Callable[[Any], None], *, width_in: float = 7.5, height_in: float = 3.6) -> str:
    """SVG text of one axes drawn by ``draw(ax)`` (no XML prolog, no timestamp)."""
    from matplotlib.backends.backend_svg import FigureCanvasSVG
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width_in, height_in))
    FigureCanvasSVG(fig)
    fig.subplots_adjust(left=0.1, right=0.9, bottom=0.14, top=0.9)
    ax = fig.add_subplot(1, 1, 1)
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        draw(ax)
        buf = io.StringIO()
        fig.savefig(buf, format="svg", metadata={"Date": None})
    text = buf.getvalue()
    text = text[text.index("<svg"):]
    # a fixed pixel size would overflow a page: the width follows the page, the aspect kept
    return re.sub(r'<svg([^>]*?) width="[^"]*" height="[^"]*"', r'<svg\1 width="100%"', text, count=1)


def report_figures(gf: Any, run: Any | None) -> list[ReportFigure]:
    """Every figure the file's data allow: servo and workspace from the file; docking from
    ``run`` (the docking proof's re-run; None: no docking figures)."""
    from .docking_series import docking_error_data, docking_error_plot, docking_force_data, docking_force_plot
    from .servo_response import servo_bode_data, servo_bode_plot, servo_step_data, servo_step_plot
    from .workspace_damping import (workspace_damping_data, workspace_damping_plot, workspace_decay_data,
                                    workspace_decay_plot)

    out: list[ReportFigure] = []

    def add(key, section, caption, data, plot):
        out.append(ReportFigure(key, section, caption, figure_svg(lambda ax: plot(data, ax)), data))

    if gf.hydraulic is not None:
        add("servo_step", "servo", "Step response of one leg's three-state loop to the file's reference step: "
            "position and valve command (hydraulic.evidence re-derives the overshoot and settling time).",
            servo_step_data(gf), servo_step_plot)
        add("servo_bode", "servo", "Closed-loop magnitude of one leg: the −3 dB bandwidth the file states "
            "(eq. 42 is third-order Butterworth, so it equals ω_nc).", servo_bode_data(gf), servo_bode_plot)
        add("workspace_damping", "stability", "Least damping of the coupled platform at every workspace pose "
            "the gate proves, continuous and as the runtime samples it; coupled.damping judges the least.",
            workspace_damping_data(gf), workspace_damping_plot)
        add("workspace_decay", "stability", "Decay rate of the slowest pole of the coupled platform at every "
            "workspace pose, continuous and sampled (−ln|z|/T); coupled.decay_rate judges the least against "
            "1 / watchdog_s.", workspace_decay_data(gf), workspace_decay_plot)
    if run is not None:
        add("docking_force", "docking", "Interaction force of the docking proof: the compensated force the "
            "runtime's screen held to its safe-stop limit, the raw plate reading (which carries the front "
            "part's inertia and weight), and the true contact the proof's criterion judges.",
            docking_force_data(run), docking_force_plot)
        add("docking_error", "docking", "True tracking error (port − connector) in y and z; the thresholds "
            "hold from convergence until the pins touch the port (shaded).", docking_error_data(run),
            docking_error_plot)
    return out
