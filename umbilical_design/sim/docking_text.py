"""A docking run in words: its summary lines, a failed criterion for one error line, the pins'
capture -- the text half of :class:`~.docking_result.DockingRun`, as a mixin."""

from __future__ import annotations

from ..core.criteria import plain
from .docking_criteria import Criterion
from .safe_stop_hold import REST_WINDOW_S

__all__ = ["RunText"]


class RunText:
    """The words of a :class:`~.docking_result.DockingRun` (every figure from its own properties)."""

    def failure_text(self, c: Criterion) -> str:
        """A failed criterion in words, for one error line (never cut): the workspace's by axis, reach and bound."""
        if c.name == "port_path_within_workspace" and self.port_path is not None:
            return f"{c.name} ({self.port_path.text()}; {self.port_path.hint()})"
        if c.name == "platform_within_workspace" and self.port_path is not None:
            return f"{c.name} ({self.platform_path.text()})"
        t = c.text()
        if t.numeric:
            return f"{c.name} ({t.value} against {t.limit}, margin {t.margin})"
        # a statement is quoted whole (the one-line table form cuts long texts; an error line must not)
        seen = c.value if isinstance(c.value, str) else t.value
        need = c.limit if isinstance(c.limit, str) else plain(c.limit)
        return f"{c.name} ({seen} against {need})"

    def summary(self) -> str:
        """Human-readable lines."""
        doc = self.to_json()
        lines = [f"scenario {self.scenario.name}: {self.scenario.description}"]
        if self.scenario_fit is not None:
            lines.append(self.scenario_fit.text())
        if self.port_path is not None:
            lines.append((self.platform_path if self.scenario.expect_safe_stop else self.port_path).text())
        for p in doc["phases"]:
            lines.append(f"  t = {p['t_s']:7.3f} s  -> {p['phase']:<12} {p['reason']}")
        mx = doc["tracking_error_max_m"]
        conv = doc["converged_t_s"]
        lines.append(f"converged at {conv:.2f} s" if conv is not None else "never converged (y, z errors under "
                     f"{self.limits.tracking_error_far_m * 1e3:g} mm, {self.limits.tracking_error_near_m * 1e3:g} mm "
                     f"within {self.limits.near_distance_m * 1e3:g} mm)")
        if mx["y"] is not None:
            rms = doc["tracking_error_rms_m"]
            lines.append(f"tracking error after convergence: y rms {rms['y'] * 1e3:.2f} mm, max {mx['y'] * 1e3:.2f} mm;"
                         f" z rms {rms['z'] * 1e3:.2f} mm, max {mx['z'] * 1e3:.2f} mm")
            adv = doc["tracking_while_advancing"]
            if adv["standing_s"] is not None and self.scenario.mode == "dock":
                mm = (lambda v: "-" if v is None else f"{v * 1e3:.2f} mm")
                lines.append(f"  while the connector moved forward: y max {mm(adv['moving_max_m']['y'])}, z max "
                             f"{mm(adv['moving_max_m']['z'])}; the forward motion stood {adv['standing_s']:.2f} s")
        if self.scenario.mode == "dock":
            lines.append(self.capture_text())
        lines.append(f"contact {'at %.2f s' % doc['contact_t_s'] if doc['contact_t_s'] is not None else 'never'}, "
                     f"latched {doc['latched']}, peak contact force {doc['peak_contact_force_n']:.1f} N, final phase "
                     f"{doc['final_phase']}, home {doc['returned_home']}")
        held = doc["reference_after_stop"]
        if held is not None:
            lines.append(f"after the safe stop at {held['t_s']:.3f} s the reference moved {held['travel_m'] * 1e3:.1f} mm "
                         f"in all, {held['last_s_m'] * 1e3:.3g} mm in the run's last {REST_WINDOW_S:g} s"
                         + (" (latched: the compliant stop follows the port)" if held["latched"] else
                            " (the pins in the bores: the compliant stop follows the port)" if held["pins_in_bores"]
                            else ""))
        if len(self.data) < round(self.scenario.duration_s * self.servo_hz):
            lines.append(f"the run ended {len(self.data) / self.servo_hz:g} s in: " + (
                "it holds in the safe stop until the operator's reset, which the scenario does not send"
                if self.final_phase == "safe_stop" else "home after the undock, the scenario has nothing left to do"))
        lines.append(f"{len(self.data) / self.servo_hz:g} s simulated in {self.wall_s:.2f} s "
                     f"({self.realtime_factor:.1f}x real time, {self.cpu_realtime_factor:.1f}x on CPU time; the runtime's tick {self.tick_share * 100:.0f} % of it)")
        for c in self.criteria():
            lines.append(c.line())
        return "\n".join(lines)

    def capture_text(self) -> str:
        """``the pins reached the chamfers at 4.12 / 4.12 s, 1.52 / 1.60 mm off their holes'
        axes (capture 8.50 mm); time to dock 11.76 s; the §5.3 gate held the advance 0.04 s``."""
        cap = self.capture
        mm = (lambda v: "never" if v is None else f"{v * 1e3:.2f}")
        if any(v is not None for v in cap["entry_t_s"]):
            ts = " / ".join("never" if v is None else f"{v:.2f}" for v in cap["entry_t_s"])
            text = (f"the pins reached the chamfers at {ts} s, " + " / ".join(mm(v) for v in cap["entry_lateral_m"])
                    + " mm off their holes' axes")
        else:
            text = "the pins never reached the port's face"
        if cap["capture_width_m"] is not None:
            text += f" (capture {cap['capture_width_m'] * 1e3:.2f} mm)"
        ttd = self.time_to_dock_s
        text += "; " + ("never latched" if ttd is None else f"time to dock {ttd:.2f} s")
        return text + f"; the §5.3 gate held the advance {self.gate_hold_s:.2f} s"
