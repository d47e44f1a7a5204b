"""Physical constants used by more than one model (one place for each fact)."""

STANDARD_GRAVITY_M_S2 = 9.80665
"""Standard acceleration of gravity g (m/s²): impact energy gH (eq. 5), DEM gravity, shear-cell budget."""
