"""[limits], [rates], [runtime] and the geometry: the operating settings the runtime enforces."""

from __future__ import annotations

import math

from ..gainfile.file import GainFile
from .checks import Checks
from ..core.errors import ParameterError


def verify_geometry(gf: GainFile, c: Checks) -> None:
    import numpy as np

    from ..laws.platform.stewart import Stewart

    try:
        st = Stewart.from_plant(gf.plant)
    except ParameterError as exc:
        c.add("kinematics.home", False, str(exc), "a home pose inside the legs' stroke", str(exc))
        return
    cond = float(np.linalg.cond(st.jacobian(st.home)))
    c.add("kinematics.home", cond < 1e3, cond, 1e3,
          f"home pose {st.home_offset_m * 1e3:+.4g} mm from mid-stroke, x = {st.home[0]:.4g} m; condition number of dl/dq there {cond:.4g} (< 1e3)")
    if gf.plant.workspace.from_mission:          # the box proven is the one the mission needs (verify.mission_workspace)
        from .mission_workspace import mission_check

        c.add("workspace.mission", *mission_check(gf.plant))


def verify_limits_rates(gf: GainFile, c: Checks) -> None:
    plant = gf.plant
    if gf.limits is not None:
        lim = gf.limits
        fr = gf.impedance.desired_force[0] if gf.impedance is not None else plant.impedance.desired_force[0]
        c.add("limits.force_above_fr", lim.contact_force_limit_n > fr, lim.contact_force_limit_n, fr,
              f"contact force limit {lim.contact_force_limit_n:g} N must exceed f_r = {fr:g} N")
        c.add("limits.approach_speed", lim.approach_speed_max_m_s <= plant.cylinder.max_speed_m_s,
              lim.approach_speed_max_m_s, plant.cylinder.max_speed_m_s,
              f"approach speed {lim.approach_speed_max_m_s:g} m/s within v_max = {plant.cylinder.max_speed_m_s:g} m/s")
        c.add("limits.tracking_thresholds",
              lim.tracking_error_near_m <= lim.tracking_error_far_m < lim.near_distance_m,
              [lim.tracking_error_near_m, lim.tracking_error_far_m], lim.near_distance_m,
              f"near {lim.tracking_error_near_m * 1e3:g} mm <= far {lim.tracking_error_far_m * 1e3:g} mm "
              f"< near distance {lim.near_distance_m * 1e3:g} mm (paper 5.3: 7, 10, 150 mm)")
        from ..laws.platform.leg_capacity import runtime_lateral_limits

        v_ref = gf.runtime.reference_speed_max_m_s if gf.runtime is not None else plant.runtime.reference_speed_max_m_s
        a_lat, legs = runtime_lateral_limits(plant, lim.tracking_accel_max_m_s2, v_ref)
        c.add("limits.lateral_capacity", legs.accel_m_s2 > 0.0, legs.accel_m_s2, 0.0,
              f"the legs' lateral acceleration at the {min(v_ref, legs.speed_m_s) * 1e3:g} mm/s lateral speed with "
              f"every leg's quasi-static load pressure within p_s over the workspace grid: {legs.accel_m_s2:.4g} m/s^2 "
              f"(leg {legs.worst_leg + 1} at x, y, z = {', '.join(f'{v * 1e3:.4g}' for v in legs.worst_pose[:3])} mm; "
              f"the lateral speed the legs allow {legs.speed_m_s * 1e3:.4g} mm/s, a leg's bound: {legs.speed_bound}); "
              f"the approach uses {a_lat:.4g} m/s^2, the smaller of it and [limits] tracking_accel_max_m_s2 = "
              f"{lim.tracking_accel_max_m_s2:g} m/s^2")
        v53 = SECTION_5_3_TRACKING_M_S[0]
        lag = (2.0 * v53) ** 2 / (2.0 * a_lat) if a_lat > 0.0 else math.inf
        c.add("limits.tracking_accel", lag <= lim.tracking_error_near_m, lag, lim.tracking_error_near_m,
              f"the approach's y, z reference reverses with a port at section 5.3's {v53 * 1e3:g} mm/s lagging "
              f"(2v)^2 / (2 a) = {lag * 1e3:.3g} mm from its {a_lat:.4g} m/s^2 limit alone: within "
              f"the near threshold {lim.tracking_error_near_m * 1e3:g} mm")
        inertia = plant.body.front_mass_kg * a_lat
        s = plant.sensors
        if s.front_accelerometer:
            left = s.accel_scale_error * inertia
            c.add("limits.tracking_accel_plate", left < lim.contact_force_limit_n, left, lim.contact_force_limit_n,
                  f"the force plate reads the front {plant.body.front_mass_kg:g} kg's inertia at the approach's "
                  f"{a_lat:.4g} m/s^2, {inertia:.4g} N; its accelerometer measures it to its "
                  f"sensitivity error {s.accel_scale_error:g}: {left:.4g} N left, below the "
                  f"{lim.contact_force_limit_n:g} N limit")
        else:
            c.add("limits.tracking_accel_plate", inertia < lim.contact_force_limit_n, inertia, lim.contact_force_limit_n,
                  f"the force plate reads the front {plant.body.front_mass_kg:g} kg's inertia at the approach's "
                  f"{a_lat:.4g} m/s^2: {inertia:.4g} N, below the {lim.contact_force_limit_n:g} N "
                  "limit even before the compensation takes it out (no accelerometer: the runtime models it)")
        margin_ok = 0.0 < lim.stroke_margin_m < plant.cylinder.stroke_m / 2
        c.add("limits.stroke_margin", margin_ok, lim.stroke_margin_m, [0.0, plant.cylinder.stroke_m / 2],
              f"stroke margin {lim.stroke_margin_m * 1e3:g} mm must be > 0 (at 0 the safe stop triggers only at the "
              f"end stop) and below half the stroke {plant.cylinder.stroke_m * 500:g} mm")
        stall = plant.supply.supply_pressure_pa * plant.cylinder.cap_area_m2
        c.add("limits.force_reachable", lim.contact_force_limit_n < stall, lim.contact_force_limit_n, stall,
              f"contact force limit {lim.contact_force_limit_n:g} N must be below one leg's stall force p_s A1 = "
              f"{stall:.4g} N (a limit the legs cannot reach never triggers the safe stop)")
        if gf.rates is not None:
            frame = 1.0 / gf.rates.vision_hz
            blind = lim.approach_speed_max_m_s * lim.vision_timeout_s
            ok = frame <= lim.vision_timeout_s and blind <= lim.near_distance_m
            c.add("limits.vision_timeout", ok, lim.vision_timeout_s, [frame, lim.near_distance_m / lim.approach_speed_max_m_s],
                  f"vision timeout {lim.vision_timeout_s:g} s must be at least one frame ({frame:g} s) and short enough "
                  f"that the approach moves blind at most the near distance: {lim.approach_speed_max_m_s:g} m/s x "
                  f"{lim.vision_timeout_s:g} s = {blind * 1e3:.4g} mm <= {lim.near_distance_m * 1e3:g} mm")
        same = lim == plant.limits
        c.add("limits.match_plant", same, "gain file", "plant file",
              "[limits] equals the plant file's" if same else "[limits] differs from the plant copy: stale or edited")
    if gf.rates is not None:
        r = gf.rates
        c.add("rates.order", r.servo_hz >= r.force_hz >= r.vision_hz, [r.servo_hz, r.force_hz, r.vision_hz],
              "servo >= force >= vision", f"servo {r.servo_hz:g} Hz, force {r.force_hz:g} Hz, vision {r.vision_hz:g} Hz")
        if gf.hydraulic is not None:
            bw_hz = gf.hydraulic.bandwidth_rad_s / (2 * math.pi)
            c.add("rates.servo_vs_bandwidth", r.servo_hz >= 10 * bw_hz, r.servo_hz, 10 * bw_hz,
                  f"servo loop {r.servo_hz:g} Hz must sample at >= 10 x the closed-loop bandwidth {bw_hz:.4g} Hz")
        same = r == plant.rates
        c.add("rates.match_plant", same, "gain file", "plant file",
              "[rates] equals the plant file's" if same else "[rates] differs from the plant copy: stale or edited")


SECTION_5_2_TRACKING_M_S = (0.100, 0.080)
"""Section 5.2: the rig tracks a port moving at 100 mm/s in y and 80 mm/s in z [m/s]."""

SECTION_5_3_TRACKING_M_S = (0.050, 0.040)
"""Section 5.3: the port sways at 50 mm/s in y and 40 mm/s in z while the rig docks [m/s]."""


def verify_runtime(gf: GainFile, c: Checks) -> None:
    """The runtime controller's settings: as the plant says, consistent with the rates, its
    sampled three-state loop with the leg-state observer stable, a retract that stays in the
    stroke."""
    rt, plant = gf.runtime, gf.plant
    same = rt == plant.runtime
    c.add("runtime.match_plant", same, "gain file", "plant file",
          "[runtime] equals the plant file's" if same else "[runtime] differs from the plant copy: stale or edited")
    if gf.rates is not None:
        period = 1.0 / gf.rates.force_hz
        c.add("runtime.force_timeout", rt.force_timeout_s >= period, rt.force_timeout_s, period,
              f"force timeout {rt.force_timeout_s * 1e3:g} ms >= one force period {period * 1e3:g} ms")
        servo_period = 1.0 / gf.rates.servo_hz
        c.add("runtime.clock_tolerance", rt.clock_tolerance_s < servo_period, rt.clock_tolerance_s, servo_period,
              f"clock tolerance {rt.clock_tolerance_s * 1e3:g} ms < one servo period {servo_period * 1e3:g} ms "
              "(a stalled or backward clock is a fault)")
    if gf.limits is not None:
        v_app = gf.limits.approach_speed_max_m_s
        c.add("runtime.reference_speed", rt.reference_speed_max_m_s >= v_app, rt.reference_speed_max_m_s, v_app,
              f"reference rate limit {rt.reference_speed_max_m_s:g} m/s >= the approach's {v_app:g} m/s")
    v52 = max(SECTION_5_2_TRACKING_M_S)
    c.add("runtime.reference_outpaces_port", rt.reference_speed_max_m_s > v52, rt.reference_speed_max_m_s, v52,
          f"the approach's y, z reference (rate limit {rt.reference_speed_max_m_s * 1e3:g} mm/s) can outpace section "
          f"5.2's {v52 * 1e3:g} mm/s port and so make up a lag")
    need = math.hypot(*SECTION_5_2_TRACKING_M_S)
    c.add("runtime.port_speed", rt.port_speed_max_m_s >= need, rt.port_speed_max_m_s, need,
          f"the approach's port-speed limit {rt.port_speed_max_m_s * 1e3:g} mm/s admits section 5.2's tracking "
          f"({SECTION_5_2_TRACKING_M_S[0] * 1e3:g} mm/s in y with {SECTION_5_2_TRACKING_M_S[1] * 1e3:g} mm/s in z: "
          f"{need * 1e3:.0f} mm/s)")
    if gf.rates is not None:
        from ..plant.sections.rig import PORT_SPEED_HISTORY as HISTORY

        lo, hi = 2.0 / gf.rates.vision_hz, HISTORY / gf.rates.vision_hz
        ok = lo <= rt.port_speed_window_s <= hi
        c.add("runtime.port_speed_window", ok, rt.port_speed_window_s, f"{lo:g}..{hi:g}",
              f"the port's speed over {rt.port_speed_window_s * 1e3:g} ms: at least two vision periods, at most the "
              f"{HISTORY} samples the runtime keeps")
    if gf.rates is not None and gf.limits is not None:
        _relative_speed_screen(gf, c)
    c.add("runtime.contact_window", rt.contact_window_m > rt.contact_depth_m, rt.contact_window_m, rt.contact_depth_m,
          f"the contact gate armed {rt.contact_window_m * 1e3:g} mm before contact, beyond the approach's aim "
          f"{rt.contact_depth_m * 1e3:g} mm past the port")
    h = gf.hydraulic
    if h is not None and gf.rates is not None:
        from ..laws.hydraulic.observer import sampled_loop

        loop = sampled_loop(h.omega_h_rad_s, h.zeta_h, h.k_sh, h.k_df, h.k_vf, h.k_af, 1.0 / gf.rates.servo_hz,
                            h.observer_pole)
        separated = abs(loop.radius - max(loop.feedback_radius, loop.observer_radius)) <= 1e-6
        c.add("runtime.sampled_loop", loop.radius < 1.0 and separated, loop.radius, 1.0,
              f"the {gf.rates.servo_hz:g} Hz three-state loop with the leg-state observer (pole "
              f"{h.observer_pole:g}, [hydraulic]): spectral radius {loop.radius:.4g} < 1 (state feedback "
              f"{loop.feedback_radius:.4g}, observer {loop.observer_radius:.4g}); 1 um RMS of LVDT noise "
              f"gives {loop.command_noise_gain * 1e3 * 1e-6:.3g} mV RMS of valve command")
    if rt.safe_stop == "retract":
        import numpy as np

        fol = plant.following              # the guide pin ([docking]) and its margin ([following])
        pin = plant.docking.pin_length_m
        need = pin + fol.pin_clear_margin_m
        c.add("runtime.retract_clears_pin", rt.retract_distance_m >= need, rt.retract_distance_m, need,
              f"the retract ({rt.retract_distance_m * 1e3:g} mm) clears the {pin * 1e3:g} mm pin plus "
              f"{fol.pin_clear_margin_m * 1e3:g} mm (docking.pin_length_m + following.pin_clear_margin_m)"
              + ("" if rt.retract_distance_m >= need else ": the pin would stay in the hole"))

        from ..laws.platform.stewart import Stewart

        try:
            st = Stewart.from_plant(plant)
        except ParameterError:
            return                              # kinematics.home reports it
        back = st.home.copy()
        back[0] -= rt.retract_distance_m
        margin = gf.limits.stroke_margin_m if gf.limits is not None else 0.0
        ok = st.reachable(back, margin)
        c.add("runtime.retract", ok, rt.retract_distance_m, "inside the stroke",
              f"retracting {rt.retract_distance_m * 1e3:g} mm along -x from home keeps every leg "
              f"{margin * 1e3:g} mm inside its stroke" if ok else
              f"retracting {rt.retract_distance_m * 1e3:g} mm along -x from home leaves the stroke "
              f"(legs {np.round(st.inverse(back), 4).tolist()} m)")




RELATIVE_SPEED_FALSE_ALARM = 1e-6
"""The relative-speed screen's allowed rate of stops on vision noise alone, per latched frame
[1]: one in 10^6 frames (11 h of latched following at 25 Hz; the certificate's docking runs,
59 or more of them each latched for 10-25 s, then see a false stop with a probability below 1 %)."""


def _relative_speed_screen(gf: GainFile, c: Checks) -> None:
    """The relative-speed screen (latched: the chord of vision's offset over ``[runtime]
    port_speed_window_s`` above ``[limits] relative_speed_max_m_s`` stops) false-alarms on the
    rig's vision noise at most :data:`RELATIVE_SPEED_FALSE_ALARM` per frame. The noise is the
    offset's at the latched connector's face (``laws.vision.noise``, from ``[sensors]`` and
    ``[vision]``); the chord spans at least one vision period less than the window's whole
    periods (a dropped oldest frame)."""
    from ..laws.platform.stewart import Stewart
    from ..laws.vision.noise import offset_noise_m, speed_false_alarm

    plant, rt, lim = gf.plant, gf.runtime, gf.limits
    period = 1.0 / gf.rates.vision_hz
    frames = math.floor(rt.port_speed_window_s / period + 1e-9)
    chord_s = max(frames - 1, 1) * period
    try:
        home = Stewart.from_plant(plant).home.tolist()
        sigma = offset_noise_m(plant.vision, home, plant.docking.connector_face_m, plant.sensors.vision_noise_px,
                               plant.sensors.laser_noise_m)
    except (ParameterError, ValueError) as exc:
        c.add("runtime.relative_speed_screen", False, str(exc), RELATIVE_SPEED_FALSE_ALARM,
              f"vision's offset noise at the latched connector cannot be computed: {exc}")
        return
    sigma_v = math.sqrt(2.0) * max(sigma) / chord_s
    p = speed_false_alarm(lim.relative_speed_max_m_s, sigma_v)
    c.add("runtime.relative_speed_screen", p <= RELATIVE_SPEED_FALSE_ALARM, p, RELATIVE_SPEED_FALSE_ALARM,
          f"latched, the relative speed is the chord of vision's offset over {chord_s * 1e3:g} ms: vision's noise "
          f"({max(sigma) * 1e3:.3g} mm, the largest axis) reads {sigma_v * 1e3:.3g} mm/s per axis against the "
          f"{lim.relative_speed_max_m_s * 1e3:g} mm/s limit, a false stop with probability {p:.3g} per frame "
          f"(at most {RELATIVE_SPEED_FALSE_ALARM:g}); one frame's difference would read "
          f"{math.sqrt(2.0) * max(sigma) / period * 1e3:.3g} mm/s, a false stop with probability "
          f"{speed_false_alarm(lim.relative_speed_max_m_s, math.sqrt(2.0) * max(sigma) / period):.3g}")
