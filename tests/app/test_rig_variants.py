"""Any rig: variants of the shipped rig (one field changed) design, backing off omega_nc, or are
refused with the binding criterion, its value and limit, and a relief whose change, re-run, holds."""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path

import pytest
from click.testing import CliRunner

from umbilical_design.app.cli import main
from umbilical_design.plant.file import load_plant

SHIPPED = Path(__file__).resolve().parents[2] / "examples" / "plant.toml"


def variant(tmp_path: Path, section: str, key: str, value: str) -> Path:
    """The shipped plant file with ``[section] key = value`` (TOML text), written to tmp_path."""
    text = SHIPPED.read_text(encoding="utf-8")
    head = re.search(rf"^\[{re.escape(section)}\]\s*$", text, flags=re.M)
    nxt = re.search(r"^\[", text[head.end():], flags=re.M)
    end = head.end() + nxt.start() if nxt else len(text)
    body, n = re.subn(rf"^{re.escape(key)}\s*=.*$", f"{key} = {value}", text[head.end():end], count=1, flags=re.M)
    assert n == 1, (section, key)
    path = tmp_path / f"{section}-{key}.toml"
    path.write_text(text[:head.end()] + body + text[end:], encoding="utf-8")
    return path


def test_the_variant_helper_changes_one_field(tmp_path):
    lp = load_plant(variant(tmp_path, "supply", "supply_pressure_pa", "21.0e6"))
    base = load_plant(None).plant
    assert lp.plant.supply.supply_pressure_pa == 21.0e6
    assert lp.plant.replace(supply=base.supply) == base


def test_a_stronger_supply_keeps_the_request():
    """21 MPa: omega_h is the same (it does not depend on p_s), the gains and the 1 mm step's
    command fall: the request holds every criterion (measured: the whole design passes, 122/122)."""
    from umbilical_design.app.design_robust.rig import rig_omega

    lp = load_plant(SHIPPED)
    lp = replace(lp, plant=lp.plant.replace(supply=replace(lp.plant.supply, supply_pressure_pa=21.0e6)))
    o = rig_omega(lp)
    assert o.feasible and not o.backed_off


def test_a_docking_statement_is_quoted_whole_on_the_error_line():
    """A safe stop's reason (the runtime's words, longer than a table cell) is not cut."""
    from umbilical_design.sim.docking_criteria import Criterion
    from umbilical_design.sim.docking_text import RunText

    reason = "leg 3 load pressure -1.518e+07 Pa outside +-1.5e+07 Pa"
    text = RunText().failure_text(Criterion("no_safe_stop", False, reason, "no safe stop"))
    assert reason in text and "…" not in text and "..." not in text


def test_a_refusal_longer_than_a_file_error_line_is_printed_whole(monkeypatch, tmp_path):
    """The CLI bounds a file's strings at 600 characters; a failed criterion's line (the tool's
    own words: criterion, value, limit, relief) is printed whole."""
    from umbilical_design.app import pipeline
    from umbilical_design.core.errors import DesignError

    long = "step 1 (place-poles) failed: " + "; ".join(f"relief {i} 1.0 -> 2.0 m (re-run margin -0.5)"
                                                        for i in range(30))
    assert len(long) > 1000

    def refuse(*a, **k):
        raise DesignError(long)

    monkeypatch.setattr(pipeline, "run_design", refuse)
    r = CliRunner().invoke(main, ["design", "--out", str(tmp_path / "o"), "--quiet", "--no-prove-docking"])
    assert r.exit_code == 1
    assert long in r.output and "..." not in r.output


@pytest.mark.slow      # two omega_nc searches on the 217-pose grid (about 10 s each alone)
def test_a_50_mm_bore_is_refused_naming_the_observer_pole_that_designs(tmp_path):
    """50 mm bore (omega_h 159.5 rad/s): no omega_nc down to 0.3 omega_h keeps the sampled coupled
    loop with the plant's observer pole 0.65 (its slowest pole grows: decay rate -6.3 rad/s at
    47.8 rad/s against 4 rad/s); the refusal names it with its value and limit, and the observer
    pole 0.5, which, re-run in the plant file, designs (omega_nc backed off to about 94 rad/s)."""
    from umbilical_design.app.design_robust.rig import rig_omega
    from umbilical_design.core.errors import DesignError

    path = variant(tmp_path, "cylinder", "piston_diameter_m", "0.050")
    with pytest.raises(DesignError) as e:
        rig_omega(load_plant(path))
    msg = str(e.value)
    assert "coupled.decay_rate = " in msg and "≥ 4.00 rad/s" in msg
    assert "runtime.observer_pole 0.65 -> 0.5 designs" in msg
    w = float(re.search(r"observer_pole 0\.65 -> 0\.5 designs \(omega_nc ([0-9.]+) rad/s", msg).group(1))
    # the proposed change, made in the plant file, designs
    both = variant(tmp_path, "cylinder", "piston_diameter_m", "0.050").read_text(encoding="utf-8")
    both = both.replace("observer_pole = 0.65", "observer_pole = 0.5")
    (tmp_path / "both.toml").write_text(both, encoding="utf-8")
    o = rig_omega(load_plant(tmp_path / "both.toml"))
    assert o.feasible and o.backed_off and o.omega_nc_rad_s == pytest.approx(w, abs=0.01)


def _servo(loaded):
    from umbilical_design.design.impedance.stability import ServoTF
    from umbilical_design.design.servo.place import OmegaRequest, run_place_poles

    d = run_place_poles(loaded, OmegaRequest()).design
    s = d.servo
    return ServoTF.three_state(s.omega_h_rad_s, s.zeta_h, s.k_sh, d.k_df, d.k_vf, d.k_af)


def test_the_latched_range_holds_the_rigs_own_mount():
    """The shipped mount as the latched connector feels it (1e6 N/m latch in series with 1e4 N/m:
    9 901 N/m) lies inside [compliance]'s 4e3..2.5e4 N/m: the range is unchanged; a 1e5 N/m mount
    (90 909 N/m felt) widens its top to it."""
    from umbilical_design.design.impedance.latched import axes_from_plant, felt_mount_stiffness

    p = load_plant(None).plant
    assert felt_mount_stiffness(p) == pytest.approx((1e10 / 1.01e6,) * 3, rel=1e-12)
    assert all((a.k_min, a.k_max) == (4.0e3, 2.5e4) for a in axes_from_plant(p))
    d = p.docking
    stiff = p.replace(docking=replace(d, mount_stiffness=(1e5, 1e5, 1e5) + tuple(d.mount_stiffness[3:])))
    assert all(a.k_max == pytest.approx(1e11 / 1.1e6, rel=1e-12) and a.k_min == 4.0e3 for a in axes_from_plant(stiff))


def test_a_stiff_mount_fails_step_2_naming_the_mount_that_relieves_it(tmp_path):
    """A 1e5 N/m port mount: the lateral admittance (60 kg, 800 N s/m) is unstable on it (the
    docking proof measured a 15 kN contact force); step 2 says so with the pole, and the relief's
    mount stiffness, put in the plant file, holds every latched verdict."""
    from umbilical_design.app.design_robust.latched import latched_failure, latched_margin

    path = variant(tmp_path, "docking", "mount_stiffness", "[1.0e5, 1.0e5, 1.0e5, 1.0e4, 1.0e4, 1.0e4]")
    lp = load_plant(path)
    servo = _servo(load_plant(None))             # (the mount does not enter place-poles)
    msg = latched_failure(lp, servo)
    assert msg is not None and "y: the latched loop is unstable at k = 9.091e+04 N/m" in msg
    m = re.search(r"docking\.mount_stiffness\[y, z\] 1e\+05 -> ([0-9.e+]+) N/m \(relieves it\)", msg)
    assert m, msg
    k = float(m.group(1))
    d = lp.plant.docking
    fixed = lp.plant.replace(docking=replace(d, mount_stiffness=(d.mount_stiffness[0], k, k) + tuple(d.mount_stiffness[3:])))
    assert latched_margin(fixed, servo) >= 0.0
    assert latched_failure(load_plant(None), servo) is None          # the shipped rig holds them


def test_the_relief_refines_a_criterion_curving_away_from_its_slope():
    """m(f) = 1 - 2 / f (ln f from the base): the linear step from the slope at f = 1 reaches only
    f = e^0.5 (margin -0.21); the secant steps close it (root at f = 2)."""
    import math

    from umbilical_design.app.design_robust.relief import _secant

    ln_f, got = _secant(lambda f: 1.0 - 2.0 / f, -1.0, 2.0)
    assert got >= 0.0 and math.exp(ln_f) == pytest.approx(2.0, rel=0.02)
    # linear in ln f: the first step is exact, no secant step
    calls = []
    ln_f, got = _secant(lambda f: calls.append(f) or math.log(f / 2.0), math.log(0.5), 1.0)
    assert got == pytest.approx(0.0, abs=1e-12) and len(calls) == 1
