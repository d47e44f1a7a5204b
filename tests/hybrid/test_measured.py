"""Measured drawpoint PSD files (cavefrag.hybrid.measured): format, checks, round trip."""

from __future__ import annotations

import re
from pathlib import Path

import jsonschema
import numpy as np
import pytest

from cavefrag.hybrid.measured import (
    MeasuredPSD,
    is_synthetic,
    load_measured_schema,
    read_measured_psd,
    write_measured_psd,
)

GOOD = "# drawpoint 12, 2024 campaign\nsize_m,passing\n1.0,0.95\n0.5,0.6\n0.25,0.3\n0.125,0.1\n"


def write(tmp_path: Path, text: str, name: str = "psd.csv") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_schema_is_a_valid_row_schema():
    schema = load_measured_schema()
    jsonschema.Draft202012Validator.check_schema(schema)
    assert set(schema["properties"]) == {"size_m", "passing"}
    assert schema["additionalProperties"] is False
    validator = jsonschema.Draft202012Validator(schema)
    assert validator.is_valid({"size_m": 0.1, "passing": 1.0})
    for bad in ({"size_m": 0.0, "passing": 0.5}, {"size_m": 0.1, "passing": 1.0001}, {"size_m": 0.1}):
        assert not validator.is_valid(bad)


def test_good_file_is_read_with_comments(tmp_path):
    m = read_measured_psd(write(tmp_path, GOOD))
    np.testing.assert_array_equal(m.sizes_m, [1.0, 0.5, 0.25, 0.125])
    np.testing.assert_array_equal(m.passing, [0.95, 0.6, 0.3, 0.1])
    assert m.comments == ("drawpoint 12, 2024 campaign",)
    assert m.synthetic is False
    assert m.source_path == tmp_path / "psd.csv"
    assert m.n_points == 4


def test_increasing_sizes_any_column_order_and_blank_lines_are_normalised(tmp_path):
    text = "passing,size_m\n0.1,0.125\n\n0.3,0.25\n0.6,0.5\n0.95,1.0\n\n"
    m = read_measured_psd(write(tmp_path, text))
    np.testing.assert_array_equal(m.sizes_m, [1.0, 0.5, 0.25, 0.125])
    np.testing.assert_array_equal(m.passing, [0.95, 0.6, 0.3, 0.1])


def test_synthetic_mark_is_detected(tmp_path):
    text = "# SYNTHETIC: made by cavefrag from xi = 0.05 plus noise sd 0.02\n# second\n" + GOOD
    m = read_measured_psd(write(tmp_path, text))
    assert m.synthetic is True
    assert m.comments[0] == "SYNTHETIC: made by cavefrag from xi = 0.05 plus noise sd 0.02"
    assert len(m.comments) == 3
    assert not is_synthetic(["synthetic-looking but lower case", "not SYNTHETIC at the start"])


def test_round_trip_is_exact(tmp_path):
    rng = np.random.default_rng(7)
    sizes = np.sort(rng.uniform(1e-3, 2.0, 9))  # increasing: written decreasing
    passing = np.sort(rng.uniform(0.0, 1.0, 9))
    comments = ("SYNTHETIC: test data", "sieved by hand, 3 t sample")
    path = tmp_path / "sub" / "rt.csv"
    write_measured_psd(path, sizes, passing, comments)
    m = read_measured_psd(path)
    np.testing.assert_array_equal(m.sizes_m, sizes[::-1])  # bit for bit
    np.testing.assert_array_equal(m.passing, passing[::-1])
    assert m.comments == comments
    assert m.synthetic
    assert [p.name for p in path.parent.iterdir()] == ["rt.csv"]  # no temporary left behind
    assert path.read_text().splitlines()[2] == "size_m,passing"


def test_writer_checks_before_writing(tmp_path):
    path = tmp_path / "bad.csv"
    with pytest.raises(ValueError, match=r"bad\.csv: row 2: passing = 0\.7: .*must not increase"):
        write_measured_psd(path, [1.0, 0.5, 0.1], [0.6, 0.7, 0.1])
    with pytest.raises(ValueError, match="spans several lines"):
        write_measured_psd(path, [1.0, 0.5, 0.1], [0.9, 0.5, 0.1], ["two\nlines"])
    assert not path.exists()


def test_direct_construction_checks_and_normalises():
    m = MeasuredPSD(np.array([0.1, 0.2, 0.4]), np.array([0.2, 0.5, 0.9]), comments=["SYNTHETIC"])
    np.testing.assert_array_equal(m.sizes_m, [0.4, 0.2, 0.1])
    assert m.synthetic and not m.sizes_m.flags.writeable
    with pytest.raises(ValueError, match=r"^measured PSD: row 3: duplicate size_m = 0\.1 \(also row 1\)$"):
        MeasuredPSD(np.array([0.1, 0.2, 0.1]), np.array([0.2, 0.5, 0.9]))


HEADER = "size_m,passing\n"
BAD = [
    ("empty", "", r"the file is empty"),
    ("blank", "\n  \n", r"the file is empty"),
    ("only comments", "# a\n# b\n", r"only comment lines"),
    (
        "missing column",
        "size_m,pass\n1,1\n0.5,0.5\n0.1,0\n",
        r"line 1: header \['size_m', 'pass'\]: missing column\(s\) \['passing'\]",
    ),
    (
        "unknown column",
        "size_m,passing,mass\n1,1,2\n0.5,0.5,2\n0.1,0,2\n",
        r"line 1: header .*unknown column\(s\) \['mass'\]",
    ),
    (
        "repeated column",
        "size_m,passing,passing\n1,1,1\n0.5,0.5,1\n0.1,0,1\n",
        r"line 1: header .*repeated column\(s\) \['passing'\]",
    ),
    ("nan", HEADER + "1,1\n0.5,NaN\n0.1,0\n", r"row 2 \(line 3\): passing = nan is not a finite number"),
    (
        "inf size",
        HEADER + "inf,1\n0.5,0.5\n0.1,0\n",
        r"row 1 \(line 2\): size_m = inf is not a finite number",
    ),
    (
        "text",
        "# c\n" + HEADER + "1,1\n0.5,half\n0.1,0\n",
        r"row 2 \(line 4\): passing = 'half' is not a number",
    ),
    ("empty cell", HEADER + "1,1\n,0.5\n0.1,0\n", r"row 2 \(line 3\): size_m = '' is not a number"),
    ("field count", HEADER + "1,1\n0.5,0.5,7\n0.1,0\n", r"row 2 \(line 3\): 3 values \['0.5', '0.5', '7'\]"),
    ("zero size", HEADER + "1,1\n0.5,0.5\n0,0\n", r"row 3 \(line 4\): size_m = 0\.0: .*minimum of 0"),
    ("negative size", HEADER + "1,1\n-0.5,0.5\n0.1,0\n", r"row 2 \(line 3\): size_m = -0\.5: .*minimum of 0"),
    ("passing > 1", HEADER + "1,1.2\n0.5,0.5\n0.1,0\n", r"row 1 \(line 2\): passing = 1\.2: .*maximum of 1"),
    (
        "passing < 0",
        HEADER + "1,1\n0.5,0.5\n0.1,-0.01\n",
        r"row 3 \(line 4\): passing = -0\.01: .*minimum of 0",
    ),
    (
        "duplicate size",
        HEADER + "1,1\n0.5,0.5\n0.5,0.4\n0.1,0\n",
        r"row 3 \(line 4\): duplicate size_m = 0\.5 \(also row 2 \(line 3\)\)",
    ),
    (
        "non-adjacent duplicate",
        HEADER + "1,1\n0.5,0.5\n0.1,0.1\n0.5,0\n",
        r"row 4 \(line 5\): duplicate size_m = 0\.5 \(also row 2 \(line 3\)\)",
    ),
    (
        "sizes not monotone",
        HEADER + "1,1\n0.5,0.5\n0.7,0.4\n0.1,0\n",
        r"row 3 \(line 4\): size_m = 0\.7 breaks the decreasing order .*previous row 0\.5",
    ),
    (
        "passing rises to fine",
        HEADER + "1,0.9\n0.5,0.95\n0.1,0\n",
        r"row 2 \(line 3\): passing = 0\.95: passing 0\.95 at size_m = 0\.5 exceeds passing 0\.9 at the",
    ),
    (
        "increasing file, passing falls",
        HEADER + "0.1,0.1\n0.5,0.6\n1,0.5\n",
        r"row 3 \(line 4\): passing = 0\.5: passing 0\.6 at size_m = 0\.5 exceeds passing 0\.5 at the larger",
    ),
    ("too few rows", "# c\n" + HEADER + "1,1\n0.5,0.5\n", r"2 data rows, need at least 3"),
    (
        "comment after header",
        HEADER + "1,1\n# late\n0.5,0.5\n0.1,0\n",
        r"line 3: comment '# late' after the header",
    ),
]


@pytest.mark.parametrize(("text", "message"), [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_file_names_file_row_and_value(tmp_path, text, message):
    path = write(tmp_path, text, "dp7.csv")
    with pytest.raises(ValueError, match=f"^{re.escape(str(path))}: {message}"):
        read_measured_psd(path)


def test_missing_file_and_non_utf8(tmp_path):
    with pytest.raises(ValueError, match=r"cannot read measured PSD .*nope\.csv: No such file"):
        read_measured_psd(tmp_path / "nope.csv")
    path = tmp_path / "latin.csv"
    path.write_bytes(b"# caf\xe9\n" + GOOD.encode())
    with pytest.raises(ValueError, match=r"latin\.csv: not UTF-8 at byte 5 \(0x"):
        read_measured_psd(path)


MM_PCT = "# same sieving, mm and %\nsize_mm,passing_pct\n1000,95\n500,60\n250,30\n125,10\n25.4,2.5\n"
M_FRACTION = "size_m,passing\n1.0,0.95\n0.5,0.6\n0.25,0.3\n0.125,0.1\n0.0254,0.025\n"


def test_millimetres_and_percent_are_read_as_metres_and_fractions(tmp_path):
    si = read_measured_psd(write(tmp_path, M_FRACTION, "si.csv"))
    mm = read_measured_psd(write(tmp_path, MM_PCT, "mm.csv"))
    np.testing.assert_allclose(mm.sizes_m, si.sizes_m, rtol=1e-15, atol=0.0)
    np.testing.assert_allclose(mm.passing, si.passing, rtol=1e-15, atol=0.0)
    mixed = read_measured_psd(write(tmp_path, "passing,size_mm\n0.95,1000\n0.6,500\n0.3,250\n", "mixed.csv"))
    np.testing.assert_array_equal(mixed.sizes_m, [1.0, 0.5, 0.25])


def test_the_same_sieving_in_mm_and_percent_gives_the_same_fit(tmp_path):
    """The back-analysis on a file in mm and % equals the one on the SI file to 1e-12."""
    from cavefrag.hybrid.backanalysis import fit_xi

    grid = np.geomspace(2.0, 0.01, 30)

    def predict(xi: float) -> np.ndarray:  # finer with ξ: Rosin-Rammler, x63 = 0.6 m / (1 + 20 ξ)
        return (1.0 - np.exp(-((grid * (1.0 + 20.0 * xi) / 0.6) ** 1.1)))[None, :]

    fits = [
        fit_xi(predict, [read_measured_psd(write(tmp_path, text, name))], grid, bounds=(1e-3, 1.0))
        for text, name in ((M_FRACTION, "si.csv"), (MM_PCT, "mm.csv"))
    ]
    assert fits[0].xi is not None and fits[0].identifiable
    for attribute in ("xi", "interval_low", "interval_high", "misfit_min"):
        si_value, mm_value = (getattr(f, attribute) for f in fits)
        assert (si_value is None) == (mm_value is None), attribute
        if si_value is not None:
            assert mm_value == pytest.approx(si_value, rel=1e-12), attribute
    assert fits[0].interval_low is not None or fits[0].interval_high is not None


UNIT_ERRORS = [
    (
        "mm read as m",
        "size_m,passing\n2000,1\n500,0.5\n100,0\n",
        r"row 1 \(line 2\): size_m = 2000\.0: 2000\.0 is greater than the maximum of 20 \(sizes in "
        r"millimetres\? name the column size_mm\)$",
    ),
    (
        "percent read as a fraction",
        "size_m,passing\n1,95\n0.5,50\n0.1,5\n",
        r"row 1 \(line 2\): passing = 95\.0: 95\.0 is greater than the maximum of 1 \(passing in "
        r"percent\? name the column passing_pct\)$",
    ),
    (
        "percent above 100",
        "size_mm,passing_pct\n1000,101\n500,50\n100,5\n",
        r"row 1 \(line 2\): passing_pct = 101\.0 \(1\.01 as a fraction\): 1\.01 is greater than the "
        r"maximum of 1$",
    ),
    (
        "two size units",
        "size_m,size_mm,passing\n1,1000,1\n0.5,500,0.5\n0.1,100,0\n",
        r"line 1: header \['size_m', 'size_mm', 'passing'\]: one quantity in two units "
        r"\['size_m and size_mm'\]",
    ),
    (
        "unknown unit",
        "size_in,passing\n40,1\n20,0.5\n4,0\n",
        r"line 1: header \['size_in', 'passing'\]: missing column\(s\) \['size_m'\]",
    ),
    (
        "order in mm names the column and mm values",
        "size_mm,passing_pct\n1000,100\n500,50\n700,40\n100,0\n",
        r"row 3 \(line 4\): size_mm = 700\.0 breaks the decreasing order of the sizes "
        r"\(previous row 500\.0\)",
    ),
    (
        "passing order in percent",
        "size_mm,passing_pct\n1000,90\n500,95\n100,0\n",
        r"row 2 \(line 3\): passing_pct = 95\.0: passing_pct 95\.0 at size_mm = 500\.0 exceeds passing_pct "
        r"90\.0 at the larger size_mm = 1000\.0",
    ),
]


@pytest.mark.parametrize(("text", "message"), [u[1:] for u in UNIT_ERRORS], ids=[u[0] for u in UNIT_ERRORS])
def test_wrong_or_mixed_units_are_refused_naming_file_row_and_column(tmp_path, text, message):
    test_bad_file_names_file_row_and_value(tmp_path, text, message)
