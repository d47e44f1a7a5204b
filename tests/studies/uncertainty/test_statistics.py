"""One implementation of a PSD's figures: the uncertainty study's statistics of every sampled PSD
(:func:`cavefrag.studies.uncertainty.propagation.statistics`) are, to the last bit, the workflow's
figures of each PSD (:func:`cavefrag.comminution.psd.summary_statistics`, ``summary.json``)."""

from __future__ import annotations

import numpy as np

from cavefrag.comminution import psd
from cavefrag.studies.uncertainty import propagation
from cavefrag.studies.uncertainty.input_keys import XI_KEY


def test_the_sampled_statistics_are_the_summary_statistics_of_each_psd(joint_model, joint_cfg):
    grid = joint_model.grid
    psds = joint_model.run({XI_KEY: np.array([1e-3, 0.05, 0.3, 1.0])})  # (ξ, windows, stages, n)
    primary = psd.primary_from_config(joint_cfg["primary_psd"], grid)
    assert propagation.STATISTICS == psd.SUMMARY_STATISTICS
    for oversize_m in (joint_cfg["cave"]["oversize_m"], 0.5, float(grid.upper_m[3]), 1e-3):
        sampled = propagation.statistics(grid, psds, oversize_m)
        np.testing.assert_array_equal(sampled, psd.psd_statistics(grid, psds, oversize_m))
        for index in np.ndindex(psds.shape[:-1]):
            figures = psd.summary_statistics(grid, psds[index], oversize_m)
            assert list(figures.values()) == sampled[index].tolist(), (index, oversize_m)
        assert list(psd.summary_statistics(grid, primary, oversize_m).values()) == (
            propagation.statistics(grid, primary[None], oversize_m)[0].tolist()
        )
