$schema: "https://json-schema.org/draft/2020-12/schema"
title: cavefrag measured drawpoint PSD (one row of the CSV)
description: >
  One row of a measured particle-size distribution (drawpoint sieving), a CSV read by
  cavefrag.hybrid.measured.read_measured_psd, in SI units once read: sieve size in metres, passing as
  a fraction (0-1) of the mass finer than that sieve. The file declares its units by its column
  names (the file columns listed at the end: size_m or size_mm, passing or passing_pct); the reader
  converts them and checks the row in SI. Whole-table rules, checked by the reader (a schema for one
  row cannot express them), each error naming the file, the row (and line), the column and the value
  as written:
  (1) optional leading comment lines starting with '#' (kept; a comment starting with 'SYNTHETIC'
  marks data made by a program, not measured), then one header line naming one size column and one
  passing column (any order, no other columns, one unit each), then the data rows; no comment lines
  after the header, blank lines are ignored;
  (2) at least 3 data rows;
  (3) every value a finite number (NaN and infinity refused);
  (4) size_m strictly decreasing or strictly increasing down the file (no repeated size); the reader
  normalises to decreasing;
  (5) passing non-increasing as the size decreases (cumulative fraction finer), equal values allowed.
  The passing at the coarsest sieve need not be 1, nor at the finest 0.
type: object
additionalProperties: false
required: [size_m, passing]
properties:
  size_m:
    description: sieve aperture (m); at most 20 m (a file in mm names its column size_mm)
    type: number
    exclusiveMinimum: 0
    maximum: 20
  passing:
    description: cumulative mass fraction finer than size_m (0-1)
    type: number
    minimum: 0
    maximum: 1
x-file-columns:       # column name in the file -> the SI quantity it gives; SI value = value / per_si
  size_m: {quantity: size_m, per_si: 1, unit: m}
  size_mm: {quantity: size_m, per_si: 1000, unit: mm}
  passing: {quantity: passing, per_si: 1, unit: fraction}
  passing_pct: {quantity: passing, per_si: 100, unit: "%"}
