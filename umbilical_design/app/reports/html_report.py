"""The sign-off report of a gain file: one self-contained HTML page (inline CSS and SVG, no
script, no network), printable.

:func:`build_report` runs the gate (``verify.check_files`` and check-gains' docking part, as
``check-gains --full --plant`` runs them: never a criterion of its own), the docking proof's re-run
giving both its ``docking.rerun`` verdict and the time series of the figures, and assembles the page: the rig in brief, the gains, every
criterion, the docking proof and certificate, the figures, the provenance, and what the file does
not prove. The page says plainly what it could not show.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, replace
from html import escape
from typing import Any

__all__ = ["HEADINGS", "Report", "build_report"]

HEADINGS = ("Rig", "Gains", "Criteria", "Docking proof and certificate", "Servo", "Stability over the workspace",
            "Docking", "Robustness", "Provenance", "What this file does not prove")
"""The report's section headings, in order (the tests look for them in the rendered page)."""

_CSS = """
body{font-family:"DejaVu Sans",Arial,Helvetica,sans-serif;margin:1.5em auto;max-width:62em;color:#111;
line-height:1.35;padding:0 1em}
h1{font-size:1.5em;margin-bottom:.2em}h2{font-size:1.2em;border-bottom:1px solid #999;margin-top:1.6em}
table{border-collapse:collapse;width:100%;font-size:.82em;margin:.5em 0}
th,td{border:1px solid #bbb;padding:2px 5px;text-align:left;vertical-align:top}
table.fixed{table-layout:fixed}td{overflow-wrap:anywhere}th{background:#eee}td.num{text-align:right}
tr.fail td{background:#fdd}.pass{color:#060;font-weight:bold}.failv{color:#b00;font-weight:bold}
.verdict{font-size:1.1em;padding:.4em .6em;border:2px solid}.verdict.ok{border-color:#060}
.verdict.bad{border-color:#b00}
.msg{color:#555;font-size:.9em}figure{margin:1em 0;break-inside:avoid;page-break-inside:avoid}
figcaption{font-size:.85em;color:#333}.absent{background:#fff6d5;border-left:4px solid #d9a400;padding:.3em .6em}
code{font-size:.9em}
@media print{body{max-width:none;margin:0;font-size:10pt}h2{break-after:avoid;page-break-after:avoid}
tr{break-inside:avoid;page-break-inside:avoid}a{color:inherit;text-decoration:none}}
@page{size:A4;margin:14mm}
"""


@dataclass(frozen=True)
class Report:
    """The page and what it found: ``exit_code`` is check-gains' (0 pass, 1 a criterion fails)."""

    html: str
    exit_code: int
    checks: tuple
    figures: tuple
    docking_status: dict | None


def build_report(gains_path: str, *, plant_path: str | None = None, command: str = "") -> Report:
    """The report of ``gains_path``, checked against ``plant_path`` (the rig's plant file, the
    truth; None: the file's own [plant] copy, and the page says so).

    Raises
    ------
    ParameterError
        A file cannot be read, or the gain file is malformed (``exit_code`` 2 territory).
    """
    from ...core.version import __version__
    from ...core.errors import ParameterError
    from ...gainfile.file import parse_gainfile_bytes
    from ...core.safe_input import InputRefused, read_regular_file
    from ...verify import check_files

    try:
        data = read_regular_file(gains_path)
    except InputRefused as exc:
        raise ParameterError("GAINS", gains_path, str(exc)) from None
    plant_bytes = None
    if plant_path is not None:
        try:
            plant_bytes = read_regular_file(plant_path)
        except InputRefused as exc:
            raise ParameterError("--plant", plant_path, str(exc)) from None
    gf = parse_gainfile_bytes(data, path=gains_path)        # GainFileError: malformed (a ParameterError)
    checked = check_files([gains_path], plant_path=plant_path)      # the gate's checks (an unproven file fails)
    fr = checked.files[0]
    if fr.error is not None:
        raise ParameterError("GAINS", gains_path, fr.error)
    run, rerun, run_note = _docking_run(gf, fr)
    if rerun is not None:              # as check-gains --full reports it
        fr = replace(fr, checks=fr.checks + (rerun,),
                     docking={"present": True, "re_run": True, "status": "bound and re-run (--full): " + rerun.message})
    from .report_figures import report_figures

    figures = report_figures(gf, run)
    doc = tomllib.loads(data.decode("utf-8"))
    from . import report_sections as s

    parts = [f"<h1>Sign-off report: {escape(gf.plant.rig)}</h1>",
             f"<p>{escape(gf.plant.description)}</p>",
             s.verdict_html(fr, checked.plant_note),
             s.rig_html(gf.plant), s.gains_html(gf), s.criteria_html(fr.checks),
             s.proof_html(gf, fr.docking, doc.get("certificate"), run_note),
             s.figures_html("Servo", [f for f in figures if f.section == "servo"], "no [hydraulic] section"),
             s.figures_html("Stability over the workspace", [f for f in figures if f.section == "stability"],
                            "no [hydraulic] section"),
             s.figures_html("Docking", [f for f in figures if f.section == "docking"], run_note),
             s.robustness_html(doc),
             s.provenance_html(gf, data, gains_path, plant_bytes, plant_path, __version__, command),
             s.not_proven_html(gf, fr, plant_path, doc)]
    html = ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>Sign-off report: {escape(gf.plant.rig)}</title><style>{_CSS}</style></head><body>\n"
            + "\n".join(parts) + "\n</body></html>\n")
    return Report(html=html, exit_code=0 if fr.ok else 1, checks=fr.checks, figures=tuple(figures),
                  docking_status=fr.docking)


def _docking_run(gf: Any, fr: Any) -> tuple[Any | None, Any | None, str]:
    """The docking proof re-run as ``check-gains --full`` re-runs it (the stored scenario, fitted
    to the plant, and seed), for its time series: the run, the gate's ``docking.rerun`` check of
    it (None: not run), and a sentence on what was run or why not."""
    if gf.docking is None:
        return None, None, "The file has no [docking] section: it is NOT proven to dock, and there is no docking run to show."
    if not fr.ok:
        return None, None, "The file fails check-gains, so the runtime refuses it: no docking run was made for the figures."
    from ...core.errors import GainFileError
    from ...sim.docking_proof import proof_scenario, prove_docking, rerun_check
    from ...verify.docking_scenarios import SCENARIOS

    d = gf.docking
    if d.scenario not in SCENARIOS:
        return None, None, f"The stored docking scenario {d.scenario!r} is not one of this tool's: no run was made."
    try:
        proof = prove_docking(gf, scenario=proof_scenario(gf.plant, d.scenario).fitted, seed=d.seed)
    except GainFileError as exc:
        return None, None, f"The runtime refused the file, so no docking run was made: {exc}"
    check = rerun_check(d, proof)
    return proof.run, check, (f"The docking figures are from the re-run of the proof ({d.scenario}, seed {d.seed}) "
                              f"that the gate's docking.rerun judged: {check.message}.")
