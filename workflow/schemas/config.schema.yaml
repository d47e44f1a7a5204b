$schema: "https://json-schema.org/draft/2020-12/schema"
title: cavefrag mine configuration
description: >
  One mine's configuration. SI units unless a key's name says otherwise (kWh/t and % only where the
  JK breakage convention uses them). Unknown keys are errors. Defaults are filled in by the validator.
  Every number must be finite (.nan and .inf are refused), a key may appear only once per mapping, and
  files must be UTF-8.
type: object
additionalProperties: false
required: [mine, primary_psd, ore, cave, circuit]

$defs:
  positive:
    type: number
    exclusiveMinimum: 0
  fraction:
    type: number
    minimum: 0
    maximum: 1
  percent_list:
    type: array
    description: values in %, one per t-family row
    minItems: 1
    maxItems: 50
    items: {type: number, minimum: 0, maximum: 100}
  size_list_m:
    type: array
    minItems: 2
    maxItems: 200
    items: {type: number, exclusiveMinimum: 0, maximum: 20}
  study_numbers:
    type: array
    description: values of one knob to run (its unit is the config key's)
    maxItems: 12
    items: {type: number, exclusiveMinimum: 0, maximum: 1.0e+12}
  study_integers:
    type: array
    description: values of one knob to run
    maxItems: 12
    items: {type: integer, minimum: 1, maximum: 100000000}
  study_fractions:
    type: array
    description: values of one knob to run (-)
    maxItems: 12
    items: {type: number, exclusiveMinimum: 0, maximum: 1}
  uncertain_input:
    type: [object, "null"]
    additionalProperties: false
    required: [distribution]
    description: >
      one uncertain input: its distribution and that distribution's values (in the input key's own
      unit); null = not uncertain (how an overlay drops an input of its base). uniform (low, high); normal (mean, sd or relative_sd; optional low/high truncation);
      lognormal (median, log_sd; optional low/high truncation); triangular (low, mode, high);
      for cave.shear_efficiency_xi also from_backanalysis (the joint back-analysis's posterior of ξ,
      and of the inputs fitted with it, with their correlations; docs/backanalysis.md) and from_shear_cell (normal from the shear cell's ξ_B and its standard error).
      mean, median and mode default to the config's own value of the key.
    properties:
      distribution: {type: string, enum: [uniform, normal, lognormal, triangular, from_backanalysis, from_shear_cell], description: "the distribution (fixed choices)"}
      low: {type: number, description: "lower bound: the support of uniform/triangular, the truncation of normal/lognormal"}
      high: {type: number, description: "upper bound: the support of uniform/triangular, the truncation of normal/lognormal"}
      mean: {type: number, description: "normal: mean (default: the config value)"}
      sd: {type: number, minimum: 0, description: "normal: standard deviation (0 = a point)"}
      relative_sd: {type: number, minimum: 0, maximum: 10, description: "normal: standard deviation as a fraction of the mean (-)"}
      median: {type: number, exclusiveMinimum: 0, description: "lognormal: median (default: the config value)"}
      log_sd: {type: number, minimum: 0, maximum: 5, description: "lognormal: standard deviation of ln x (0 = a point) (-)"}
      mode: {type: number, description: "triangular: mode (default: the config value)"}
  device:
    type: object
    description: >
      One device of the handling circuit. `type` picks the model; the keys it needs are listed
      per type below. Keys that belong to another type are errors.
    additionalProperties: false
    required: [type, name]
    properties:
      type:
        type: string
        enum: [screen, grizzly, crusher, transfer, bin, stockpile]
        description: device model (fixed choices)
      name:
        type: string
        pattern: "^[a-z][a-z0-9_]{0,39}$"
        description: stage name used for output files (lower-case letters, digits, _)
      d50c_m: {type: number, exclusiveMinimum: 0, maximum: 10, description: "screen/grizzly corrected cut size (m)"}
      alpha: {type: number, exclusiveMinimum: 0, maximum: 50, description: "screen/grizzly Whiten sharpness (-)"}
      bypass: {type: number, minimum: 0, exclusiveMaximum: 1, description: "screen/grizzly fraction of fines misplaced to oversize (-), default 0"}
      oversize:
        type: array
        maxItems: 10
        items: {$ref: "#/$defs/device"}
        description: devices applied to the screen's oversize before it rejoins the undersize (e.g. a rock breaker)
      k1_m: {type: number, exclusiveMinimum: 0, maximum: 10, description: "crusher size below which nothing breaks (m)"}
      k2_m: {type: number, exclusiveMinimum: 0, maximum: 10, description: "crusher size above which everything breaks (m)"}
      k3: {type: number, exclusiveMinimum: 0, maximum: 20, description: "crusher classification curve exponent (-), default 2.3"}
      t10_pct: {type: number, exclusiveMinimum: 0, maximum: 100, description: "crusher breakage index t10 (%)"}
      drop_height_m: {type: number, minimum: 0, maximum: 200, description: "free-fall height at the transfer (required) or on filling a bin/stockpile (m), default 0"}
      count: {type: integer, minimum: 1, maximum: 100, description: "number of identical transfer points in series (-), default 1"}
      appearance: {type: string, enum: [t1_knot, no_t1_knot], description: "crusher/transfer/bin/stockpile t-family convention; default ore.appearance.crushers (crusher) or ore.appearance.low_energy (others)"}
    allOf:
      - if: {properties: {type: {enum: [screen, grizzly]}}}
        then: {required: [d50c_m, alpha]}
      - if: {properties: {type: {const: crusher}}}
        then: {required: [k1_m, k2_m, k3, t10_pct]}
      - if: {properties: {type: {const: transfer}}}
        then: {required: [drop_height_m]}

properties:
  mine:
    type: object
    description: the mine and its caved rock
    additionalProperties: false
    required: [name, rock_density_kg_m3]
    properties:
      name:
        type: string
        pattern: "^[a-z][a-z0-9_]{0,39}$"
        description: short identifier; outputs go to results/<name>/
      description:
        type: string
        maxLength: 500
        description: free text for charts and reports (never enters a LIGGGHTS deck)
      rock_density_kg_m3:
        type: number
        exclusiveMinimum: 0
        maximum: 8000
        description: intact rock (solid) density (kg/m³)
      bulk_porosity:
        type: number
        minimum: 0.05
        maximum: 0.7
        default: 0.35
        description: porosity n of the caved rock mass; bulk density = ρ_s (1 − n) (-)
      draw_rate_t_per_day:
        type: number
        exclusiveMinimum: 0
        maximum: 10000
        default: 300
        description: draw rate per drawpoint (t/day), maps drawn mass to months
      report_months:
        type: array
        minItems: 1
        items: {type: number, exclusiveMinimum: 0, maximum: 600}
        default: [6, 12]
        description: "draw times at which drawpoint PSDs are reported (months): the ends of the reporting windows; when cave.draw.schedule_csv is given and this key is not, the schedule's period starts and ends"

  size_classes:
    type: object
    description: >
      the sieve series every PSD lives on. At most 200 size classes (pan included), counted from
      top_m, bottom_m and ratio before anything is allocated: the breakage models build n × n
      matrices, measured ≈ 5 n² × 8 bytes per element and breakage event (1.6 MB at n = 200, ≈ 1.8 GB
      for a chunk of 2048 cave elements; 14 000 classes would need ≈ 8 GB for one element).
    additionalProperties: false
    default: {}
    properties:
      top_m:
        type: number
        exclusiveMinimum: 0
        maximum: 20
        default: 4.0
        description: top sieve (m); must exceed the largest primary fragment
      bottom_m:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 1.0e-4
        description: smallest sieve (m); everything finer is the pan
      ratio:
        type: number
        minimum: 1.05
        maximum: 4
        default: 1.4142135623730951
        description: sieve ratio between neighbouring classes (√2 series by default) (-)

  primary_psd:
    type: object
    additionalProperties: false
    required: [model]
    description: primary fragmentation entering the cave (from SRM/BCF or a fitted distribution)
    properties:
      model:
        type: string
        enum: [rosin_rammler, swebrec, table]
        description: "distribution: rosin_rammler (x50_m, n), swebrec (x50_m, xmax_m, b) or table (size_m, retained)"
      x50_m: {type: number, exclusiveMinimum: 0, maximum: 20, description: "median fragment size (m)"}
      n: {type: number, exclusiveMinimum: 0, maximum: 10, description: "Rosin–Rammler uniformity index (-)"}
      xmax_m: {type: number, exclusiveMinimum: 0, maximum: 20, description: "Swebrec maximum fragment size (m)"}
      b: {type: number, exclusiveMinimum: 0, maximum: 20, description: "Swebrec undulation exponent (-)"}
      size_m: {$ref: "#/$defs/size_list_m", description: "table: class upper sizes, descending (m)"}
      retained:
        type: array
        minItems: 2
        maxItems: 200
        items: {type: number}
        description: "table: mass fraction retained per class, summing to 1 (-)"
    allOf:
      - if: {properties: {model: {const: rosin_rammler}}}
        then: {required: [x50_m, n]}
      - if: {properties: {model: {const: swebrec}}}
        then: {required: [x50_m, xmax_m, b]}
      - if: {properties: {model: {const: table}}}
        then: {required: [size_m, retained]}

  ore:
    type: object
    description: breakage properties of the ore
    additionalProperties: false
    required: [a_pct, b_t_per_kwh, t_family]
    properties:
      a_pct:
        type: number
        exclusiveMinimum: 0
        maximum: 100
        description: JK drop-weight A, the limiting t10 (%)
      b_t_per_kwh:
        type: number
        exclusiveMinimum: 0
        maximum: 20
        description: JK drop-weight b (t/kWh); t10 = A(1 − exp(−b Ecs)), Ecs in kWh/t
      t_family:
        type: object
        additionalProperties: false
        required: [t10, t2, t4, t25, t50, t75]
        description: t_n (%) at each t10 (%) from the ore's drop-weight tests; monotone
        properties:
          t10: {$ref: "#/$defs/percent_list"}
          t2: {$ref: "#/$defs/percent_list"}
          t4: {$ref: "#/$defs/percent_list"}
          t25: {$ref: "#/$defs/percent_list"}
          t50: {$ref: "#/$defs/percent_list"}
          t75: {$ref: "#/$defs/percent_list"}
          scale: {type: number, minimum: 0.2, maximum: 5, default: 1.0, description: "exponent s on the ratios t_n/t10 of the table, t_n' = t10 (t_n/t10)^s: 1 = the table as measured, > 1 a wider product around t10 (this project's handle on the t-family's uncertainty, not a JK convention) (-)"}
      size_effect:
        type: object
        additionalProperties: false
        default: {}
        properties:
          model:
            type: string
            enum: [none, shi_kojovic]
            default: none
            description: none = eq. (2) for every size; shi_kojovic = t10 = A{1 − exp[−f_mat x (E − E_min)]}
          f_mat_kg_per_j_m: {type: number, exclusiveMinimum: 0, maximum: 100, description: "Shi–Kojovic f_mat (kg/(J·m))"}
          e_min_j_per_kg: {type: number, minimum: 0, maximum: 10000, default: 0, description: "Shi–Kojovic threshold energy (J/kg)"}
        if: {properties: {model: {const: shi_kojovic}}, required: [model]}
        then: {required: [f_mat_kg_per_j_m]}
      hardin:
        type: object
        additionalProperties: false
        default: {}
        description: compression breakage B_r = S^n_b/(1 + S^n_b), S = (σ_oct/σ_s)(e/e_ref)^κ (Hardin 1985 form)
        properties:
          strength_pa: {type: number, exclusiveMinimum: 0, maximum: 1.0e+10, default: 3.0e+7, description: "σ_s, octahedral stress giving B_r = 1/2 at e_ref (Pa)"}
          n_b: {type: number, exclusiveMinimum: 0, maximum: 10, default: 1.0, description: "exponent n_b (-)"}
          void_ratio_ref: {type: number, exclusiveMinimum: 0, maximum: 5, default: 0.6, description: "reference void ratio e_ref (-)"}
          void_ratio_exponent: {type: number, minimum: 0, maximum: 10, default: 1.0, description: "void-ratio sensitivity κ (-)"}
          fractal_dimension: {type: number, minimum: 1.5, exclusiveMaximum: 3, default: 2.5, description: "limit grading F = (d/d_max)^(3−D) (-)"}
      appearance:
        type: object
        additionalProperties: false
        default: {}
        description: >
          t-family convention that rebuilds a broken parent's product from its t_n
          (docs/t_family_conventions.md). t1_knot = t1 100 % at the parent size, natural cubic
          spline in ln size and ln passing (what JK-style crusher calibrations assume);
          no_t1_knot = power laws between the t_n, the t4–t2 law continued up to the parent size
          (vanishing energy moves nothing out of a class)
        properties:
          crushers: {type: string, enum: [t1_knot, no_t1_knot], default: t1_knot, description: "convention of crushers and rock breakers (a device's own appearance key overrides it)"}
          low_energy: {type: string, enum: [t1_knot, no_t1_knot], default: no_t1_knot, description: "convention of transfers, ore passes, bins, stockpiles and the cave's impact and shear"}

  cave:
    type: object
    description: the cave as a comminution device (paper §4) — its sector DEM, draw and loading
    additionalProperties: false
    required: [air_gap_m]
    properties:
      loading:
        type: string
        enum: [dem, nominal]
        default: dem
        description: >
          where each drawn element's loading comes from: `dem` = the sector DEM's element histories
          (the hybrid method); `nominal` = one labelled quick-look path from `cave.nominal` for all ore
      shear_efficiency_xi:
        oneOf:
          - {$ref: "#/$defs/fraction"}
          - {type: string, enum: [from_shear_cell]}
        default: 0.05
        description: "ξ, fraction of frictional work available for comminution (-), eq. (6); a number, or `from_shear_cell` = the shear-cell study's ξ_B"
      air_gap_m:
        type: number
        minimum: 0
        maximum: 500
        description: free-fall height through the air gap above the muck pile (m), eq. (5); constant unless air_gap_table is given
      air_gap_table:
        type: [object, "null"]
        default: null
        additionalProperties: false
        required: [months, height_m]
        description: air gap against draw time, linear between points and constant beyond them (replaces air_gap_m for entering elements)
        properties:
          months: {type: array, minItems: 2, maxItems: 200, items: {type: number, minimum: 0, maximum: 600}, description: "draw months, increasing (month)"}
          height_m: {type: array, minItems: 2, maxItems: 200, items: {type: number, minimum: 0, maximum: 500}, description: "air gap at those months (m)"}
      energy_bins: {type: [integer, "null"], minimum: 1, maximum: 100000, default: null, description: "null: one product per drawn element (exact); a number: elements grouped into this many bins of impact and shear energy per window, one product each (docs/speed_accuracy.md; the ξ back-analysis always uses the exact path)"}
      oversize_m:
        type: number
        exclusiveMinimum: 0
        maximum: 20
        default: 1.5
        description: fragments above this size need secondary breaking at the drawpoint (m); reported as % oversize
      fragment_shape_factor:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.524
        description: "fragment volume-shape factor k_v = V/d³, d the sieve size (-); 0.524 = π/6, a sphere of the class's size; flatter rock fragments have a smaller k_v and so more fragments per kt (the forecast's oversize fragments per kt, docs/forecast.md)"
      sector:
        type: object
        additionalProperties: false
        default: {}
        description: sector geometry of the DEM (m); drawpoints on a regular grid, one drawbell each
        properties:
          drawpoints_x: {type: integer, minimum: 1, maximum: 8, default: 2, description: "drawpoints along x (-)"}
          drawpoints_y: {type: integer, minimum: 1, maximum: 8, default: 2, description: "drawpoints along y (-)"}
          spacing_x_m: {type: number, minimum: 5, maximum: 60, default: 15.0, description: "drawpoint spacing along x (m)"}
          spacing_y_m: {type: number, minimum: 5, maximum: 60, default: 18.0, description: "drawpoint spacing along y (m)"}
          opening_m: {type: number, minimum: 1, maximum: 20, default: 4.5, description: "side of the square drawbell opening (m)"}
          drawbell_depth_m: {type: number, minimum: 1, maximum: 40, default: 12.0, description: "height of the drawbell from its opening to the apex pillars (m)"}
          column_height_m: {type: number, minimum: 10, maximum: 600, default: 200.0, description: "caved column above the apex pillars, held at this height by caved rock entering at the top (m)"}
          boundary: {type: string, enum: [periodic, walls], default: periodic, description: "lateral boundaries: periodic (an infinite regular layout) or frictional walls (an isolated sector)"}
          element_radius_m: {type: number, minimum: 0.2, maximum: 5, default: 1.5, description: "mean radius of the DEM material elements (m); each element carries the mine's PSD"}
          radius_spread: {type: number, minimum: 0, maximum: 0.5, default: 0.15, description: "elements have radii R(1 ± spread), half of them each (-)"}
      draw:
        type: object
        additionalProperties: false
        default: {}
        description: the draw schedule; mass drawn is the clock (months = mass drawn / draw rate)
        properties:
          rate_factors:
            type: [array, "null"]
            default: null
            items: {type: number, minimum: 0.05, maximum: 20}
            maxItems: 64
            description: "per-drawpoint multiples of mine.draw_rate_t_per_day, x fastest (null = all 1: uniform, interactive draw) (-)"
          schedule_csv: {type: [string, "null"], default: null, maxLength: 500, description: "production schedule (CSV: drawpoint, period_start_month, period_end_month, tonnes; docs/schedule.md): each drawpoint draws its tonnes over each of its periods and is idle between them; replaces draw_rate_t_per_day and rate_factors (null = constant rates)"}
          event_steps: {type: integer, minimum: 10, maximum: 1000000, default: 800, description: "DEM steps between extraction events: sets the (accelerated) draw speed (-); 800 keeps the drawpoint P50 within 0.9 % of 1600 (400: 8 %, docs/speed_accuracy.md)"}
          extraction_height_m: {type: [number, "null"], exclusiveMinimum: 0, maximum: 30, default: null, description: "height of the extraction zone above each opening; elements whose centres are in it are drawn at an event (m); null = 1.5 element diameters"}
          sample_every_events: {type: integer, minimum: 1, maximum: 100000, default: 1, description: "element states are sampled every this many events (-); an element drawn between samples loses the strain of its last stretch, which is where it shears most"}
          energy_every_steps: {type: integer, minimum: 1, maximum: 1000000, default: 100, description: "DEM steps between the energy frames (every contact's dissipation rates, integrated in time: cave energy budget and each element's frictional work); must divide event_steps (-); 100 holds 99 % of the budget's dissipation on the CI sector, 200 96 %"}
          warm_up_columns: {type: number, minimum: 0, maximum: 10, default: 1.0, description: "column masses (footprint × column height × bulk density) drawn before the mine's month 0, so that the windows see a mature cave whose rock came down the whole column; 0 = report from the settled fill (-)"}
      dem:
        type: object
        additionalProperties: false
        default: {}
        description: contact model of the material elements (linear spring, like PFC); DEM time is accelerated
        properties:
          kn_n_per_m: {type: number, exclusiveMinimum: 0, maximum: 1.0e+12, default: 2.0e+8, description: "normal contact stiffness K_n (N/m); the overlap at the column base is about σ_v (2R)² / K_n; the deepest (impacts, pinches) are recorded in draw.json → energy_budget → max_pair_overlap_ratio, max_wall_overlap_ratio (docs/cave.md §Contacts)"}
          kt_ratio: {type: number, exclusiveMinimum: 0, maximum: 2, default: 0.7, description: "K_t / K_n (-)"}
          restitution: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.3, description: "coefficient of restitution (-)"}
          friction: {type: number, minimum: 0, maximum: 2, default: 0.6, description: "element–element and element–wall friction coefficient (-)"}
          rolling_friction: {type: number, minimum: 0, maximum: 1, default: 0.1, description: "rolling friction coefficient (LIGGGHTS cdt model), a stand-in for angular fragments (-)"}
          youngs_modulus_pa: {type: number, exclusiveMinimum: 5.0e+6, maximum: 1.0e+12, default: 1.0e+8, description: "Young's modulus for the Rayleigh-time check (Pa)"}
          poisson_ratio: {type: number, minimum: 0, maximum: 0.5, default: 0.25, description: "Poisson's ratio (-)"}
          settle_s: {type: number, exclusiveMinimum: 0, maximum: 10000, default: 30.0, description: "DEM time for the fill to settle before the draw (s): a half with caved rock topping up the column and a viscous drag, a quarter with the drag only, a quarter undamped (checked at rest)"}
          timestep_fraction: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.05, description: "automatic timestep as a fraction of the linear contact time (-): a settled periodic column kept ringing at 0.1 (kinetic energy growing) and came to rest at 0.05"}
          timestep_s: {type: [number, "null"], exclusiveMinimum: 0, maximum: 1.0, default: null, description: "DEM timestep (s); null = timestep_fraction × the critical time"}
          seed: {type: integer, minimum: 1, maximum: 100000000, default: 20231, description: "random seed of the fill and of the top-up layers, made in Python: the same elements at any rank count (-)"}
          ranks: {type: integer, minimum: 1, maximum: 4096, default: 2, description: "MPI ranks of the cave DEM runs (the rules' threads); part of the DEM key: the trajectories differ in their last digits with the rank count"}
      zones:
        type: object
        additionalProperties: false
        default: {}
        description: flow zones of an element over a sample interval, by rates per month of draw
        properties:
          shear_rate_per_month: {type: number, exclusiveMinimum: 0, maximum: 1000, default: 0.5, description: "shearing (IMZ edge) when the shear strain rate is at least this (1/month)"}
          speed_m_per_month: {type: number, exclusiveMinimum: 0, maximum: 1.0e+4, default: 2.0, description: "otherwise plug flow when moving at least this fast, else stagnant (m/month)"}
          strain_neighbours: {type: integer, minimum: 6, maximum: 64, default: 12, description: "neighbours in each element's least-squares deformation gradient (-)"}
          strain_interval_months: {type: number, minimum: 0, maximum: 24, default: 1.0, description: "strain is measured over intervals of this much draw (month; 0 = between consecutive samples): summing sample-to-sample strain piles up the elements' non-affine rattling (docs/cave.md §3)"}
      nominal:
        type: object
        additionalProperties: false
        default: {}
        description: >
          the quick-look path of `loading: nominal` (not the hybrid method): one representative
          stress–strain path for all drawn ore
        properties:
          normal_stress_pa: {type: number, minimum: 0, maximum: 1.0e+9, default: 1.0e+6, description: "σ in the shearing IMZ edge (Pa)"}
          shear_strain: {type: number, minimum: 0, maximum: 1000, default: 2.0, description: "Γ, total shear strain along the path (-)"}
          octahedral_stress_pa: {type: number, minimum: 0, maximum: 1.0e+10, default: 5.0e+6, description: "σ_oct in stagnant zones for Hardin compression (Pa)"}
          void_ratio: {type: number, exclusiveMinimum: 0, maximum: 5, description: "void ratio e of the caved rock (-); default e = n/(1 − n) from mine.bulk_porosity n; if given it must agree with it within ± 0.005"}

  circuit:
    type: object
    description: the handling circuit from drawpoint to SAG feed
    additionalProperties: false
    required: [devices]
    properties:
      devices:
        type: array
        minItems: 1
        maxItems: 50
        items: {$ref: "#/$defs/device"}
        description: ordered handling devices from drawpoint to SAG feed

  shear_cell:
    type: object
    additionalProperties: false
    default: {}
    description: annular shear-cell DEM study of shear attrition (paper §3, docs/design.md §6); the defaults are the full study
    properties:
      contact_model: {type: string, enum: [hooke/stiffness, hertz], default: hooke/stiffness, description: "LIGGGHTS contact model; linear (hooke/stiffness) keeps K_n in law (3) constant"}
      kn_n_per_m: {type: number, exclusiveMinimum: 0, maximum: 1.0e+9, default: 1500.0, description: "linear normal contact stiffness K_n (N/m)"}
      kt_ratio: {type: number, exclusiveMinimum: 0, maximum: 2, default: 0.8, description: "tangential stiffness K_t / K_n (-)"}
      restitution: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.5, description: "coefficient of restitution, sets the contact damping (-)"}
      friction: {type: number, minimum: 0, maximum: 2, default: 0.5, description: "interparticle friction coefficient μ (-)"}
      youngs_modulus_pa: {type: number, exclusiveMinimum: 5.0e+6, maximum: 1.0e+12, default: 6.0e+6, description: "Young's modulus (Pa): Hertz stiffness, and the Rayleigh time of the timestep check (LIGGGHTS needs > 5e6 Pa)"}
      poisson_ratio: {type: number, minimum: 0, exclusiveMaximum: 0.5, default: 0.25, description: "Poisson's ratio (-)"}
      density_kg_m3: {type: number, exclusiveMinimum: 0, maximum: 20000, default: 2500.0, description: "particle density (kg/m³)"}
      particle_radius_m: {type: number, exclusiveMinimum: 0, maximum: 0.05, default: 5.0e-4, description: "mean sample particle radius R (m)"}
      radius_spread: {type: number, minimum: 0, maximum: 0.4, default: 0.1, description: "half the sample is R(1 − s), half R(1 + s) (-)"}
      plate_radius_m: {type: number, exclusiveMinimum: 0, maximum: 0.05, default: 5.0e-4, description: "radius of the glued plate spheres, sets the roughness (m)"}
      length_x_m: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.016, description: "periodic cell length in the shear direction (m)"}
      length_y_m: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.008, description: "periodic cell width (m)"}
      particles: {type: integer, minimum: 20, maximum: 200000, default: 1500, description: "number of sample particles inserted (-)"}
      plate_speed_m_s: {type: number, exclusiveMinimum: 0, maximum: 10, default: 0.25, description: "relative plate speed V (m/s)"}
      strain_target: {type: number, exclusiveMinimum: 0, maximum: 1000, default: 12.5, description: "shear strain Γ_max of the shear stage (-); 12.5 keeps ω̂ within 0.7 % of Γ_max = 50 (docs/speed_accuracy.md)"}
      sample_every_steps: {type: integer, minimum: 1, maximum: 100000, default: 200, description: "steps between contact samples for the slip work (-); 200 keeps ω̂ within 0.11 % of sampling every 25 steps (docs/speed_accuracy.md)"}
      servo_drag_n_s_per_m: {type: number, exclusiveMinimum: 0, maximum: 1000, default: 0.1, description: "servo drag per top-plate sphere (N·s/m)"}
      settle_steps: {type: integer, minimum: 0, maximum: 10000000, default: 20000, description: "gravity settling steps (-)"}
      ramp_steps: {type: integer, minimum: 1, maximum: 10000000, default: 10000, description: "steps ramping the normal load to σ_N (-)"}
      hold_steps: {type: integer, minimum: 1, maximum: 10000000, default: 15000, description: "steps holding σ_N before the restart is written (-)"}
      hold_extensions: {type: integer, minimum: 0, maximum: 1000, default: 10, description: "further holds of hold_steps each allowed until σ_N and the gap are steady (numerics.compaction_tolerance); the compaction fails with the numbers when they are not (-)"}
      timestep_s: {type: [number, "null"], exclusiveMinimum: 0, maximum: 1.0, default: null, description: "DEM timestep (s); null = numerics.timestep_fraction × the critical time"}
      seed: {type: integer, minimum: 10000, maximum: 2000000000, default: 32452843, description: "random seed of the packing (-)"}
      ranks: {type: integer, minimum: 1, maximum: 256, default: 1, description: "MPI ranks per DEM run (-); part of the DEM key (the insert/pack fill and the float sums change with the decomposition)"}
      study_xi:
        type: object
        additionalProperties: false
        default: {}
        description: study 1, one σ_N and several ξ (paper Fig. 4)
        properties:
          sigma_n_pa: {type: number, exclusiveMinimum: 0, maximum: 1.0e+8, default: 24800.0, description: "normal stress σ_N (Pa)"}
          xi: {type: array, minItems: 1, maxItems: 20, items: {type: number, exclusiveMinimum: 0, maximum: 100}, default: [0.001, 0.01, 0.1, 1.0], description: "attrition efficiencies ξ (-)"}
      study_stress:
        type: object
        additionalProperties: false
        default: {}
        description: study 2, one ξ and several σ_N
        properties:
          xi: {type: number, exclusiveMinimum: 0, maximum: 100, default: 0.1, description: "attrition efficiency ξ (-)"}
          sigma_n_pa: {type: array, minItems: 1, maxItems: 20, items: {type: number, exclusiveMinimum: 0, maximum: 1.0e+8}, default: [24800.0, 50000.0, 100000.0, 150000.0], description: "normal stresses σ_N (Pa)"}

  attrition:
    type: object
    additionalProperties: false
    default: {}
    description: microphysical attrition law (3) and the laboratory comparison
    properties:
      lab_data_csv:
        type: [string, "null"]
        pattern: "^[A-Za-z0-9_./-]+$"
        default: null
        description: "CSV with shear_strain, fraction_retained_largest_sieve, relative to the working directory; read and checked at validation; null = the shipped reconstruction of the paper's fit"
      normalisation:
        type: string
        enum: [kn_r2, kn_r]
        default: kn_r2
        description: "E_i in law (3): K_n R² (J, default) or K_n R (the paper literally, N)"
      lab_material:
        type: object
        additionalProperties: false
        default: {}
        description: >
          breakage of the laboratory material, through which ξ_B is calibrated in the cave's own measure
          (ξ × slip work per kg → eq. 2 t10 with the ore's t-family → fraction kept on the largest sieve;
          docs/shear_cell.md). Extrudate 'C' has no published drop-weight A and b: the defaults are
          ASSUMED (the example ore's), and ξ_B scales as 1/(A·b) for small decays
        properties:
          a_pct: {type: number, exclusiveMinimum: 0, maximum: 100, default: 62.0, description: "JK A of the lab material (%); default assumed"}
          b_t_per_kwh: {type: number, exclusiveMinimum: 0, maximum: 20, default: 0.9, description: "JK b of the lab material (t/kWh); default assumed"}
          top_size_m: {type: number, exclusiveMinimum: 0, maximum: 1, default: 4.0e-3, description: "upper size of the mono-sized lab feed (m); default assumed (the √2 sieve above 2.8 mm)"}
          largest_sieve_m: {type: number, exclusiveMinimum: 0, maximum: 1, default: 2.8e-3, description: "largest sieve of the lab test, the one whose retained fraction decays at α_B (m); 2.8 mm in Bridgwater et al. (2003), paper §3.3"}
          source: {type: string, enum: [assumed, measured], default: assumed, description: "whether a_pct and b_t_per_kwh were measured on the lab material (recorded in xi_b.json)"}

  measured:
    type: object
    additionalProperties: false
    default: {}
    description: >
      measured PSDs for the back-analysis of ξ (paper §4.1, Fig. 6): CSV files with a size column
      (size_m in m or size_mm in mm) and a passing column (passing as a fraction finer or passing_pct
      in %), see workflow/schemas/measured_psd.schema.yaml
    properties:
      drawpoint:
        type: object
        default: {}
        description: "measured sector drawpoint PSD per reporting window: a file, or a list of files (several campaigns), e.g. {00-06mo: a.csv, 06-12mo: [b.csv, c.csv]}"
        propertyNames: {pattern: "^[0-9]{2}(p[0-9])?-[0-9]{2}(p[0-9])?mo$"}
        additionalProperties:
          oneOf:
            - {type: string, minLength: 1, maxLength: 500}
            - {type: array, minItems: 1, maxItems: 100, items: {type: string, minLength: 1, maxLength: 500}}
      sag_feed_csv: {type: [string, "null"], default: null, maxLength: 500, description: "measured SAG-feed PSD of the last window (CSV), drawn dotted on cave_to_mill.png"}
      synthetic:
        type: object
        additionalProperties: false
        required: [xi]
        description: >
          when no measured drawpoint file is given: a SYNTHETIC measured set made by the workflow from
          this ξ plus Gaussian noise, to show that the back-analysis recovers it (labelled synthetic)
        properties:
          xi: {$ref: "#/$defs/fraction", description: "ξ that generates the synthetic sieving (-)"}
          noise_sd: {type: number, minimum: 0, maximum: 0.2, default: 0.01, description: "standard deviation of the noise on passing (fraction, -)"}
          seed: {type: integer, minimum: 0, maximum: 1000000000, default: 1, description: "random seed of the noise (-)"}
          noise_correlation: {type: number, minimum: 0, exclusiveMaximum: 1, default: 0.0, description: "AR(1) correlation of the noise between neighbouring sieves, coarse to fine (-)"}
          primary_x50_factor: {type: number, minimum: 0.5, maximum: 2.0, default: 1.0, description: "the synthetic set is made from a primary PSD with x50 × this factor, a discrepancy the fit does not know (-)"}
          bootstrap_elements: {type: boolean, default: false, description: "made from the drawn elements resampled with replacement (seed), a stand-in for another DEM fill"}
          sieves_m:
            type: array
            minItems: 3
            maxItems: 100
            items: {type: number, exclusiveMinimum: 0, maximum: 100}
            default: [2.0, 1.5, 1.0, 0.75, 0.5, 0.3, 0.2, 0.1, 0.05, 0.02]
            description: "sieve sizes of the synthetic sieving (m)"
      xi_bounds:
        type: array
        minItems: 2
        maxItems: 2
        items: {$ref: "#/$defs/fraction"}
        default: [1.0e-4, 1.0]
        description: "search bounds [low, high] of the back-analysed ξ, low < high (-)"
      fit_with:
        type: [array, "null"]
        maxItems: 4
        uniqueItems: true
        items: {type: string, enum: [primary_psd.x50_m, primary_psd.n, ore.hardin.strength_pa, ore.hardin.n_b, ore.a_pct, ore.b_t_per_kwh, ore.t_family.scale, cave.air_gap_m, mine.bulk_porosity]}
        default: null
        description: "inputs fitted together with ξ in the back-analysis, each with its prior from uncertainty.inputs (docs/backanalysis.md); null = primary_psd.x50_m and ore.hardin.strength_pa, those of the two that have a distribution there; [] fits ξ alone, which claims a precision the data do not have when another input is off"

  numerics:
    type: object
    additionalProperties: false
    default: {}
    description: numerical knobs of the DEM scenes
    properties:
      rayleigh_fraction: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.1, description: "largest allowed timestep as a fraction of the critical time (Rayleigh, and linear contact time) (-); the shear cell integrates unstably at 0.15 (ω̂ 4× off, docs/speed_accuracy.md)"}
      timestep_fraction: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.1, description: "automatic timestep as a fraction of the critical time (-)"}
      slip_tolerance: {type: number, minimum: 0, maximum: 0.5, default: 1.0e-3, description: "a contact slides when K_t|history| ≥ (1 − tol) μ|F_n| (-)"}
      compaction_tolerance: {type: number, exclusiveMinimum: 0, maximum: 0.5, default: 0.01, description: "the compacted sample is steady when, over the last quarter of a hold, the mean σ_N is within this fraction of the target and the gap drifts by less than this fraction between the window's halves (-)"}

  speed_accuracy:
    type: object
    additionalProperties: false
    default: {}
    description: >
      `snakemake speed_accuracy`: convergence of each numerical knob, one at a time around this
      config's values, against the finest value listed (the reference); every setting is a cached
      job (docs/speed_accuracy.md). Lists name the values to run; this config's own value is always
      added.
    properties:
      budget:
        type: object
        additionalProperties: false
        default: {}
        description: the error a default may have against the fine reference
        properties:
          omega_hat: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.02, description: "relative error of ω̂ (-)"}
          passing_pp: {type: number, exclusiveMinimum: 0, maximum: 100, default: 2.0, description: "passing at any sieve (percentage points)"}
          p50_p80: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.05, description: "relative error of P50 and of P80 (-)"}
      shear_cell:
        type: object
        additionalProperties: false
        default: {}
        description: shear-cell knobs, each run at one σ_N and fitted at one ξ
        properties:
          sigma_n_pa: {type: number, exclusiveMinimum: 0, maximum: 1.0e+8, default: 24800.0, description: "normal stress of every run (Pa)"}
          xi: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.1, description: "ξ of the ω̂ fit (-)"}
          particles: {$ref: "#/$defs/study_integers", default: [500, 1000, 3000]}
          timestep_fraction: {$ref: "#/$defs/study_fractions", default: [0.05]}
          sample_every_steps: {$ref: "#/$defs/study_integers", default: [25, 100, 400]}
          strain_target: {$ref: "#/$defs/study_numbers", default: [6.25, 25.0, 50.0]}
          kn_n_per_m: {$ref: "#/$defs/study_numbers", default: [375.0, 750.0, 3000.0, 6000.0]}
      cave:
        type: object
        additionalProperties: false
        default: {}
        description: cave knobs, on a study sector (the mine's sector with `sector` replacing its keys)
        properties:
          sector:
            type: object
            default: {drawpoints_x: 1, drawpoints_y: 1, column_height_m: 100.0}
            description: "keys of cave.sector replaced for every cave setting (validated as cave.sector)"
          report_months: {type: array, minItems: 1, maxItems: 4, items: {type: number, exclusiveMinimum: 0, maximum: 120}, default: [6.0, 12.0], description: "window ends compared (month)"}
          element_radius_m: {$ref: "#/$defs/study_numbers", default: [1.0]}
          event_steps: {$ref: "#/$defs/study_integers", default: [100, 400, 1600]}
          sample_every_events: {$ref: "#/$defs/study_integers", default: [2, 4, 8]}
          strain_interval_months: {$ref: "#/$defs/study_numbers", default: [0.25, 0.5, 2.0]}
          column_height_m: {$ref: "#/$defs/study_numbers", default: [50.0, 200.0]}
      comminution:
        type: object
        additionalProperties: false
        default: {}
        description: comminution knobs, on this mine's cave histories
        properties:
          size_ratio: {$ref: "#/$defs/study_numbers", default: [2.0, 1.189207115002721]}
          energy_bins: {$ref: "#/$defs/study_integers", default: [8, 16, 32, 64, 128, 256]}

  uncertainty:
    type: object
    additionalProperties: false
    default: {}
    description: >
      uncertainty bands and global sensitivity (docs/uncertainty.md): the inputs below are sampled
      (Sobol quasi-random, Saltelli's scheme) and pushed through the hybrid post-processing and the
      circuit with the DEM element histories fixed (the DEM never re-runs for a sample). No inputs:
      no bands (the charts show the deterministic curves only).
    properties:
      samples: {type: integer, minimum: 8, maximum: 65536, default: 1024, description: "Sobol base samples N, a power of 2; the model runs N (D + 2) times for D inputs, the bands use 2N of them (-)"}
      seed: {type: integer, minimum: 0, maximum: 1000000000, default: 1, description: "seed of the scrambled Sobol sequence and of the bootstrap of the confidence intervals (-)"}
      element_bins: {type: [integer, "null"], minimum: 1, maximum: 100000, default: 64, description: "drawn elements grouped into this many loading bins per window for the samples (one impact and shear product per bin and sample; compression per element); null = every element's own product (exact, ~50 ms per sample for 10⁴ elements); benchmarks/results/uncertainty.csv gives the error"}
      inputs:
        type: object
        default: {}
        maxProperties: 40
        description: >
          uncertain inputs by config key: cave.shear_efficiency_xi, ore.a_pct, ore.b_t_per_kwh,
          ore.a_times_b (A·b, then A = A·b / b; not with ore.a_pct), ore.t_family.scale,
          ore.hardin.strength_pa, ore.hardin.n_b, primary_psd.x50_m, primary_psd.n (Rosin–Rammler) or
          primary_psd.b (Swebrec), cave.air_gap_m, mine.bulk_porosity, circuit.<device>.d50c_m
          (screen, grizzly), circuit.<device>.k1_m / k2_m / t10_pct (crusher)
        additionalProperties: {$ref: "#/$defs/uncertain_input"}
      correlations:
        type: array
        default: []
        maxItems: 20
        description: "Gaussian-copula correlations between pairs of inputs (e.g. A and b of a drop-weight fit, strongly negative); the sensitivity indices are then those of the Cholesky-ordered independent parts (docs/uncertainty.md)"
        items:
          type: object
          additionalProperties: false
          required: [inputs, coefficient]
          properties:
            inputs: {type: array, minItems: 2, maxItems: 2, items: {type: string, maxLength: 80}, description: "the two input keys"}
            coefficient: {type: number, minimum: -1, maximum: 1, description: "correlation coefficient of their normal scores (-)"}
      confidence_level: {type: number, exclusiveMinimum: 0.5, exclusiveMaximum: 1, default: 0.95, description: "level of the bootstrap confidence intervals of the Sobol indices (-)"}
