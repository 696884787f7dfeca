"""The scene classifier's training data is cached on disk under a digest of its inputs."""

from __future__ import annotations

import numpy as np

from tourguide.plugins.grounding import scene


def test_training_data_is_cached_and_a_bad_cache_file_is_recomputed(tmp_path, monkeypatch):
    monkeypatch.setenv("TOURGUIDE_CACHE_DIR", str(tmp_path))
    fresh = scene.cached_training_data(per_room=1, n_procedural=0, seed=7)
    files = list(tmp_path.glob("scene_training_*.npz"))
    assert len(files) == 1
    calls = []
    monkeypatch.setattr(scene, "sample_training_data", lambda *a, **k: calls.append(a))
    again = scene.cached_training_data(per_room=1, n_procedural=0, seed=7)
    assert not calls  # read back, not recomputed
    np.testing.assert_array_equal(again[0], fresh[0])
    np.testing.assert_array_equal(again[1], fresh[1])
    assert again[1].dtype.kind == "U"

    monkeypatch.undo()
    monkeypatch.setenv("TOURGUIDE_CACHE_DIR", str(tmp_path))
    files[0].write_bytes(b"not an npz file")
    redone = scene.cached_training_data(per_room=1, n_procedural=0, seed=7)
    np.testing.assert_array_equal(redone[0], fresh[0])
    # other inputs, other file
    scene.cached_training_data(per_room=1, n_procedural=0, seed=8)
    assert len(list(tmp_path.glob("scene_training_*.npz"))) == 2
