"""Any rig: omega_nc backed off to what the rig delivers, or a refusal that names the binding
criterion (value, limit) and the plant parameters that would relieve it (``relief``)."""

from __future__ import annotations

from ...core.errors import DesignError
from ...plant.file import LoadedPlant
from .omega import RATIO_FLOOR, OmegaChoice, choose_omega, place_margins
from .relief import combined_relief, find_relief

RELIEF_SHOWN = 1
"""Reliefs named in the one-line refusal (the best by re-run margin; --json has every one)."""


def refusal(loaded: LoadedPlant, omega: OmegaChoice) -> tuple[str, tuple]:
    """(the one-line reason, the reliefs) for a rig no omega_nc fits (``omega.feasible`` False)."""
    from ...design.servo.place import OmegaRequest, run_place_poles

    name = omega.active.name
    ratio = omega.omega_nc_rad_s / omega.place.design.servo.omega_h_rad_s

    def margin_of(lp: LoadedPlant) -> float:
        p = run_place_poles(lp, OmegaRequest(ratio=ratio))
        return next(m.margin for m in place_margins(p) if m.name == name)

    reliefs = find_relief(loaded, margin_of, omega.active.margin)
    shown = [r.text() for r in reliefs if r.proposed is not None][:RELIEF_SHOWN] or ["none of the rig's parameters "
                                                                                    "tried moves it within +-10 %"]
    if not any(r.relieves for r in reliefs):
        both = combined_relief(loaded, margin_of, omega.active.margin, reliefs)
        if both is not None:
            shown.append(both.text())
    text = (f"no omega_nc in [{omega.place.design.servo.omega_h_rad_s * RATIO_FLOOR:.4g}, {omega.upper_rad_s:.4g}] "
            f"rad/s holds every criterion; least violated at {omega.omega_nc_rad_s:.4g} rad/s: {omega.active.text()}; "
            f"relief (re-run): " + "; ".join(shown))
    return text, reliefs


def rig_omega(loaded: LoadedPlant) -> OmegaChoice:
    """The backed-off omega_nc of ``loaded``; raises :class:`DesignError` (the refusal) when none fits."""
    omega = choose_omega(loaded)
    if not omega.feasible:
        raise DesignError("step 1 (place-poles) failed: " + refusal(loaded, omega)[0])
    return omega
