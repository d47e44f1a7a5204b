"""Physical constants used by more than one model (one place for each fact)."""

STANDARD_GRAVITY_M_S2 = 9.80665
"""Standard acceleration of gravity g (m/s²): impact energy gH (eq. 5), DEM gravity, shear-cell budget."""

ELEMENT_CHUNK = 2048
"""Elements per chunk of a batch product computation (memory ≈ 5 n² × 8 bytes per element for n size
classes): the breakage models' batches, the window products and the memory estimate all use it."""
