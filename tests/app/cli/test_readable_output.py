"""Output a person reads: check-gains' criteria in engineering units agree with the sign-off
report's table, row for row; each count says what it holds; progress goes to stderr only (a
heartbeat on a pipe, nothing with --quiet), never into the JSON."""

from __future__ import annotations

import html
import json
import re

import pytest
from click.testing import CliRunner

from umbilical_design.app.cli import main
from umbilical_design.verify.criteria import CRITERIA, spec_of

from tests.conftest import REPO

EXAMPLE = REPO / "examples" / "gains.toml"
PLANT = REPO / "examples" / "plant.toml"


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def _report_rows(checks) -> dict[str, tuple[str, str, str, str, str]]:
    """The report's criteria table, parsed from its HTML: name -> (label, message, value, limit, margin)."""
    from umbilical_design.app.reports.report_sections import criteria_html

    rows = re.findall(r'<tr(?: class="fail")?><td><code>(.*?)</code><br>(.*?)<div class="msg">(.*?)</div></td>'
                      r'<td class="num">(.*?)</td><td class="num">(.*?)</td><td class="num">(.*?)</td>',
                      criteria_html(checks))
    return {html.unescape(n): tuple(html.unescape(x) for x in rest) for n, *rest in rows}


def test_check_gains_lists_every_criterion_as_the_report_shows_it():
    from umbilical_design.verify import check_files

    r = run("check-gains", "--list", "--plant", PLANT, EXAMPLE)
    assert r.exit_code == 0, r.output
    prefix = f"{EXAMPLE}: "
    lines = [ln[len(prefix):] for ln in r.output.splitlines() if ln.startswith(prefix + "ok  ")
             or ln.startswith(prefix + "FAIL")]
    report = check_files([str(EXAMPLE)], plant_path=str(PLANT))
    rows = _report_rows(report.files[0].checks)
    assert len(rows) == len(lines) == len(report.files[0].checks) == 127
    assert f"ok: {len(rows)} of {len(rows)} checks pass" in r.output
    by_name = {re.match(r"^(?:ok  |FAIL)  (\S+)  ", ln).group(1): ln for ln in lines}
    assert list(by_name) == list(rows)                     # the gate's order, every check once
    numeric = 0
    for name, (label, message, value, limit, margin) in rows.items():
        line = by_name[name]
        assert line.startswith(f"ok    {name}  {label}"), (line, label)
        if margin != "—":                                  # the report's value, limit and margin, verbatim
            assert line == f"ok    {name}  {label}  {value}  {limit}  margin {margin}", (line, rows[name])
            numeric += 1
        else:                                              # a statement: its message, no fake limit
            assert line == f"ok    {name}  {label}: {message}", line
            assert "(limit" not in line
    assert numeric >= 60
    # SI only inside: lengths in mm, pressures in MPa, frequencies in Hz on the console
    assert "  18.4 mm  ≥ 0 mm  margin 18.4 mm" in by_name["coupled.reach"]
    assert "  500 Hz  ≥ 198 Hz  margin 302 Hz" in by_name["rates.servo_vs_bandwidth"]
    assert "  1.00 ms  < 2.00 ms  margin 1.00 ms" in by_name["runtime.clock_tolerance"]


def test_every_check_of_the_run_has_a_label_unit_and_sense():
    from umbilical_design.verify import check_files

    report = check_files([str(EXAMPLE)], plant_path=str(PLANT))
    for c in report.files[0].checks:
        spec, _ = spec_of(c.name)
        assert spec.unit != "—" and spec.label, c.name          # a check this table lacks shows SI and "—"
    for name, spec in CRITERIA.items():
        assert spec.sense in ("<=", ">=", "<", ">", "in", "==", ""), name


def test_the_json_keeps_si_and_adds_what_the_console_shows():
    doc = json.loads(run("check-gains", "--json", "--plant", PLANT, EXAMPLE).output)
    c = next(x for x in doc["files"][0]["checks"] if x["name"] == "limits.approach_speed")
    assert c["value"] == pytest.approx(0.1) and c["display"]["value"] == "100 mm/s"
    assert c["display"] == {"label": "approach speed within v_max", "value": "100 mm/s", "limit": "≤ 250 mm/s",
                            "margin": "150 mm/s"}


@pytest.mark.parametrize("args, count, note", [
    (["--plant", PLANT], 127, "(the docking proof bound, not re-run: --full re-runs it)"),
    ([], 124, "(no --plant: the 3 plant-file checks not run; the docking proof bound, not re-run: --full re-runs it)"),
    (["--plant", PLANT, "--no-coupled"], 115, "(--no-coupled: the coupled platform's checks not run; the docking "
                                              "proof bound, not re-run: --full re-runs it)"),
])
def test_the_count_says_what_it_counts(args, count, note):
    r = run("check-gains", *args, EXAMPLE)
    assert r.exit_code == 0, r.output
    assert f"{EXAMPLE}: ok: {count} of {count} checks pass {note}" in r.output.splitlines()


def test_the_count_table_is_documented():
    text = (REPO / "docs" / "commands.md").read_text()
    section = text[text.index("### What a check count counts"):]
    for n in ("118", "124", "127", "128"):
        assert f"| {n} |" in section, n


# -- progress: stderr only ------------------------------------------------------------------

def _workspace(monkeypatch, *extra, interval_s=0.05):
    import umbilical_design.core.progress as progress

    monkeypatch.setattr(progress, "HEARTBEAT_S", interval_s)
    return CliRunner().invoke(main, ["workspace", "--json", *extra])


def test_a_piped_run_gets_heartbeats_on_stderr_and_the_json_is_unchanged(monkeypatch):
    loud = _workspace(monkeypatch)
    assert loud.exit_code == 0, loud.stderr
    beats = [ln for ln in loud.stderr.splitlines() if re.fullmatch(r"coupled loop: \d+ s, \d of 4 parts \(\d+ %\)", ln)]
    assert beats and len(beats) == len(loud.stderr.splitlines()), loud.stderr   # nothing else, no \r on a pipe
    assert "\r" not in loud.stderr
    quiet = _workspace(monkeypatch, "--quiet")
    assert quiet.exit_code == 0 and quiet.stderr == ""
    assert json.loads(loud.stdout) == json.loads(quiet.stdout)


def test_short_work_on_a_pipe_is_silent_at_the_default_interval(monkeypatch):
    r = _workspace(monkeypatch, interval_s=3600.0)
    assert r.exit_code == 0 and r.stderr == ""


def test_the_count_note_of_each_kind_of_run():
    from umbilical_design.verify.checks import Check
    from umbilical_design.verify.report import count_note

    def checks(*names):
        return [Check(n, True, None, None, "") for n in ("sections.complete", "coupled.reach", *names)]

    bound = ("docking.proven", "docking.inputs", "docking.seal", "docking.criteria")
    assert count_note(checks(*bound)) == "the docking proof bound"                  # design: the proof it just ran
    assert count_note(checks(*bound), docking={"re_run": False}) == \
        "the docking proof bound, not re-run: --full re-runs it"
    assert count_note(checks(*bound, "docking.rerun"), docking={"re_run": True}) == "the docking proof bound and re-run"
    assert count_note(checks()) == "no docking proof to bind: no [docking] section"   # design --no-prove-docking
    assert count_note(checks(*bound), plant_checked=False).startswith("no --plant: the 3 plant-file checks not run; ")
    cert = tuple(f"certificate.{n}" for n in ("inputs", "dispersions", "seal", "bounds", "verdict"))
    assert count_note(checks(*bound, *cert)).endswith("; with the certificate's 5")
    assert count_note(checks(*bound, *cert, "certificate.rerun")).endswith("; with the certificate's 6, re-run")
