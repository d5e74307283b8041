"""Regenerate, or check, the generated blocks of docs/status.md and docs/commands.md.

Every block is captured from a real run on the shipped rig: one `design --out out` (its console
output, and its OUT/design.json, the document `design --json` prints), one `certify` on a small
validation sample, and the cheap commands whose example output docs/commands.md shows. Each block
sits between the comments

    <!-- begin generated: NAME (python scripts/gen_docs.py --write) -->
    <!-- end generated: NAME -->

and the prose around it is hand-written.

    python scripts/gen_docs.py --write    # regenerate the blocks in place
    python scripts/gen_docs.py            # check (CI): exit 1 naming each stale block

The check does not compare text on floats: another machine's runs differ in the last digits.
Text between numbers must match exactly; two numbers match when they differ by at most
REL_TOL of the larger, or, printed with 3 significant digits or more, by at most ULPS unit of
the last digit either prints (a rounding across a digit boundary). Numbers without a decimal
point or exponent, counts among them, match by REL_TOL only. Wall-clock timings are masked out
of both sides before the comparison (TIMINGS).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
import tomllib
from contextlib import contextmanager
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
DOCS = REPO / "docs"
SIG = 4
"""Significant digits of every number status.md formats itself."""
REL_TOL = 5e-3
"""Relative tolerance of the check: a stale figure moves by more than this; a rerun elsewhere by less."""
ULPS = 1
"""Units of the last printed digit by which a number of 3 or more significant digits may differ."""
TIMINGS = (r"simulated in [0-9.]+ s", r"[0-9.]+ ?x (real time|per CPU second|on CPU time)",
           r"tick [0-9.]+ % of it", r"took [0-9.]+ s")
"""Wall-clock figures in the captured outputs: never compared."""
CERTIFY = ("--cheap-samples", "20", "--docking-samples", "1", "--jobs", "1")
"""The validation sample of the status page: 20 cheap samples, 1 docking sample (2 closed-loop runs)."""
BEGIN = "<!-- begin generated: {} (python scripts/gen_docs.py --write) -->"
END = "<!-- end generated: {} -->"
NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


# ---------------------------------------------------------------- tolerant comparison
def _ulp(token: str) -> float:
    """One unit of the last digit ``token`` prints; 0 for an integer without exponent and for a
    number of fewer than 3 significant digits (there one unit is a large relative change)."""
    mantissa, _, exponent = token.lower().lstrip("+-").partition("e")
    if not exponent and "." not in mantissa:
        return 0.0
    decimals = len(mantissa.partition(".")[2])
    if len(mantissa.replace(".", "").lstrip("0")) < 3:
        return 0.0
    return 10.0 ** (int(exponent or 0) - decimals)


def numbers_match(a: str, b: str) -> bool:
    x, y = float(a), float(b)
    return abs(x - y) <= max(REL_TOL * max(abs(x), abs(y)), ULPS * max(_ulp(a), _ulp(b)))


def _mask(text: str) -> str:
    for pattern in TIMINGS:
        text = re.sub(pattern, "<timing>", text)
    return text


def differences(old: str, new: str) -> list[str]:
    """Where ``old`` and ``new`` differ beyond the tolerance (empty: they agree)."""
    out = []
    old_lines, new_lines = _mask(old).splitlines(), _mask(new).splitlines()
    if len(old_lines) != len(new_lines):
        out.append(f"{len(old_lines)} lines, regenerated {len(new_lines)}")
    for i, (p, q) in enumerate(zip(old_lines, new_lines), 1):
        if NUMBER.split(p) != NUMBER.split(q):
            out.append(f"line {i}: text differs:\n    doc: {p}\n    run: {q}")
            continue
        for s, t in zip(NUMBER.findall(p), NUMBER.findall(q)):
            if not numbers_match(s, t):
                out.append(f"line {i}: {s} against {t} (tolerance {REL_TOL:g} relative or {ULPS} unit of the "
                           f"last digit):\n    doc: {p}\n    run: {q}")
                break
    return out


def blocks(text: str) -> dict[str, str]:
    found = {}
    for m in re.finditer(r"<!-- begin generated: (\S+) \(.*?\) -->\n(.*?)<!-- end generated: \1 -->", text, re.S):
        found[m.group(1)] = m.group(2)
    return found


def replace_blocks(text: str, new: dict[str, str]) -> str:
    def sub(m):
        name = m.group(1)
        return f"{BEGIN.format(name)}\n{new[name]}{END.format(name)}" if name in new else m.group(0)
    return re.sub(r"<!-- begin generated: (\S+) \(.*?\) -->\n(.*?)<!-- end generated: \1 -->", sub, text, flags=re.S)


# ---------------------------------------------------------------- formatting
def g(x, digits: int = SIG) -> str:
    """``x`` to ``digits`` significant digits (lists element by element; booleans and text as they are)."""
    if isinstance(x, bool) or x is None or isinstance(x, str):
        return "—" if x is None else str(x)
    if isinstance(x, (list, tuple)):
        return "[" + ", ".join(g(v, digits) for v in x) + "]"
    if isinstance(x, int):
        return str(x)
    return f"{x:.{digits}g}"


def table(header: list[str], rows: list[list]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------- the runs
class Runs:
    """The captured outputs, keyed by block name, and the two JSON documents."""

    def __init__(self):
        self.console: dict[str, str] = {}
        self.design: dict = {}
        self.certificate: dict = {}
        self.seconds = 0.0
        self.timings: dict[str, float] = {}


@contextmanager
def _cwd(path: Path):
    old = os.getcwd()
    os.chdir(path)
    try:
        yield
    finally:
        os.chdir(old)


def _keep(output: str, keep) -> str:
    """The lines of ``output`` a block shows: all, ("head", n), ("tail", n) or ("grep", regex)."""
    lines = output.rstrip("\n").splitlines()
    if keep is None:
        return "\n".join(lines)
    how, arg = keep
    if how == "head":
        return "\n".join(lines[:arg] + ["..."])
    if how == "tail":
        return "\n".join(["..."] + lines[-arg:])
    return "\n".join(["..."] + [ln for ln in lines if re.search(arg, ln)])


# name: (argv shown after `umbilical-design`, the exit status it must give, the lines shown)
COMMANDS = {
    "design": (["design", "--out", "out"], 0, None),
    "check-gains": (["check-gains", "--plant", "examples/plant.toml", "examples/gains.toml", "forged.toml"], 1, None),
    "place-poles": (["place-poles"], 0, None),
    "place-poles-refused": (["place-poles", "--omega-nc-hz", "60"], 1, ("tail", 3)),
    "flow-compensation": (["flow-compensation"], 0, None),
    "flow-compensation-deadband": (["flow-compensation", "--deadband-v", "0.2804"], 0, ("tail", 4)),
    "impedance-check": (["impedance-check"], 0, ("head", 3)),
    "impedance-check-fail": (["impedance-check", "--bd", "300", "--servo", "ideal"], 1, ("grep", r"^FAIL  x:")),
    "simulate-adaptive": (["simulate-adaptive"], 0, None),
    "workspace": (["workspace"], 0, None),
    "report": (["report", "examples/gains.toml", "--plant", "examples/plant.toml", "--out", "report.html"], 0, None),
}
SHOWN_TOGETHER = {"flow-compensation": ["flow-compensation", "flow-compensation-deadband"],
                  "impedance-check": ["impedance-check", "impedance-check-fail"]}
"""Blocks that show two commands in one listing."""


def _forge(src: Path, dst: Path) -> None:
    """The shipped gain file with a forged [adaptive] proof (gamma2 = 130, k_e~(0) = 10 N/m)."""
    import tomli_w

    doc = tomllib.loads(src.read_text())
    doc["adaptive"]["gamma2"] = 130.0
    doc["adaptive"]["k_e_initial"] = 10.0
    dst.write_text(tomli_w.dumps(doc))


SIDE = ("flow-compensation", "flow-compensation-deadband", "report")
"""Commands run in processes of their own, one after the other, beside the in-process ones and
certify: three lanes keep both cores of a CI machine busy."""


def _subprocess(argv: list[str], cwd: Path) -> tuple[int, str, float]:
    """(exit status, stdout and stderr as a terminal shows them, seconds) of one command."""
    t1 = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "umbilical_design.app.cli", *argv], cwd=cwd,
                       env={**os.environ, "MPLBACKEND": "Agg"}, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       text=True)
    return r.returncode, r.stdout, time.perf_counter() - t1


HEARTBEAT = re.compile(r"^(?:\[\d+/\d+\] )?[^:\n]+: \d+ s(?:, [^\n]*)?\n", re.M)
"""A progress heartbeat on a pipe (``core.progress``: the task, its whole seconds, how far it
is): how many a run writes depends on the machine's speed, so the captured output drops them."""


def _shown(name: str, argv: list[str], code: int, expected: int, output: str, keep) -> str:
    if code != expected:
        raise SystemExit(f"gen_docs: `umbilical-design {' '.join(argv)}` exited {code}, expected {expected}:\n{output}")
    output = HEARTBEAT.sub("", output)
    return f"$ umbilical-design {' '.join(argv)}\n{_keep(output, keep)}"


def run_all() -> Runs:
    """Every run, in a temporary folder laid out like the repository's examples."""
    from concurrent.futures import ThreadPoolExecutor

    from click.testing import CliRunner

    from umbilical_design.app.cli import main

    runs, t0 = Runs(), time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="gen_docs_") as tmp, ThreadPoolExecutor(2) as pool:
        root = Path(tmp)
        (root / "examples").mkdir()
        for name in ("plant.toml", "gains.toml"):
            shutil.copy(REPO / "examples" / name, root / "examples" / name)
        _forge(root / "examples" / "gains.toml", root / "forged.toml")
        (root / "certify").mkdir()
        shutil.copy(REPO / "examples" / "gains.toml", root / "certify" / "gains.toml")
        certify_argv = ["certify", "gains.toml", *CERTIFY, "--out", "cert"]
        certify = pool.submit(_subprocess, certify_argv, root / "certify")
        side = pool.submit(lambda: {name: _subprocess(COMMANDS[name][0], root) for name in SIDE})
        try:
            with _cwd(root):
                for name, (argv, code, keep) in COMMANDS.items():
                    if name in SIDE:
                        continue
                    t1 = time.perf_counter()
                    r = CliRunner().invoke(main, argv)
                    runs.timings[name] = time.perf_counter() - t1
                    runs.console[name] = _shown(name, argv, r.exit_code, code, r.output, keep)
                runs.design = json.loads((root / "out" / "design.json").read_text())
            for name, (code, output, seconds) in side.result().items():
                argv, expected, keep = COMMANDS[name]
                runs.timings[name] = seconds
                runs.console[name] = _shown(name, argv, code, expected, output, keep)
            code, output, runs.timings["certify"] = certify.result()
            if code not in (0, 1):
                raise SystemExit(f"gen_docs: certify exited {code}:\n{output}")
            runs.console["certify"] = f"$ umbilical-design {' '.join(certify_argv)}\n{HEARTBEAT.sub('', output).rstrip()}"
            runs.certificate = json.loads((root / "certify" / "cert" / "certificate.json").read_text())
        finally:
            certify.result(), side.result()              # never leave a run writing into the removed folder
    runs.seconds = time.perf_counter() - t0
    return runs


# ---------------------------------------------------------------- the blocks
def _fence(text: str) -> str:
    return f"```\n{text}\n```\n"


def command_blocks(runs: Runs) -> dict[str, str]:
    out = {}
    for name in COMMAND_BLOCKS:
        parts = SHOWN_TOGETHER.get(name, [name])
        out[name] = _fence("\n".join(runs.console[p] for p in parts))
    return out


def _check(doc: dict, name: str) -> dict:
    return next(c for c in doc["check_gains"]["files"][0]["checks"] if c["name"] == name)


STATUS_BLOCKS = ("status-servo", "status-impedance", "status-following", "status-adaptive", "status-docking",
                 "status-gate", "status-certificate")
COMMAND_BLOCKS = tuple(n for n in [*COMMANDS, "certify"] if not any(n in g[1:] for g in SHOWN_TOGETHER.values()))


def status_blocks(runs: Runs) -> dict[str, str]:
    d = runs.design
    pp, imp, ad, dock = d["place_poles"], d["impedance_check"], d["simulate_adaptive"], d["simulate_docking"]
    checks = d["check_gains"]["files"][0]["checks"]
    passed = sum(c["ok"] for c in checks)
    co = pp["coupled"]
    servo = table(["quantity", "value", "requirement"], [
        ["ω_nc [rad/s]", g(pp["omega_nc_rad_s"]), f"≤ {g(pp['omega_nc_max_rad_s'])} (limit: {pp['omega_nc_limit']})"],
        ["k_df [V/m], k_vf [V/(m/s)], k_af [V/(m/s²)]",
         ", ".join(g(pp["gains"][k]) for k in ("k_df", "k_vf", "k_af")), "—"],
        ["−3 dB bandwidth [Hz]", g(pp["bandwidth_rad_s"] / 6.283185307179586), "—"],
        ["step overshoot [%]", g(pp["overshoot_pct"]), "—"],
        ["valve-loop least damping", g(pp["valve_loop"]["min_damping"]), f"≥ {g(pp['valve_loop']['required_min_damping'])}"],
        ["peak valve command, 1 mm step [V]", g(pp["peak_command_v"]), f"≤ {g(pp['input_max_v'])}"],
        [f"coupled least damping, {co['poses']} poses (sampled, observer)", g(co["min_least_damping"]),
         f"≥ {g(co['required_min_damping'])}"],
        ["modal masses [kg]", f"{g(co['modal_mass_range_kg'][0])} … {g(co['modal_mass_range_kg'][1])}",
         f"placed for {g(co['design_mass_kg'])}"],
    ])
    axes = imp["axes"]
    imp_rows = []
    for name, a in axes.items():
        unit = "N s/m" if name in "xyz" else "N m s/rad"
        imp_rows.append([name, f"{g(a['b_d'])} {unit}", g(a["k_d"]), g(a["zeta_d"]), g(a["bound_min_zeta_d"]),
                         "ok" if a["ok"] else "FAIL"])
    impedance = table(["axis", "b_d", "k_d", "ζ_d", "eq. 54 min ζ_d", "contact verdicts"], imp_rows)
    follow = []
    for axis in ("x", "y", "z"):
        c = _check(d, f"following.verdict[{axis}]")
        follow.append([axis, g(c["value"][0] * 1e3), g(c["value"][1]), g(c["limit"][0] * 1e3), g(c["limit"][1]),
                       "ok" if c["ok"] else "FAIL"])
    following = table(["axis", "lag [mm]", "force to follow [N]", "lag limit [mm]", "force budget [N]", "verdict"],
                      follow)
    adaptive = table(["quantity", "value", "requirement"], [
        ["final force [N]", g(ad["final_force_n"]), f"within 1 % of f_r = {g(ad['scenario']['f_r_n'])}"],
        ["settling time (1 %) [s]", g(ad["settling_time_s"]), "—"],
        ["V(0), V(end)", f"{g(ad['lyapunov_initial'])}, {g(ad['lyapunov_final'])}", "V(end) ≤ V(0)"],
    ])
    dock_rows = []
    for c in dock.get("criteria", []):
        value, limit = c["value"], c["limit"]
        if c["name"].startswith("tracking_error") or c["name"] in ("port_path_within_workspace", "pins_captured"):
            value, limit = value * 1e3, limit * 1e3
            c = {**c, "name": c["name"] + " [mm]"}
        elif c["name"] == "peak_contact_force":
            c = {**c, "name": c["name"] + " [N]"}
        dock_rows.append([c["name"], g(value), g(limit), "ok" if c["ok"] else "FAIL"])
    docking = table(["criterion", "value", "limit", "verdict"], dock_rows)
    gate_rows = []
    for name in ("coupled.damping", "coupled.flow_gain", "coupled.reach", "coupled.command_range",
                 "coupled.gravity_load", "coupled.plate_noise", "coupled.plate_loop", "runtime.sampled_loop",
                 "undock.release_strike", "hydraulic.valve_loop_damping", "adaptive.step_gain"):
        c = _check(d, name)
        gate_rows.append([f"`{name}`", g(c["value"]), g(c["limit"]), "ok" if c["ok"] else "FAIL"])
    gate = (f"check-gains on the designed file: **{passed} of {len(checks)} checks pass**. A selection "
            "(values and limits in SI, as `--json` gives them):\n\n"
            + table(["check", "value", "limit", "verdict"], gate_rows))
    return dict(zip(STATUS_BLOCKS, (servo, impedance, following, adaptive, docking, gate,
                                    certificate_block(runs.certificate)), strict=True))


def certificate_block(cert: dict) -> str:
    from umbilical_design.robustness.stats import proportion_interval

    conf = cert["confidence"]
    rows = []
    for part in ("cheap", "docking"):
        p = cert[part]
        lo, hi = proportion_interval(p["failures"], p["samples"], method="clopper-pearson", confidence=conf)
        rows.append([part, p["samples"], p["failures"], f"{g(100 * p['bound'])} %", f"{g(100 * lo)} … {g(100 * hi)} %",
                     f"{g(100 * p['target'])} %", "pass" if p["passed"] else "FAIL"])
    head = (f"Validation sample: seed {cert['seed']}, {cert['cheap']['samples']} cheap samples and "
            f"{cert['docking']['samples']} docking sample(s) (each docking sample is two closed-loop runs), "
            f"confidence {g(100 * conf)} %; verdict **{cert['verdict']}**.\n\n")
    body = table(["part", "samples N", "failures k", f"bound (one-sided {g(100 * conf)} %)",
                  f"two-sided {g(100 * conf)} % interval (Clopper–Pearson)", "target", "verdict"], rows)
    crit = [[part, f"`{c['name']}`", c["failures"], g(c["worst_margin"])]
            for part in ("cheap", "docking") for c in cert[part]["criteria"]]
    return head + body + "\nPer criterion (the least margin in the criterion's SI unit; negative is a failure):\n\n" + table(
        ["part", "criterion", "failures", "least margin"], crit)


# ---------------------------------------------------------------- main
FILES = {"status.md": status_blocks, "commands.md": command_blocks}


def regenerate(runs: Runs) -> dict[Path, dict[str, str]]:
    return {DOCS / name: make(runs) for name, make in FILES.items()}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--write", action="store_true", help="regenerate the blocks in place (default: check)")
    args = ap.parse_args(argv)
    runs = run_all()
    stale = []
    for path, new in regenerate(runs).items():
        text = path.read_text(encoding="utf-8")
        old = blocks(text)
        missing = sorted(set(new) - set(old))
        if args.write:
            if missing:
                print(f"{path.relative_to(REPO)}: no begin/end comments for {', '.join(missing)}", file=sys.stderr)
                return 2
            path.write_text(replace_blocks(text, new), encoding="utf-8")
            continue
        for name in missing:
            stale.append(f"{path.relative_to(REPO)}: block {name} is missing")
        for name in sorted(set(new) & set(old)):
            for d in differences(old[name], new[name]):
                stale.append(f"{path.relative_to(REPO)} [{name}]: {d}")
    print(f"gen_docs: runs took {runs.seconds:.1f} s ("
          + ", ".join(f"{k} {v:.1f} s" for k, v in runs.timings.items()) + ")", file=sys.stderr)
    if stale:
        print("\n".join(stale), file=sys.stderr)
        print("stale generated docs: run `python scripts/gen_docs.py --write`", file=sys.stderr)
        return 1
    print("wrote the generated blocks" if args.write else "generated docs are current")
    return 0


if __name__ == "__main__":
    sys.exit(main())
