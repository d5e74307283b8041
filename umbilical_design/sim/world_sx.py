"""The docking world's plant as CasADi functions, compiled once to C and cached.

:func:`build_functions` writes the plant's right-hand side once, symbolically, from the shared
laws (``dynamics.rigid_body_sx`` eq. 14, ``dynamics.chamber_legs`` eqs. 15-18, ``sim.port``,
``sim.docking_device`` with ``impedance.contact``), and builds from it:

- ``step``: one controller tick -- ``substeps`` classical RK4 steps of the state with the valve
  commands held, the spools' exact (matrix-exponential) trajectory at every stage, and the port
  mount's base at every stage from the cubic Hermite curve through its pose and rate at the
  tick's two ends (exact for the target simulator's piecewise-linear waves between their
  corners);
- ``outputs``: what :class:`~umbilical_design.sim.world.DockingWorld` reports at a state (leg
  lengths, rates and forces, the contact and force-plate wrenches, the stored energies, the pins'
  depth and the latch's coordinates).

The plant's numbers are constants of the code, so the C compiler folds them; a SHA-256 of what
the code depends on (the plant's values, the tick, the sub-stepping, the laws' source files,
CasADi's version, the compiler) names the shared library in the cache directory
(``$UMBILICAL_DESIGN_CACHE``, default ``~/.cache/umbilical-design``), built by the system's C
compiler (``$CC``, default ``cc``, ``-O1``) on first use (a few seconds) and written by temporary
file and rename; later worlds of the same plant load it in milliseconds. Without a compiler, or with
``UMBILICAL_DESIGN_NO_COMPILE=1``, CasADi's virtual machine evaluates the same functions (about ten
times slower).

Packing (all float64): step's input [x (45), spool (6), spool rate (6), command (6), base and base
rate at the tick's start (6 + 6) and end (6 + 6), latch (1 + 6)]; its output [x, spool, spool
rate]; outputs' input [x (45), spool (6), base (6), base rate (6), latch (7)].
"""

from __future__ import annotations

import hashlib
import math
import os
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..laws.hydraulic.chamber_legs import ChamberLegs
from ..laws.platform.rigid_body import PlatformDynamics
from ..laws.platform.rigid_body_sx import platform_sx
from ..plant.file import Plant
from .docking_device import DockingDevice
from .port import PortMount
from ..plant.sections.body import inertia_matrix

N_STATE = 45
ACCOUNTS = ("hydraulic_in", "port_work", "compressibility", "valve", "leakage", "friction", "cushion",
            "contact", "mount")
STEP_IN = N_STATE + 6 + 6 + 6 + 24 + 7
STEP_OUT = N_STATE + 12
OUT_IN = N_STATE + 6 + 6 + 6 + 7
# outputs' layout
OUT_FIELDS = (("kinetic", 1), ("potential", 1), ("lengths", 6), ("rates", 6), ("forces", 6), ("wrench", 6),
              ("plate", 6), ("pin_depth", 1), ("face_gap", 1), ("latch_coords", 6), ("qdd", 6),
              ("accel", 3))
OUT_N = sum(n for _, n in OUT_FIELDS)


@dataclass(frozen=True)
class PlantFunctions:
    """The compiled (or virtual-machine) functions and how they were made."""

    step: Any
    outputs: Any
    compiled: bool
    library: str | None


def _valve_zoh(plant: Plant, h: float) -> dict[float, tuple[np.ndarray, np.ndarray]]:
    """Exact discretisation of y'' = w^2 (u - y) - 2 z w y' over fractions of a substep."""
    from scipy.linalg import expm

    w, z = 2.0 * math.pi * plant.valve.natural_frequency_hz, plant.valve.damping_ratio
    a = np.array([[0.0, 1.0], [-w * w, -2.0 * z * w]])
    out = {}
    for frac in (0.5, 1.0):
        m = np.zeros((3, 3))
        m[:2, :2], m[:2, 2] = a * frac * h, np.array([0.0, w * w]) * frac * h
        e = expm(m)
        out[frac] = (e[:2, :2], e[:2, 2])
    return out


def _symbolic_plant(plant: Plant, dyn: PlatformDynamics, legs: ChamberLegs, device: DockingDevice,
                    mount: PortMount):
    """(inputs, state derivative, outputs) as SX expressions."""
    import casadi as ca

    from ..core.casadi_ops import CASADI_OPS as ops

    x = ca.SX.sym("x", N_STATE)
    spool = ca.SX.sym("y", 6)
    base, base_rate = ca.SX.sym("b", 6), ca.SX.sym("bd", 6)
    latch = ca.SX.sym("latch", 7)
    q, qd, p1, p2, port, port_rate = x[0:6], x[6:12], x[12:18], x[18:24], x[24:30], x[30:36]
    sym = platform_sx(dyn, q, qd)
    ld = sym.jacobian @ qd
    lr = legs.rates(sym.lengths, ld, spool, p1, p2, plant.valve.input_max_v, ops=ops)
    dev = device.symbolic(q, qd, port, port_rate, sym.rotation, sym.omega, latch[0], latch[1:7])
    q_mount, mount_loss, base_work = mount.force(port, port_rate, base, base_rate, ops=ops)
    qdd = ca.solve(sym.mass, sym.jacobian.T @ lr.force_n - sym.rest + dev.platform_q)
    port_acc = (dev.port_q + q_mount) / ops.const(mount.mass)
    acc = ca.vertcat(lr.supply_power_w, base_work, lr.compressibility_w, lr.valve_loss_w, lr.leakage_loss_w,
                     lr.friction_loss_w, lr.cushion_loss_w, dev.loss_w, mount_loss)
    xdot = ca.vertcat(qd, qdd, lr.p1_rate_pa_s, lr.p2_rate_pa_s, port_rate, port_acc, acc)
    fluid, cushion = legs.stored_energy_j(sym.lengths, p1, p2, ops=ops)
    port_kin, mount_store = mount.stored_energy_j(port, port_rate, base, ops=ops)
    kinetic = sym.kinetic + port_kin
    potential = sym.potential + fluid + cushion + dev.stored_j + mount_store
    plate, specific = _plate_wrench(plant, device, q, qd, qdd, sym, dev)
    out = ca.vertcat(kinetic, potential, sym.lengths, ld, lr.force_n, dev.wrench, plate, dev.pin_depth_m,
                     dev.face_gap_m, dev.latch_coords, qdd, specific)
    return (x, spool, base, base_rate, latch), xdot, out


def _plate_wrench(plant: Plant, device: DockingDevice, q, qd, qdd, sym, dev):
    """What the force plate measures: the wrench it exerts on the part in front of it (docking
    device and connector), {B}, moment about the plate's origin; Newton-Euler on that part:
    F = m_f (a_f - g) - F_c, M = (r_f - r_p) x m_f (a_f - g) + I_f alpha + omega x I_f omega - M_c;
    and what an accelerometer at the front part's centre of gravity measures, the specific force
    a_f - g in {B} axes ([sensors] front_accelerometer). Returns (wrench, specific force)."""
    import casadi as ca


    b = plant.body
    r, w = sym.rotation, sym.omega
    c = q[:3]
    cog = c + r @ ca.DM(b.front_cog_m)
    plate = c + r @ ca.DM(b.force_plate_m)
    face = c + r @ ca.DM(device.face)
    jac = ca.jacobian(cog, q)
    a_f = jac @ qdd + ca.jtimes(jac @ qd, q, qd)
    alpha = ca.jacobian(w, q) @ qd + ca.jacobian(w, qd) @ qdd
    i_f = r @ ca.DM(inertia_matrix(b.front_inertia_kg_m2)) @ r.T
    specific = a_f - ca.DM(b.gravity_m_s2)
    inertial = b.front_mass_kg * specific
    f_c, m_c = dev.wrench[:3], dev.wrench[3:]
    force = inertial - f_c
    moment = ca.cross(cog - plate, inertial) + i_f @ alpha + ca.cross(w, i_f @ w) - (m_c + ca.cross(face - plate, f_c))
    return ca.vertcat(force, moment), specific


def _hermite(b0, r0, b1, r1, tau: float, dt: float):
    """Cubic Hermite pose and rate at fraction tau of a tick of dt [s]."""
    t2, t3 = tau * tau, tau * tau * tau
    pos = (2 * t3 - 3 * t2 + 1) * b0 + (t3 - 2 * t2 + tau) * dt * r0 + (-2 * t3 + 3 * t2) * b1 + (t3 - t2) * dt * r1
    rate = ((6 * t2 - 6 * tau) * b0 + (-6 * t2 + 6 * tau) * b1) / dt + (3 * t2 - 4 * tau + 1) * r0 + (3 * t2 - 2 * tau) * r1
    return pos, rate


def _step_function(rhs, zoh, dt: float, substeps: int):
    import casadi as ca

    z = ca.MX.sym("in", STEP_IN)
    x, y, yd, u = z[0:45], z[45:51], z[51:57], z[57:63]
    b0, r0, b1, r1 = z[63:69], z[69:75], z[75:81], z[81:87]
    latch = z[87:94]
    h = dt / substeps
    (phi_h, gam_h), (phi_f, gam_f) = zoh[0.5], zoh[1.0]
    for k in range(substeps):
        pa, ra = _hermite(b0, r0, b1, r1, k / substeps, dt)
        pm, rm = _hermite(b0, r0, b1, r1, (k + 0.5) / substeps, dt)
        pb, rb = _hermite(b0, r0, b1, r1, (k + 1.0) / substeps, dt)
        y_half = phi_h[0, 0] * y + phi_h[0, 1] * yd + gam_h[0] * u
        y_end = phi_f[0, 0] * y + phi_f[0, 1] * yd + gam_f[0] * u
        yd_end = phi_f[1, 0] * y + phi_f[1, 1] * yd + gam_f[1] * u
        k1 = rhs(x, y, pa, ra, latch)
        k2 = rhs(x + 0.5 * h * k1, y_half, pm, rm, latch)
        k3 = rhs(x + 0.5 * h * k2, y_half, pm, rm, latch)
        k4 = rhs(x + h * k3, y_end, pb, rb, latch)
        x = x + (h / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)
        y, yd = y_end, yd_end
    return ca.Function("ud_world_step", [z], [ca.vertcat(x, y, yd)])


def cache_dir() -> Path:
    """Where compiled plants are kept (``$UMBILICAL_DESIGN_CACHE`` or ``~/.cache/umbilical-design``)."""
    env = os.environ.get("UMBILICAL_DESIGN_CACHE")
    return Path(env) if env else Path.home() / ".cache" / "umbilical-design"


_SOURCES = ("sim/world_sx.py", "sim/docking_device.py", "sim/port.py", "core/casadi_ops.py", "laws/impedance/contact.py",
            "laws/hydraulic/chamber_legs.py", "laws/platform/rigid_body_sx.py", "laws/platform/rigid_body.py", "laws/hydraulic/valve.py",
            "laws/hydraulic/servo.py", "laws/platform/stewart.py", "core/ops.py")


def _cache_key(plant: Plant, dt_s: float, substeps: int, cc: str) -> str:
    """What the compiled plant depends on: the plant's values, the tick and its sub-stepping, the
    laws' source, CasADi's version and the compiler."""
    import json

    import casadi as ca

    h = hashlib.sha256()
    h.update(json.dumps(plant.to_dict(), sort_keys=True).encode())
    h.update(f"{dt_s!r} {substeps} {ca.__version__} {cc}".encode())
    root = Path(__file__).resolve().parents[1]
    for rel in _SOURCES:
        h.update((root / rel).read_bytes())
    return h.hexdigest()[:32]


def _compiler() -> str | None:
    if os.environ.get("UMBILICAL_DESIGN_NO_COMPILE") == "1":
        return None
    cc = os.environ.get("CC", "cc")
    return cc if shutil.which(cc) is not None else None


def _load(target: Path) -> tuple[Any, Any]:
    import casadi as ca

    return ca.external("ud_world_step", str(target)), ca.external("ud_world_outputs", str(target))


def _compile(funcs, target: Path, cc: str) -> bool:
    """Generate C for ``funcs`` and compile it into ``target`` (temporary file, then rename);
    False when the compiler fails or the cache directory is not writable."""
    import casadi as ca

    with tempfile.TemporaryDirectory() as tmp:
        gen = ca.CodeGenerator("ud_world.c", {"with_header": False})
        for f in funcs:
            gen.add(f)
        gen.generate(tmp + os.sep)
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
            fd, part = tempfile.mkstemp(dir=target.parent, prefix=".ud_world_", suffix=".so")
        except OSError:                        # no writable cache: the virtual machine instead
            return False
        os.close(fd)
        try:
            done = subprocess.run([cc, "-O1", "-fPIC", "-shared", str(Path(tmp, "ud_world.c")), "-o", part, "-lm"],
                                  capture_output=True)
            if done.returncode != 0:
                return False
            os.replace(part, target)
        finally:
            if os.path.exists(part):
                os.unlink(part)
    return True


def build_functions(plant: Plant, *, dt_s: float, substeps: int, dyn: PlatformDynamics, legs: ChamberLegs,
                    device: DockingDevice, mount: PortMount) -> PlantFunctions:
    """The plant's ``step`` and ``outputs`` functions (see the module notes): the cached library
    when there is one for this plant, tick and source, else built (and compiled when a compiler
    works)."""
    import casadi as ca

    cc = _compiler()
    target = cache_dir() / f"ud_world_{_cache_key(plant, dt_s, substeps, cc)}.so" if cc else None
    if target is not None and target.exists():
        step_c, outputs_c = _load(target)
        return PlantFunctions(step=step_c, outputs=outputs_c, compiled=True, library=str(target))
    inputs, xdot, out = _symbolic_plant(plant, dyn, legs, device, mount)
    rhs = ca.Function("ud_world_rhs", list(inputs), [xdot])
    step = _step_function(rhs, _valve_zoh(plant, dt_s / substeps), dt_s, substeps)
    z = ca.SX.sym("z", OUT_IN)
    x, spool, base, base_rate, latch = inputs
    outputs = ca.Function("ud_world_outputs", [z],
                          [ca.substitute(out, ca.vertcat(x, spool, base, base_rate, latch), z)])
    if target is None or not _compile([step, outputs], target, cc):
        return PlantFunctions(step=step, outputs=outputs, compiled=False, library=None)
    step_c, outputs_c = _load(target)
    return PlantFunctions(step=step_c, outputs=outputs_c, compiled=True, library=str(target))


class Caller:
    """A CasADi function of one float64 vector to one, called through its buffer (no conversions:
    a few microseconds a call)."""

    def __init__(self, fn: Any, n_in: int, n_out: int) -> None:
        self.inp = np.zeros(n_in)
        self.out = np.zeros(n_out)
        self._buf, self._eval = fn.buffer()
        self._buf.set_arg(0, memoryview(self.inp))
        self._buf.set_res(0, memoryview(self.out))

    def __call__(self) -> np.ndarray:
        self._eval()
        return self.out
