"""numerics.stacks: a stack split over threads gives what one call on the whole stack gives, and
the batched eigenproblems agree with one eigenproblem at a time."""

from __future__ import annotations

import numpy as np
import pytest

from umbilical_design.laws.hydraulic.observer import stationary_covariance
from umbilical_design.numerics import stacks
from umbilical_design.numerics.zoh import expm_taylor, zoh_stack


@pytest.fixture
def two_threads():
    stacks.set_threads(2)
    yield
    stacks.set_threads(None)


def _stable_stack(n_mats: int, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    a = rng.standard_normal((n_mats, n, n))
    return 0.95 * a / np.max(np.abs(np.linalg.eigvals(a)), axis=-1)[:, None, None]


def test_split_eigenvalues_are_the_whole_stacks_and_each_matrix_own(two_threads):
    a = _stable_stack(101, 30, 1)
    split = stacks.eigvals_stack(a)
    assert np.array_equal(split, np.linalg.eigvals(a))          # the same routine on the same numbers
    for k in (0, 50, 100):                                       # one eigenproblem at a time, as a set
        one = np.sort_complex(np.linalg.eigvals(a[k]))
        assert np.max(np.abs(np.sort_complex(split[k]) - one)) <= 1e-12 * np.max(np.abs(one))


def test_a_stack_of_real_spectra_stays_real_and_a_short_stack_is_not_split(two_threads):
    d = np.stack([np.diag(np.arange(1.0, 5.0) * (k + 1)) for k in range(40)])
    assert stacks.eigvals_stack(d).dtype == np.float64
    calls = []
    stacks.map_stack(lambda x: calls.append(len(x)) or x, np.zeros((stacks.MIN_CHUNK, 2, 2)))
    assert calls == [stacks.MIN_CHUNK]


def test_split_covariance_solves_the_lyapunov_equation(two_threads):
    a = _stable_stack(64, 12, 2)
    rng = np.random.default_rng(3)
    b = rng.standard_normal((64, 12, 2))
    q = b @ np.swapaxes(b, -1, -2)
    p = stationary_covariance(a, q)
    stacks.set_threads(1)
    whole = stationary_covariance(a, q)
    # each slice doubles until its own steps are below 1e-16 of its entries: equal to rounding
    assert np.max(np.abs(p - whole)) <= 1e-14 * np.max(np.abs(whole))
    res = p - a @ p @ np.swapaxes(a, -1, -2) - q
    assert np.max(np.abs(res)) <= 1e-12 * np.max(np.abs(p))


def test_one_unstable_matrix_makes_the_split_covariance_inf(two_threads):
    a = _stable_stack(40, 6, 4)
    a[33] *= 1.2 / 0.95
    with np.errstate(over="ignore", invalid="ignore"):        # as check-gains runs it
        p = stationary_covariance(a, np.broadcast_to(np.eye(6), a.shape).copy())
    assert np.all(np.isinf(p))
    # the caller's error handling reaches the thread that has the unstable matrix (the second half)
    with pytest.raises(FloatingPointError), np.errstate(over="raise", invalid="ignore"):
        stationary_covariance(a, np.broadcast_to(np.eye(6), a.shape).copy())


def test_split_exponential_is_scaled_as_the_whole_stack(two_threads):
    rng = np.random.default_rng(5)
    a = rng.standard_normal((48, 8, 8)) * np.linspace(0.1, 40.0, 48)[:, None, None]
    b = rng.standard_normal((48, 8, 2))
    phi, gam = zoh_stack(a, b, 0.01)
    stacks.set_threads(1)
    phi1, gam1 = zoh_stack(a, b, 0.01)
    assert np.array_equal(phi, phi1) and np.array_equal(gam, gam1)


def test_taylor_exponential_by_paterson_stockmeyer_is_the_plain_series():
    """The 14-term series summed in 6 products equals the term-by-term sum (and exp of a
    diagonal matrix)."""
    rng = np.random.default_rng(6)
    x = rng.standard_normal((5, 7, 7)) * 0.06               # ||x|| <= 0.5: no squaring
    term, plain = np.broadcast_to(np.eye(7), x.shape).copy(), np.broadcast_to(np.eye(7), x.shape).copy()
    for k in range(1, 15):
        term = term @ x / k
        plain = plain + term
    assert np.max(np.abs(expm_taylor(x) - plain)) <= 1e-15
    d = np.diag([-3.0, 0.5, 7.0])
    assert np.allclose(expm_taylor(d), np.diag(np.exp([-3.0, 0.5, 7.0])), rtol=1e-13, atol=0.0)


def test_threads_must_be_at_least_one():
    with pytest.raises(ValueError):
        stacks.set_threads(0)


def test_concurrent_computations_keep_their_order_and_the_first_error(two_threads):
    import threading

    names = []

    def work(k):
        def fn():
            names.append(threading.current_thread().name)
            return k * k
        return fn

    assert stacks.concurrently(work(1), work(2), work(3)) == [1, 4, 9]
    assert names.count(threading.current_thread().name) == 1          # the first here, the others pooled

    def bad():
        raise ZeroDivisionError("first")

    with pytest.raises(ZeroDivisionError, match="first"):
        stacks.concurrently(bad, work(4))
    stacks.set_threads(1)
    names.clear()
    assert stacks.concurrently(work(1), work(2)) == [1, 4]
    assert set(names) == {threading.current_thread().name}


def test_the_threads_live_for_one_call(two_threads):
    """A process that forks later (the report's figure workers refuse a multi-threaded one)
    finds no thread left behind."""
    import threading

    before = threading.active_count()
    stacks.eigvals_stack(_stable_stack(40, 5, 7))
    stacks.concurrently(lambda: 1, lambda: 2)
    assert threading.active_count() == before
