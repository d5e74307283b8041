"""Monte-Carlo robustness of a gain file over dispersions of the rig and its environment:
the dispersion file, per-sample truth and evaluation, the serial and Dask runners,
the streamed results and their statistics.

Modules: :mod:`.parameters` (what may be dispersed), :mod:`.dispersions` (the file),
:mod:`.sampling` (index-keyed randomness), :mod:`.truth` (the perturbed rig),
:mod:`.criteria` (the evaluation registry), :mod:`.evaluations` and :mod:`.hooks` (what a
sample is judged by), :mod:`.context`, :mod:`.evaluate`, :mod:`.runners`, :mod:`.store`,
:mod:`.stats`, :mod:`.result`, :mod:`.job`. Nothing here imports Dask at import time.
"""
