# Illustrative deep, strong-ore block cave with a large air gap (not a real operation).
# Coarse primary fragmentation, hard ore (A*b = 30), high cave stresses, 40 m air gap.
# A complete mine on its own: keys left out take the schema defaults listed with every key and
# unit in config/README.md (never values of another mine). Numbers need a decimal point or an
# exponent sign (1.0e+6, not 1e6).
mine:
  name: deep_strong
  description: "Illustrative deep strong-ore cave, 1200 m below surface, large air gap"
  rock_density_kg_m3: 2750.0
  bulk_porosity: 0.35

size_classes:
  top_m: 6.0

primary_psd:          # e.g. from an SRM or BCF study
  model: rosin_rammler
  x50_m: 0.9
  n: 1.2

ore:                  # JK drop-weight parameters (illustrative, A*b = 30: hard)
  a_pct: 60.0
  b_t_per_kwh: 0.5
  t_family:           # illustrative curves of the usual JK shape (cf. Napier-Munn et al. 1996)
    t10: [10.0, 20.0, 30.0, 40.0, 50.0]
    t2:  [35.0, 59.0, 76.0, 87.0, 94.0]
    t4:  [21.0, 38.0, 53.0, 66.0, 77.0]
    t25: [4.8, 9.8, 15.0, 20.5, 26.0]
    t50: [2.7, 5.5, 8.5, 11.8, 15.2]
    t75: [2.0, 4.0, 6.2, 8.6, 11.0]
  hardin:
    strength_pa: 6.0e+7
    # D of the limiting grading F = (d/d_max)^(3-D). With D = 2.5 (the paper's value) the fractal
    # line is barely finer than a broad caved-rock PSD on Hardin's log scale and caps B_r near
    # 0.01, far below Hardin's prediction; crushed rock shows D of 2.5-2.9 (Turcotte 1986).
    fractal_dimension: 2.8

cave:
  air_gap_m: 40.0
  air_gap_table: {months: [0.0, 12.0], height_m: [40.0, 60.0]}   # the air gap grows as the cave back outruns the draw
  sector: {drawpoints_x: 1, drawpoints_y: 1, column_height_m: 300.0}
  # K_n four times the schema's 2e8 N/m: at 2e8 a pinch between two elements overlapping by 0.79 m
  # shot one through the apex pillar ("Lost atoms" at DEM month 21, 2026-12-22; docs/cave.md
  # §Contacts). At 8e8 the deepest overlaps were 0.47 R (pairs) and 0.59 R (walls), against at least
  # 0.74 and 0.81 before, and the 27.9-month draw lost nothing. event_steps doubles with sqrt(K_n)
  # so the draw keeps its speed in DEM time.
  draw: {event_steps: 1600}
  dem: {settle_s: 80.0, kn_n_per_m: 8.0e+8}
  nominal:            # only for `loading: nominal` (a quick look without the DEM)
    normal_stress_pa: 2.5e+6
    shear_strain: 3.0
    octahedral_stress_pa: 1.2e+7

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

uncertainty:          # bands and Sobol indices (docs/uncertainty.md): ILLUSTRATIVE spreads, not measured ones
  inputs:             # centred on this file's values (ξ: the schema default 0.05, no sieving to back-analyse)
    cave.shear_efficiency_xi: {distribution: normal, relative_sd: 0.10}
    ore.a_pct: {distribution: normal, relative_sd: 0.05}
    ore.b_t_per_kwh: {distribution: normal, relative_sd: 0.10}
    ore.t_family.scale: {distribution: normal, relative_sd: 0.05}
    ore.hardin.strength_pa: {distribution: lognormal, log_sd: 0.5}
    ore.hardin.n_b: {distribution: normal, relative_sd: 0.10}
    primary_psd.x50_m: {distribution: lognormal, log_sd: 0.15}
    primary_psd.n: {distribution: normal, relative_sd: 0.10}
    # no cave.air_gap_m: this mine gives an air_gap_table
    mine.bulk_porosity: {distribution: normal, relative_sd: 0.05}
    circuit.grizzly.d50c_m: {distribution: normal, relative_sd: 0.05}
    circuit.gyratory.k1_m: {distribution: normal, relative_sd: 0.05}
    circuit.gyratory.k2_m: {distribution: normal, relative_sd: 0.05}
    circuit.gyratory.t10_pct: {distribution: normal, relative_sd: 0.10}
