"""Critical DEM time scales and the pre-run timestep check (docs/design.md §5, §10)."""

from __future__ import annotations

import math


def rayleigh_time_s(
    radius_m: float, density_kg_m3: float, youngs_modulus_pa: float, poisson_ratio: float
) -> float:
    """Rayleigh time π r sqrt(ρ/G) / (0.1631 ν + 0.8766), the formula of LIGGGHTS's check/timestep/gran."""
    shear_modulus = youngs_modulus_pa / (2.0 * (1.0 + poisson_ratio))
    return math.pi * radius_m * math.sqrt(density_kg_m3 / shear_modulus) / (0.1631 * poisson_ratio + 0.8766)


def damping_ratio(restitution: float) -> float:
    """Damping ratio ζ of a linear spring–dashpot with coefficient of restitution e."""
    if not 0.0 < restitution <= 1.0:
        raise ValueError(f"coefficient of restitution must be in (0, 1], got {restitution!r}")
    log_e = math.log(restitution)
    return -log_e / math.sqrt(math.pi**2 + log_e**2)


def linear_contact_time_s(effective_mass_kg: float, kn_n_per_m: float, restitution: float = 1.0) -> float:
    """Duration π / (ω0 sqrt(1 − ζ²)) of a linear spring–dashpot contact, ω0 = sqrt(k/m_eff)."""
    omega0 = math.sqrt(kn_n_per_m / effective_mass_kg)
    zeta = damping_ratio(restitution)
    return math.pi / (omega0 * math.sqrt(1.0 - zeta**2))


DECK_CHECK_SLACK = 1.0 + 1.0e-6
"""The decks' own `fix check/timestep/gran` limit is ``rayleigh_fraction`` × this: a timestep our
check allows at exactly the limit must not trip LIGGGHTS's check on the last digit of its own
Rayleigh time (seen at timestep_fraction = rayleigh_fraction = 0.2: "time-step is 20.000000 %")."""


def check_timestep(timestep_s: float, limits_s: dict[str, float], fraction: float) -> None:
    """Refuse ``timestep_s`` above ``fraction`` × each limit; the message gives the largest allowed value.

    A limit that is not a finite positive time (NaN or inf from a zero stiffness, modulus or mass)
    cannot vouch for any timestep and is refused too, as is a non-finite timestep.
    """
    if not 0.0 < timestep_s < math.inf:
        raise ValueError(f"timestep must be finite and > 0 s, got {timestep_s!r}")
    if not limits_s:
        raise ValueError("check_timestep needs at least one critical time")
    for name, limit in limits_s.items():
        if not 0.0 < limit < math.inf:
            raise ValueError(f"the {name} must be finite and > 0 s, got {limit!r} (check the contact values)")
    if not 0.0 < fraction <= 1.0:
        raise ValueError(f"timestep fraction of the critical time must be in (0, 1], got {fraction!r}")
    name, limit = min(limits_s.items(), key=lambda item: item[1])
    allowed = fraction * limit
    if timestep_s > allowed:
        raise ValueError(
            f"timestep {timestep_s:.4g} s exceeds {fraction:g} x the {name} {limit:.4g} s; "
            f"the largest allowed timestep is {allowed:.4g} s"
        )
