"""The cores a computation uses (railvib/cores.py): the prediction's linear algebra runs numpy's
BLAS on one thread (its own threads do the parallel work), and leaves the BLAS as it was."""

from __future__ import annotations

import pytest
from threadpoolctl import threadpool_info

import railvib as rv
from railvib.cores import available_cores, one_blas_thread


def _blas_threads() -> int:
    return max((lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"), default=1)


def test_available_cores_is_at_least_one():
    assert available_cores() >= 1


def test_one_blas_thread_inside_and_restored_after():
    before = _blas_threads()
    with one_blas_thread():
        assert _blas_threads() == 1
        with one_blas_thread():            # nested: still one, and the outer limit survives the inner exit
            assert _blas_threads() == 1
        assert _blas_threads() == 1
    assert _blas_threads() == before


def test_the_prediction_runs_its_linear_algebra_on_one_blas_thread(monkeypatch):
    """Seen from inside the prediction (the wheel-rail force solves): one BLAS thread. With a
    BLAS thread per core, thin products of the axle count against thousands of nodes ran
    7x slower on two busy cores (a 10-coach prediction 32 s against 4.6 s)."""
    before = _blas_threads()
    if before == 1:
        pytest.skip("numpy's BLAS runs on one thread here already (one core, or a limit set outside)")
    seen = []
    original = rv.TrainModel.observation_force_rule

    def spy(self, *args, **kwargs):
        seen.append(_blas_threads())
        return original(self, *args, **kwargs)

    monkeypatch.setattr(rv.TrainModel, "observation_force_rule", spy)
    model = rv.TrainModel(rv.Train([rv.presets.vehicle("mk3")]),
                          rv.TrackGround(rv.presets.track("sheng2004_heavier"), rv.presets.ground("sheng2004")))
    model.predict(speed=30.0, distances=[10.0], roughness=rv.roughness.preset("combined_default"), bands=(10, 12.5))
    assert seen and set(seen) == {1}
    assert _blas_threads() == before
