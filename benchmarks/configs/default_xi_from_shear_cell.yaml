# The default mine with ξ from the shear cell (ξ_B through the breakage model, issue 16 item 2).
base: ../../config/config.yaml
mine: {name: example_cave_xi_b}
cave:
  shear_efficiency_xi: from_shear_cell
