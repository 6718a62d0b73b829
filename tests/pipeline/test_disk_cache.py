"""The disk cache the viewer keeps between runs (``pipeline.disk_cache``): meshes and
stage results round-trip, unreadable entries count as missing, old entries go."""

from __future__ import annotations

import numpy as np


def test_disk_cache_round_trips_and_forgets_what_it_cannot_read(tmp_path):
    from meshlab_vis.mesh import as_mesh
    from meshlab_vis.pipeline.disk_cache import DiskCache

    cache = DiskCache(tmp_path / "cache", keep=2)
    mesh = as_mesh(np.eye(3), np.array([[0, 1, 2]]), N=np.eye(3))
    assert cache.get_mesh(("a", 1, 2)) is None
    cache.put_mesh(("a", 1, 2), mesh)
    back = cache.get_mesh(("a", 1, 2))
    assert np.array_equal(back.V, mesh.V) and np.array_equal(back.F, mesh.F) and np.array_equal(back.N, mesh.N)
    assert not back.V.flags.writeable  # memory-mapped, read only
    assert cache.get_mesh(("a", 1, 3)) is None  # another file version

    assert not cache.has("bake", ("k", 1)) and cache.get("bake", ("k", 1)) is None
    cache.put("bake", ("k", 1), {"x": np.arange(4)})
    assert cache.has("bake", ("k", 1)) and np.array_equal(cache.get("bake", ("k", 1))["x"], np.arange(4))
    # A truncated entry is missing (and removed), not an error.
    entry = next((tmp_path / "cache").glob("bake-*.pkl"))
    entry.write_bytes(entry.read_bytes()[:10])
    assert cache.get("bake", ("k", 1)) is None and not entry.exists()
    # At most ``keep`` entries per kind, the least recently used go first.
    for i in range(4):
        cache.put("atlas", ("k", i), i)
    assert len(list((tmp_path / "cache").glob("atlas-*.pkl"))) == 2
    assert cache.get("atlas", ("k", 3)) == 3 and cache.get("atlas", ("k", 0)) is None
