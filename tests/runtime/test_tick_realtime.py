"""The tick in a real-time process: what it leaves on the heap, what the garbage collector sees of
it, and the D(q) refresh's numbers. Counts and bytes, not times (times depend on the machine:
``benchmarks/tick.py`` measures them)."""

from __future__ import annotations

import gc
import tracemalloc
from pathlib import Path

import numpy as np
import pytest

from umbilical_design.gainfile.file import load_gainfile
from umbilical_design.laws.platform.decoupling import LegSpaceDecoupling
from umbilical_design.runtime import Controller, Measurement
from umbilical_design.runtime.phases import Phase
from umbilical_design.sim.reference_plant import ReferencePlant


GAINS = Path(__file__).resolve().parents[2] / "examples" / "gains.toml"


@pytest.fixture(scope="module")
def gains():
    return load_gainfile(GAINS)


def _docking(gains, verified: bool = True):
    """A controller docking against the coupled reference plant's port face (25 mm ahead), and a
    function that runs it ``n`` ticks. (Not the independent-leg test plant: the runtime's D(q) is
    the platform's, and on independent legs an asymmetric mode grows from the last bits of the
    arithmetic -- it docks on numpy 2 only because its rounding keeps the six legs identical.)"""
    c = Controller(gains, plant=gains.plant, force_sensor="contact", unverified_for_tests=not verified)
    plant = ReferencePlant(gains=gains, port_m=c.stewart.home[:3] + np.array([0.025, 0.0, 0.0]))
    m = Measurement()
    k = [0]

    def run(n, tick=None):
        tick = tick or c.tick
        for _ in range(n):
            plant.measure(m)
            m.request = "dock" if k[0] == 10 else ""
            tick(m)
            plant.step(c.cmd.valve_v)
            k[0] += 1
    return c, run


def test_ten_thousand_ticks_leave_nothing_on_the_heap(gains):
    """Docking in steady force control (no phase change, so the transition log does not grow): over
    10^4 ticks -- 1000 D(q) checks, 2000 force samples, 500 vision frames -- tracemalloc's traced
    size and the number of objects the collector tracks come back to what they were. The tracing
    starts before the controller and the plant are built, so a state value replaced during the run
    is counted both ways (the verification at activation skipped: under tracing it costs
    seconds, and the tick is the same). A tick that kept one float per call would leave 240 kB;
    the allowance, 1 kB, is a few objects of numpy's or the interpreter's caches."""
    gc.collect()
    tracemalloc.start()
    try:
        c, run = _docking(gains, verified=False)
        run(1500)                                       # through the approach into the force loop
        assert c.machine.phase == Phase.DOCKING
        gc.collect()
        a, objects_a = tracemalloc.get_traced_memory()[0], len(gc.get_objects())
        run(10_000)
        gc.collect()
        b, objects_b = tracemalloc.get_traced_memory()[0], len(gc.get_objects())
    finally:
        tracemalloc.stop()
    assert c.machine.phase == Phase.DOCKING, c.machine.fault
    assert b - a < 1024, f"the heap grew by {b - a} bytes over 10^4 ticks"
    assert objects_b - objects_a <= 0, f"{objects_b - objects_a} more objects tracked by the collector"


@pytest.mark.skipif(np.lib.NumpyVersion(np.__version__) < "2.0.0",
                    reason="the byte count is numpy 2's: on numpy 1.x tracemalloc's reading around an empty call "
                           "shifts with numpy's own scalar allocations, so the baseline does not cancel")
def test_each_tick_frees_what_it_allocates(gains):
    """Tick by tick (tracemalloc's traced size around each call, less what the same reading
    around an empty call shows): what a tick leaves allocated is its new state values replacing
    the old ones, freed on the next -- so the sum over 1900 ticks stays below one tick's worth
    (the 568 B a tick handles: four 6-float readings and their lists)."""
    c, run = _docking(gains)
    run(1500)
    left = []

    def around(fn):
        def measured(m):
            before = tracemalloc.get_traced_memory()[0]
            fn(m)
            left.append(tracemalloc.get_traced_memory()[0] - before)
        return measured

    tracemalloc.start()
    try:
        run(100, around(c.tick))
        left.clear()
        run(1900, around(lambda m: None))
        empty = sum(left)
        left.clear()
        c2, run2 = _docking(gains, verified=False)
        run2(1500)
        run2(100, around(c2.tick))
        left.clear()
        run2(1900, around(c2.tick))
    finally:
        tracemalloc.stop()
    assert c2.machine.phase == Phase.DOCKING
    assert abs(sum(left) - empty) < 1024, f"{sum(left) - empty} bytes left by 1900 ticks"


def test_after_prepare_realtime_no_collection_starts_inside_a_tick(gains):
    """With the collector's threshold at 1 (a collection at almost every allocation of a tracked
    object), none starts inside a tick once ``prepare_realtime`` ran, and what activation
    made is frozen; the collector is enabled again after each tick. Without it the same run
    collects inside the ticks (the test can fail)."""
    c, run = _docking(gains)
    run(1500)
    inside, starts = [False], []

    def on_gc(phase, info):
        if phase == "start":
            starts.append(inside[0])

    def flagged(m):
        inside[0] = True
        c.tick(m)
        inside[0] = False

    threshold = gc.get_threshold()
    gc.callbacks.append(on_gc)
    try:
        gc.set_threshold(1)
        run(300, flagged)
        without = sum(starts)
        starts.clear()
        frozen = c.prepare_realtime()
        run(300, lambda m: (inside.__setitem__(0, True), c.tick(m), inside.__setitem__(0, False)))
        assert gc.isenabled()
    finally:
        gc.set_threshold(*threshold)
        gc.callbacks.remove(on_gc)
        gc.unfreeze()
    assert without > 0, "the reference run saw no collection inside a tick: the check would prove nothing"
    assert frozen > 10_000
    assert starts and not any(starts), f"{sum(starts)} of {len(starts)} collections started inside a tick"
    assert c.machine.phase == Phase.DOCKING


def test_prepare_realtime_keeps_a_disabled_collector_disabled(gains):
    """A process that runs with the collector off keeps it off (the tick enables only what it
    disabled)."""
    c = Controller(gains, plant=gains.plant, force_sensor="contact")
    c.prepare_realtime()
    gc.disable()
    try:
        c.tick(Measurement())
        assert not gc.isenabled()
    finally:
        gc.enable()
        gc.unfreeze()


def test_the_refresh_computes_the_laws_d_and_its_inverse(gains):
    """The runtime's refresh (M(q) on floats) against the law's own D(q) (``LegSpaceDecoupling.matrix``,
    numpy throughout) at 200 poses over the workspace: within 1e-12 of the largest entry (float
    reassociation; measured about 4e-16), and D^-1 is numpy's inverse of that D bit for bit."""
    c = Controller(gains, plant=gains.plant, force_sensor="contact")
    dec = c.legs.decoupling
    rng = np.random.default_rng(7)
    home = np.array(c.home)
    for _ in range(200):
        pose = (home + rng.uniform(-1, 1, 6) * [0.04, 0.04, 0.04, 0.08, 0.08, 0.08]).tolist()
        assert dec.refresh(pose)
        d, di = np.array(dec.rows), np.array(dec.inv_rows)
        ref = LegSpaceDecoupling.matrix(dec, pose)
        assert np.max(np.abs(d - ref)) <= 1e-12 * np.max(np.abs(ref))
        assert np.array_equal(di, np.linalg.inv(d))
        assert dec.pose_at == pose


def test_the_refresh_keeps_d_where_it_cannot_be_computed(gains):
    """A pose that is no number leaves D and its pose as they were (False)."""
    c = Controller(gains, plant=gains.plant, force_sensor="contact")
    dec = c.legs.decoupling
    assert dec.refresh(list(c.home))
    rows, at = [list(r) for r in dec.rows], list(dec.pose_at)
    assert not dec.refresh([float("nan")] * 6)
    assert dec.rows == rows and dec.pose_at == at
