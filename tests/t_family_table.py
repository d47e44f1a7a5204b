"""An example JK t-family table (t10 = 10–50 % against t2, t4, t25, t50, t75 in per cent), the ore's
progeny curves of the comminution tests: the ``t_family`` fixture of ``tests/conftest.py`` and the
helpers of ``tests/comminution/builders.py`` build on it, and tests that need it outside a fixture
(module constants, parametrisations) call it directly."""

from __future__ import annotations

import numpy as np

from cavefrag.comminution.t_family import TFamily


def example_t_family() -> TFamily:
    return TFamily(
        np.array([10.0, 20.0, 30.0, 40.0, 50.0]),
        {
            2: np.array([35.0, 59.0, 76.0, 87.0, 94.0]),
            4: np.array([21.0, 38.0, 53.0, 66.0, 77.0]),
            25: np.array([4.8, 9.8, 15.0, 20.5, 26.0]),
            50: np.array([2.7, 5.5, 8.5, 11.8, 15.2]),
            75: np.array([2.0, 4.0, 6.2, 8.6, 11.0]),
        },
    )
