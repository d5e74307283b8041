"""Any rig: omega_nc backed off to what the rig delivers, or a refusal that names the binding
criterion (value, limit) and the plant parameters that would relieve it (``relief``)."""

from __future__ import annotations

from ...core.errors import DesignError
from ...plant.file import LoadedPlant
from .omega import RATIO_FLOOR, OmegaChoice, choose_omega, place_margins
from .relief import combined_relief, find_relief

RELIEF_SHOWN = 1
"""Reliefs named in the one-line refusal (the best by re-run margin; --json has every one)."""

OBSERVER_STEP = 0.15
"""Step of the leg observer's z-plane pole tried below the plant's (``[runtime] observer_pole``),
down to :data:`OBSERVER_FLOOR`: the pole trades the sampled loop's damping against LVDT noise on
the valves, so the slowest that designs is the one named."""

OBSERVER_FLOOR = 0.2
"""Fastest observer pole tried (the plant file's documented noise cost: 85 mV per um of LVDT
noise at 0.3, against 7.9 mV at 0.65; a deadbeat observer, 370 mV, is no design choice)."""


def observer_relief(loaded: LoadedPlant) -> tuple[float, OmegaChoice] | None:
    """The slowest observer pole below the plant's, in :data:`OBSERVER_STEP` steps to
    :data:`OBSERVER_FLOOR`, for which an omega_nc holds every criterion (the whole back-off
    re-run on the changed plant), with that choice; None when none does. The pole is a plant
    file choice (the runtime reads it, check-gains holds the file to it), not the design's."""
    from dataclasses import replace

    p = loaded.plant
    z = p.runtime.observer_pole - OBSERVER_STEP
    while z >= OBSERVER_FLOOR - 1e-12:
        changed = replace(loaded, plant=p.replace(runtime=replace(p.runtime, observer_pole=round(z, 4))))
        o = choose_omega(changed)
        if o.feasible:
            return round(z, 4), o
        z -= OBSERVER_STEP
    return None


def whole_step(loaded: LoadedPlant, relief) -> str:
    """The whole back-off re-run with ``relief``'s change: it relieves its criterion at the
    omega_nc it was found at, and another may bind there or at any other omega_nc."""
    from dataclasses import replace

    from .relief import PARAMETERS

    scaled = next(f for n, _, _, f in PARAMETERS if n == relief.parameter)
    try:
        o = choose_omega(replace(loaded, plant=scaled(loaded.plant, relief.proposed / relief.value)))
    except ValueError as exc:   # the changed rig is not a physical one (the plant's own checks)
        return f"[the whole step re-run: the changed rig is not valid: {exc}]"
    if o.feasible:
        return f"[the whole step re-run: designs, omega_nc {o.omega_nc_rad_s:.2f} rad/s]"
    return f"[the whole step re-run: still refused, {o.active.text()} at {o.omega_nc_rad_s:.4g} rad/s]"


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
    if reliefs and reliefs[0].relieves:
        shown[0] += " " + whole_step(loaded, reliefs[0])
    if not any(r.relieves for r in reliefs):
        both = combined_relief(loaded, margin_of, omega.active.margin, reliefs)
        if both is not None:
            shown.append(both.text())
    if omega.active.name.startswith("coupled."):        # the sampled coupled loop: the observer is in it
        obs = observer_relief(loaded)
        shown.append(f"runtime.observer_pole {loaded.plant.runtime.observer_pole:g} -> {obs[0]:g} designs "
                     f"(omega_nc {obs[1].omega_nc_rad_s:.2f} rad/s, {obs[1].active.text()})" if obs is not None else
                     f"no observer pole down to {OBSERVER_FLOOR:g} designs")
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
