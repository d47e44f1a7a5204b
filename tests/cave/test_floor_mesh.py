"""The drawbell floor must be a conforming mesh: LIGGGHTS 3.8 drops the contact of a sphere with one
of two coplanar triangles sharing a node, and at a T-junction that let elements pressed onto the
apex pillars sink through them and leave the box ("Lost atoms", every shipped mine at the defaults).
Checked on the mesh itself and in LIGGGHTS with a sphere pushed along the pillars."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from cavefrag.cave import geometry as geo
from cavefrag.cave.keys import settle_params
from cavefrag.cave.setup import CaveSetup
from cavefrag.config import load_config
from cavefrag.liggghts.meshes import write_stl
from cavefrag.liggghts.runner import run_liggghts

REPO = Path(__file__).resolve().parents[2]


def t_junctions(points: np.ndarray, triangles: np.ndarray, tol: float = 1e-9) -> list[tuple[int, int]]:
    """(vertex, triangle) pairs where a mesh vertex lies inside one of the triangle's edges."""
    unique = np.unique(points.round(9), axis=0)
    found = []
    for t, tri in enumerate(triangles):
        for a, b in ((0, 1), (1, 2), (2, 0)):
            p, q = points[tri[a]], points[tri[b]]
            edge = q - p
            s = (unique - p) @ edge / (edge @ edge)
            off = np.linalg.norm(unique - p - s[:, None] * edge, axis=1)
            inside = (s > tol) & (s < 1 - tol) & (off < tol * max(1.0, np.linalg.norm(edge)))
            found += [(int(v), t) for v in np.flatnonzero(inside)]
    return found


def default_setup() -> CaveSetup:
    return CaveSetup.from_config(settle_params(load_config(REPO / "config" / "config.yaml")))


def test_the_check_finds_a_t_junction():
    full = geo._flat(0.0, 8.0, 0.0, 3.8, 0.0)  # a full-width strip beside two shorter pieces
    mesh = geo._quads_to_mesh([full, geo._flat(0.0, 3.8, 3.8, 4.2, 0.0), geo._flat(3.8, 8.0, 3.8, 4.2, 0.0)])
    assert t_junctions(*mesh)


@pytest.mark.parametrize("config", ["config/config.yaml", "config/ci.yaml", "config/mines/deep_strong.yaml"])
def test_the_drawbell_floor_has_no_t_junction_and_keeps_its_area(config):
    setup = CaveSetup.from_config(settle_params(load_config(REPO / config)))
    floor = geo.drawbell_floor(setup.geometry, setup.radius_large_m)
    assert t_junctions(*floor) == []
    g = setup.geometry
    assert geo.horizontal_projected_area_m2(floor) == pytest.approx(
        g.footprint_m2 - g.n_drawpoints * g.opening_m**2
    )


DECK = """atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region box block -1 {lx} -1 {ly} -4 20 units box
create_box 1 box
neighbor 0.3 bin
neigh_modify delay 0
fix m_kn all property/global kn peratomtypepair 1 2.0e8
fix m_kt all property/global kt peratomtypepair 1 1.4e8
fix m_gn all property/global gamman peratomtypepair 1 50.0
fix m_gt all property/global gammat peratomtypepair 1 50.0
fix m_E all property/global youngsModulus peratomtype 1.0e8
fix m_nu all property/global poissonsRatio peratomtype 0.25
fix m_e all property/global coefficientRestitution peratomtypepair 1 0.3
fix m_mu all property/global coefficientFriction peratomtypepair 1 0.0
fix m_rf all property/global coefficientRollingFriction peratomtypepair 1 0.0
pair_style gran model hooke/stiffness tangential history rolling_friction cdt
pair_coeff * *
timestep 1.0e-3
fix floor all mesh/surface/stress file floor.stl type 1
fix wall_contact all wall/gran model hooke/stiffness tangential history rolling_friction cdt &
  mesh n_meshes 1 meshes floor
create_atoms 1 single {x0} {y0} {z0} units box
set atom 1 diameter {diameter} density 2700.0
fix push all addforce 0.0 0.0 -{force}
fix integrate all nve/sphere
velocity all set {vx} {vy} 0.0 units box
variable z equal z[1]
thermo_style custom step v_z
thermo 100
run {steps}
"""


@pytest.mark.liggghts
@pytest.mark.skipif(shutil.which("liggghts") is None, reason="needs LIGGGHTS")
@pytest.mark.parametrize(
    ("start", "velocity"),
    [((1.0, 18.0), (1.0, 0.0)), ((15.0, 1.0), (0.0, 1.0)), ((1.0, 17.5), (1.0, 0.0))],
    ids=["along_y_18_across_the_corner", "along_x_15_across_the_corner", "along_y_17.5_over_the_seams"],
)
def test_a_sphere_pressed_onto_the_apex_pillars_stays_at_its_height_across_every_seam(
    tmp_path, start, velocity
):
    """0.3 R of overlap under a constant push; sliding (no friction) along the pillar strips and
    over the 4-cell corner, it must stay at D + R − F/K_n (it fell through at the first T-junction)."""
    setup = default_setup()
    g, radius = setup.geometry, setup.radius_small_m
    write_stl(tmp_path / "floor.stl", *geo.drawbell_floor(g, setup.radius_large_m))
    force, height = 0.3 * radius * 2.0e8, g.drawbell_depth_m + 0.7 * radius
    steps = int(
        min((g.length_x_m - 2.0) / max(velocity[0], 1e-9), (g.length_y_m - 2.0) / max(velocity[1], 1e-9))
        / 1e-3
    )
    deck = tmp_path / "push.in"
    values = {"lx": g.length_x_m + 1, "ly": g.length_y_m + 1, "x0": start[0], "y0": start[1], "z0": height}
    values |= {"diameter": 2 * radius, "force": force, "vx": velocity[0], "vy": velocity[1], "steps": steps}
    deck.write_text(DECK.format(**values))
    result = run_liggghts(deck, tmp_path, tmp_path / "log.txt")
    assert result.steps == steps
    text = (tmp_path / "log.txt").read_text()
    rows = [line.split() for line in text.splitlines() if line.strip() and line.split()[0].isdigit()]
    z = np.array([float(row[1]) for row in rows if len(row) == 2])
    assert len(z) > 50
    np.testing.assert_allclose(z, height, atol=1e-3 * radius)
