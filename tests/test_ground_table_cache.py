"""The k_G tables kept on disk between runs (railvib.ground.table_cache)."""

from __future__ import annotations

import numpy as np
import pytest

import railvib as rv
from railvib.ground import table_cache as cache
from railvib.ground import under_track

BETA = np.array([0.8, 0.8001, 2.5])
OMEGA = 2 * np.pi * np.array([20.0, 20.01, 31.0])


def _fresh_table(ground, half_width):
    """A new table object (not the in-memory shared one), attached to the cache as railvib does."""
    return under_track._shared_table.__wrapped__(ground, half_width, 1e-5, 1.025, 1.0 + 0.1 / 12)


@pytest.fixture
def folder(tmp_path, monkeypatch):
    monkeypatch.setenv("RAILVIB_CACHE_DIR", str(tmp_path))
    return tmp_path


def test_saved_nodes_are_loaded_by_the_next_table_unchanged(folder):
    ground = rv.presets.ground("sheng2004")
    first = _fresh_table(ground, 1.05)
    k_first = first.stiffness(beta=BETA, omega=OMEGA)
    built = first.nodes_built
    assert built > 0
    cache.save()
    name = under_track._table_key(ground, 1.05, 1e-5, 1.025, 1.0 + 0.1 / 12)
    assert (folder / f"kG-{name}.npz").is_file()
    second = _fresh_table(ground, 1.05)
    assert second.nodes_built == built            # loaded, nothing computed
    # the same nodes give bit-identical interpolated values
    assert np.array_equal(second.stiffness(beta=BETA, omega=OMEGA), k_first)
    assert second.nodes_built == built


def test_the_key_holds_everything_the_nodes_depend_on():
    ground = rv.presets.ground("sheng2004")
    other = rv.LayeredGround(layers=ground.layers, halfspace=rv.HalfSpace(
        young_modulus=ground.halfspace.young_modulus * 1.001, poisson_ratio=ground.halfspace.poisson_ratio,
        density=ground.halfspace.density, loss_factor=ground.halfspace.loss_factor))
    args = (1.35, 1e-5, 1.025, 1.0 + 0.1 / 12, under_track.TABLE_RANGE)
    reference = cache.key(ground, *args)
    assert cache.key(ground, *args) == reference
    assert cache.key(other, *args) != reference
    assert cache.key(ground, 1.3, *args[1:]) != reference
    assert cache.key(ground, 1.35, 1e-4, *args[2:]) != reference
    assert cache.key(ground, *args[:4], dict(under_track.TABLE_RANGE, wavenumber_max=50.0)) != reference


def test_a_corrupt_file_is_ignored_with_a_warning_and_replaced(folder):
    ground = rv.presets.ground("sheng2004")
    name = under_track._table_key(ground, 1.07, 1e-5, 1.025, 1.0 + 0.1 / 12)
    (folder / f"kG-{name}.npz").write_bytes(b"not a numpy file")
    with pytest.warns(RuntimeWarning, match="ignoring the k_G cache file"):
        table = _fresh_table(ground, 1.07)
    assert table.nodes_built == 0
    k = table.stiffness(beta=BETA, omega=OMEGA)
    assert np.all(np.isfinite(k))
    with pytest.warns(RuntimeWarning, match="ignoring the k_G cache file"):
        cache.save()                                # reads the bad file once more, then replaces it
    assert _fresh_table(ground, 1.07).nodes_built == table.nodes_built


def test_kappa_tables_saved_for_other_processes_give_the_same_blocks(folder):
    """A table that loads another's nodes and extends their rows (a study's second worker) takes
    the rows' kappa-tables from the file save_kappa_tables wrote, and builds from them the blocks
    the first table builds, bit for bit, as does one that computes the kappa-tables again."""
    ground = rv.presets.ground("sheng2004")
    first = _fresh_table(ground, 1.05)
    first.stiffness(beta=BETA, omega=OMEGA)
    cache.save()
    name = under_track._table_key(ground, 1.05, 1e-5, 1.025, 1.0 + 0.1 / 12)
    kappa_file = folder / f"kG-{name}-kappa-tables.npz"
    assert not kappa_file.exists()                        # not saved with every prediction
    before = cache.snapshot()
    cache.save_kappa_tables(since=before)
    assert not kappa_file.exists()                        # nothing gained since the snapshot
    cache.save_kappa_tables()
    rows = first.kappa_tables()["rows"]
    assert kappa_file.is_file() and rows.size > 0
    second = _fresh_table(ground, 1.05)                   # loads the nodes and the kappa-tables
    assert np.array_equal(second.kappa_tables()["rows"], rows)
    kappa_file.unlink()
    third = _fresh_table(ground, 1.05)                    # loads the nodes only
    assert third.kappa_tables()["rows"].size == 0
    beta = BETA * 3.0                                     # the same rows, other blocks
    expected = first.stiffness(beta=beta, omega=OMEGA)
    assert np.array_equal(second.stiffness(beta=beta, omega=OMEGA), expected)
    assert np.array_equal(third.stiffness(beta=beta, omega=OMEGA), expected)
    assert second.nodes_built == third.nodes_built == first.nodes_built


def test_a_corrupt_kappa_table_file_is_ignored_with_a_warning(folder):
    ground = rv.presets.ground("sheng2004")
    first = _fresh_table(ground, 1.07)
    k = first.stiffness(beta=BETA, omega=OMEGA)
    cache.save()
    cache.save_kappa_tables()
    name = under_track._table_key(ground, 1.07, 1e-5, 1.025, 1.0 + 0.1 / 12)
    kappa_file = folder / f"kG-{name}-kappa-tables.npz"
    with np.load(kappa_file) as data:
        arrays = {field: data[field] for field in data.files}
    damaged = dict(arrays, edges=arrays["edges"][:-1])  # one edge short: not the tables' arrays
    for content in (b"not a numpy file", damaged):
        if isinstance(content, bytes):
            kappa_file.write_bytes(content)
        else:
            np.savez(kappa_file, **content)
        with pytest.warns(RuntimeWarning, match="ignoring the kappa-table cache file"):
            table = _fresh_table(ground, 1.07)
        assert table.kappa_tables()["rows"].size == 0
        assert np.array_equal(table.stiffness(beta=BETA * 3.0, omega=OMEGA),
                              first.stiffness(beta=BETA * 3.0, omega=OMEGA))
    assert np.array_equal(table.stiffness(beta=BETA, omega=OMEGA), k)


def test_blocks_from_elsewhere_are_rejected_by_the_engine():
    table = _fresh_table(rv.presets.ground("sheng2004"), 1.09)
    width = table.block_size
    with pytest.raises(ValueError, match="out of range"):
        table.load_blocks(index=np.array([table.block_count]), values=np.zeros((1, width), complex))
    with pytest.raises(ValueError, match="finite"):
        table.load_blocks(index=np.array([0]), values=np.full((1, width), np.nan, complex))
    with pytest.raises(ValueError, match="block_size"):
        table.load_blocks(index=np.array([0]), values=np.zeros((1, width + 1), complex))


def test_disabled_cache_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.setenv("RAILVIB_CACHE_DIR", "off")
    assert cache.directory() is None
    table = _fresh_table(rv.presets.ground("sheng2004"), 1.11)
    table.stiffness(beta=BETA, omega=OMEGA)
    cache.save()
    assert not any(tmp_path.iterdir())


_WRITER = """
import sys, numpy as np, railvib as rv
from railvib.ground import table_cache as cache, under_track
ground = rv.presets.ground("sheng2004")
table = under_track._shared_table.__wrapped__(ground, 1.35, 1e-5, 1.025, 1.0 + 0.1 / 12)
seed = int(sys.argv[1])
for round in range(3):  # add nodes and save, three times, while the other writers do the same
    beta = np.array([0.8, 0.8001, 2.5]) * (1.0 + 0.2 * seed + 0.05 * round)
    table.stiffness(beta=beta, omega=2 * np.pi * np.array([20.0, 20.01, 31.0]))
    cache.save()
"""


def test_concurrent_writers_leave_a_whole_file_that_loads_unchanged(folder):
    """Four processes save the same table at once, three times each: every file a reader sees
    is whole (os.replace of a file written under a name unique to its writer), nothing is
    left behind, and what it holds reloads to the values computed afresh."""
    import subprocess
    import sys
    import warnings
    ground = rv.presets.ground("sheng2004")
    name = under_track._table_key(ground, 1.35, 1e-5, 1.025, 1.0 + 0.1 / 12)
    path = folder / f"kG-{name}.npz"
    writers = [subprocess.Popen([sys.executable, "-c", _WRITER, str(k)]) for k in range(4)]
    reads = 0
    while any(w.poll() is None for w in writers):
        if path.is_file():
            with np.load(path, allow_pickle=False) as data:   # never half a file
                assert str(data["key"]) == name
                reads += 1
    assert all(w.wait() == 0 for w in writers)
    assert not [p for p in folder.iterdir() if p.name.endswith(".tmp.npz")]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        loaded = _fresh_table(ground, 1.35)
    assert loaded.nodes_built > 0
    beta, omega = BETA, OMEGA
    with np.load(path, allow_pickle=False) as data:
        assert int(data["blocks"]) == loaded.block_count
    fresh = under_track._shared_table.__wrapped__(ground, 1.35, 1e-5, 1.025, 1.0 + 0.1 / 12)
    assert np.array_equal(loaded.stiffness(beta=beta, omega=omega), fresh.stiffness(beta=beta, omega=omega))


def test_the_nodes_a_process_built_never_fall_when_a_table_is_let_go(monkeypatch):
    from railvib.ground import table_cache

    class Built:                                   # a table with a fixed count of nodes built
        def __init__(self, nodes):
            self.nodes_built = nodes

    monkeypatch.setenv("RAILVIB_CACHE_DIR", "off")
    monkeypatch.setattr(table_cache, "_TABLES", {})
    monkeypatch.setattr(table_cache, "_RELEASED", [0])
    monkeypatch.setattr(table_cache, "_LOADED", [0])
    for k in range(table_cache.MAX_TABLES + 3):    # 3 tables let go on the way
        table_cache.attach(Built(10), f"table-{k}")
    assert len(table_cache._TABLES) == table_cache.MAX_TABLES
    assert table_cache.nodes_built() == 10 * (table_cache.MAX_TABLES + 3)
