"""What check-gains cannot vouch for without the rig's plant file: the numbers the runtime
uses that it takes from the gain file's ``[plant]`` copy and that no check re-derives.

Without ``--plant`` every number of ``[plant]`` is believed (a consistent edit of ``[plant]`` and
the sections passes); those below are not even tied to a recomputation (``verify.fields``:
NOT_REVERIFIED, or BOUNDED -- a change inside the bound passes), so an edit of one of them alone
passes too. This is why the runtime activates a file only against the rig's plant file or with
a signed attestation of a gate run that had it.
"""

from __future__ import annotations

from .fields import BOUNDED, NOT_REVERIFIED

RUNTIME_PLANT_FIELDS = (
    # every [plant] value runtime.config.RuntimeConfig reads (tests/verify/test_unchecked.py
    # holds this list to the config's sources and to what changes the config)
    "plant.cylinder.piston_diameter_m", "plant.cylinder.rod_diameter_m", "plant.cylinder.retracted_length_m",
    "plant.cylinder.extended_length_m", "plant.cylinder.cushion_length_m", "plant.cylinder.stroke_m",
    "plant.cylinder.dead_volume_cap_m3", "plant.cylinder.dead_volume_rod_m3",
    "plant.fluid.bulk_modulus_pa", "plant.supply.supply_pressure_pa",
    "plant.stewart.base_radius_m", "plant.stewart.platform_radius_m", "plant.stewart.base_half_angle_deg",
    "plant.stewart.platform_half_angle_deg", "plant.stewart.home_offset_m",
    "plant.body.mass_kg", "plant.body.cog_m", "plant.body.inertia_kg_m2", "plant.body.gravity_m_s2",
    "plant.body.leg_moving_mass_kg", "plant.body.front_mass_kg", "plant.body.front_cog_m",
    "plant.body.front_inertia_kg_m2", "plant.body.force_plate_m",
    "plant.vision.focal_length_px", "plant.vision.image_half_width_px", "plant.vision.image_half_height_px",
    "plant.vision.camera_position_m", "plant.vision.camera_rotation_rad", "plant.vision.laser_offsets_m",
    "plant.vision.laser_range_min_m", "plant.vision.laser_range_max_m", "plant.vision.tilt_max_rad",
    "plant.vision.port_in_target_m",
    "plant.following.tracker_discount", "plant.following.free_tracker_discount", "plant.following.pin_clear_margin_m",
    "plant.docking.pin_length_m", "plant.docking.chamfer_width_m", "plant.docking.chamfer_angle_deg",
    "plant.docking.connector_face_m",
    "plant.compliance.enabled", "plant.compliance.insertion_speed_m_s", "plant.compliance.insertion_force_n",
    "plant.compliance.withdraw_speed_m_s", "plant.compliance.latched_mass", "plant.compliance.latched_damping",
    "plant.compliance.latched_damping_hf", "plant.compliance.latched_washout_rad_s",
    "plant.compliance.undock_relaxed_force_n", "plant.compliance.undock_relaxed_hold_s",
    "plant.compliance.undock_relax_timeout_s", "plant.compliance.undock_relax_corner_rad_s",
    "plant.compliance.latch_open_timeout_s",
    "plant.sensors.force_filter_hz", "plant.sensors.front_accelerometer", "plant.sensors.lvdt_noise_m",
    "plant.valve.flow_pressure_coefficient_m3_per_s_pa",
    # the legs' lateral capacity (laws.platform.leg_capacity) the approach's acceleration is held to
    "plant.cylinder.viscous_friction_n_s_per_m", "plant.valve.rated_flow_m3_per_s", "plant.valve.rated_pressure_drop_pa",
    "plant.workspace.rotation_max_rad", "plant.workspace.rotation_min_rad", "plant.workspace.translation_max_m",
    "plant.workspace.translation_min_m",
)
"""Every ``[plant]`` value the runtime reads (dotted gain-file names)."""


def _listed(name: str, table: dict[str, str]) -> str | None:
    previous = None
    for key, why in table.items():
        why = previous if why == "as above" else why       # (the table's shorthand, resolved)
        previous = why
        if name == key or name.startswith(key + "."):
            return why
    return None


def unchecked_without_plant() -> tuple[tuple[str, str], ...]:
    """(field, why) of every runtime number from ``[plant]`` that no check re-derives: what
    check-gains cannot check without ``--plant``."""
    out = []
    for name in RUNTIME_PLANT_FIELDS:
        why = _listed(name, BOUNDED)
        why = f"held only to a bound: {why}" if why is not None else _listed(name, NOT_REVERIFIED)
        if why is not None:
            out.append((name, why))
    return tuple(out)


def unchecked_summary(fields: tuple[tuple[str, str], ...] | None = None) -> str:
    """The fields of :func:`unchecked_without_plant`, grouped by section: ``plant.vision.{a, b}; ...``."""
    groups: dict[str, list[str]] = {}
    for name, _ in (unchecked_without_plant() if fields is None else fields):
        section, _, key = name.rpartition(".")
        groups.setdefault(section, []).append(key)
    return "; ".join(f"{s}.{{{', '.join(keys)}}}" for s, keys in groups.items())
