"""check-gains' docking part: above the binding that ``verify.docking`` checks in every file, the
checks only the docking simulation's layer can make (``sim.docking_proof``): the stored scenario
and sensors are this tool's, and with ``--full`` the run again. Each file's report says plainly
which was done (``FileReport.docking``)."""

from __future__ import annotations

from dataclasses import replace

NOT_REQUIRED = "not required (--no-coupled: the per-leg criteria only)"


def with_docking(report, *, full: bool, require: bool):
    """``report`` (a ``verify.CheckReport``) with each readable file's docking checks and status."""
    from ..errors import GainFileError
    from ..gainfile import load_gainfile

    files = []
    for f in report.files:
        if f.error is not None:
            files.append(f)
            continue
        try:
            gf = load_gainfile(f.path)
        except GainFileError:           # (changed since it was checked: the report already holds it)
            files.append(f)
            continue
        if gf.docking is None:
            others = [c.name for c in f.checks if not c.ok and not c.name.startswith("docking.")]
            why = (f"the runtime refuses this file (it fails {', '.join(others)}), so it cannot be docked" if others
                   else "run `umbilical-design simulate-docking --gains FILE --write`")
            status = ({"present": False, "re_run": False, "status": f"NOT proven: no [docking] section; {why}"}
                      if require else {"present": False, "re_run": False, "status": NOT_REQUIRED})
            files.append(replace(f, docking=status))
            continue
        from ..sim.docking_proof import docking_checks

        extra, status = docking_checks(gf, full=full)
        files.append(replace(f, checks=f.checks + tuple(extra), docking=status))
    return replace(report, files=tuple(files))
