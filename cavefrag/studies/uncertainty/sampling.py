"""Quasi-random samples of the uncertain inputs, their correlations, and what must hold in every sample.

Samples are Saltelli's (2002, 2010) scheme on a scrambled Sobol sequence (SALib, on
``scipy.stats.qmc``): for N base points and D inputs, N (D + 2) rows — per base point the rows A,
AB_1 … AB_D and B — mapped from the unit cube through a Gaussian copula (the correlations) and each
input's inverse CDF.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import stats

from cavefrag.core.errors import key_value
from cavefrag.studies.uncertainty.input_keys import A_TIMES_B_KEY, XI_KEY, devices_by_name
from cavefrag.studies.uncertainty.inputs import UncertainInput, active_inputs, nominal_value, xi_kind


def posterior_correlations(
    config: Mapping[str, Any], xi_derived: Mapping[str, Mapping[str, Any]] | None
) -> list[dict[str, Any]]:
    """With ξ ``from_backanalysis``: the posterior correlations of ξ with each input fitted with it
    that is uncertain too, as ``uncertainty.correlations`` entries (normal scores ≈ ln values)."""
    derived = (xi_derived or {}).get("from_backanalysis", {})
    if xi_kind(config) != "from_backanalysis" or "correlations" not in derived:
        return []
    uncertain = active_inputs(config)
    return [
        {"inputs": [XI_KEY, key], "coefficient": float(np.clip(r, -0.99, 0.99))}
        for key, r in derived["correlations"].items()
        if key in uncertain
    ]


def correlation_matrix(
    config: Mapping[str, Any], inputs: Sequence[UncertainInput], extra: Sequence[Mapping[str, Any]] = ()
) -> NDArray[np.float64]:
    """The inputs' correlation matrix of normal scores from ``uncertainty.correlations`` and ``extra``
    (e.g. :func:`posterior_correlations`); checked (known inputs, no pair twice, |ρ| < 1, positive
    definite)."""
    keys = [item.key for item in inputs]
    matrix = np.eye(len(keys))
    for k, entry in enumerate([*config["uncertainty"]["correlations"], *extra]):
        where = f"uncertainty.correlations[{k}]"
        pair, rho = entry["inputs"], float(entry["coefficient"])
        for name in pair:
            if name not in keys:
                raise ValueError(f"{key_value(f'{where}.inputs', pair)}: {name!r} is not an uncertain input")
        i, j = keys.index(pair[0]), keys.index(pair[1])
        if i == j:
            raise ValueError(f"{key_value(f'{where}.inputs', pair)}: an input with itself")
        if matrix[i, j] != 0.0:
            raise ValueError(f"{key_value(f'{where}.inputs', pair)}: this pair is correlated twice")
        if abs(rho) >= 1.0:
            raise ValueError(
                f"{key_value(f'{where}.coefficient', rho)}: ±1 makes the two one input; sample one of them"
            )
        matrix[i, j] = matrix[j, i] = rho
    try:
        np.linalg.cholesky(matrix)
    except np.linalg.LinAlgError:
        raise ValueError(
            f"{key_value('uncertainty.correlations', config['uncertainty']['correlations'])}: the "
            "coefficients together are not a valid correlation matrix (not positive definite)"
        ) from None
    return matrix


def check_samples(config: Mapping[str, Any], samples: InputSamples) -> None:
    """What must hold in every sample across keys: A = A·b / b ≤ 100 %, and K1 < K2 of every crusher."""
    columns = dict(zip(samples.keys, samples.values.T, strict=True))

    def value(key: str) -> NDArray[np.float64]:
        return (
            columns[key] if key in columns else np.full(samples.values.shape[0], nominal_value(config, key))
        )

    def refuse(key: str, rows: NDArray[np.bool_], what: str) -> None:
        count = int(np.count_nonzero(rows))
        if count:
            raise ValueError(
                f"{key_value(f'uncertainty.inputs.{key}', config['uncertainty']['inputs'][key])}: {what} in "
                f"{count} of {rows.size} samples; narrow or bound the distributions (low/high)"
            )

    if A_TIMES_B_KEY in columns:
        refuse(
            A_TIMES_B_KEY,
            value(A_TIMES_B_KEY) / value("ore.b_t_per_kwh") > 100.0,
            "A = A·b / b exceeds 100 %",
        )
    for name, device in devices_by_name(config["circuit"]["devices"]).items():
        k1, k2 = f"circuit.{name}.k1_m", f"circuit.{name}.k2_m"
        if device["type"] == "crusher" and (k1 in columns or k2 in columns):
            refuse(k1 if k1 in columns else k2, value(k1) >= value(k2), "K1 is not below K2")


@dataclass(frozen=True)
class InputSamples:
    """Saltelli rows of the inputs: ``values`` (rows, D) in each key's unit; ``band_rows`` the A and B
    rows (2N quasi-random draws of the joint distribution); ``problem`` SALib's problem (on the
    independent unit factors)."""

    keys: tuple[str, ...]
    values: NDArray[np.float64]
    band_rows: NDArray[np.int64]
    problem: dict[str, Any]
    base_samples: int

    def column(self, key: str) -> NDArray[np.float64]:
        return self.values[:, self.keys.index(key)]


def sample_inputs(
    inputs: Sequence[UncertainInput], correlation: NDArray[np.float64], base_samples: int, seed: int
) -> InputSamples:
    """Saltelli rows (no second-order terms) of ``inputs`` with ``base_samples`` Sobol base points."""
    from SALib.sample import sobol as sobol_sample

    d = len(inputs)
    if d == 0:
        raise ValueError("no uncertain inputs to sample")
    problem = {"num_vars": d, "names": [item.key for item in inputs], "bounds": [[0.0, 1.0]] * d}
    unit = sobol_sample.sample(problem, base_samples, calc_second_order=False, scramble=True, seed=seed)
    eps = np.finfo(float).eps
    unit = np.clip(unit, eps, 1.0 - eps)  # a scrambled Sobol point is never 0 or 1; guard the ppf
    if not np.allclose(correlation, np.eye(d)):
        scores = stats.norm.ppf(unit) @ np.linalg.cholesky(correlation).T
        unit = stats.norm.cdf(scores)
    values = np.column_stack([item.distribution.ppf(unit[:, k]) for k, item in enumerate(inputs)])
    block = d + 2
    starts = np.arange(base_samples) * block
    band_rows = np.sort(np.concatenate([starts, starts + block - 1]))
    return InputSamples(tuple(problem["names"]), values, band_rows, problem, base_samples)


__all__ = [
    "InputSamples",
    "check_samples",
    "correlation_matrix",
    "posterior_correlations",
    "sample_inputs",
]
