"""The back-analysis chart draws what the fit says (panels, interval, open ends) and refuses bad input."""

import matplotlib.pyplot as plt
import numpy as np
import pytest

from cavefrag.charts import backanalysis


def fit(**change):
    xi = np.geomspace(1e-3, 0.3, 41)
    density = np.exp(-0.5 * ((np.log(xi) - np.log(0.04)) / 0.4) ** 2)
    base = {
        "marginal_xi": xi.tolist(), "marginal_density": density.tolist(), "xi": 0.04,
        "interval_low": 0.02, "interval_high": 0.09, "confidence": 0.95, "message": "ξ = 0.04 …",
        "least_squares_xi_alone": {"xi": 0.08, "interval_low": 0.07, "interval_high": 0.09},
        "generating_xi": 0.05, "correlations": {"primary_psd.x50_m": 0.7},
        "joint_marginals": {
            "primary_psd.x50_m": {"values": [0.5, 0.6, 0.7], "mass": np.full((41, 3), 1 / 123).tolist()}
        },
    }  # fmt: skip
    return {**base, **change}


def test_the_chart_has_the_posterior_the_comparison_and_the_joint_panel(tmp_path, monkeypatch):
    figures = []
    monkeypatch.setattr(plt, "close", figures.append)
    path = backanalysis.xi_posterior_chart(fit(), tmp_path / "xi.png")
    assert path.stat().st_size > 10_000
    left, right = figures[0].axes
    labels = [t.get_text() for t in left.get_legend().get_texts()]
    assert any(label.startswith("least squares, ξ alone: 0.08") for label in labels)
    assert any("generating ξ = 0.05" in label for label in labels)
    assert "+0.70" in right.get_title() and right.get_ylabel() == "primary x50 (m)"
    open_end = backanalysis.xi_posterior_chart(fit(interval_low=None, joint_marginals={}), tmp_path / "o.png")
    assert open_end.exists()
    assert len(figures[1].axes) == 1
    assert any("open at a bound" in t.get_text() for t in figures[1].axes[0].get_legend().get_texts())


@pytest.mark.parametrize(
    ("change", "match"),
    [({"marginal_xi": [0.01]}, "marginal_xi"), ({"marginal_density": [1.0, 2.0]}, "marginal_xi"),
     ({"marginal_xi": [-1.0] * 41}, "positive")],
    ids=["one-node", "density-length", "negative"],
)  # fmt: skip
def test_bad_fits_are_refused(tmp_path, change, match):
    with pytest.raises(ValueError, match=match):
        backanalysis.xi_posterior_chart(fit(**change), tmp_path / "bad.png")


def test_a_missing_key_is_named(tmp_path):
    broken = fit()
    del broken["message"]
    with pytest.raises(ValueError, match="message"):
        backanalysis.xi_posterior_chart(broken, tmp_path / "bad.png")
