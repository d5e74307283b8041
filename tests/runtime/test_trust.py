"""The plant is truth, or the file is signed: the runtime activates a gain file only against the
rig's plant file or under an attestation the gate signed, and refuses every other file in one line."""

from __future__ import annotations

import dataclasses
import shutil

import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from umbilical_design.app.cli import main
from umbilical_design.core.errors import GainFileError
from umbilical_design.core.version import __version__
from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.runtime import Controller
from umbilical_design.verify import attestation as att

from tests.conftest import REPO

GAINS = REPO / "examples" / "gains.toml"
PLANT = REPO / "examples" / "plant.toml"


@pytest.fixture(scope="module")
def signed(tmp_path_factory):
    """A copy of the shipped gain file signed by check-gains --plant --sign, and its key pair."""
    folder = tmp_path_factory.mktemp("signed")
    r = CliRunner().invoke(main, ["keygen", "--out", str(folder / "keys")])
    assert r.exit_code == 0, r.output
    gains = folder / "gains.toml"
    shutil.copy(GAINS, gains)
    r = CliRunner().invoke(main, ["check-gains", "--plant", str(PLANT), "--sign", str(folder / "keys" / "ci.key"),
                                  str(gains)])
    assert r.exit_code == 0, r.output
    assert f"signed: {gains}.att" in r.output
    return gains, folder / "keys" / "ci.pub", folder / "keys" / "ci.key"


def _copy(signed, tmp_path, data: bytes | None = None, attestation: bytes | None = None):
    gains, _, _ = signed
    g = tmp_path / "gains.toml"
    g.write_bytes(gains.read_bytes() if data is None else data)
    (tmp_path / "gains.toml.att").write_bytes(att.attestation_path(gains).read_bytes() if attestation is None
                                              else attestation)
    return g


def test_a_valid_signature_is_accepted(signed):
    gains, pub, _ = signed
    c = Controller.from_gain_file(gains, trusted_keys=[pub])
    assert c.gains.plant_sha256 == load_gainfile(GAINS).plant_sha256
    c = Controller.from_gain_file(gains, trusted_keys=[pub.read_bytes()])         # PEM bytes do as well
    assert c.config.servo_period_s > 0


@pytest.mark.parametrize("bit", [0, 8 * 1000 + 3, -1])
def test_one_flipped_bit_of_the_gain_file_is_refused(signed, tmp_path, bit):
    gains, pub, _ = signed
    data = bytearray(gains.read_bytes())
    data[bit // 8] ^= 1 << (bit % 8)
    g = _copy(signed, tmp_path, data=bytes(data))
    with pytest.raises(att.AttestationError) as err:
        Controller.from_gain_file(g, trusted_keys=[pub])
    assert "changed after it was checked" in str(err.value) and "\n" not in str(err.value)


def test_one_flipped_bit_of_the_attestation_is_refused(signed, tmp_path):
    gains, pub, _ = signed
    doc = att.attestation_path(gains).read_bytes()
    for at in (doc.index(b'"checks": ') + 10, doc.index(b'"signature": "') + 20):
        edited = bytearray(doc)
        edited[at] ^= 1
        g = _copy(signed, tmp_path, attestation=bytes(edited))
        with pytest.raises(att.AttestationError, match="altered after signing|not an attestation|not base64"):
            Controller.from_gain_file(g, trusted_keys=[pub])


def test_a_signature_by_an_untrusted_key_is_refused(signed):
    gains, pub, _ = signed
    _, other = att.generate_key_pair()
    with pytest.raises(att.AttestationError, match="not one of the 1 trusted key"):
        Controller.from_gain_file(gains, trusted_keys=[other])
    assert Controller.from_gain_file(gains, trusted_keys=[other, pub]).gains is not None     # one trusted key suffices


def test_a_missing_attestation_is_refused_in_one_line_saying_what_to_do(signed, tmp_path):
    _, pub, _ = signed
    g = tmp_path / "gains.toml"
    shutil.copy(GAINS, g)
    with pytest.raises(att.AttestationError) as err:
        Controller.from_gain_file(g, trusted_keys=[pub])
    text = str(err.value)
    assert "\n" not in text and f"{g}.att" in text
    assert "check-gains --plant PLANT --sign KEY gains.toml` on the CI" in text and "plant=" in text


def test_another_package_version_is_refused_naming_both(signed, tmp_path, monkeypatch):
    gains, pub, key = signed
    data = gains.read_bytes()
    monkeypatch.setattr(att, "__version__", "0.0.9")
    doc = att.attestation_bytes(data, PLANT.read_bytes(), att.load_private_key(key), checks=1)
    monkeypatch.undo()
    g = _copy(signed, tmp_path, attestation=doc)
    with pytest.raises(att.AttestationError, match=f"signed by umbilical-design 0.0.9, this runtime is {__version__}"):
        Controller.from_gain_file(g, trusted_keys=[pub])


def test_a_signed_verdict_that_is_not_a_pass_is_refused(signed, tmp_path):
    gains, pub, key = signed
    doc = att.attestation_bytes(gains.read_bytes(), PLANT.read_bytes(), att.load_private_key(key), checks=1,
                                verdict="fail")
    g = _copy(signed, tmp_path, attestation=doc)
    with pytest.raises(att.AttestationError, match="signed verdict is 'fail', not 'pass'"):
        Controller.from_gain_file(g, trusted_keys=[pub])


def test_an_attestation_of_another_plant_file_is_refused(signed, tmp_path):
    gains, pub, key = signed
    other_plant = (REPO / "examples" / "section5" / "plant.toml").read_bytes()
    doc = att.attestation_bytes(gains.read_bytes(), other_plant, att.load_private_key(key), checks=1)
    g = _copy(signed, tmp_path, attestation=doc)
    with pytest.raises(GainFileError, match="not the attestation of this file"):
        Controller.from_gain_file(g, trusted_keys=[pub])


def test_neither_plant_nor_attestation_is_refused_saying_what_to_do():
    with pytest.raises(GainFileError) as err:
        Controller.from_gain_file(GAINS)
    text = str(err.value)
    assert "\n" not in text and "plant=" in text and "trusted_keys=" in text and "--sign" in text
    with pytest.raises(GainFileError, match="plant="):
        Controller(load_gainfile(GAINS))
    assert Controller(load_gainfile(GAINS), unverified_for_tests=True).gains is not None     # the tests' way round


def test_the_plant_route_checks_the_file_the_loaded_plant_and_the_plant():
    from umbilical_design.plant.file import load_plant

    gf = load_gainfile(GAINS)
    assert Controller.from_gain_file(GAINS, plant=PLANT).gains == gf
    assert Controller(gf, plant=load_plant(PLANT)).gains == gf
    s5 = REPO / "examples" / "section5" / "plant.toml"
    with pytest.raises(GainFileError, match="provenance.plant_sha256, provenance.plant_contents"):
        Controller.from_gain_file(GAINS, plant=s5)
    with pytest.raises(GainFileError, match="provenance.plant_sha256, provenance.plant_contents"):
        Controller(gf, plant=load_plant(s5))
    moved = dataclasses.replace(gf.plant.vision, camera_position_m=(0.5, 0.0, 0.0))
    with pytest.raises(GainFileError, match="provenance.plant_contents"):
        Controller(gf, plant=dataclasses.replace(gf.plant, vision=moved))


# -- any single-field edit of a signed file is refused --------------------------------------------
def _value_lines(text: str) -> list[int]:
    return [i for i, ln in enumerate(text.splitlines()) if " = " in ln and not ln.lstrip().startswith("#")]


SIGNED_TEXT = GAINS.read_text()
LINES = _value_lines(SIGNED_TEXT)


@st.composite
def single_field_edit(draw):
    """The shipped gain file's text with one ``key = value`` line's value replaced by another."""
    lines = SIGNED_TEXT.splitlines(keepends=True)
    i = draw(st.sampled_from(LINES))
    key, _, old = lines[i].rstrip("\n").partition(" = ")
    new = draw(st.one_of(
        st.floats(allow_nan=False, allow_infinity=False, width=32).map(repr),
        st.integers(-10**6, 10**6).map(str), st.sampled_from(["true", "false"]),
        st.text("abcdef0123456789", min_size=1, max_size=64).map(lambda s: f'"{s}"'),
        st.just(old).map(lambda v: v + "0" if v[-1:].isdigit() else v + " "),   # the last digit's neighbour
    ))
    if new == old:
        new = old + " "
    lines[i] = f"{key} = {new}\n"
    return "".join(lines)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(edited=single_field_edit())
def test_any_single_field_edit_of_a_signed_file_is_refused(signed, tmp_path, edited):
    gains, pub, _ = signed
    assert edited != SIGNED_TEXT
    g = _copy(signed, tmp_path, data=edited.encode())
    with pytest.raises(att.AttestationError, match="changed after it was checked"):
        Controller.from_gain_file(g, trusted_keys=[pub])
