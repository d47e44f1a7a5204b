"""STL meshes written with meshio, checked by geometry and loaded by LIGGGHTS itself."""

from __future__ import annotations

import subprocess

import meshio
import numpy as np
import pytest

from cavefrag.liggghts.meshes import floor_with_openings, sawtooth_plate, triangle_areas, write_stl


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")  # meshio sniffing ASCII vs binary
def test_sawtooth_plate_covers_the_cell(tmp_path):
    points, triangles = sawtooth_plate(0.016, 0.008, 0.0, teeth=8, amplitude_m=4e-4)
    path = write_stl(tmp_path / "plate.stl", points, triangles)
    back = meshio.read(path)
    # projected area of the tilted facets equals the cell area
    normals = np.cross(
        points[triangles[:, 1]] - points[triangles[:, 0]], points[triangles[:, 2]] - points[triangles[:, 0]]
    )
    assert np.sum(0.5 * np.abs(normals[:, 2])) == pytest.approx(0.016 * 0.008, rel=1e-12)
    assert back.points[:, 2].max() == pytest.approx(4e-4)
    assert len(back.cells_dict["triangle"]) == len(triangles)


def test_floor_area_excludes_the_openings():
    openings = [(0.2, 0.4, 0.3, 0.5), (0.6, 0.8, 0.3, 0.5)]
    points, triangles = floor_with_openings(1.0, 1.0, 0.0, openings)
    assert triangle_areas(points, triangles).sum() == pytest.approx(1.0 - 2 * 0.04, rel=1e-12)
    with pytest.raises(ValueError, match="not inside the floor"):
        floor_with_openings(1.0, 1.0, 0.0, [(0.9, 1.2, 0.0, 0.1)])


def test_degenerate_triangles_are_refused(tmp_path):
    with pytest.raises(ValueError, match="degenerate"):
        write_stl(tmp_path / "bad.stl", np.zeros((3, 3)), np.array([[0, 1, 2]]))


@pytest.mark.liggghts
def test_liggghts_reads_the_meshes(tmp_path):
    write_stl(tmp_path / "plate.stl", *sawtooth_plate(0.016, 0.008, 0.001, teeth=8, amplitude_m=4e-4))
    write_stl(
        tmp_path / "floor.stl", *floor_with_openings(0.016, 0.008, 0.0005, [(0.006, 0.01, 0.002, 0.006)])
    )
    deck = tmp_path / "in.mesh"
    deck.write_text(
        "atom_style granular\natom_modify map array sort 0 0\nboundary p p f\nnewton off\n"
        "communicate single vel yes\nunits si\nregion box block 0 0.016 0 0.008 -0.001 0.01 units box\n"
        "create_box 1 box\nneighbor 0.0002 bin\nneigh_modify delay 0\n"
        "fix m1 all property/global youngsModulus peratomtype 1e7\n"
        "fix m2 all property/global poissonsRatio peratomtype 0.25\n"
        "fix m3 all property/global coefficientRestitution peratomtypepair 1 0.5\n"
        "fix m4 all property/global coefficientFriction peratomtypepair 1 0.5\n"
        "pair_style gran model hertz tangential history\npair_coeff * *\ntimestep 1e-6\n"
        "fix plate all mesh/surface file plate.stl type 1\nfix floor all mesh/surface file floor.stl type 1\n"
        "fix walls all wall/gran model hertz tangential history mesh n_meshes 2 meshes plate floor\nrun 10\n"
    )
    done = subprocess.run(
        ["liggghts", "-in", "in.mesh", "-log", "log.txt"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        errors="replace",
    )
    assert done.returncode == 0, done.stdout[-2000:]
    assert "ERROR" not in done.stdout
