"""`export`: a gain file in a format another controller reads."""

from __future__ import annotations

import click

from .support import guarded

FORMATS = ("ros2-admittance", "json")
MAX_UPDATE_RATE_HZ = 10_000_000    # (ros2_discrete.MAX_RATE_HZ, not imported: --help stays light)


def _check_target(out_path: str, gains_path: str) -> None:
    """Refuse, before anything is computed, an --out that cannot be written or is the gain file."""
    import os
    from pathlib import Path

    from .support import InputError

    p = Path(out_path)
    if p.is_dir():
        raise InputError(f"--out {out_path}: is a folder; give a file name")
    if p.exists() and p.resolve() == Path(gains_path).resolve():
        raise InputError(f"--out {out_path}: is the gain file itself; give another file")
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise InputError(f"--out {out_path}: folder {parent} does not exist")
    if not os.access(parent, os.W_OK):
        raise InputError(f"--out {out_path}: folder {parent} is not writable")


@click.command("export")
@click.argument("gains", type=click.Path(dir_okay=False))
@click.option("--format", "fmt", type=click.Choice(FORMATS), required=True,
              help="ros2-admittance: the parameter file of ros2_controllers' admittance_controller "
                   "(the target impedance only; the file's header says what is not exported). json: every number "
                   "the runtime's tick reads (SI), for a PLC or C++ controller and Controller.from_runtime_config_json.")
@click.option("--update-rate", "update_rate", type=click.IntRange(min=1, max=MAX_UPDATE_RATE_HZ), default=None,
              help="The controller manager's update rate the file is checked at and states [Hz, integer]. "
                   "Required for ros2-admittance (only).")
@click.option("--force-sensor", "force_sensor", type=click.Choice(("plate", "contact")), default=None,
              help="json only: the force input the controller reads, 'plate' (the force plate, default) or "
                   "'contact' (the contact wrench itself).")
@click.option("--out", "out_path", type=click.Path(dir_okay=False), default=None,
              help="Write the file here (atomically; nothing is written when a check fails). Default: stdout.")
@guarded
def export(gains, fmt, update_rate, force_sensor, out_path) -> None:
    """Export GAINS (a gain file) for a rig's own controller.

    json: the runtime's configuration (every field of RuntimeConfig, SI, floats exact) with a header
    (format, schema version, package version, the gain file's and the plant's SHA-256, the checks
    passed), valid against the schema the package ships (data/schema/). The gain file must pass
    every check the runtime's activation makes; the runtime built from the JSON trusts that.

    ros2-admittance: admittance.mass = m_d, admittance.stiffness = k_d and admittance.damping_ratio =
    b_d / (2 sqrt(m_d k_d)) per axis from the [impedance] section, checked against the controller's
    parameter rules and, at --update-rate, its semi-implicit Euler tick on every axis (spectral
    radius in free space and at the stiffest port, contact kept after a step into the port).
    Names only the rig knows are RIG_ placeholders. The report goes to stdout with --out, else to
    stderr (stdout is then the file). Exit 0 written, 1 a check fails (the numbers, and the
    lowest update rate that passes; nothing written), 2 bad input.
    """
    import hashlib

    from ...core.version import __version__
    from .support import CriterionFailed, InputError
    from ...core.atomic import write_bytes_atomic
    from ...core.errors import WHOLE_FILE, GainFileError
    from ..export.ros2_admittance import export_ros2_admittance
    from ...gainfile.file import parse_gainfile_bytes
    from ...core.safe_input import MAX_FILE_BYTES, InputRefused, read_regular_file

    if fmt == "json":
        if update_rate is not None:
            raise InputError(f"--update-rate {update_rate}: only for --format ros2-admittance (the JSON holds the "
                             "runtime's own rates)")
    elif force_sensor is not None:
        raise InputError(f"--force-sensor {force_sensor}: only for --format json")
    elif update_rate is None:
        raise InputError("--update-rate: required for --format ros2-admittance (the controller manager's rate, "
                         "an integer >= 1 Hz)")
    if out_path is not None:
        _check_target(out_path, gains)
    try:
        data = read_regular_file(gains, max_bytes=MAX_FILE_BYTES)
    except InputRefused as exc:
        raise GainFileError("(file)", WHOLE_FILE, str(exc), path=gains) from None
    gf = parse_gainfile_bytes(data, path=gains)
    if fmt == "json":
        _export_json(gf, gains, hashlib.sha256(data).hexdigest(), force_sensor or "plate", out_path)
        return
    result = export_ros2_admittance(gf, source=gains, sha256=hashlib.sha256(data).hexdigest(),
                                    update_rate_hz=update_rate, tool_version=__version__)
    click.echo(result.summary(), err=out_path is None)
    if not result.ok:
        raise CriterionFailed(f"{gains}: {result.error_line()}; nothing written")
    if out_path is None:
        click.echo(result.text, nl=False)
    else:
        write_bytes_atomic(out_path, result.text.encode("utf-8"))
        click.echo(f"wrote {out_path}")


def _export_json(gf, gains: str, sha256: str, force_sensor: str, out_path: str | None) -> None:
    """--format json: refuse a file the activation would refuse (exit 1, the failing checks), else write."""
    from ...core.atomic import write_bytes_atomic
    from ...core.version import __version__
    from ..export.runtime_json import export_runtime_json
    from .support import CriterionFailed

    result = export_runtime_json(gf, source=gains, sha256=sha256, tool_version=__version__, force_sensor=force_sensor)
    click.echo(result.summary(), err=out_path is None)
    if not result.ok:
        raise CriterionFailed(f"{gains}: {result.error_line()} (each with its numbers above); nothing written")
    if out_path is None:
        click.echo(result.text, nl=False)
    else:
        write_bytes_atomic(out_path, result.text.encode("ascii"))
        click.echo(f"wrote {out_path}")
