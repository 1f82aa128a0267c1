"""railvib's cache folder and its atomic writes (railvib.disk_cache)."""

from __future__ import annotations

from pathlib import Path

import pytest

from railvib import disk_cache


def test_the_folder_follows_the_environment(tmp_path, monkeypatch):
    monkeypatch.setenv("RAILVIB_CACHE_DIR", str(tmp_path))
    assert disk_cache.directory() == tmp_path
    for off in ("off", "", " OFF ", "none", "0"):
        monkeypatch.setenv("RAILVIB_CACHE_DIR", off)
        assert disk_cache.directory() is None
    monkeypatch.delenv("RAILVIB_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert disk_cache.directory() == tmp_path / "xdg" / "railvib"


def test_keys_tell_their_parts_apart():
    assert disk_cache.key("a", "b") == disk_cache.key("a", "b")
    assert len({disk_cache.key("a", "b"), disk_cache.key("ab"), disk_cache.key("b", "a")}) == 3


def test_a_failed_write_leaves_the_old_file_and_nothing_else(tmp_path):
    path = tmp_path / "sub" / "record.json"
    disk_cache.write_atomically(path, lambda stream: stream.write(b"first"))
    assert path.read_bytes() == b"first"

    def broken(stream):
        stream.write(b"half a fi")
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        disk_cache.write_atomically(path, broken)
    assert path.read_bytes() == b"first"
    assert sorted(p.name for p in path.parent.iterdir()) == ["record.json"]
    disk_cache.write_atomically(path, lambda stream: stream.write(b"second"))
    assert path.read_bytes() == b"second" and sorted(Path(p).name for p in path.parent.iterdir()) == ["record.json"]
