"""PCA of R values (judderlab.analysis.pca) against an independent eigen-decomposition.

The explained-variance ratios of standardised data are the eigenvalues of its
correlation matrix over their sum (computed here with numpy.linalg.eigvalsh, independent
of the SVD inside); rtol 1e-10 (both are direct dense linear algebra on a 6 x 4 matrix).
"""

from __future__ import annotations

import numpy as np
import pytest

from judderlab.analysis.pca import RValue, pca_r_values, read_r_values_csv
from judderlab.errors import InputFileError, ModelError

CONDITIONS = ("60C", "150C", "250C", "after-cooling-250C")


def _values(seed=7):
    rng = np.random.default_rng(seed)
    # one judder propensity per material drives every condition (rank one) + small scatter
    propensity = {"F6": 0.02, "F8": 0.15, "F9": 0.06}
    weight = np.array([1.0, 0.4, 0.8, 1.5])
    out = []
    for m, p in propensity.items():
        for src in ("bench", "simulation"):
            for c, w in zip(CONDITIONS, weight):
                out.append(RValue(m, c, src, p * w + rng.normal(0, 0.003)))
    return out


def test_explained_variance_equals_correlation_eigenvalues_and_groups_materials():
    vals = _values()
    res = pca_r_values(vals)
    assert res.variables == sorted(CONDITIONS) and len(res.observations) == 6
    corr = np.corrcoef(res.data, rowvar=False)
    eig = np.sort(np.linalg.eigvalsh(corr))[::-1]
    np.testing.assert_allclose(res.explained_variance_ratio, eig[: res.explained_variance_ratio.size] / eig.sum(),
                               rtol=1e-10, atol=1e-14)
    assert res.explained_variance_ratio[0] > 0.9  # the rank-one structure
    # bench and simulation of one material lie together on PC1, materials apart
    pc1 = {o: s for o, s in zip(res.observations, res.scores[:, 0])}
    spread_within = max(abs(pc1[(m, "bench")] - pc1[(m, "simulation")]) for m in ("F6", "F8", "F9"))
    spread_between = abs(pc1[("F8", "bench")] - pc1[("F6", "bench")])
    assert spread_within < 0.2 * spread_between
    ax = res.plot()
    assert ax.get_xlabel().startswith("PC1")


def test_conditions_missing_somewhere_are_dropped_and_too_little_data_is_an_error():
    vals = [v for v in _values() if not (v.material == "F9" and v.condition == "250C")]
    res = pca_r_values(vals)
    assert res.dropped == ["250C"] and "250C" not in res.variables
    with pytest.raises(ModelError, match=">= 2"):
        pca_r_values([RValue("F8", "60C", "bench", 0.1), RValue("F8", "150C", "bench", 0.05)])


def test_csv_reader(tmp_path):
    p = tmp_path / "bench_measurements.csv"
    p.write_text("# R from the real bench\nmaterial,condition,R_Nms\nF8,60C,0.14\nF8,150C,0.02\n")
    vals = read_r_values_csv(p)
    assert vals == [RValue("F8", "60C", "bench_measurements", 0.14), RValue("F8", "150C", "bench_measurements", 0.02)]
    bad = tmp_path / "bad.csv"
    bad.write_text("material,condition,R\nF8,60C,0.1\n")
    with pytest.raises(InputFileError, match="R_Nms"):
        read_r_values_csv(bad)
    bad.write_text("material,condition,R_Nms\nF8,60C,lots\n")
    with pytest.raises(InputFileError, match="row 2"):
        read_r_values_csv(bad)
