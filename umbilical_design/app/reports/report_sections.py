"""The sign-off report's sections as HTML fragments (``reports.html_report`` assembles them).
Every string from a file is escaped; numbers are shown in engineering units
(``core.quantities``)."""

from __future__ import annotations

import hashlib
from html import escape
from typing import Any

from ...verify.criteria import criterion_rows
from ...core.quantities import format_quantity as q

AXES = ("x", "y", "z", "roll", "pitch", "yaw")


def _table(header: list[str], rows: list[list[str]], *, num_from: int = 1, row_class=None,
           widths: list[int] | None = None) -> str:
    head = "".join(f"<th>{escape(h)}</th>" for h in header)
    cols = ("<colgroup>" + "".join(f'<col style="width:{w}%">' for w in widths) + "</colgroup>") if widths else ""
    body = []
    for k, r in enumerate(rows):
        cls = f' class="{row_class[k]}"' if row_class and row_class[k] else ""
        cells = "".join(f'<td class="num">{c}</td>' if i >= num_from else f"<td>{c}</td>" for i, c in enumerate(r))
        body.append(f"<tr{cls}>{cells}</tr>")
    fixed = ' class="fixed"' if widths else ""
    return f"<table{fixed}>{cols}<thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


def verdict_html(fr: Any, plant_note: str) -> str:
    failed = [c for c in fr.checks if not c.ok]
    ok = not failed
    text = (f"check-gains: PASS, {len(fr.checks)} of {len(fr.checks)} criteria hold" if ok else
            f"check-gains: FAIL, {len(failed)} of {len(fr.checks)} criteria fail: "
            + ", ".join(escape(c.name) for c in failed))
    count = ("" if not any(c.name == "docking.rerun" for c in fr.checks) else
             f" The count is that of <code>check-gains --full</code>: the {len(fr.checks) - 1} criteria of "
             "<code>check-gains</code> and <code>docking.rerun</code>, the docking proof re-run for this page.")
    return (f'<p class="verdict {"ok" if ok else "bad"}">{text}.</p>'
            f'<p class="msg">{escape(plant_note)}.{count}</p>')


def rig_html(p: Any) -> str:
    c, v, s, b, r = p.cylinder, p.valve, p.supply, p.body, p.rates
    rows = [["cylinder", f"bore {q(c.piston_diameter_m, 'm')}, rod {q(c.rod_diameter_m, 'm')}, stroke "
             f"{q(c.stroke_m, 'm')}; leg {q(c.retracted_length_m, 'm')} retracted to {q(c.extended_length_m, 'm')}"],
            ["supply", f"{q(s.supply_pressure_pa, 'Pa')} (return {q(s.return_pressure_pa, 'Pa')}); oil bulk modulus "
             f"{q(p.fluid.bulk_modulus_pa, 'Pa')}"],
            ["valve", f"rated flow {q(v.rated_flow_m3_per_s * 60000.0, '1')} L/min at {q(v.rated_pressure_drop_pa, 'Pa')}; "
             f"{q(v.natural_frequency_hz, 'Hz')}, damping {v.damping_ratio:g}; input ±{q(v.input_max_v, 'V')}"],
            ["moving mass", f"platform and payload {q(b.mass_kg, 'kg')} (in front of the force plate "
             f"{q(b.front_mass_kg, 'kg')}); per-leg design mass {q(c.load_mass_kg, 'kg')}"],
            ["loop rates", f"servo {q(r.servo_hz, 'Hz')}, force {q(r.force_hz, 'Hz')}, vision {q(r.vision_hz, 'Hz')}"]]
    return "<h2>Rig</h2><p class=\"msg\">From the gain file's [plant] copy.</p>" + _table(["part", "as designed"], rows, num_from=9)


def gains_html(gf: Any) -> str:
    out = ["<h2>Gains</h2>"]
    h = gf.hydraulic
    if h is not None:
        out.append(f"<p>Three-state servo (eq. 43 corrected), {escape(h.cylinder_model)} cylinder model, "
                   f"{'with' if h.compensated else 'without'} flow compensation, leg law {escape(h.decoupling)}.</p>")
        out.append(_table(["quantity", "value"], [
            ["ω_nc (f_nc)", f"{h.omega_nc_rad_s:.4g} rad/s ({q(h.omega_nc_rad_s, 'rad/s', digits=4)})"],
            ["k_df", f"{h.k_df:.6g} V/m"], ["k_vf", f"{h.k_vf:.6g} V/(m/s)"], ["k_af", f"{h.k_af:.6g} V/(m/s²)"],
            ["ω_h (f_h), ζ_h", f"{h.omega_h_rad_s:.4g} rad/s ({q(h.omega_h_rad_s, 'rad/s', digits=4)}), {h.zeta_h:.4g}"],
            ["bandwidth, overshoot, settling", f"{q(h.bandwidth_rad_s, 'rad/s', digits=4)}, {h.overshoot_pct:.2f} %, "
             f"{q(h.settling_time_s, 's')}"]]))
    im = gf.impedance
    if im is not None:
        rows = [[a, f"{im.mass[i]:.4g}", f"{im.damping[i]:.5g}", f"{im.stiffness[i]:.5g}", f"{im.zeta_d[i]:.3g}",
                 f"{im.stiffness_min[i]:.3g} – {im.stiffness_max[i]:.3g}"] for i, a in enumerate(AXES)]
        out.append("<p>Target impedance per axis (eq. 49; x, y, z in kg, N s/m, N/m; rotations in kg m², "
                   "N m s/rad, N m/rad), proven over the environment range:</p>")
        out.append(_table(["axis", "m_d", "b_d", "k_d", "ζ_d", "k_e range"], rows))
    ad = gf.adaptive
    if ad is not None:
        out.append(f"<p>Adaptive estimator (eqs. 69-82): γ1 = {ad.gamma1:g}, γ2 = {ad.gamma2:g}, k̃_e(0) = "
                   f"{ad.k_e_initial:g} N/m, bounds {ad.stiffness_min:g} – {ad.stiffness_max:g} N/m, f_r = "
                   f"{q(ad.desired_force_n, 'N')}, contact gate {q(ad.contact_gate_n, 'N')}.</p>")
    missing = gf.missing_sections
    if missing:
        out.append(f'<p class="absent">Missing section(s): {escape(", ".join(missing))}.</p>')
    return "\n".join(out)


def criteria_html(checks: Any) -> str:
    rows = criterion_rows(checks)
    cells = [[f"<code>{escape(r.name)}</code><br>{escape(r.label)}<div class=\"msg\">{escape(r.message)}</div>",
              escape(r.value), escape(r.limit), escape(r.margin),
              '<span class="pass">pass</span>' if r.ok else '<span class="failv">FAIL</span>', escape(r.ref)]
             for r in rows]
    return ("<h2>Criteria</h2><p class=\"msg\">Every criterion of the gate (check-gains, as computed by the "
            "verification library for this page), in its order; value and limit in engineering units (mm, N, MPa, "
            "Hz, s, ms; as <code>check-gains --list</code> prints them), margin = how far inside the limit (negative: "
            "outside); criteria with no unit (a count, a text, a flag) are shown as stored.</p>" + _table(["criterion", "value", "limit", "margin", "verdict", "paper"], cells,
                                   row_class=["" if r.ok else "fail" for r in rows], widths=[40, 17, 17, 10, 6, 10]))


def proof_html(gf: Any, status: dict | None, certificate: Any, run_note: str) -> str:
    out = ["<h2>Docking proof and certificate</h2>"]
    d = gf.docking
    if d is None:
        out.append('<p class="absent">No docking proof: the file has no [docking] section.</p>')
    else:
        out.append(_table(["figure of the proof", "value"], [
            ["scenario, seed, sensor", escape(f"{d.scenario} (paper §5.3), seed {d.seed}, {d.force_sensor} sensor")],
            ["converged at", q(d.converged_t_s, "s")], ["latched, inserted, home", escape(f"{d.latched}, {d.inserted}, {d.returned_home}")],
            ["pins' lateral error at chamfer entry", f"{q(d.capture_error_m, 'm')} (capture ≤ {q(d.capture_width_m, 'm')})"],
            ["time to dock; the §5.3 gate held the advance", f"{q(d.time_to_dock_s, 's')}; {q(d.gate_hold_s, 's')}"],
            ["peak contact force", f"{q(d.peak_contact_force_n, 'N')} (criterion ≤ {q(d.force_criterion_n, 'N')})"],
            ["tracking error max y, z", f"{q(d.tracking_error_max_m[0], 'm')}, {q(d.tracking_error_max_m[1], 'm')}"],
            ["tracking error rms y, z", f"{q(d.tracking_error_rms_m[0], 'm')}, {q(d.tracking_error_rms_m[1], 'm')}"],
            ["gate's status", escape(status["status"]) if status else "—"],
            ["this report", escape(run_note)]], num_from=9))
    if isinstance(certificate, dict) and certificate:
        rows = [[escape(str(k)), escape(_short(v))] for k, v in certificate.items()]
        out.append("<p>[certificate] (failure-probability bounds over the dispersions), as the file states it:</p>"
                   + _table(["field", "value"], rows, num_from=9))
    else:
        out.append('<p class="absent">No certificate: the file has no [certificate] section, so no failure-'
                   "probability bound over the dispersions is claimed for it.</p>")
    return "\n".join(out)


def _short(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, list):
        return "[" + ", ".join(_short(x) for x in v) + "]"
    return str(v)


def figures_html(title: str, figures: list, absent: str) -> str:
    if not figures:
        return f'<h2>{escape(title)}</h2><p class="absent">No figure: {escape(absent)}</p>'
    return f"<h2>{escape(title)}</h2>" + "".join(
        f'<figure id="fig-{f.key}">{f.svg}<figcaption>{escape(f.caption)}</figcaption></figure>' for f in figures)


def robustness_html(doc: dict) -> str:
    return ("<h2>Robustness</h2><p class=\"absent\">No robustness data: a gain file holds no Monte-Carlo result. "
            "Run <code>umbilical-design robustness GAINS --out DIR</code> over the rig's dispersions; this page "
            "claims nothing about the design's behaviour away from the nominal plant beyond the ranges the "
            "criteria state.</p>")


def provenance_html(gf: Any, data: bytes, gains_path: str, plant_bytes: bytes | None, plant_path: str | None,
                    version: str, command: str) -> str:
    rows = [["this report", escape(f"umbilical-design {version}"), f"<code>{escape(command or '-')}</code>"],
            ["gain file", f"<code>{escape(gains_path)}</code>", f"SHA-256 <code>{hashlib.sha256(data).hexdigest()}</code>"],
            ["designed from plant", escape(gf.plant_source), f"SHA-256 <code>{escape(gf.plant_sha256)}</code>"],
            ["plant keys left to their defaults", str(len(gf.plant_defaults)),
             escape(", ".join(gf.plant_defaults)) if gf.plant_defaults else "none: the plant file sets every key"]]
    if plant_bytes is not None:
        rows.append(["checked against plant", f"<code>{escape(str(plant_path))}</code>",
                     f"SHA-256 <code>{hashlib.sha256(plant_bytes).hexdigest()}</code>"])
    for name, prov in gf.section_provenance.items():
        rows.append([f"[{escape(name)}]", escape(f"{prov.tool_version}, {prov.created_utc}"),
                     f"<code>{escape(prov.command)}</code>"])
    return ("<h2>Provenance</h2><p class=\"msg\">The criteria and figures on this page were computed by the "
            "command in the first row; each section of the file was written by the command beside it.</p>"
            + _table(["what", "by / from", "digest or command"], rows, num_from=9))


def not_proven_html(gf: Any, fr: Any, plant_path: str | None, doc: dict) -> str:
    from ...verify import BOUNDED, NOT_REVERIFIED

    items = []
    if plant_path is None:
        items.append("The file was checked against its own [plant] copy only (no --plant): a consistent edit of "
                     "[plant] and the sections would pass.")
    if gf.docking is None:
        items.append("Docking: no [docking] section, so the file is not proven to dock.")
    elif fr.docking and not fr.docking.get("re_run"):
        items.append("Docking: the gate checked the stored result's binding, not a re-run field by field "
                     "(check-gains --full does).")
    if not isinstance(doc.get("certificate"), dict):
        items.append("No certificate: no failure-probability bound over the declared dispersions.")
    items.append("No robustness result: nothing about dispersed plants beyond the stated ranges.")
    items.append("The models proven are those the criteria name (linear servo, coupled linearised platform over "
                 "the workspace grid, the docking world of one seed); poses between grid points and seeds other "
                 "than the proof's are not proven.")
    present = set(_fields(doc))
    nr = [(k, why) for k, why in NOT_REVERIFIED.items() if any(f == k or f.startswith(k + ".") for f in present)]
    bd = [(k, why) for k, why in BOUNDED.items() if any(f == k or f.startswith(k + ".") for f in present)]
    html = ["<h2>What this file does not prove</h2><ul>" + "".join(f"<li>{escape(i)}</li>" for i in items) + "</ul>",
            "<p>Fields the gate reads but does not hold to a recomputation:</p>",
            _table(["field", "why"], [[f"<code>{escape(k)}</code>", escape(w)] for k, w in nr], num_from=9),
            "<p>Fields the gate holds to a bound, not an equality (a change inside the bound passes):</p>",
            _table(["field", "bound"], [[f"<code>{escape(k)}</code>", escape(w)] for k, w in bd], num_from=9)]
    return "\n".join(html)


def _fields(doc: Any, prefix: str = "") -> list[str]:
    out = []
    for k, v in doc.items():
        name = f"{prefix}{k}"
        out.extend(_fields(v, name + ".") if isinstance(v, dict) else [name])
    return out


__all__ = ["criteria_html", "figures_html", "gains_html", "not_proven_html", "proof_html", "provenance_html",
           "rig_html", "robustness_html", "verdict_html"]
