"""The k_G tables of moving loads kept on disk between runs.

A tabulated ground (:func:`railvib.ground_under_track` with ``tabulated=True``) builds its
nodes, each an integral across the track width, where moving-load lines first read them: a
few seconds of a first Mk 3 prediction, the same for every run on the same ground. The nodes
depend only on the ground, the contact half-width, the tolerance, the grids and the engine,
so they are saved to ``<cache>/kG-<key>.npz`` and loaded when the same table is made again
(another ``railvib run``, ``railvib paper``, a script): k_G is then not recomputed.

The key is a SHA-256 of all that defines the nodes: the ground (its exact repr: every layer's
parameters), the half-width, the tolerance, the grid ratios and range, the block size, the
railvib version and a hash of the compiled engine (a rebuilt engine starts afresh). A file
that does not match its key, or cannot be read, is ignored with a warning and replaced.

Where: the cache folder of :mod:`railvib.disk_cache` (``$RAILVIB_CACHE_DIR``, else
``~/.cache/railvib``; ``RAILVIB_CACHE_DIR=off`` disables it). Saving happens after each
prediction and at exit, only if nodes were added; a file is written under a temporary name and
renamed, so concurrent runs never read half a file (the last writer's file wins; it holds what
it read).

The rows' kappa-tables. A block of nodes is built from its row's kappa-table (G at that
frequency, ~0.4 ms on the Table 2 ground), which the table keeps while the row has blocks left
to build. A process that loaded the nodes from the file but extends their rows (a study's
worker running other speeds than the case that built the table) would build those kappa-tables
again: the second worker of a 20-case sweep extends 560 of the 840 rows the first case built,
~0.44 ms each (its first case, 0.78 s, took 0.67 s with them loaded). So the case that builds a
table for others (a study's group leader, :func:`save_kappa_tables`) also saves them, to
``<cache>/kG-<key>-kappa-tables.npz`` (~13 kB a row, 11 MB for that sweep's 840 rows), and a
process making the same table loads them with its nodes. A block built on a loaded kappa-table
is the block built on a computed one, bit for bit. They are not saved after every prediction:
most runs extend no row another process needs, and the file is several times the nodes'.
"""

from __future__ import annotations

import atexit
import functools
import hashlib
import warnings
from pathlib import Path
from typing import Optional

import numpy as np

from .. import _core
from .. import disk_cache
from ..disk_cache import directory
from ..version import __version__

#: What the files hold: the centreline displacement H = 1/k_G at the (slowness, omega)
#: nodes, in the table's blocks (their size is in the key).
FORMAT = "H-slowness-blocks-1"
#: Tables registered in this process: key -> [table, nodes when last loaded or saved]; the
#: oldest is saved and let go beyond MAX_TABLES (as railvib.ground.under_track keeps 8 in memory).
_TABLES: dict = {}
MAX_TABLES = 8


@functools.lru_cache(maxsize=1)
def _engine_fingerprint() -> str:
    digest = hashlib.sha256()
    with open(_core.__file__, "rb") as handle:
        for chunk in iter(lambda: handle.read(1 << 20), b""):
            digest.update(chunk)
    return digest.hexdigest()[:16]


def key(ground, half_width: float, tolerance: float, slowness_ratio: float, omega_ratio: float,
        grid_range: dict) -> str:
    """The file key of a table: everything its nodes depend on."""
    parts = (repr(ground), repr(float(half_width)), repr(float(tolerance)), repr(float(slowness_ratio)),
             repr(float(omega_ratio)), repr(sorted((k, float(v)) for k, v in grid_range.items())),
             repr(_core.TabulatedGroundUnderTrack.block_size), FORMAT, __version__, _engine_fingerprint())
    return disk_cache.key(*parts)


def _path(name: str) -> Optional[Path]:
    folder = directory()
    return None if folder is None else folder / f"kG-{name}.npz"


def _read(table, name: str, path: Path) -> None:
    try:
        with np.load(path, allow_pickle=False) as data:
            if str(data["key"]) != name or int(data["blocks"]) != table.block_count:
                raise ValueError("the file's key or table size does not match")
            before = table.nodes_built
            table.load_blocks(index=data["index"], values=data["values"])
            _LOADED[0] += table.nodes_built - before
    except Exception as error:  # a corrupt or foreign file must never stop a prediction
        warnings.warn(f"railvib: ignoring the k_G cache file {path} ({error}); it will be rewritten",
                      RuntimeWarning, stacklevel=3)


#: What the kappa-table files hold: _core.TabulatedGroundUnderTrack.kappa_tables()'s arrays.
KAPPA_FORMAT = "kappa-tables-1"
_KAPPA_FIELDS = ("rows", "panels", "scaled", "evaluations", "scalars", "edges", "coefficients", "errors")


def _kappa_path(name: str) -> Optional[Path]:
    folder = directory()
    return None if folder is None else folder / f"kG-{name}-kappa-tables.npz"


def _read_kappa_tables(table, name: str, path: Path) -> None:
    try:
        with np.load(path, allow_pickle=False) as data:
            if (str(data["key"]) != name or str(data["format"]) != KAPPA_FORMAT
                    or int(data["frequency_nodes"]) != table.frequency_nodes):
                raise ValueError("the file's key, format or table size does not match")
            table.load_kappa_tables(**{field: data[field] for field in _KAPPA_FIELDS})
    except Exception as error:  # as for the nodes: never stops a prediction
        warnings.warn(f"railvib: ignoring the kappa-table cache file {path} ({error}); it will be rewritten",
                      RuntimeWarning, stacklevel=3)


def attach(table, name: str) -> None:
    """Load the saved nodes of table ``name`` (if any) and its rows' kappa-tables (if saved),
    and register it for saving."""
    path = _path(name)
    if path is not None and path.is_file():
        _read(table, name, path)
    kappa_path = _kappa_path(name)
    if kappa_path is not None and kappa_path.is_file():
        _read_kappa_tables(table, name, kappa_path)
    _TABLES[name] = [table, table.nodes_built]
    while len(_TABLES) > MAX_TABLES:
        oldest = next(iter(_TABLES))
        save(oldest)
        _RELEASED[0] += _TABLES[oldest][0].nodes_built
        del _TABLES[oldest]


#: Nodes read from cache files by this process (so that nodes_built counts computed ones only).
_LOADED = [0]
#: Nodes held by the tables let go beyond MAX_TABLES (a soil Monte Carlo: a table per sample),
#: so that nodes_built never falls when one is released.
_RELEASED = [0]


def nodes_built() -> int:
    """The k_G nodes this process computed (not read from a cache file) in the tables it holds:
    how much of a computation went into the table."""
    return int(sum(table.nodes_built for table, _ in _TABLES.values())) + _RELEASED[0] - _LOADED[0]


def save(name: Optional[str] = None) -> None:
    """Save the registered tables (or the one ``name``) that gained nodes since last loaded or
    saved. Never raises: a cache that cannot be written costs time, not results."""
    for table_name, entry in list(_TABLES.items()):
        if name is not None and table_name != name:
            continue
        table, saved = entry
        nodes = table.nodes_built
        path = _path(table_name)
        if path is None or nodes == saved:
            continue
        try:
            if path.is_file():  # keep what another run added meanwhile
                _read(table, table_name, path)
            index, values = table.built_blocks()
            disk_cache.write_atomically(path, lambda stream: np.savez(
                stream, key=np.array(table_name), blocks=np.array(table.block_count), index=index, values=values))
            entry[1] = table.nodes_built
        except OSError as error:
            warnings.warn(f"railvib: could not save the k_G cache {path} ({error})", RuntimeWarning, stacklevel=2)


def snapshot() -> dict:
    """The nodes each registered table holds now, by name (for :func:`save_kappa_tables`)."""
    return {name: entry[0].nodes_built for name, entry in _TABLES.items()}


def save_kappa_tables(since: Optional[dict] = None) -> None:
    """Save the kappa-tables of the registered tables that gained nodes since ``since`` (a
    :func:`snapshot`; all tables if None), for other processes that will extend their rows
    (module text). Never raises."""
    for table_name, (table, _) in list(_TABLES.items()):
        path = _kappa_path(table_name)
        if path is None or (since is not None and since.get(table_name) == table.nodes_built):
            continue
        arrays = table.kappa_tables()
        if arrays["rows"].size == 0:
            continue
        try:
            disk_cache.write_atomically(path, lambda stream: np.savez(
                stream, key=np.array(table_name), format=np.array(KAPPA_FORMAT),
                frequency_nodes=np.array(table.frequency_nodes), **arrays))
        except OSError as error:
            warnings.warn(f"railvib: could not save the kappa-table cache {path} ({error})", RuntimeWarning,
                          stacklevel=2)


atexit.register(save)
