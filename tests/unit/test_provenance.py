"""File hashes and JSON-plain values (judderlab.provenance), against hashlib and json."""

import hashlib
import json
import math

import numpy as np

from judderlab.provenance import plain, sha256_of


def test_sha256_of_equals_hashlib_on_a_file_larger_than_one_block(tmp_path):
    data = np.random.default_rng(1).bytes(3 * (1 << 20) + 17)  # spans four 1 MiB reads
    path = tmp_path / "rec.bin"
    path.write_bytes(data)
    assert sha256_of(path) == hashlib.sha256(data).hexdigest()
    empty = tmp_path / "empty"
    empty.write_bytes(b"")
    assert sha256_of(empty) == hashlib.sha256(b"").hexdigest()


def test_plain_values_serialise_and_drop_non_finite():
    values = [np.bool_(True), np.int64(3), np.float32(0.5), np.float64(math.nan), -math.inf, "x", None]
    out = [plain(v) for v in values]
    assert out == [True, 3, 0.5, None, None, "x", None]
    assert [type(v) for v in out[:3]] == [bool, int, float]
    json.dumps(out, allow_nan=False)
