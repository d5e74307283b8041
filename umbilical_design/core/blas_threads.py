"""One BLAS thread for a process that forks workers or does only small matrices, set before
numpy loads (the gate, the design: a command that needs no figure machinery imports this
alone)."""

from __future__ import annotations

import os
import sys

__all__ = ["single_threaded_blas"]


def single_threaded_blas() -> None:
    """Ask numpy's BLAS for one thread, if numpy is not loaded yet: a process that forks
    workers should have no threads (their locks would be copied in whatever state), and the
    matrices of a design (at most 48 x 48) gain nothing from BLAS threads. Call it before
    the first numpy import; the renderer is then best started after the imports it shares
    with its workers (numpy, the plant, the design modules), which a fork copies for free."""
    if "numpy" not in sys.modules:
        for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
            os.environ.setdefault(var, "1")
