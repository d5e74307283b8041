"""The flow gain the per-leg design is placed for: the single-rod legs' largest small-signal gain.

The per-leg servo model (``laws.hydraulic.servo``, eq. 25) takes k_sh = k_sv k_q / A1 with eq. 24's
no-load k_q: the symmetric cylinder's law. The single-rod legs the rig is built from respond to a
spool step more strongly -- by the area factor A1 (A1/V1 + A2/V2) / (A1^2/V1 + A2^2/V2) (1.27 at
mid-stroke for a 0.54 area ratio) and by the land's drop at the holding pressures, which differs
with the direction of motion (``legs.LegModel.single_rod_gain_factor``) -- between 1.07 and 1.89
times the no-load law over the section 5 rig's workspace, 1.13 to 1.95 on the shipped rig. The
three-state loop loses damping as its flow gain grows (a 1.37x gain had the section 5 design,
proven at 0.218 damping, unstable at 68 rad/s: the approach's limit cycle), and a lower gain only
slows it, so the design is placed for the LARGEST gain the legs have: every other pose and
direction is then a slower but damped loop (check-gains' ``coupled.flow_gain`` proves it over
``[workspace]``: least 0.225 on the section 5 rig, 0.177 on the shipped rig).
"""

from __future__ import annotations

import threading
from collections import OrderedDict

import numpy as np

from ...laws.hydraulic.legs import LegModel
from ...laws.hydraulic.servo import CylinderModel, ServoModel, servo_model
from ...laws.platform.rigid_body import PlatformDynamics
from ...plant.file import Plant

__all__ = ["design_flow_gain_factor", "placed_servo_model"]


def placed_servo_model(plant: Plant, *, cylinder_model: CylinderModel | None = None,
                       compensated: bool | None = None, position_m: float | None = None,
                       flow_gain: str = "single-rod") -> ServoModel:
    """The per-leg servo model the design is placed for (``laws.hydraulic.servo.servo_model``).

    ``flow_gain``: 'single-rod' (default): k_sh = k_sv k_q / A1 times
    :func:`design_flow_gain_factor` (the gain the legs as built have, the case the three-state
    loop must be damped at); 'no-load': eq. 24's k_q alone (the symmetric cylinder's law of the
    paper). The other arguments as ``servo_model``'s.
    """
    comp = plant.compensation.enabled if compensated is None else compensated
    factor = design_flow_gain_factor(plant, comp) if flow_gain == "single-rod" else 1.0
    return servo_model(plant, cylinder_model=cylinder_model, compensated=compensated, position_m=position_m,
                       flow_gain_factor=factor)


def design_flow_gain_factor(plant: Plant, compensated: bool) -> float:
    """The largest single-rod small-signal flow gain factor (relative to eq. 24's k_q) over the
    legs of every ``[workspace]`` grid pose, held at rest against gravity, in both directions of
    motion (with ``compensated``: the compensated regime's factor where it is larger). >= the
    area factor's least value; 1 for a symmetric cylinder at no load."""
    c = plant.cylinder
    # what the factor reads of the plant, by value: a sample differing elsewhere (its valve, its
    # leakage, the single-leg design mass) shares it
    cyl = (c.cap_area_m2, c.rod_side_area_m2, c.stroke_m, c.dead_volume_cap_m3, c.dead_volume_rod_m3,
           c.retracted_length_m, c.extended_length_m, c.cushion_length_m)
    key = (cyl, plant.supply, plant.stewart, plant.body, plant.workspace, bool(compensated))
    with _lock:
        hit = _factors.get(key)
        if hit is not None:
            _factors.move_to_end(key)
            return hit
    value = _factor(plant, bool(compensated))
    with _lock:
        _factors[key] = value
        while len(_factors) > FACTORS_KEPT:
            _factors.popitem(last=False)
    return value


FACTORS_KEPT = 256
"""Factors kept by value (a float each): the robust design asks for some 80 plants' a few times each."""

_factors: OrderedDict = OrderedDict()
_lock = threading.Lock()


def _factor(plant: Plant, compensated: bool) -> float:
    dyn = PlatformDynamics.from_plant(plant)
    st = dyn.stewart
    legs = LegModel(plant, cylinder_model="asymmetric", compensated=compensated)
    pos, f0 = [], []
    for off in plant.workspace.offsets():
        q = st.home + off
        f0.append(dyn.static_leg_forces(q))
        pos.append(st.inverse(q) - st.length_min_m)
    # the law is elementwise: every pose's legs in one call per direction (the same numbers)
    pos, f0 = np.array(pos), np.array(f0)
    return max(0.0, *(float(np.max(legs.single_rod_gain_factor(pos, f0, d))) for d in ("extend", "retract")))
