"""Helpers the commands share: per-axis option values, the plant and gain file to work on."""

from __future__ import annotations

import click

from .support import FiniteFloat


def axis_values(text: str | None, name: str, *, gt: float | None = None, ge: float | None = None):
    """'v' or 'v1,...,v6' -> six floats (None when not given)."""
    if text is None:
        return None
    from .support import InputError

    parts = [p.strip() for p in text.split(",")]
    if len(parts) not in (1, 6):
        raise InputError(f"{name} = {text!r}: give one value for all axes or six (x,y,z,roll,pitch,yaw)")
    conv = FiniteFloat(gt=gt, ge=ge)
    try:
        vals = [conv.convert(p, None, None) for p in parts]
    except click.BadParameter as exc:
        raise InputError(f"{name} = {text!r}: {exc.message}") from None
    return tuple(vals * 6) if len(vals) == 1 else tuple(vals)


def resolve_plant_and_gains(plant_path, gains_path, *, writing: bool = False):
    """The plant (from --plant, else the gain file's copy, else the shipped rig) and the gain
    file (None when none is given, or when it does not exist yet and the command writes it; a
    missing file that is only read is an error). A target the command will write is checked
    before anything is computed."""
    from ...gainfile.file import load_gainfile
    from ...gainfile.update import check_gains_source, check_gains_target
    from ...plant.file import LoadedPlant, load_plant

    if writing and gains_path is not None:
        check_gains_target(gains_path, plant_path=plant_path)
    gains = load_gainfile(gains_path) if check_gains_source(gains_path, writing=writing) else None
    if plant_path is None and gains is not None:
        return LoadedPlant(plant=gains.plant, source=gains.plant_source, sha256=gains.plant_sha256,
                           defaulted=gains.plant_defaults), gains
    return load_plant(plant_path), gains


def write_section(gains_path, loaded, name: str, section, *, as_json: bool) -> None:
    """Write one design section (dependent sections removed, plant copies added) and say so
    (on stderr with --json, so stdout stays one JSON document)."""
    from ...core.version import __version__
    from .support import command_line
    from ...gainfile.file import update_design_section

    result = update_design_section(gains_path, loaded, name, section, command=command_line(),
                                   tool_version=__version__)
    for line in [f"wrote [{name}] to {gains_path}", *result.messages(gains_path)]:
        click.echo(line, err=as_json)


def check_force_option(option: str, value: float, plant, gains) -> None:
    """A desired contact force option must push (> 0) and stay below the contact force limit
    (the gain file's [limits] if it has them, else the plant's) [N]."""
    from .support import InputError

    limits = gains.limits if gains is not None and gains.limits is not None else plant.limits
    lim = limits.contact_force_limit_n
    if not 0.0 < value < lim:
        raise InputError(f"{option} = {value:g} N: must be > 0 and below the contact force limit "
                         f"limits.contact_force_limit_n = {lim:g} N")


def check_proof_options(*, scenario: str, servo_mode: str, dt_s: float | None, force_hz: float,
                        port_options: tuple, noise: tuple, plant) -> None:
    """``simulate-adaptive --write`` stores a proof check-gains re-simulates: a static port,
    the hydraulic servo, the rig's force-loop period, at least the plant's sensor noise."""
    from .support import InputError
    from ...design.single_axis.adaptive_job import SCENARIOS, is_static

    if not is_static(SCENARIOS[scenario]) or any(v not in (None, 0.0) for v in port_options[:2]):
        raise InputError(f"--write with --scenario {scenario}: the stored proof is a static-port run "
                         "(--scenario paper, no port motion) that check-gains re-simulates")
    if servo_mode != "hydraulic":
        raise InputError(f"--write needs --servo hydraulic (got {servo_mode}): the runtime runs the three-state servo")
    if dt_s is not None and abs(dt_s * force_hz - 1.0) > 1e-9:
        raise InputError(f"--dt = {dt_s:g} s with --write: the proof runs at the rig's force-loop period "
                         f"1/rates.force_hz = {1.0 / force_hz:g} s (leave --dt out)")
    for opt, given, floor in (("--force-noise-n", noise[0], plant.sensors.force_noise_n),
                              ("--position-noise-m", noise[1], plant.sensors.lvdt_noise_m)):
        if given is not None and given < floor:
            raise InputError(f"{opt} = {given:g} with --write: must be at least the plant's sensor noise {floor:g}")
