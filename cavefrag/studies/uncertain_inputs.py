"""Uncertain inputs of a mine (config ``uncertainty``): which config keys may be uncertain, their
distributions, the checks a schema cannot express, and quasi-random samples of them.

Every input is a config key (``ore.a_pct``, ``circuit.gyratory.k1_m`` …) in that key's own unit, plus
one derived key, ``ore.a_times_b`` (A·b, the JK hardness; A = A·b / b). A distribution may only put
mass inside the schema's range for its key: a uniform or triangular must lie inside it; a normal or
lognormal is truncated at its ``low``/``high`` or, without them, at the range itself, and is refused
when that would cut off more than :data:`MASS_OUTSIDE_TOLERANCE` of it.

Samples are Saltelli's (2002, 2010) scheme on a scrambled Sobol sequence (SALib, on
``scipy.stats.qmc``): for N base points and D inputs, N (D + 2) rows — per base point the rows A,
AB_1 … AB_D and B — mapped from the unit cube through a Gaussian copula (the correlations) and each
input's inverse CDF.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import stats

from cavefrag.core.errors import key_value
from cavefrag.core.schema import load_schema
from cavefrag.shear_cell.study import cave_xi_b

MASS_OUTSIDE_TOLERANCE = 1e-6
"""Largest probability a normal or lognormal without ``low``/``high`` may put outside its key's range
(it is then truncated at the range); more is refused."""
Z_95 = 1.959963984540054
"""Two-sided 95 % normal quantile: the ξ back-analysis interval is ξ ± 1.96 sd in the normal reading."""
XI_KEY = "cave.shear_efficiency_xi"
A_TIMES_B_KEY = "ore.a_times_b"
DERIVED_XI = ("from_backanalysis", "from_shear_cell")
CIRCUIT_KEYS = {"screen": ("d50c_m",), "grizzly": ("d50c_m",), "crusher": ("k1_m", "k2_m", "t10_pct")}
"""Device parameters that may be uncertain, per device type."""

FIXED_INPUTS: dict[str, str] = {
    XI_KEY: "shear efficiency ξ (-)",
    "ore.a_pct": "JK A (%)",
    "ore.b_t_per_kwh": "JK b (t/kWh)",
    A_TIMES_B_KEY: "JK A·b (% t/kWh)",
    "ore.t_family.scale": "t-family scale s (-)",
    "ore.hardin.strength_pa": "Hardin strength σ_s (Pa)",
    "ore.hardin.n_b": "Hardin exponent n_b (-)",
    "primary_psd.x50_m": "primary x50 (m)",
    "primary_psd.n": "primary Rosin–Rammler n (-)",
    "primary_psd.b": "primary Swebrec b (-)",
    "cave.air_gap_m": "air gap (m)",
    "mine.bulk_porosity": "bulk porosity (-)",
}
"""The inputs that are not circuit devices, with their chart labels (unit in brackets)."""


@dataclass(frozen=True)
class Range:
    """An allowed interval of a key (from the schema): ``low``/``high`` with open or closed ends."""

    low: float
    high: float
    low_open: bool = False
    high_open: bool = False

    def holds(self, value: float) -> bool:
        above = value > self.low if self.low_open else value >= self.low
        below = value < self.high if self.high_open else value <= self.high
        return bool(above and below)

    def text(self) -> str:
        return f"{'(' if self.low_open else '['}{self.low:g}, {self.high:g}{')' if self.high_open else ']'}"


@dataclass(frozen=True)
class Distribution:
    """One input's distribution, resolved to numbers: ``kind`` with ``low``/``high`` (support or
    truncation, ±inf for none) and ``centre``/``spread`` (normal: mean, sd; lognormal: median,
    log_sd; triangular: mode; uniform: unused)."""

    kind: str
    low: float
    high: float
    centre: float = math.nan
    spread: float = 0.0
    log_edges: tuple[float, ...] = ()
    """``posterior`` only: cell edges in ln value, with ``cdf`` the cumulative mass at each edge."""
    cdf: tuple[float, ...] = ()

    @property
    def is_point(self) -> bool:
        if self.kind == "posterior":
            return False
        if self.kind in ("uniform", "triangular"):
            return self.low == self.high
        return self.spread == 0.0

    def support(self) -> tuple[float, float]:
        """Smallest and largest value the distribution can take."""
        if self.is_point:
            value = self.point_value()
            return value, value
        if self.kind == "lognormal":
            return max(self.low, 0.0), self.high
        return self.low, self.high

    def point_value(self) -> float:
        return self.low if self.kind in ("uniform", "triangular") else self.centre

    def ppf(self, u: NDArray[np.float64]) -> NDArray[np.float64]:
        """Inverse CDF at probabilities ``u`` in (0, 1)."""
        u = np.asarray(u, dtype=float)
        if self.is_point:
            return np.full(u.shape, self.point_value())
        if self.kind == "posterior":
            return np.exp(np.interp(u, self.cdf, self.log_edges))
        if self.kind == "uniform":
            return self.low + u * (self.high - self.low)
        if self.kind == "triangular":
            c = (self.centre - self.low) / (self.high - self.low)
            return stats.triang.ppf(u, c, loc=self.low, scale=self.high - self.low)
        if self.kind == "normal":
            a, b = (self.low - self.centre) / self.spread, (self.high - self.centre) / self.spread
            return stats.truncnorm.ppf(u, a, b, loc=self.centre, scale=self.spread)
        # lognormal: ln x is a normal truncated at ln low, ln high
        mu = math.log(self.centre)
        log_low = math.log(self.low) if self.low > 0.0 else -math.inf
        log_high = math.log(self.high) if math.isfinite(self.high) else math.inf
        a, b = (log_low - mu) / self.spread, (log_high - mu) / self.spread
        return np.exp(stats.truncnorm.ppf(u, a, b, loc=mu, scale=self.spread))

    def mass_outside(self, allowed: Range) -> float:
        """Probability of the untruncated normal/lognormal outside ``allowed``."""
        if self.kind == "normal":
            dist = stats.norm(self.centre, self.spread)
            return float(dist.cdf(allowed.low) + dist.sf(allowed.high))
        low = math.log(allowed.low) if allowed.low > 0.0 else -math.inf
        dist = stats.norm(math.log(self.centre), self.spread)
        return float(dist.cdf(low) + dist.sf(math.log(allowed.high)))

    def describe(self) -> str:
        if self.kind == "posterior":
            low, median, high = self.ppf(np.array([0.025, 0.5, 0.975]))
            return f"back-analysis posterior (median {median:.3g}, 95 % {low:.3g}–{high:.3g})"
        if self.kind in ("uniform", "triangular"):
            mode = f", mode {self.centre:g}" if self.kind == "triangular" else ""
            return f"{self.kind}({self.low:g}, {self.high:g}{mode})"
        name = "mean" if self.kind == "normal" else "median"
        spread = "sd" if self.kind == "normal" else "log_sd"
        return f"{self.kind}({name} {self.centre:g}, {spread} {self.spread:g})"


@dataclass(frozen=True)
class UncertainInput:
    """An uncertain input: its key, chart label, allowed range, nominal (config) value, distribution."""

    key: str
    label: str
    allowed: Range
    nominal: float
    distribution: Distribution


def _schema_node(schema: Mapping[str, Any], node: Mapping[str, Any]) -> Mapping[str, Any]:
    """Follow a local ``$ref`` and a ``oneOf``'s numeric branch."""
    if "$ref" in node:
        node = schema["$defs"][node["$ref"].rsplit("/", 1)[-1]]
    for branch in node.get("oneOf", ()):
        resolved = _schema_node(schema, branch)
        if resolved.get("type") == "number":
            return resolved
    return node


def _range_of(node: Mapping[str, Any]) -> Range:
    low_open, high_open = "exclusiveMinimum" in node, "exclusiveMaximum" in node
    low = node.get("exclusiveMinimum", node.get("minimum", -math.inf))
    high = node.get("exclusiveMaximum", node.get("maximum", math.inf))
    return Range(float(low), float(high), low_open, high_open)


def devices_by_name(devices: Sequence[Mapping[str, Any]]) -> dict[str, Mapping[str, Any]]:
    """Every device of the circuit by name, oversize devices (e.g. a rock breaker) included."""
    out: dict[str, Mapping[str, Any]] = {}
    for device in devices:
        out[device["name"]] = device
        out.update(devices_by_name(device.get("oversize", ())))
    return out


def allowed_keys(config: Mapping[str, Any]) -> list[str]:
    """Every input key this config may make uncertain."""
    keys = list(FIXED_INPUTS)
    for name, device in devices_by_name(config["circuit"]["devices"]).items():
        keys += [f"circuit.{name}.{k}" for k in CIRCUIT_KEYS.get(device["type"], ())]
    return keys


def key_range(schema: Mapping[str, Any], key: str) -> Range:
    """The schema's range of an input key (A·b: the product of the ranges of A and b)."""
    if key == A_TIMES_B_KEY:
        a, b = key_range(schema, "ore.a_pct"), key_range(schema, "ore.b_t_per_kwh")
        return Range(a.low * b.low, a.high * b.high, True, a.high_open or b.high_open)
    parts = key.split(".")
    if parts[0] == "circuit":
        node = schema["$defs"]["device"]["properties"][parts[2]]
    else:
        node = schema["properties"][parts[0]]
        for part in parts[1:]:
            node = _schema_node(schema, node)["properties"][part]
    return _range_of(_schema_node(schema, node))


def nominal_value(config: Mapping[str, Any], key: str) -> float | None:
    """The config's own value of an input key; None where it has no number (ξ = ``from_shear_cell``,
    known only after the shear-cell study; a key of another PSD model)."""
    if key == A_TIMES_B_KEY:
        return float(config["ore"]["a_pct"]) * float(config["ore"]["b_t_per_kwh"])
    parts = key.split(".")
    if parts[0] == "circuit":
        return float(devices_by_name(config["circuit"]["devices"])[parts[1]][parts[2]])
    node: Any = config
    for part in parts:
        node = node.get(part) if isinstance(node, Mapping) else None
    return float(node) if isinstance(node, int | float) and not isinstance(node, bool) else None


def _ppf_distribution(
    key: str, spec: Mapping[str, Any], nominal: float | None, allowed: Range, derived: Mapping[str, float]
) -> Distribution:
    """The numbers of one input's distribution (derived ξ from ``derived``: ``mean``, ``sd``)."""
    where = f"uncertainty.inputs.{key}"
    kind = spec["distribution"]
    keys = {
        "uniform": ({"low", "high"}, set()),
        "triangular": ({"low", "high"}, {"mode"}),
        "normal": (set(), {"mean", "sd", "relative_sd", "low", "high"}),
        "lognormal": ({"log_sd"}, {"median", "low", "high"}),
        "from_backanalysis": (set(), set()),
        "from_shear_cell": (set(), set()),
    }[kind]
    given = set(spec) - {"distribution"}
    for name in sorted(keys[0] - given):
        raise ValueError(f"{key_value(where, spec)}: {kind} needs '{name}'")
    for name in sorted(given - keys[0] - keys[1]):
        raise ValueError(f"{key_value(f'{where}.{name}', spec[name])}: not a value of a {kind} distribution")
    if kind in DERIVED_XI:
        if key != XI_KEY:
            raise ValueError(f"{key_value(f'{where}.distribution', kind)}: only for {XI_KEY}")
        if not derived:
            raise ValueError(f"{key_value(f'{where}.distribution', kind)}: its result file was not given")
        if "posteriors" in derived:
            return derived["posteriors"][XI_KEY]
        return Distribution("normal", allowed.low, allowed.high, derived["mean"], derived["sd"])

    def centre(name: str) -> float:
        value = spec.get(name, nominal)
        if value is None:
            raise ValueError(f"{key_value(where, spec)}: give '{name}' (the config has no number for {key})")
        return float(value)

    low, high = float(spec.get("low", -math.inf)), float(spec.get("high", math.inf))
    if low > high:
        raise ValueError(f"{key_value(f'{where}.low', low)}: above high = {high!r} (bounds reversed)")
    if kind == "uniform":
        return Distribution("uniform", low, high)
    if kind == "triangular":
        mode = centre("mode")
        if not low <= mode <= high:
            raise ValueError(
                f"{key_value(f'{where}.mode', mode)}: must lie in [low, high] = [{low!r}, {high!r}]"
            )
        return Distribution("triangular", low, high, mode)
    if kind == "normal":
        if "sd" in spec and "relative_sd" in spec:
            raise ValueError(f"{key_value(where, spec)}: give sd or relative_sd, not both")
        mean = centre("mean")
        if "sd" in spec:
            sd = float(spec["sd"])
        elif "relative_sd" in spec:
            sd = abs(mean) * float(spec["relative_sd"])
        else:
            raise ValueError(f"{key_value(where, spec)}: normal needs 'sd' or 'relative_sd'")
        dist = Distribution("normal", low, high, mean, sd)
    else:
        median = centre("median")
        if not median > 0.0:
            raise ValueError(f"{key_value(where, spec)}: a lognormal needs a median > 0, {key} is {median!r}")
        dist = Distribution("lognormal", low, high, median, float(spec["log_sd"]))
    if not dist.is_point and not (dist.low <= dist.centre <= dist.high):
        name = "mean" if kind == "normal" else "median"
        raise ValueError(
            f"{key_value(f'{where}.{name}', dist.centre)}: outside its truncation [{low!r}, {high!r}]"
        )
    return dist


def _within_range(key: str, dist: Distribution, allowed: Range) -> Distribution:
    """``dist`` if it puts no mass outside ``allowed`` (an untruncated normal/lognormal is truncated at
    the range when it puts at most :data:`MASS_OUTSIDE_TOLERANCE` outside it), else ValueError."""
    where = f"uncertainty.inputs.{key}"
    if dist.kind in ("normal", "lognormal") and not dist.is_point:
        untruncated = [math.isinf(dist.low), math.isinf(dist.high)]
        if any(untruncated):
            outside = dist.mass_outside(allowed)
            if outside > MASS_OUTSIDE_TOLERANCE:
                raise ValueError(
                    f"{key_value(where, dist.describe())}: puts {outside:.3g} of its mass outside the "
                    f"range {allowed.text()} of {key}; narrow it or give low/high within the range"
                )
            dist = Distribution(
                dist.kind,
                allowed.low if untruncated[0] else dist.low,
                allowed.high if untruncated[1] else dist.high,
                dist.centre,
                dist.spread,
            )
    low, high = dist.support()
    ends_inside = allowed.holds(low) and allowed.holds(high)
    truncated_at_open_end = dist.kind in ("normal", "lognormal") and not dist.is_point
    if truncated_at_open_end:  # a truncation point itself has no mass: an open range end may be one
        ends_inside = allowed.low <= low and high <= allowed.high and low < high
    if not ends_inside:
        raise ValueError(
            f"{key_value(where, dist.describe())}: puts mass outside the range {allowed.text()} of {key} "
            f"(support [{low:g}, {high:g}])"
        )
    return dist


def posterior_distribution(values: Sequence[float], mass: Sequence[float]) -> Distribution:
    """A ``posterior`` distribution from a back-analysis marginal: ``mass`` at positive ``values``
    (ascending), each node's mass spread over its cell in ln value (midpoints, the end cells clipped
    at the end nodes), as :func:`cavefrag.studies.joint_backanalysis.log_quantiles`."""
    logs = np.log(np.asarray(values, dtype=float))
    weights = np.asarray(mass, dtype=float)
    edges = np.concatenate([[logs[0]], 0.5 * (logs[1:] + logs[:-1]), [logs[-1]]])
    cdf = np.concatenate([[0.0], np.cumsum(weights) / weights.sum()])
    return Distribution("posterior", float(np.exp(logs[0])), float(np.exp(logs[-1])),
                        log_edges=tuple(edges.tolist()), cdf=tuple(cdf.tolist()))  # fmt: skip


def derived_xi(
    xi_b: Mapping[str, Any] | None, backanalysis: Mapping[str, Any] | None
) -> dict[str, dict[str, Any]]:
    """The derived ξ distributions: ``from_shear_cell`` = mean and sd of the shear cell's ξ_B and its
    standard error (``xi_b.json``); ``from_backanalysis`` = the joint back-analysis's posterior
    (``xi_backanalysis.json`` → ``marginals``: ξ and every input fitted with it, each as
    :func:`posterior_distribution`, and the posterior correlations of ln ξ with each)."""
    out: dict[str, dict[str, Any]] = {}
    if xi_b is not None:
        mean, sd = cave_xi_b(xi_b)
        out["from_shear_cell"] = {"mean": mean, "sd": sd}
    if backanalysis is not None:
        if not backanalysis["identifiable"]:
            raise ValueError(
                f"{XI_KEY}: from_backanalysis needs an identified ξ, the back-analysis says: "
                f"{backanalysis['message']}"
            )
        out["from_backanalysis"] = {
            "posteriors": {
                key: posterior_distribution(m["values"], m["mass"])
                for key, m in backanalysis["marginals"].items()
            },
            "correlations": dict(backanalysis["correlations"]),
        }
    return out


def resolve_inputs(
    config: Mapping[str, Any],
    schema: Mapping[str, Any],
    *,
    xi_nominal: float | None = None,
    xi_derived: Mapping[str, Mapping[str, float]] | None = None,
) -> list[UncertainInput]:
    """The config's uncertain inputs, checked and resolved to numbers, in config order.

    ``xi_nominal``: ξ when the config's is ``from_shear_cell``; ``xi_derived``: ``{distribution:
    {mean, sd}}`` for ``from_backanalysis``/``from_shear_cell`` (at validation, before those files
    exist, placeholders within the range are used).
    """
    allowed = allowed_keys(config)
    derived = xi_derived or {kind: {"mean": 0.5, "sd": 0.0} for kind in DERIVED_XI}
    out = []
    _check_models(config, active_inputs(config))
    for key, spec in active_inputs(config).items():
        if key not in allowed:
            where = key_value(f"uncertainty.inputs.{key}", spec)
            device = key.split(".")[1] if key.startswith("circuit.") and key.count(".") == 2 else None
            if device is not None and device not in devices_by_name(config["circuit"]["devices"]):
                raise ValueError(
                    f"{where}: circuit.devices has no device {device!r}; set this input to null to drop it"
                )
            raise ValueError(f"{where}: unknown input; allowed: {', '.join(allowed)}")
        nominal = nominal_value(config, key)
        if key == XI_KEY and nominal is None:
            nominal = xi_nominal
        limits = _effective_range(config, key, key_range(schema, key))
        kind = spec["distribution"]
        dist = _ppf_distribution(key, spec, nominal, limits, derived.get(kind, {}))
        posteriors = derived.get("from_backanalysis", {}).get("posteriors", {})
        if key != XI_KEY and key in posteriors and _xi_kind(config) == "from_backanalysis":
            dist = posteriors[key]  # fitted with ξ: the back-analysis has updated its prior
        dist = _within_range(key, dist, limits)
        label = FIXED_INPUTS.get(key) or _device_label(key)
        out.append(UncertainInput(key, label, limits, math.nan if nominal is None else nominal, dist))
    return out


def _xi_kind(config: Mapping[str, Any]) -> str | None:
    return (active_inputs(config).get(XI_KEY) or {}).get("distribution")


def posterior_correlations(
    config: Mapping[str, Any], xi_derived: Mapping[str, Mapping[str, Any]] | None
) -> list[dict[str, Any]]:
    """With ξ ``from_backanalysis``: the posterior correlations of ξ with each input fitted with it
    that is uncertain too, as ``uncertainty.correlations`` entries (normal scores ≈ ln values)."""
    derived = (xi_derived or {}).get("from_backanalysis", {})
    if _xi_kind(config) != "from_backanalysis" or "correlations" not in derived:
        return []
    uncertain = active_inputs(config)
    return [
        {"inputs": [XI_KEY, key], "coefficient": float(np.clip(r, -0.99, 0.99))}
        for key, r in derived["correlations"].items()
        if key in uncertain
    ]


def _effective_range(config: Mapping[str, Any], key: str, allowed: Range) -> Range:
    """The schema's range, narrowed where another key bounds this one: x50 below the top sieve (and
    the Swebrec xmax)."""
    if key != "primary_psd.x50_m":
        return allowed
    ceiling = min(
        float(config["size_classes"]["top_m"]), float(config["primary_psd"].get("xmax_m", math.inf))
    )
    if ceiling < allowed.high:
        return Range(allowed.low, ceiling, allowed.low_open, True)
    return allowed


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


def _device_label(key: str) -> str:
    _, device, name = key.split(".")
    unit = {"d50c_m": "d50c (m)", "k1_m": "K1 (m)", "k2_m": "K2 (m)", "t10_pct": "t10 (%)"}[name]
    return f"{device} {unit}"


def active_inputs(config: Mapping[str, Any]) -> dict[str, Mapping[str, Any]]:
    """The uncertain inputs of the config (an input set to null by an overlay is not uncertain)."""
    return {key: spec for key, spec in config["uncertainty"]["inputs"].items() if spec is not None}


def _check_models(config: Mapping[str, Any], inputs: Mapping[str, Mapping[str, Any]]) -> None:
    """Inputs that need a model choice the config does not make (checked before their values)."""
    model = config["primary_psd"]["model"]
    needs = {
        "primary_psd.n": ("rosin_rammler",),
        "primary_psd.b": ("swebrec",),
        "primary_psd.x50_m": ("rosin_rammler", "swebrec"),
    }
    for key, models in needs.items():
        if key in inputs and model not in models:
            raise ValueError(
                f"{key_value(f'uncertainty.inputs.{key}', inputs[key])}: primary_psd.model is "
                f"{model!r}, this input needs {' or '.join(models)}; set it to null to drop it"
            )
    if "cave.air_gap_m" in inputs and config["cave"].get("air_gap_table"):
        raise ValueError(
            f"{key_value('uncertainty.inputs.cave.air_gap_m', inputs['cave.air_gap_m'])}: cave.air_gap_table "
            "replaces air_gap_m; an uncertain air gap needs a constant one (or set this input to null)"
        )
    if A_TIMES_B_KEY in inputs and "ore.a_pct" in inputs:
        raise ValueError(
            f"{key_value(f'uncertainty.inputs.{A_TIMES_B_KEY}', inputs[A_TIMES_B_KEY])}: give A·b or A "
            "(ore.a_pct), not both"
        )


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


def check_uncertainty(config: Mapping[str, Any]) -> None:
    """Validation of the ``uncertainty`` section (called from :func:`cavefrag.config.check_semantics`)."""

    section = config["uncertainty"]
    base = section["samples"]
    if base & (base - 1):
        raise ValueError(f"{key_value('uncertainty.samples', base)}: must be a power of 2 (Sobol balance)")
    inputs = resolve_inputs(config, load_schema(), xi_nominal=0.5)
    if inputs:  # the very samples the study will run (ξ's own value does not enter these checks)
        check_samples(
            config, sample_inputs(inputs, correlation_matrix(config, inputs), base, section["seed"])
        )
    spec = active_inputs(config).get(XI_KEY, {})
    if spec.get("distribution") == "from_backanalysis":
        measured = config["measured"]
        if config["cave"]["loading"] != "dem" or not (measured["drawpoint"] or measured.get("synthetic")):
            raise ValueError(
                f"{key_value(f'uncertainty.inputs.{XI_KEY}.distribution', 'from_backanalysis')}: needs the "
                "DEM cave (cave.loading: dem) and measured drawpoint sieving (measured.drawpoint or "
                "measured.synthetic)"
            )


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
    "A_TIMES_B_KEY",
    "MASS_OUTSIDE_TOLERANCE",
    "XI_KEY",
    "Distribution",
    "InputSamples",
    "Range",
    "UncertainInput",
    "active_inputs",
    "allowed_keys",
    "check_samples",
    "check_uncertainty",
    "correlation_matrix",
    "derived_xi",
    "key_range",
    "nominal_value",
    "posterior_correlations",
    "posterior_distribution",
    "resolve_inputs",
    "sample_inputs",
]
