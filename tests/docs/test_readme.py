"""What the README claims about the commands is true: its set-up block is the two lines CI runs,
every command it names exists, every flag it names belongs to that command, every command of its
table writes the files the table names, and its links and paths resolve in the repository."""

from __future__ import annotations

import re
import shlex
import shutil
from functools import cache
from pathlib import Path

import pytest
from click.testing import CliRunner

from umbilical_design.app.cli import main

from tests.conftest import REPO

README = (REPO / "README.md").read_text(encoding="utf-8")
MAX_LINES = 120
"""The README stays a page: what it is, the set-up, the walk-through, one table, links."""
CHEAP_ARGS = {"certify": ["--cheap-samples", "2", "--docking-samples", "1", "--jobs", "1"],
              "robustness": ["--samples", "2", "--criteria", "cheap", "--jobs", "1"],
              "simulate-docking": ["--duration", "2"]}
"""Added to a table command's run to keep it short: its outputs are the same files."""
SLOW = {"design", "report", "certify", "robustness", "simulate-docking", "workspace", "impedance-check", "flow-compensation"}


@cache
def help_text(command: str | None = None) -> str:
    r = CliRunner().invoke(main, [command, "--help"] if command else ["--help"])
    assert r.exit_code == 0, r.output
    return r.output


@cache
def commands() -> frozenset[str]:
    listing = help_text().split("Commands:", 1)[1]
    return frozenset(re.findall(r"^  ([a-z][a-z0-9-]*)\s", listing, re.M))


@cache
def flags(command: str) -> frozenset[str]:
    """Every option spelling of the command's --help (both halves of --x/--no-x)."""
    options = help_text(command).split("Options:", 1)[1]
    specs = [re.split(r"\s{2,}", ln.strip(), maxsplit=1)[0] for ln in options.splitlines() if re.match(r"^\s+-", ln)]
    return frozenset(f for spec in specs for f in re.findall(r"--[a-z0-9][a-z0-9-]*", spec))


def _table_rows() -> list[list[str]]:
    section = README.split("## Commands and their outputs", 1)[1].split("\n## ", 1)[0]
    rows = [ln for ln in section.splitlines() if ln.startswith("| `")]
    assert rows, "the README's command table is missing"
    return [[c.strip() for c in ln.strip("|").split(" | ")] for ln in rows]


def _spans(text: str) -> list[str]:
    return re.findall(r"`([^`\n]+)`", text)


def _invocations() -> list[tuple[str, list[str]]]:
    """(command, flags) for every place the README names a command: the walk-through's lines, code
    spans that start with a command, and the table's rows (a row's flags are all its command's)."""
    found = []
    blocks = re.findall(r"```sh\n(.*?)```", README, re.S)
    for line in [ln for b in blocks for ln in b.splitlines()] + _spans(README):
        tokens = shlex.split(line) if line.count("'") % 2 == 0 and line.count('"') % 2 == 0 else line.split()
        for i, tok in enumerate(tokens[:-1]):
            if tok.endswith("umbilical-design"):
                found.append((tokens[i + 1], [t for t in tokens[i + 2:] if t.startswith("--")]))
    named = commands()
    for span in _spans(README):
        first = span.split()[0]
        if first in named:
            found.append((first, [t for t in span.split() if t.startswith("--")]))
    for row in _table_rows():
        command = row[0].strip("`").split()[0]
        found.append((command, re.findall(r"(--[a-z0-9][a-z0-9-]*)", " ".join(row))))
    return found


def test_the_readme_is_a_page():
    lines = README.splitlines()
    assert len(lines) <= MAX_LINES, f"README.md has {len(lines)} lines (at most {MAX_LINES})"


def test_the_first_lines_are_the_two_set_up_commands():
    """CI (.ci/run) runs the first sh block's two lines exactly: install + the main job, the tests."""
    lines = README.splitlines()
    start = lines.index("```sh")
    assert start <= 3, "the set-up block must open the README"
    end = lines.index("```", start + 1)
    install, tests = lines[start + 1:end]
    assert install.startswith("python3.11 -m venv .venv && ") and "pip install" in install
    assert install.rstrip().endswith("umbilical-design design --out out")
    assert tests.startswith(".venv/bin/python -m pytest")


@pytest.mark.parametrize("command", sorted({c for c, _ in _invocations()}))
def test_each_command_named_exists(command):
    assert command in commands(), f"README names `{command}`, not in `umbilical-design --help`: {sorted(commands())}"


@pytest.mark.parametrize("command,flag", sorted({(c, f) for c, fs in _invocations() for f in fs}))
def test_each_flag_named_belongs_to_its_command(command, flag):
    assert command in commands()
    assert flag in flags(command), f"README names `{command} {flag}`; its --help has {sorted(flags(command))}"


def _writes(row: list[str]) -> list[str]:
    return [s for s in _spans(row[2]) if re.fullmatch(r"[\w<>.-]+\.(png|json|csv|toml|html)", s)]


def _table_params():
    for row in _table_rows():
        command = row[0].strip("`").split()[0]
        marks = [pytest.mark.slow] if command in SLOW else []
        yield pytest.param(row, id=command, marks=marks)


@pytest.mark.parametrize("row", list(_table_params()))
def test_each_table_command_writes_what_the_table_says(row, tmp_path, monkeypatch):
    """The row's command, as the table spells it (GAINS, DIR, FILE filled in), writes its files."""
    argv = row[0].strip("`").split()
    command = argv[0]
    assert command in commands()
    gains = tmp_path / "gains.toml"
    shutil.copy(REPO / "examples" / "gains.toml", gains)
    out_dir = tmp_path / "out"
    out_file = tmp_path / {"init": "plant.toml", "report": "report.html", "export": "admittance.yaml"}.get(command, "file")
    fill = {"GAINS": str(gains), "FILE…": str(gains), "DIR": str(out_dir), "HZ": "500", "FILE": str(out_file)}
    if command == "check-gains":
        fill["FILE…"] = str(REPO / "examples" / "gains.toml")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    r = CliRunner().invoke(main, [fill.get(a, a) for a in argv] + CHEAP_ARGS.get(command, []))
    assert r.exit_code in (0, 1), r.output          # a verdict, pass or fail: the files are written either way
    if command == "check-gains":
        assert row[2].startswith("nothing") and not list(tmp_path.glob("out*")), r.output
        return
    names = _writes(row)
    if not names:                                   # one file: the --out FILE of the row
        assert "FILE" in argv and out_file.is_file(), (argv, r.output)
        return
    written = {p.name for p in out_dir.iterdir()} if out_dir.is_dir() else set()
    if "gains.toml" in names and "--gains" not in argv:
        assert (out_dir / "gains.toml").is_file()
    missing = [n for n in names if n != "gains.toml" and n not in written]
    assert not missing, f"`{' '.join(argv)}` did not write {missing}; it wrote {sorted(written)}"
    if command == "certify":
        assert "[certificate]" in gains.read_text()


def _links(text: str) -> list[str]:
    return [t for t in re.findall(r"\]\(([^)\s]+)\)", text) if not re.match(r"[a-z]+:", t)]


@pytest.mark.parametrize("page", ["README.md"] + sorted(f"docs/{p.name}" for p in (REPO / "docs").glob("*.md")))
def test_links_resolve_to_files_in_the_repository(page):
    path = REPO / page
    broken = [t for t in _links(path.read_text(encoding="utf-8"))
              if t.split("#", 1)[0] and not (path.parent / t.split("#", 1)[0]).exists()]
    assert not broken, f"{page}: links to files that do not exist: {broken}"


def test_the_paths_the_readme_names_exist():
    """Repository paths in code spans (examples, docs, scripts); the walk-through's own outputs excepted."""
    paths = [s for s in _spans(README) if re.fullmatch(r"[\w.-]+(/[\w.-]+)+", s)
             and not s.startswith(("out/", "myrig/"))]
    assert paths, "the README names no repository path"
    missing = [p for p in paths if not (REPO / p).exists()]
    assert not missing, missing


def test_no_link_points_outside_the_repository():
    root = REPO.resolve()
    for page in [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]:
        for target in _links(page.read_text(encoding="utf-8")):
            resolved = (page.parent / target.split("#", 1)[0]).resolve()
            assert resolved == root or root in resolved.parents, f"{page.name} links outside the repository: {target}"


def test_the_design_commands_take_plant_and_json():
    """The README: the design commands (the table's rows from design to simulate-docking) take
    --plant FILE and --json, and run with no arguments."""
    names = [row[0].strip("`").split()[0] for row in _table_rows()]
    design_commands = names[names.index("design"):names.index("simulate-docking") + 1]
    assert len(design_commands) >= 5, names
    for command in design_commands:
        assert {"--plant", "--json"} <= flags(command), (command, sorted(flags(command)))
        usage = help_text(command).splitlines()[0]
        assert usage.rstrip().endswith("[OPTIONS]"), usage       # no required argument
