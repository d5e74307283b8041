"""Figure-returning plot functions, one module per job; this module gathers them. Each takes
result objects and returns a ``matplotlib.figure.Figure`` built directly (never pyplot state);
:func:`save_figure` writes one atomically as PNG with the Agg canvas, headless.
"""

from __future__ import annotations

from ._figure import new_figure, save_figure
from .adaptive_plots import adaptive_figure
from .flow_plots import flow_distortion_figure, flow_tracking_figure
from .impedance_plots import force_error_map_figure, stability_map_figure
from .servo_plots import loop_margins, servo_bode_figure, servo_step_figure

__all__ = ["adaptive_figure", "flow_distortion_figure", "flow_tracking_figure", "force_error_map_figure",
           "loop_margins", "new_figure", "save_figure", "servo_bode_figure", "servo_step_figure",
           "stability_map_figure"]
