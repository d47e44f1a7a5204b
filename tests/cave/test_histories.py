"""Streaming element histories: closed-form sums on affine motions, draw/entry bookkeeping, aborts."""

from __future__ import annotations

import math

import h5py
import numpy as np
import pytest

from cavefrag.cave import histories
from cavefrag.cave.histories import HistoryAccumulator
from cavefrag.cave.history_file import iter_samples, read_element_table
from cavefrag.cave.history_sample import Sample
from cavefrag.cave.zones import ZoneThresholds
from tests.cave.affine_packings import BOUNDED, CAVE, deform, simple_shear
from tests.cave.sheared_samples import (
    D_GAMMA,
    GAMMA,
    MONTHS,
    PHI,
    PRESSURES,
    SHEARING,
    TAU,
    accumulate,
    make_sample,
    scene,
    shuffled_samples,
)


def test_affine_shear_closed_forms(tmp_path):
    table = accumulate(tmp_path / "h.h5", shuffled_samples())
    ids, radius, positions, _, _ = scene()
    np.testing.assert_array_equal(table["id"], np.sort(ids))
    np.testing.assert_allclose(table["gamma"], 2 * D_GAMMA, rtol=1e-9)
    expected_work = D_GAMMA * ((PRESSURES[0] + PRESSURES[1]) / 2 + (PRESSURES[1] + PRESSURES[2]) / 2)
    np.testing.assert_allclose(table["stress_gamma_pa"], expected_work, rtol=1e-9)
    np.testing.assert_allclose(table["months_shearing"], MONTHS[-1], rtol=1e-15)
    assert np.all(table["months_plug"] == 0.0) and np.all(table["months_stagnant"] == 0.0)
    np.testing.assert_allclose(table["max_mean_stress_pa"], max(PRESSURES), rtol=1e-12)
    # every sample closes an interval: the means (1 + 2)/2 and (2 + 4)/2 MPa, the larger one kept
    np.testing.assert_allclose(table["max_interval_mean_stress_pa"], 3.0e6, rtol=1e-12)
    np.testing.assert_allclose(table["max_octahedral_shear_stress_pa"], math.sqrt(2.0 / 3.0) * TAU, rtol=1e-9)
    assert np.all(table["entry_month"] == 0.0) and np.all(table["last_month"] == 3.0)
    assert np.all(table["n_samples"] == 3) and np.all(table["n_intervals"] == 2)
    assert np.all(table["n_invalid_intervals"] == 0)
    order = np.argsort(ids)
    np.testing.assert_allclose(table["first_position_m"], positions[0][order], rtol=1e-15)
    np.testing.assert_allclose(table["last_position_m"], positions[2][order], rtol=1e-15)
    np.testing.assert_allclose(table["radius_m"], radius[order], rtol=1e-15)
    # net displacement = 2 γ (z − c_z) + 2 m of translation along x, unwrapped
    z_centre = 0.5 * 6 * 2.0
    dx = 2 * GAMMA * (positions[0][order, 2] - z_centre) + 2.0
    np.testing.assert_allclose(table["displacement_m"][:, 0], dx, rtol=0, atol=1e-9)


def test_zone_time_follows_speed_when_not_shearing(tmp_path):
    ids, _, positions, lo, hi = scene()
    speed_threshold = 0.7  # speeds |1 m + γ (z − c_z)| / 1.5 month span ~0.48–0.85 m/month
    thresholds = ZoneThresholds(shear_rate_per_month=1.0, speed_m_per_month=speed_threshold)
    table = accumulate(tmp_path / "h.h5", shuffled_samples(), thresholds)
    z = positions[0][np.argsort(ids), 2]
    speed = np.abs(GAMMA * (z - (hi[2] + lo[2]) / 2) + 1.0) / 1.5
    plug = speed >= speed_threshold
    assert 100 < plug.sum() < len(plug) - 100
    np.testing.assert_allclose(table["months_plug"], np.where(plug, 3.0, 0.0), rtol=1e-15)
    np.testing.assert_allclose(table["months_stagnant"], np.where(plug, 0.0, 3.0), rtol=1e-15)
    assert np.all(table["months_shearing"] == 0.0)


def test_zero_month_interval_adds_strain_but_no_time(tmp_path):
    ids, radius, positions, _, _ = scene()
    samples = [make_sample(m, ids, x, radius, 1e6) for m, x in zip((0.0, 1.5, 1.5), positions, strict=True)]
    path = tmp_path / "h.h5"
    table = accumulate(path, samples)
    np.testing.assert_allclose(table["gamma"], 2 * D_GAMMA, rtol=1e-9)
    np.testing.assert_allclose(table["months_shearing"], 1.5, rtol=1e-15)
    zones = [data["zone"] for _, data in iter_samples(path)]
    assert np.all(zones[0] == -1) and np.all(zones[1] == 1) and np.all(zones[2] == -1)


def test_drawn_and_entering_elements(tmp_path):
    ids, radius, positions, _, _ = scene()
    n = len(ids)
    drawn, entering = np.arange(0, 5), np.arange(n - 5, n)
    keep = np.setdiff1d(np.arange(n), entering)
    rows = [keep, keep, np.setdiff1d(np.arange(n), drawn)]
    samples = [
        make_sample(m, ids, x, radius, 1e6, rows=r) for m, x, r in zip(MONTHS, positions, rows, strict=True)
    ]
    table = accumulate(tmp_path / "h.h5", samples)
    row = {i: k for k, i in enumerate(table["id"])}
    for j in drawn:
        k = row[ids[j]]
        assert table["last_month"][k] == 1.5 and table["entry_month"][k] == 0.0
        assert table["gamma"][k] == pytest.approx(D_GAMMA, rel=1e-9)
        assert table["months_shearing"][k] == 1.5 and table["n_samples"][k] == 2
        np.testing.assert_array_equal(table["last_position_m"][k], positions[1][j])
    for j in entering:
        k = row[ids[j]]
        assert table["entry_month"][k] == 3.0 and table["last_month"][k] == 3.0
        assert table["gamma"][k] == 0.0 and table["n_samples"][k] == 1 and table["n_intervals"][k] == 0
        assert table["months_shearing"][k] + table["months_plug"][k] + table["months_stagnant"][k] == 0.0
        np.testing.assert_array_equal(table["first_position_m"][k], positions[2][j])
    others = np.setdiff1d(np.arange(n), np.concatenate([drawn, entering]))
    np.testing.assert_allclose(table["gamma"][[row[i] for i in ids[others]]], 2 * D_GAMMA, rtol=1e-9)


def bad(sample, **changes):
    fields = {k: getattr(sample, k) for k in Sample.__dataclass_fields__}
    return Sample(**{**fields, **changes})


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda s: bad(s, month=1.0), "month 1.0 is before the previous month 1.5"),
        (lambda s: bad(s, ids=np.where(np.arange(len(s.ids)) == 1, s.ids[0], s.ids)), "duplicate ids"),
        (lambda s: bad(s, stress_volume_pa_m3=np.where(np.eye(len(s.ids), 6, dtype=bool), np.nan, 0.0)),
         "stress_volume_pa_m3 has non-finite"),
        (lambda s: bad(s, positions_m=s.positions_m[:-1]), "positions_m must have shape"),
        (lambda s: bad(s, month=float("nan")), "month must be finite"),
    ],
)  # fmt: skip
def test_bad_input_raises_and_removes_temp_file(tmp_path, change, message):
    samples = shuffled_samples()
    *_, lo, hi = scene()
    path = tmp_path / "h.h5"
    acc = HistoryAccumulator(path, lo, hi, CAVE, PHI, SHEARING, config_hash="abc")
    acc.add(samples[0])
    acc.add(samples[1])
    with pytest.raises(ValueError, match=message):
        acc.add(change(samples[2]))
    assert not path.exists() and not acc.tmp_path.exists()
    with pytest.raises(ValueError, match="closed or aborted"):
        acc.add(samples[2])


def test_constructor_checks(tmp_path):
    *_, lo, hi = scene()
    with pytest.raises(ValueError, match="reserved file attributes \\['config_hash'\\]"):
        HistoryAccumulator(
            tmp_path / "h.h5", lo, hi, CAVE, PHI, SHEARING, attrs={"config_hash": "x"}, config_hash=""
        )
    with pytest.raises(ValueError, match="solid_fraction"):
        HistoryAccumulator(tmp_path / "h.h5", lo, hi, CAVE, 1.5, SHEARING, config_hash="")
    with pytest.raises(ValueError, match="periodic"):
        HistoryAccumulator(tmp_path / "h.h5", lo, hi, (True, False), PHI, SHEARING, config_hash="")
    acc = HistoryAccumulator(tmp_path / "h.h5", lo, hi, CAVE, PHI, SHEARING, config_hash="")
    with pytest.raises(ValueError, match="no samples"):
        acc.close()
    assert list(tmp_path.iterdir()) == []


def test_failure_while_writing_leaves_no_file(tmp_path, monkeypatch):
    path = tmp_path / "h.h5"
    path.write_bytes(b"previous run")
    samples = shuffled_samples()
    calls = {"n": 0}
    real = histories.write_dataset

    def flaky(group, name, values, unit):
        calls["n"] += 1
        if calls["n"] > 15:
            raise OSError("disk full")
        real(group, name, values, unit)

    monkeypatch.setattr(histories, "write_dataset", flaky)
    with pytest.raises(OSError, match="disk full"):
        accumulate(path, samples)
    assert path.read_bytes() == b"previous run"  # the old file is untouched
    assert sorted(p.name for p in tmp_path.iterdir()) == ["h.h5"]


def test_exception_in_with_block_aborts(tmp_path):
    ids, *_, lo, hi = scene()
    path = tmp_path / "h.h5"
    with (
        pytest.raises(RuntimeError),
        HistoryAccumulator(path, lo, hi, CAVE, PHI, SHEARING, config_hash="") as acc,
    ):
        acc.add(shuffled_samples()[0])
        assert acc.tmp_path.exists()
        raise RuntimeError("reader failed")
    assert list(tmp_path.iterdir()) == []
    with HistoryAccumulator(path, lo, hi, CAVE, PHI, SHEARING, config_hash="") as acc:
        for sample in shuffled_samples():
            acc.add(sample)
    with h5py.File(path, "r") as h5:
        assert h5.attrs["n_elements"] == len(ids) and len(h5["samples"]) == 3


def test_strain_interval_measures_the_whole_interval_and_the_partial_one_of_a_drawn_element(tmp_path):
    """With a 3-month strain interval the two 0.05 shears make one interval of γ = 0.1 (not two of
    0.05); an element drawn after sample 1 gets its partial interval 0 → 1."""
    ids, radius, positions, lo, hi = scene()
    everyone, gone = np.arange(len(ids)), np.arange(1, len(ids))
    samples = [make_sample(MONTHS[0], ids, positions[0], radius, 1e6, rows=everyone),
               make_sample(MONTHS[1], ids, positions[1], radius, 1e6, rows=everyone),
               make_sample(MONTHS[2], ids, positions[2], radius, 1e6, rows=gone)]  # fmt: skip
    acc = HistoryAccumulator(tmp_path / "h.h5", lo, hi, CAVE, PHI, SHEARING, strain_interval_months=3.0,
                             config_hash="abc")  # fmt: skip
    for sample in samples:
        acc.add(sample)
    table = acc.close()
    whole = 2 * GAMMA
    drawn = table["id"] == ids[0]
    np.testing.assert_allclose(table["gamma"][~drawn], whole, rtol=1e-9)
    np.testing.assert_allclose(table["gamma"][drawn], D_GAMMA, rtol=1e-9)
    np.testing.assert_allclose(table["stress_gamma_pa"][~drawn], 1e6 * whole, rtol=1e-9)
    np.testing.assert_allclose(table["months_shearing"][~drawn], 3.0)
    # one 3-month interval of constant 1 MPa, and the drawn element's partial one
    np.testing.assert_allclose(table["max_interval_mean_stress_pa"], 1.0e6, rtol=1e-12)
    np.testing.assert_allclose(table["months_shearing"][drawn], 1.5)
    starts = [int(data["interval_start"][0]) for _, data in iter_samples(tmp_path / "h.h5")]
    assert starts == [-1, -1, 0]


def test_simple_shear_of_two_over_one_interval_is_recovered(tmp_path):
    """An imposed homogeneous simple shear γ = 2 between two samples (one strain interval) gives every
    element Γ = 2 (the Green–Lagrange √(2 E_dev:E_dev) gave 3.06) and ∫p dΓ = p Γ."""
    ids, radius, positions, lo, hi = scene()
    # walls all round: a shear of 2 moves elements by more than half the periodic box length
    sheared = deform(positions[0], simple_shear(2.0), (hi + lo) / 2, lo, hi, BOUNDED, (0.0, 0.0, 0.0))
    samples = [make_sample(0.0, ids, positions[0], radius, 1e6), make_sample(1.0, ids, sheared, radius, 1e6)]
    with HistoryAccumulator(tmp_path / "g.h5", lo, hi, BOUNDED, PHI, SHEARING, config_hash="abc") as acc:
        for sample in samples:
            acc.add(sample)
    table = read_element_table(tmp_path / "g.h5")
    assert np.all(table["n_invalid_intervals"] == 0)
    np.testing.assert_allclose(table["gamma"], 2.0, rtol=0.05)
    np.testing.assert_allclose(table["gamma"], 2.0, rtol=1e-9)  # exact for an affine motion
    np.testing.assert_allclose(table["stress_gamma_pa"], 2.0e6, rtol=1e-9)


def test_compression_stress_is_an_interval_time_mean_that_converges_with_sampling(tmp_path):
    """p(t) = p0 (1 + a sin(2π 7t)) over one 1-month interval: the maximum over samples climbs to
    p0 (1 + a) as sampling gets denser, the interval's time-mean stays near p0."""
    ids, radius, positions, lo, hi = scene()
    p0, a = 2.0e6, 0.5
    results = {}
    for n in (9, 33, 129):
        months = np.linspace(0.0, 1.0, n)
        pressure = p0 * (1 + a * np.sin(2 * np.pi * 7.3 * months))
        path = tmp_path / f"s{n}.h5"
        acc = HistoryAccumulator(
            path, lo, hi, CAVE, PHI, SHEARING, strain_interval_months=1.0, config_hash="x"
        )
        for m, p in zip(months, pressure, strict=True):
            acc.add(make_sample(m, ids, positions[0], radius, p))
        table = acc.close()
        results[n] = (table["max_interval_mean_stress_pa"][0], table["max_mean_stress_pa"][0])
    exact = p0 * (1 + a * (1 - np.cos(2 * np.pi * 7.3)) / (2 * np.pi * 7.3))  # the time-mean over [0, 1]
    for n in (33, 129):
        assert results[n][0] == pytest.approx(exact, rel=0.02)
    assert abs(results[129][0] - results[33][0]) < 0.02 * exact
    assert results[129][1] > 1.4 * p0 > results[129][0]  # the sampled maximum is ~p0 (1 + a)


def test_tension_adds_no_shear_work(tmp_path):
    """A mean stress < 0 (an element pulled by missing wall contacts) counts as 0 in ∫σ dΓ."""
    ids, radius, positions, _, _ = scene()
    samples = [make_sample(month, ids, x, radius, -2e5) for month, x in zip(MONTHS, positions, strict=True)]
    table = accumulate(tmp_path / "t.h5", samples)
    assert np.all(table["gamma"] > 0.0)
    np.testing.assert_array_equal(table["stress_gamma_pa"], 0.0)
