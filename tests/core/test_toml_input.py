"""One strict TOML loader (``safe_input.load_toml_input``) for the plant file and the dispersion
file: the same refusals, each one line naming the option and path (unreadable) or the file (not
bounded TOML), with what the file is; exit 2 at the CLI."""

from __future__ import annotations

import hashlib
import os

import pytest
from click.testing import CliRunner

from umbilical_design.app.cli import main
from umbilical_design.core.errors import ParameterError
from umbilical_design.plant.file import load_plant, shipped_plant_bytes
from umbilical_design.robustness.dispersions import load_dispersions, shipped_dispersion_bytes
from umbilical_design.core.safe_input import MAX_FILE_BYTES, load_toml_input

from tests.conftest import REPO

LOADERS = [(load_plant, "--plant", "a plant or gain file", shipped_plant_bytes),
           (load_dispersions, "--dispersions", "a dispersion file", shipped_dispersion_bytes)]


def _bad_files(tmp_path, shipped: bytes) -> dict:
    big = tmp_path / "big.toml"
    big.write_bytes(shipped + b"#" * (MAX_FILE_BYTES + 1))
    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)
    broken = tmp_path / "broken.toml"
    broken.write_bytes(b"schema = [1, 2\n")
    latin = tmp_path / "latin.toml"
    latin.write_bytes(b'description = "\xe9"\n')
    return {"big": big, "fifo": fifo, "dir": tmp_path, "broken": broken, "latin": latin}


@pytest.mark.parametrize("loader,option,kind,shipped", LOADERS)
def test_both_callers_refuse_the_same_inputs_with_one_line_naming_the_file(tmp_path, loader, option, kind, shipped):
    bad = _bad_files(tmp_path, shipped())
    expected = {"big": (f"{option} = '{bad['big']}': is {bad['big'].stat().st_size} bytes; {kind} is at most "
                        f"{MAX_FILE_BYTES} bytes"),
                "fifo": f"{option} = '{bad['fifo']}': is a FIFO (named pipe), not a regular file",
                "dir": f"{option} = '{bad['dir']}': is a directory, not a regular file",
                "broken": f"{bad['broken']}: is not valid TOML (",
                "latin": f"{bad['latin']}: is not UTF-8 text (byte 15)"}
    for name, path in bad.items():
        with pytest.raises(ParameterError) as info:
            loader(path)
        msg = str(info.value)
        assert "\n" not in msg and msg.startswith(expected[name]), (name, msg)


@pytest.mark.parametrize("loader,option,kind,shipped", LOADERS)
def test_the_shipped_file_and_its_example_copy_load_alike(loader, option, kind, shipped):
    name = "plant.toml" if option == "--plant" else "dispersions.toml"
    a, b = loader(None), loader(REPO / "examples" / name)
    assert a.sha256 == b.sha256 and a.source.startswith("<shipped") and b.source.endswith(name)


def test_the_loader_returns_the_document_bytes_and_their_hash(tmp_path):
    p = tmp_path / "x.toml"
    p.write_bytes(b"a = 1\n")
    src = load_toml_input(p, option="--x", shipped="data/rig.toml", shipped_source="<x>")
    assert src.doc == {"a": 1} and src.data == b"a = 1\n" and src.source == str(p)
    assert src.sha256 == hashlib.sha256(b"a = 1\n").hexdigest()


@pytest.mark.parametrize("argv", [["place-poles", "--plant", "{broken}"],
                                  ["robustness", "examples/gains.toml", "--dispersions", "{broken}", "--jobs", "1"],
                                  ["robustness", "examples/gains.toml", "--dispersions", "{big}", "--jobs", "1"]])
def test_cli_exit_2_and_one_line(tmp_path, argv, monkeypatch):
    monkeypatch.chdir(REPO)
    bad = _bad_files(tmp_path, shipped_dispersion_bytes())
    r = CliRunner().invoke(main, [a.format(**bad) for a in argv])
    lines = [ln for ln in r.output.splitlines() if ln.strip()]
    assert r.exit_code == 2 and len(lines) == 1 and "Traceback" not in r.output, r.output
    assert ("not valid TOML" if "{broken}" in argv else "a dispersion file is at most") in lines[0]


@pytest.mark.parametrize("loader,option,kind,shipped", LOADERS)
def test_a_long_path_is_named_whole(tmp_path, loader, option, kind, shipped):
    deep = tmp_path / ("d" * 40) / ("e" * 40)      # past the 80 characters a string from a file is cut to
    deep.mkdir(parents=True)
    path = deep / "missing.toml"
    with pytest.raises(ParameterError) as info:
        loader(path)
    msg = str(info.value)
    assert "\n" not in msg and msg.startswith(f"{option} = '{path}': cannot be read"), msg
