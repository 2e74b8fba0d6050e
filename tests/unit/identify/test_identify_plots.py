"""mu(v) plots per condition: they run, carry the fitted law, and write a PNG."""

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from judderlab.dyno import synthesize_engagements  # noqa: E402
from judderlab.friction import LinearFriction, PolynomialFriction  # noqa: E402
from judderlab.identify import analyse_record, fit_condition  # noqa: E402
from judderlab.identify.plots import (  # noqa: E402
    ConditionCurve,
    law_label,
    plot_condition,
    plot_conditions,
    save_figure,
)

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _condition(law, n=3, seed=0):
    rec = synthesize_engagements(law, n, torque_noise=0.02, seed=seed)
    p = rec.parameters
    a = analyse_record(rec.time, rec.motor_speed, rec.disc_speed, rec.torque, normal_force=rec.normal_force,
                       outer_radius=p.outer_radius, inner_radius=p.inner_radius, surfaces=p.surfaces)
    return a.points


@pytest.fixture(scope="module")
def curves():
    # F8-like laws of thesis ch. 6 (60 °C: mu' = -0.013 s/m; 250 °C: 0.43 + 0.013 v) and an F6-like polynomial
    out = []
    for name, law, model in (("F8 60 °C", LinearFriction(0.45, -0.013), "linear"),
                             ("F8 250 °C", LinearFriction(0.43, 0.013), "linear"),
                             ("F6 250 °C", PolynomialFriction((0.45, -0.02, 0.0012)), "polynomial")):
        pts = _condition(law)
        cf = fit_condition(pts, model=model)
        params, report = cf.pooled
        g = cf.mean.get("gradient")
        ci = None if g is None else (g - 1.96 * cf.standard_error["gradient"], g + 1.96 * cf.standard_error["gradient"])
        out.append(ConditionCurve(name, pts, params, slope_ci=ci, r2=report.r2))
    return out


def test_single_condition_axes(curves):
    c = curves[0]
    ax = plot_condition(c.points, c.params, condition=c.condition, slope_ci=c.slope_ci, r2=c.r2)
    assert ax.get_title() == "F8 60 °C"
    assert "[m/s]" in ax.get_xlabel()
    line = ax.get_lines()[0]
    v, mu = line.get_data()
    # the drawn line is the fitted law, exactly
    np.testing.assert_allclose(mu, c.params["mu0"] + c.params["gradient"] * v, rtol=0, atol=1e-15)
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("μ' 95 %" in t and "− 0.01" in t for t in texts), texts
    assert any("3 engagements" in t for t in texts)


def test_grid_and_png(tmp_path, curves):
    fig = plot_conditions(curves, ncols=2)
    assert len(fig.axes) == 3  # the 4th grid cell is removed
    assert [ax.get_title() for ax in fig.axes] == [c.condition for c in curves]
    path = save_figure(fig, tmp_path / "mu_v.png")
    data = path.read_bytes()
    assert data[:8] == PNG_MAGIC and len(data) > 10_000
    with pytest.raises(FileExistsError, match="exists"):
        save_figure(fig, path)
    save_figure(fig.axes[0], path, overwrite=True)  # an Axes saves its figure
    with pytest.raises(FileExistsError, match="input record"):
        save_figure(fig, tmp_path / "rec.png", inputs=[tmp_path / "rec.png"], overwrite=True)
    with pytest.raises(ValueError, match="suffix"):
        save_figure(fig, tmp_path / "noformat")


def test_subsampling_keeps_the_count():
    rng = np.random.default_rng(1)
    v = rng.uniform(0, 13, 50_000)
    ax = plot_condition([(v, 0.4 + 0.001 * v)], {"mu0": 0.4, "gradient": 0.001}, max_points=1000)
    assert ax.collections[0].get_offsets().shape == (1000, 2)
    assert "50,000 points" in ax.get_legend().get_texts()[0].get_text()


def test_law_label():
    assert law_label({"mu0": 0.43, "gradient": -0.003}) == "μ = 0.430 − 0.0030 v"
    text = law_label({"coefficients": (0.45, -0.02, 0.0012)}, mu0_ci=(0.44, 0.46), r2=0.9)
    assert text.splitlines() == ["μ = 0.450 − 0.0200 v + 0.0012 v²", "μ0 95 % [0.440, 0.460]", "R² = 0.900"]
