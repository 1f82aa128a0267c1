"""numpy's huge-page advice held off inside a prediction (railvib/memory.py)."""

from __future__ import annotations

import threading

import numpy as np
import pytest

import railvib.memory as memory

pytestmark = pytest.mark.skipif(memory._set_advice is None, reason="this numpy has no huge-page switch")


def _advice():
    return np._core.multiarray._get_madvise_hugepage()


def _inside():
    with memory.without_huge_page_advice():
        return _advice()


def test_the_advice_is_off_inside_and_numpys_setting_back_after():
    # Read back from numpy itself: off inside the block, also in a block on another thread,
    # still off here after that block closed, and numpy's own setting back when the last
    # block closes, also after an error.
    before = _advice()
    seen = []
    with memory.without_huge_page_advice():
        seen.append(_advice())
        worker = threading.Thread(target=lambda: seen.append(_inside()))
        worker.start()
        worker.join()
        seen.append(_advice())
    assert seen == [False, False, False] and _advice() == before
    with pytest.raises(RuntimeError):
        with memory.without_huge_page_advice():
            raise RuntimeError
    assert _advice() == before


def test_a_prediction_restores_the_advice(monkeypatch):
    # The prediction's spectra run inside the block (seen from inside), and numpy's setting is
    # back after it.
    import railvib as rv
    import railvib.prediction.spectra as spectra
    before, seen = _advice(), []
    original = spectra._spectra

    def spy(*args, **kwargs):
        seen.append(_advice())
        return original(*args, **kwargs)

    monkeypatch.setattr(spectra, "_spectra", spy)
    model = rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")]),
                          rv.TrackGround(rv.presets.track("sheng2004_heavier"), rv.presets.ground("sheng2004")))
    model.predict(speed=40.0, distances=[5.0], roughness=rv.roughness.preset("combined_default"),
                  bands=rv.ThirdOctaveBands(10.0, 12.5))
    assert seen == [False] and _advice() == before
