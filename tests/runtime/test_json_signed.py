"""The JSON route runs only a signed document: ``export --format json --plant P --sign KEY --out F``
writes F and F.att together, ``Controller.from_runtime_config_json(F, trusted_keys=[...])``
verifies that exactly these bytes passed the activation's checks, and refuses every other case
in one line (nothing re-verifiable on the rig: the signature is the trust)."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from umbilical_design.app.cli import main
from umbilical_design.runtime import Controller
from umbilical_design.runtime.config_json import JSON_GATE, ConfigDocumentError
from umbilical_design.verify import attestation as att

from tests.conftest import REPO

GAINS = REPO / "examples" / "gains.toml"
PLANT = REPO / "examples" / "plant.toml"


@pytest.fixture(scope="module")
def signed(tmp_path_factory):
    """The shipped gain file exported as JSON and signed, with its key pair."""
    folder = tmp_path_factory.mktemp("json")
    r = CliRunner().invoke(main, ["keygen", "--out", str(folder / "keys")])
    assert r.exit_code == 0, r.output
    out = folder / "runtime.json"
    r = CliRunner().invoke(main, ["export", str(GAINS), "--format", "json", "--plant", str(PLANT),
                                  "--sign", str(folder / "keys" / "ci.key"), "--out", str(out)])
    assert r.exit_code == 0, r.output
    assert f"wrote {out} and its attestation {out}.att" in r.output
    return out, folder / "keys" / "ci.pub", folder / "keys" / "ci.key"


def test_a_signed_document_runs_and_its_attestation_names_the_gate(signed):
    out, pub, _ = signed
    doc = json.loads(att.attestation_path(out).read_text())
    assert doc["payload"]["gate"] == JSON_GATE and doc["payload"]["verdict"] == "pass"
    header = json.loads(out.read_text())["header"]
    assert doc["payload"]["checks"] == header["verification"]["checks_passed"] > 100
    c = Controller.from_runtime_config_json(out, trusted_keys=[pub])
    assert c.gains is None and c.provenance["config_sha256"] == header["config_sha256"]
    plain = Controller.from_runtime_config_json(out, allow_unsigned=True)
    assert plain.config == c.config


def test_an_unsigned_document_is_refused_unless_allowed(signed):
    out, _, _ = signed
    with pytest.raises(ConfigDocumentError) as err:
        Controller.from_runtime_config_json(out)
    msg = str(err.value)
    assert "\n" not in msg and "trusted_keys" in msg and "--sign KEY" in msg and "allow_unsigned=True" in msg


def test_an_edit_with_its_digest_recomputed_is_refused(signed, tmp_path):
    """The digest alone is recomputable by anyone: the signature over the bytes is not."""
    from umbilical_design.runtime.config_json import config_sha256, document_text

    out, pub, _ = signed
    doc = json.loads(out.read_text())
    doc["config"]["k_df"] = doc["config"]["k_df"] * 1.5
    doc["header"]["config_sha256"] = config_sha256(doc["config"])
    edited = tmp_path / "runtime.json"
    edited.write_text(document_text(doc))
    (tmp_path / "runtime.json.att").write_bytes(att.attestation_path(out).read_bytes())
    Controller.from_runtime_config_json(edited, allow_unsigned=True)      # a consistent document...
    with pytest.raises(att.AttestationError, match="changed after it was checked") as err:
        Controller.from_runtime_config_json(edited, trusted_keys=[pub])   # ...but not the one signed
    assert "\n" not in str(err.value) and "--sign KEY" in str(err.value)


def test_a_missing_attestation_an_untrusted_key_and_another_gate_are_refused(signed, tmp_path):
    out, pub, key = signed
    copy = tmp_path / "runtime.json"
    copy.write_bytes(out.read_bytes())
    with pytest.raises(att.AttestationError, match="no attestation") as err:
        Controller.from_runtime_config_json(copy, trusted_keys=[pub])
    assert "export GAINS --format json" in str(err.value) and "plant=" in str(err.value)
    _, other_pub = att.generate_key_pair()
    (tmp_path / "runtime.json.att").write_bytes(att.attestation_path(out).read_bytes())
    with pytest.raises(att.AttestationError, match="not one of the 1 trusted"):
        Controller.from_runtime_config_json(copy, trusted_keys=[other_pub])
    gate_att = att.attestation_bytes(copy.read_bytes(), PLANT.read_bytes(), att.load_private_key(key), checks=124)
    (tmp_path / "runtime.json.att").write_bytes(gate_att)        # check-gains' gate, not the export's
    with pytest.raises(att.AttestationError, match="not of 'export --format json --plant'"):
        Controller.from_runtime_config_json(copy, trusted_keys=[pub])


@pytest.mark.parametrize("args, words", [
    (["--format", "json", "--plant", str(PLANT)], "--sign K: only for --format json with --out"),
    (["--format", "c", "--plant", str(PLANT), "--out", "."], "--sign K: only for --format json with --out"),
])
def test_sign_without_a_json_file_exits_2_in_one_line(args, words):
    r = CliRunner().invoke(main, ["export", str(GAINS), *args, "--sign", "K"])
    assert r.exit_code == 2 and words in r.output and "Traceback" not in r.output


def test_a_bad_key_writes_nothing(tmp_path):
    bad = tmp_path / "bad.key"
    bad.write_text("not a key")
    out = tmp_path / "runtime.json"
    r = CliRunner().invoke(main, ["export", str(GAINS), "--format", "json", "--plant", str(PLANT),
                                  "--sign", str(bad), "--out", str(out)])
    assert r.exit_code == 2 and "Traceback" not in r.output and len(r.output.strip().splitlines()) == 1
    assert not out.exists() and not att.attestation_path(out).exists()
