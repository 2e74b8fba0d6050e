"""Scale-out backends and the chunk store, in-process (judderlab.scaleout)."""

from __future__ import annotations

import numpy as np
import pytest

from judderlab.errors import ModelError
from judderlab.scaleout import (
    ChunkStore,
    chunk_bounds,
    chunk_seeds,
    payload_key,
    run_tasks,
)


def square(payload, offset=0.0):
    return {"y": np.asarray(payload, dtype=float) ** 2 + offset}


def test_in_process_results_in_order_with_kwargs():
    results, info = run_tasks(square, [np.arange(3), np.arange(2)], kwargs={"offset": 1.0})
    np.testing.assert_array_equal(results[0]["y"], [1.0, 2.0, 5.0])
    assert info == {"computed": 2, "reused": 0, "backend": "in-process", "tasks": 2}


def test_store_reuses_finished_tasks(tmp_path):
    payloads = [np.arange(k + 1) for k in range(4)]
    keys = [payload_key("t", p) for p in payloads]
    store = ChunkStore(tmp_path)
    seen = []
    run_tasks(square, payloads[:2], keys=keys[:2], store=store, progress=lambda d, n: seen.append((d, n)))
    assert seen == [(0, 2), (1, 2), (2, 2)]
    results, info = run_tasks(square, payloads, keys=keys, store=store)
    assert info["computed"] == 2 and info["reused"] == 2
    np.testing.assert_array_equal(results[3]["y"], np.arange(4.0) ** 2)
    assert sorted(store.keys()) == sorted(keys)
    # no temporary files are left behind (atomic writes)
    assert not [p for p in tmp_path.iterdir() if p.suffix != ".npz"]


def test_unreadable_chunk_is_recomputed(tmp_path):
    store = ChunkStore(tmp_path)
    key = payload_key("x")
    store.path(key).write_bytes(b"not an npz")
    assert store.load(key) is None
    _, info = run_tasks(square, [np.ones(2)], keys=[key], store=store)
    assert info["computed"] == 1 and store.load(key)["y"].tolist() == [1.0, 1.0]


def test_keys_distinguish_contents():
    a = payload_key(np.array([1.0, 2.0]), 0.1)
    assert a == payload_key(np.array([1.0, 2.0]), 0.1)
    assert a != payload_key(np.array([1.0, 2.0 + 1e-15]), 0.1)
    assert a != payload_key(np.array([1.0, 2.0]), 0.1 + 1e-17 * 0 + 1e-16)
    assert a != payload_key(np.array([1, 2]), 0.1)  # dtype counts


def test_chunks_and_seeds():
    assert chunk_bounds(7, 3) == [(0, 3), (3, 6), (6, 7)]
    with pytest.raises(ModelError):
        chunk_bounds(7, 0)
    s1 = [np.random.default_rng(s).random() for s in chunk_seeds(5, 3)]
    s2 = [np.random.default_rng(s).random() for s in chunk_seeds(5, 4)]
    assert s1 == s2[:3] and len(set(s2)) == 4


def test_backend_arguments_are_checked():
    with pytest.raises(ModelError, match="either"):
        run_tasks(square, [1], scheduler="tcp://127.0.0.1:1", workers=2)
    with pytest.raises(ModelError, match="scheduler address"):
        run_tasks(square, [1], scheduler="localhost")
    with pytest.raises(ModelError, match="task keys"):
        run_tasks(square, [1], store=ChunkStore("."))
