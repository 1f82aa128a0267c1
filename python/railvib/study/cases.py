"""One case of a study computed, and every finished case kept on disk.

:func:`compute_case` is what a Dask worker (or the serial loop) runs: it rebuilds the model
from the case's resolved inputs alone (a scenario document, no shared state), predicts with
the worker's threads (one by default: the worker process is the unit of parallelism; the
numbers do not depend on the thread count either) and returns plain numpy arrays.

:class:`CaseStore` keeps each result in ``<folder>/cases/<digest>.npz``, written to a unique
temporary name and renamed (``os.replace`` is atomic), so a study killed at any moment leaves
only whole files; the file holds the digest of the inputs it was computed from, and a file
whose name or content does not match is ignored and recomputed.
"""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path
from typing import Optional

import numpy as np

#: The arrays a case returns (and its file holds), each (receivers, bands) but passby_time.
LEVELS = ("level_total", "level_quasistatic", "level_dynamic",
          "exposure_total", "exposure_quasistatic", "exposure_dynamic")


def compute_case(inputs: dict, after=None, threads: int = 1, share_table: bool = False) -> dict:
    """The prediction of one case (its resolved inputs, :class:`railvib.study.Case`).

    ``after`` is ignored: it is the result of another case of the same ground, passed so that
    the scheduler runs this case after that one, where its k_G table already is. threads:
    the prediction's threads (the results do not depend on it). share_table: other processes
    will extend the k_G table this case builds (a group leader's followers on other workers):
    its rows' kappa-tables are saved beside its nodes (:func:`railvib.ground.table_cache.
    save_kappa_tables`), so that they do not build them again.
    Returns the LEVELS arrays, passby_time [s], seconds spent and the worker's process id.
    """
    from ..scenario import parse_scenario
    from ..third_octave_bands import ThirdOctaveBands
    from ..vehicle.train_model import TrainModel

    from ..ground import table_cache

    start, cpu, nodes = time.perf_counter(), time.process_time(), table_cache.nodes_built()
    began, tables = time.time(), table_cache.snapshot()
    scenario = parse_scenario(inputs["scenario"], source="<study case>")
    model = TrainModel(scenario.build_train(), scenario.build_track_ground())
    speed = float(scenario.speeds[0])
    prediction = model.predict(speed=speed, distances=list(scenario.distances),
                               roughness=scenario.build_roughness(), bands=ThirdOctaveBands(*scenario.outputs.bands),
                               reference_velocity=scenario.outputs.reference_velocity,
                               passby_time=scenario.passby_time(speed), threads=threads, **inputs["settings"])
    if share_table:
        table_cache.save_kappa_tables(since=tables)
    out = {name: np.asarray(getattr(prediction, name), dtype=float) for name in LEVELS}
    out["passby_time"] = np.float64(prediction.passby_time)
    out["band_centres"] = np.asarray(prediction.band_centres, dtype=float)
    out["seconds"] = time.perf_counter() - start
    out["cpu_seconds"] = time.process_time() - cpu
    out["table_nodes"] = table_cache.nodes_built() - nodes
    out["began"], out["ended"] = began, time.time()
    out["pid"] = os.getpid()
    return out


#: What a case returns about its own run (kept in the study's records, not in its file).
RECORD = ("seconds", "cpu_seconds", "table_nodes", "began", "ended", "pid")


class CaseStore:
    """Finished cases of a study on disk: ``<folder>/cases/<digest>.npz``."""

    def __init__(self, folder):
        self.folder = Path(folder) / "cases"

    def path(self, digest: str) -> Path:
        return self.folder / f"{digest}.npz"

    def load(self, digest: str) -> Optional[dict]:
        """The stored result of the case ``digest``, or None (absent, unreadable or not this case)."""
        path = self.path(digest)
        if not path.is_file():
            return None
        try:
            with np.load(path, allow_pickle=False) as data:
                if str(data["digest"]) != digest:
                    return None
                return {name: data[name] for name in data.files if name != "digest"}
        except Exception:  # a damaged file is recomputed, never trusted
            return None

    def save(self, digest: str, result: dict) -> Path:
        """Write one result atomically (a unique temporary file in the same folder, then os.replace)."""
        self.folder.mkdir(parents=True, exist_ok=True)
        arrays = {name: np.asarray(value) for name, value in result.items() if name not in RECORD}
        handle, temporary = tempfile.mkstemp(prefix=f".{digest}.", suffix=".tmp", dir=self.folder)
        try:
            with os.fdopen(handle, "wb") as stream:
                np.savez(stream, digest=np.array(digest), **arrays)
                stream.flush()
                os.fsync(stream.fileno())
            os.replace(temporary, self.path(digest))
        except BaseException:
            Path(temporary).unlink(missing_ok=True)
            raise
        return self.path(digest)

    def finished(self, digests) -> set:
        """Which of ``digests`` have a readable stored result."""
        return {d for d in digests if self.load(d) is not None}
