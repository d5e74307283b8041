"""verify_gainfile: every criterion of one parsed gain file."""

from __future__ import annotations

import hashlib

from ..core.errors import ParameterError
from ..gainfile.file import DESIGN_SECTIONS, GainFile
from ..core.safe_input import parse_toml_input
from ..plant.file import OPTIONAL_SECTIONS, Plant, plant_and_defaults
from .adaptive import verify_adaptive
from .checks import Check, Checks
from .docking import verify_docking
from .hydraulic import verify_hydraulic
from .impedance import verify_impedance
from .operating import verify_geometry, verify_limits_rates, verify_runtime
from .undock import verify_undock


def verify_gainfile(gf: GainFile, *, plant_file: tuple[bytes, str] | None = None,
                    coupled: bool = True, require_docking: bool = True) -> list[Check]:
    """Every criterion of a parsed gain file: check-gains' and the runtime's activation's, one
    function for both (``runtime.activation``). ``plant_file`` = (bytes, path) also checks the
    provenance SHA-256 and that the plant file still says what the file's copy says;
    ``coupled`` (default True: the runtime runs only gains proven on the platform) re-runs the
    gains on the coupled platform over the workspace (``verify.coupled``); False leaves out
    that proof (per-leg criteria only). A [docking] section's binding is always checked
    (``verify.docking``: its digests, seal, scenario, sensors and figures); ``require_docking``
    (the default, the gate's and the runtime's) fails a file without one, False accepts it
    (``--allow-unproven``; the docking simulation, which runs the runtime to make the proof)."""
    c = Checks()
    missing = gf.missing_sections
    c.add("sections.complete", not missing, missing, list(DESIGN_SECTIONS),
          "all design sections present" if not missing else
          "missing section(s): " + ", ".join(f"[{m}]" for m in missing) + "; rerun `umbilical-design design`")
    if plant_file is not None:
        data, path = plant_file
        sha = hashlib.sha256(data).hexdigest()
        c.add("provenance.plant_sha256", sha == gf.plant_sha256, sha, gf.plant_sha256,
              f"{path} has SHA-256 {sha[:12]}..., the gain file was designed from {gf.plant_sha256[:12]}...")
        try:
            given: Plant | None
            doc = parse_toml_input(data, source=path)
            given, defaulted = plant_and_defaults(doc, source=path)
        except ParameterError as exc:
            given = None
            c.add("provenance.plant_contents", False, str(exc), "a valid plant file", f"{path}: {exc}")
        if given is not None:
            c.add("provenance.plant_contents", given == gf.plant, path, "[plant] copy",
                  "the plant file says what the gain file's copy says" if given == gf.plant
                  else f"{path} differs from the gain file's [plant] copy")
            # a file without the record may predate it: then only whole optional sections may be left out
            legacy = not gf.plant_defaults and all(k.split(".")[0] in OPTIONAL_SECTIONS
                                                   and k.split(".")[0] not in doc for k in defaulted)
            same = tuple(defaulted) == gf.plant_defaults or legacy
            c.add("provenance.plant_defaults", same, len(defaulted), len(gf.plant_defaults),
                  (f"the {len(defaulted)} plant key(s) the file leaves to their defaults are the ones recorded"
                   if not legacy or not defaulted else f"no record: the plant file leaves out only whole optional "
                   f"section(s) ({len(defaulted)} keys), as plant files did before the record")
                  if same else f"{path} leaves {len(defaulted)} key(s) to their defaults, the gain file records "
                  f"{len(gf.plant_defaults)}: {sorted(set(defaulted) ^ set(gf.plant_defaults))[:3]}")
    if gf.hydraulic is not None:
        verify_hydraulic(gf, c)
    if gf.impedance is not None:
        verify_impedance(gf, c)
    if gf.adaptive is not None:
        verify_adaptive(gf, c)
    verify_limits_rates(gf, c)
    if gf.runtime is not None:
        verify_runtime(gf, c)
    verify_geometry(gf, c)
    verify_undock(gf, c)                          # [plant.compliance] undock_* (runtime.undock)
    verify_docking(gf, c, require=require_docking)
    if coupled and gf.hydraulic is not None:      # the coupled platform (eq. 14), verify.coupled
        from .coupled import coupled_checks
        from .noise import noise_checks
        from .compensation_deadband import deadband_checks
        from .plate_loop import plate_loop_checks
        from .flow_gain import flow_gain_check
        from ..numerics.stacks import concurrently
        proof = coupled_checks(gf)            # the workspace proof, which the others read
        flow, rest = concurrently(lambda: flow_gain_check(gf),
                                  lambda: [*noise_checks(gf), *deadband_checks(gf), *plate_loop_checks(gf)])
        for r in [*proof, flow, *rest]:
            c.add(r.name, r.ok, r.value, r.limit, r.message)
    return c.items


