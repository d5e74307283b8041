"""`report`: the sign-off report of a gain file, one self-contained HTML page."""

from __future__ import annotations

import click

from .support import CriterionFailed, command_line, guarded


@click.command("report")
@click.argument("gains_path", metavar="GAINS", type=click.Path(dir_okay=False))
@click.option("--out", "out_path", type=click.Path(dir_okay=False), default="report.html", show_default=True,
              help="The HTML file to write (replaced whole, atomically; its folder is created if missing).")
@click.option("--plant", "plant_path", type=click.Path(dir_okay=False), default=None,
              help="The rig's plant file, the truth the gain file is checked against (as check-gains --plant). "
                   "Without it the file is checked against its own [plant] copy, and the report says so.")
@guarded
def report(gains_path, out_path, plant_path) -> None:
    """Write the sign-off report of GAINS: one HTML file, readable offline and printable.

    The rig, the gains, every check-gains criterion (value, limit and margin in mm, N, MPa, Hz),
    the docking proof and certificate, the servo, workspace and docking figures (the docking proof
    re-run for its time series, some 10-30 s), the provenance, and what the file does not prove.
    Exit 0 when every criterion holds, 1 when one fails (the report is written and shows it),
    2 when a file cannot be read.
    """
    from pathlib import Path

    from ...core.atomic import write_text_atomic
    from ..reports.html_report import build_report

    from .support import check_out_file

    check_out_file("--out", out_path, {"gain file": gains_path, "plant file": plant_path})
    result = build_report(gains_path, plant_path=plant_path, command=command_line())
    out = Path(out_path)
    out.parent.mkdir(parents=True, exist_ok=True)
    write_text_atomic(out, result.html)
    from ...verify.report import count_note

    failed = [c.name for c in result.checks if not c.ok]
    note = count_note(result.checks, plant_checked=plant_path is not None)
    click.echo(f"wrote {out}: {len(result.checks) - len(failed)} of {len(result.checks)} criteria hold"
               + (f" ({note})" if note else "") + f", {len(result.figures)} figures")
    if failed:
        raise CriterionFailed(f"{gains_path}: {len(failed)} criteria fail ({', '.join(failed)}); the report shows them")
