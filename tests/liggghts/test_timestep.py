"""The timestep check (cavefrag.liggghts.timestep): a timestep no finite critical time vouches for is
refused (the stability cases, docs/design.md §10)."""

from __future__ import annotations

import pytest

from cavefrag.liggghts.timestep import check_timestep
from tests.stability_cases import TIMESTEP_REFUSED


@pytest.mark.parametrize(
    ("timestep", "limits", "message"),
    [
        (1e-3, {"Rayleigh time": 1e-3}, r"timestep 0.001 s exceeds 0.2 x the Rayleigh time .* 0.0002 s"),
        (float("nan"), {"Rayleigh time": 1e-3}, "timestep must be finite and > 0 s, got nan"),
        (1e-6, {"Rayleigh time": float("inf")}, "the Rayleigh time must be finite and > 0 s, got inf"),
        (1e-6, {"linear contact time": float("nan")}, "the linear contact time must be finite .* got nan"),
    ],
    ids=TIMESTEP_REFUSED.ids(),
)
def test_a_timestep_no_finite_critical_time_vouches_for_is_refused(timestep, limits, message):
    with pytest.raises(ValueError, match=message):
        check_timestep(timestep, limits, 0.2)
    check_timestep(1e-6, {"Rayleigh time": 1e-3}, 0.2)  # well inside: accepted
