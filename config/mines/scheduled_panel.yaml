# Example mine drawn by a production schedule (illustrative values, not a real operation): the ore and
# circuit of the default example mine (config/config.yaml), a 2 x 2 panel of drawpoints drawn for 36
# months by config/schedules/panel_36mo.csv: DP01 twice as fast as the others, DP03 idle for months
# 12-18, DP04 opened at month 6 and idle for months 24-30 (docs/schedule.md). The reporting windows are
# the schedule's six-month periods. `make schedule` runs it (its wall time: docs/schedule.md).
mine:
  name: scheduled_panel
  description: "Illustrative block cave panel on a 36-month production schedule"
  rock_density_kg_m3: 2700.0

size_classes:
  top_m: 5.0

primary_psd:          # e.g. from an SRM or BCF study
  model: rosin_rammler
  x50_m: 0.6
  n: 1.1

ore:                  # JK drop-weight parameters (illustrative, A*b = 56: medium hardness)
  a_pct: 62.0
  b_t_per_kwh: 0.9
  t_family:           # illustrative curves of the usual JK shape (cf. Napier-Munn et al. 1996)
    t10: [10.0, 20.0, 30.0, 40.0, 50.0]
    t2:  [35.0, 59.0, 76.0, 87.0, 94.0]
    t4:  [21.0, 38.0, 53.0, 66.0, 77.0]
    t25: [4.8, 9.8, 15.0, 20.5, 26.0]
    t50: [2.7, 5.5, 8.5, 11.8, 15.2]
    t75: [2.0, 4.0, 6.2, 8.6, 11.0]
  hardin:
    strength_pa: 3.0e+7
    # D of the limiting grading F = (d/d_max)^(3-D). With D = 2.5 (the paper's value) the fractal
    # line is barely finer than a broad caved-rock PSD on Hardin's log scale and caps B_r near
    # 0.01, far below Hardin's prediction; crushed rock shows D of 2.5-2.9 (Turcotte 1986).
    fractal_dimension: 2.8

cave:
  air_gap_m: 20.0
  shear_efficiency_xi: 0.05
  # A 2 x 2 panel of a periodic layout, each drawpoint drawn by its own tonnes per period; a 100 m
  # caved column (topped up with caved rock as it draws down) keeps the 36-month DEM within an hour.
  sector: {drawpoints_x: 2, drawpoints_y: 2, spacing_x_m: 15.0, spacing_y_m: 18.0, column_height_m: 100.0}
  draw: {schedule_csv: config/schedules/panel_36mo.csv}
  dem: {settle_s: 60.0, ranks: 2}
  nominal:            # only for `loading: nominal` (a quick look without the DEM)
    normal_stress_pa: 1.0e+6
    shear_strain: 4.0
    octahedral_stress_pa: 4.0e+6

circuit:
  devices:
    - type: grizzly
      name: grizzly
      d50c_m: 1.0
      alpha: 4.0
      bypass: 0.02
      oversize:
        - {type: crusher, name: rock_breaker, k1_m: 0.6, k2_m: 1.1, k3: 2.3, t10_pct: 5.0}
    - {type: bin, name: ore_pass, drop_height_m: 30.0}
    - {type: crusher, name: gyratory, k1_m: 0.15, k2_m: 0.35, k3: 2.3, t10_pct: 8.0}
    - {type: transfer, name: conveyors, drop_height_m: 3.0, count: 5}
    - {type: stockpile, name: stockpile, drop_height_m: 20.0}

measured:             # no sieving of this illustrative mine: a SYNTHETIC set shows the back-analysis,
  synthetic:          # made with discrepancies the fit does not know (docs/backanalysis.md)
    xi: 0.05
    noise_sd: 0.01
    noise_correlation: 0.5     # sieving error correlated between neighbouring sieves
    primary_x50_factor: 1.1    # the rock came 10 % coarser than primary_psd says
    bootstrap_elements: true   # the drawn elements resampled: a stand-in for another DEM fill
    seed: 1

uncertainty:          # bands and Sobol indices (docs/uncertainty.md): ILLUSTRATIVE spreads, not measured ones
  samples: 1024       # Sobol base samples: 1024 x (14 inputs + 2) = 16 384 model runs, ~11 s
  inputs:             # centred on this file's values; relative spreads follow an edited value
    # from the joint back-analysis of the (SYNTHETIC) sieving: ξ and the inputs fitted with it
    # (measured.fit_with: primary x50, Hardin strength) are drawn from its posterior, with its
    # correlations of ξ against them (docs/backanalysis.md); their spreads below are the fit's priors
    cave.shear_efficiency_xi: {distribution: from_backanalysis}
    ore.a_pct: {distribution: normal, relative_sd: 0.05}
    ore.b_t_per_kwh: {distribution: normal, relative_sd: 0.10}
    ore.t_family.scale: {distribution: normal, relative_sd: 0.05}
    ore.hardin.strength_pa: {distribution: lognormal, log_sd: 0.5}
    ore.hardin.n_b: {distribution: normal, relative_sd: 0.10}
    primary_psd.x50_m: {distribution: lognormal, log_sd: 0.15}
    primary_psd.n: {distribution: normal, relative_sd: 0.10}
    cave.air_gap_m: {distribution: normal, relative_sd: 0.20}
    mine.bulk_porosity: {distribution: normal, relative_sd: 0.05}
    circuit.grizzly.d50c_m: {distribution: normal, relative_sd: 0.05}
    circuit.gyratory.k1_m: {distribution: normal, relative_sd: 0.05}
    circuit.gyratory.k2_m: {distribution: normal, relative_sd: 0.05}
    circuit.gyratory.t10_pct: {distribution: normal, relative_sd: 0.10}
