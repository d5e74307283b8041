"""keygen makes an Ed25519 pair (the private key 0600, never overwritten); check-gains --sign
writes FILE.att only for a file that passes, and only with --plant."""

from __future__ import annotations

import json
import shutil
import stat
import tomllib

import tomli_w
from click.testing import CliRunner

from umbilical_design.app.cli import main
from umbilical_design.verify import attestation as att

from tests.conftest import REPO

GAINS = REPO / "examples" / "gains.toml"
PLANT = REPO / "examples" / "plant.toml"


def _run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def test_keygen_writes_a_pair_the_private_key_0600_and_never_overwrites(tmp_path):
    r = _run("keygen", "--out", tmp_path / "keys")
    assert r.exit_code == 0, r.output
    key, pub = tmp_path / "keys" / "ci.key", tmp_path / "keys" / "ci.pub"
    assert stat.S_IMODE(key.stat().st_mode) == 0o600
    private, public = att.load_private_key(key), att.load_public_key(pub)
    assert private.public_key().public_bytes_raw() == public.public_bytes_raw()
    before = key.read_bytes()
    r = _run("keygen", "--out", tmp_path / "keys")
    assert r.exit_code == 2 and "already exists" in r.output and len(r.output.strip().splitlines()) == 1, r.output
    assert key.read_bytes() == before
    (tmp_path / "only.pub").write_text("x")           # either file there refuses, and nothing is written
    r = _run("keygen", "--out", tmp_path, "--name", "only")
    assert r.exit_code == 2 and not (tmp_path / "only.key").exists()
    r = _run("keygen", "--out", tmp_path, "--name", "../x")
    assert r.exit_code == 2 and "--name" in r.output


def test_sign_needs_plant_and_a_readable_key(tmp_path):
    r = _run("check-gains", "--sign", tmp_path / "none.key", GAINS)
    assert r.exit_code == 2 and "--sign: needs --plant" in r.output, r.output
    r = _run("check-gains", "--plant", PLANT, "--no-coupled", "--sign", tmp_path / "none.key", GAINS)
    assert r.exit_code == 2 and "coupled" in r.output, r.output
    (tmp_path / "bad.key").write_text("not a key\n")
    r = _run("check-gains", "--plant", PLANT, "--sign", tmp_path / "bad.key", GAINS)
    assert r.exit_code == 2 and "--sign" in r.output and len(r.output.strip().splitlines()) == 1, r.output


def test_sign_writes_an_attestation_for_a_passing_file_only(tmp_path):
    assert _run("keygen", "--out", tmp_path).exit_code == 0
    good, bad = tmp_path / "good.toml", tmp_path / "bad.toml"
    shutil.copy(GAINS, good)
    doc = tomllib.loads(GAINS.read_text())
    doc["hydraulic"]["k_vf"] = -doc["hydraulic"]["k_vf"]
    bad.write_text(tomli_w.dumps(doc))
    r = _run("check-gains", "--plant", PLANT, "--sign", tmp_path / "ci.key", "--json", good, bad)
    assert r.exit_code == 1, r.output
    files = {f["path"]: f for f in json.loads(r.stdout)["files"]}
    assert files[str(good)]["signed"]["attestation"] == f"{good}.att"
    assert files[str(bad)]["signed"] == {"attestation": None, "status": "not signed: the file does not pass"}
    assert not (tmp_path / "bad.toml.att").exists()
    doc = json.loads((tmp_path / "good.toml.att").read_text())
    assert set(doc) == {"payload", "public_key_sha256", "signature"}
    assert doc["payload"]["schema"] == att.ATTESTATION_SCHEMA and doc["payload"]["verdict"] == "pass"
    a = att.verify_attestation(good.read_bytes(), [tmp_path / "ci.pub"], gains_path=good)
    assert a.checks == doc["payload"]["checks"] > 100 and a.gate == "check-gains --plant"


def test_without_plant_check_gains_names_the_numbers_it_could_not_check():
    from umbilical_design.verify.unchecked import unchecked_without_plant

    r = _run("check-gains", "--no-coupled", GAINS)
    assert r.exit_code == 0, r.output
    note = r.output.strip().splitlines()[-1]
    assert "plant.vision.{focal_length_px" in note and "connector_face_m" in note and "front_mass_kg" in note
    assert "the runtime activates such a file only" in note
    r = _run("check-gains", "--no-coupled", "--json", GAINS)
    listed = json.loads(r.stdout)["unchecked"]
    assert [u["field"] for u in listed] == [n for n, _ in unchecked_without_plant()] and all(u["why"] for u in listed)
    r = _run("check-gains", "--no-coupled", "--json", "--plant", PLANT, GAINS)
    assert json.loads(r.stdout)["unchecked"] == []
