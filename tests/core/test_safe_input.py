"""Inputs bounded before they are read: regular files only, a size
cap, TOML that cannot hang or recurse, one-line escaped errors, one bad file never stops a
multi-file report."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
from click.testing import CliRunner

from umbilical_design.app.cli import main
from umbilical_design.core.errors import MAX_LINE, ParameterError
from umbilical_design.plant.file import parse_plant_bytes, shipped_plant_bytes
from umbilical_design.core.safe_input import MAX_FILE_BYTES, MAX_KEY_PARTS, InputRefused, loads_toml, read_regular_file
from umbilical_design.verify import check_files

from tests.conftest import REPO

UD = [sys.executable, "-m", "umbilical_design.app.cli"]


def run(*args):
    return CliRunner().invoke(main, list(args))


def _one_line(text: str) -> str:
    lines = [ln for ln in text.splitlines() if ln.strip()]
    assert len(lines) == 1, text
    assert "Traceback" not in text
    return lines[0]


@pytest.mark.parametrize("argv", [["place-poles", "--plant", "{fifo}"],
                                  ["check-gains", "{fifo}"],
                                  ["check-gains", "--plant", "{fifo}", "examples/gains.toml"],
                                  ["impedance-check", "--gains", "{fifo}"]])
def test_a_fifo_is_refused_without_blocking(tmp_path, argv):
    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)
    args = [a.format(fifo=fifo) for a in argv]
    # no writer ever opens the FIFO: a blocking open would hang until the timeout
    proc = subprocess.run(UD + args, capture_output=True, text=True, timeout=60, cwd=REPO)
    assert proc.returncode == 2, proc.stderr + proc.stdout
    assert "FIFO" in proc.stdout + proc.stderr


@pytest.mark.parametrize("path,kind", [("/dev/zero", "character device"), ("/dev/null", "character device")])
def test_devices_are_refused(path, kind):
    r = run("place-poles", "--plant", path)
    assert r.exit_code == 2
    assert kind in _one_line(r.output)
    with pytest.raises(InputRefused, match=kind):
        read_regular_file(path)


def test_a_directory_is_refused(tmp_path):
    with pytest.raises(InputRefused, match="a directory"):
        read_regular_file(tmp_path)


def test_size_cap(tmp_path):
    big = tmp_path / "big.toml"
    big.write_bytes(shipped_plant_bytes() + b"#" * (MAX_FILE_BYTES + 1))
    r = run("place-poles", "--plant", str(big))
    assert r.exit_code == 2 and f"at most {MAX_FILE_BYTES} bytes" in _one_line(r.output)
    r = run("check-gains", str(big))
    assert r.exit_code == 2 and "at most" in r.output


def test_long_dotted_keys_are_refused_before_parsing():
    """98 kB of one dotted key: tomllib checks each prefix against the others (quadratic, ~30 s
    here); the pre-scan refuses it by its number of parts, linearly."""
    for text in ("x." * 49_000 + "y = 1\n", "x . " * 24_000 + "y = 1\n", '"a".' * 24_000 + "y = 1\n"):
        assert len(text) > 95_000
        with pytest.raises(InputRefused, match=f"more than {MAX_KEY_PARTS} parts"):
            loads_toml(text.encode())
    # the real files pass the pre-scan
    loads_toml(shipped_plant_bytes())
    loads_toml((REPO / "examples" / "gains.toml").read_bytes())


@pytest.mark.parametrize("text,match", [
    ("a = " + "[" * 5000 + "]" * 5000 + "\n", "nested too deeply"),
    ("a = " + "{b = " * 3000 + "1" + "}" * 3000 + "\n", "nested too deeply"),
    ("a = 1" + "0" * 5000 + "\n", "too long to read"),
    ("a = [1, 2\n", "not valid TOML"),
    (b"\xff\xfe".decode("latin-1"), "not UTF-8"),
])
def test_nesting_overflow_and_garbage_are_one_line(text, match):
    data = text.encode("latin-1") if text.startswith("\xff") else text.encode()
    with pytest.raises(ParameterError) as exc:
        parse_plant_bytes(data, source="p.toml")
    assert match in str(exc.value) and "\n" not in str(exc.value)


def test_an_integer_beyond_float_range_names_the_key():
    text = shipped_plant_bytes().decode().replace("stroke_m = 0.392", "stroke_m = " + "9" * 400)
    with pytest.raises(ParameterError) as exc:
        parse_plant_bytes(text.encode())
    assert str(exc.value).startswith("cylinder.stroke_m = an integer of ")


def test_control_characters_are_escaped_and_lines_capped():
    doc = shipped_plant_bytes().decode().replace('schema = "umbilical-plant/1"',
                                                 'schema = "\\u001b[2J\\u202e' + "z" * 5000 + '"')
    with pytest.raises(ParameterError) as exc:
        parse_plant_bytes(doc.encode())
    msg = str(exc.value)
    assert "\x1b" not in msg and "\u202e" not in msg and "\\x1b" in msg
    assert len(msg) <= MAX_LINE


def test_one_bad_file_never_stops_a_multi_file_report(tmp_path):
    good = str(REPO / "examples" / "gains.toml")
    slow = tmp_path / "dotted.toml"
    slow.write_text("x." * 49_000 + "y = 1\n")
    deep = tmp_path / "deep.toml"
    deep.write_text("a = " + "[" * 5000 + "]" * 5000 + "\n")
    fifo = tmp_path / "fifo.toml"
    os.mkfifo(fifo)
    paths = [good, str(slow), str(deep), str(fifo), str(tmp_path / "missing.toml"), good]
    for jobs in (1, 2):
        report = check_files(paths, jobs=jobs)
        assert [f.path for f in report.files] == paths
        assert [f.ok for f in report.files] == [True, False, False, False, False, True]
        assert report.exit_code == 2
        for f in report.files[1:5]:
            assert f.error is not None and "\n" not in f.error and f.path in f.error
