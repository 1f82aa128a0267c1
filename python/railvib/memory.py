"""How a computation's large arrays get their memory: numpy's huge-page advice held off.

On Linux numpy advises the kernel (madvise MADV_HUGEPAGE) to back every array of 4 MB or more
with 2 MB pages. Where the kernel's transparent huge pages are set to defragment on demand for
such regions (``/sys/kernel/mm/transparent_hugepage/defrag`` = ``madvise``, a common
default), a page fault in an advised region with no free huge page stalls on compaction
instead of falling back to small pages (numpy issue 31590). A long train's prediction makes
such arrays fresh each time (the D_lm of 30 coaches: 95 MB, twice; the inverse tables of the
forces: 100 MB, twice), and their first touch is then the stall: measured here, 0.61 s to fill
95 MB with the advice against 0.044 s without, and a 30-coach prediction 6.6 s against 5.4 s
(1 coach: no change; 10 coaches: 3 %).

So a prediction runs without the advice (:func:`without_huge_page_advice`) and restores
numpy's setting after. Only where memory comes from is changed, not a number. Where numpy has
no such switch (not Linux, another numpy) nothing is done.
"""

from __future__ import annotations

import contextlib
import threading

import numpy as np

_lock = threading.Lock()
_depth = 0        # computations inside the block, on any thread
_saved = None     # numpy's setting before the first of them

try:
    _set_advice = np._core.multiarray._set_madvise_hugepage
except AttributeError:  # no such switch in this numpy
    _set_advice = None


@contextlib.contextmanager
def without_huge_page_advice():
    """numpy's huge-page advice off inside the block, numpy's own setting back when the last
    block open on any thread closes (predictions may run side by side on threads)."""
    global _depth, _saved
    if _set_advice is None:
        yield
        return
    with _lock:
        if _depth == 0:
            _saved = _set_advice(False)
        _depth += 1
    try:
        yield
    finally:
        with _lock:
            _depth -= 1
            if _depth == 0:
                _set_advice(_saved)
