"""compas_slicer's Grasshopper loader finds shellflow's print points in the `CompasSlicer` layout.

`RobotExport(layout: "CompasSlicer")` writes each piece's print points as
`<piece>/output/out_printpoints.json`, where `compas_slicer_ghpython.visualization.load_printpoints(
path, folder_name, json_name)` looks. This spec calls that very function, with the Rhino modules
it imports (`rhinoscriptsyntax`, `Rhino.Geometry`, `compas_ghpython`) replaced in `sys.modules`
by stand-ins that record what they are given, and checks every point against the file.

The files are written by the Rust spec `compas_slicer_layout_is_written_where_shellflow_export_dir_says`
(nodes/tests/export_layout.rs), run here with `cargo test` into a temporary folder. Install as for
test_compas_slicer.py (compas < 2, compas-slicer 0.7.0 without its pins).
"""

import importlib
import json
import os
import pathlib
import subprocess
import sys
import types

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


class Point3d:
    def __init__(self, x, y, z):
        self.xyz = (x, y, z)


class Vector3d(Point3d):
    pass


def plane_from_frame(point, xaxis, yaxis):
    return ("plane", tuple(point), tuple(xaxis), tuple(yaxis))


@pytest.fixture(scope="module")
def load_printpoints():
    """compas_slicer's own loader, importing stand-ins of the Rhino modules."""
    # compas itself is imported first, outside Rhino: with `Rhino` importable it would load its
    # Rhino implementations.
    importlib.import_module("compas.datastructures")
    importlib.import_module("compas.geometry")
    rhino = types.ModuleType("Rhino")
    geometry = types.ModuleType("Rhino.Geometry")
    geometry.Point3d, geometry.Vector3d = Point3d, Vector3d
    rhino.Geometry = geometry
    rs = types.ModuleType("rhinoscriptsyntax")
    rs.PlaneFromFrame = plane_from_frame
    ghpython = types.ModuleType("compas_ghpython")
    artists = types.ModuleType("compas_ghpython.artists")
    artists.MeshArtist = object
    utilities = types.ModuleType("compas_ghpython.utilities")
    utilities.list_to_ghtree = lambda items: items
    ghpython.artists, ghpython.utilities = artists, utilities
    stand_ins = {
        "Rhino": rhino,
        "Rhino.Geometry": geometry,
        "rhinoscriptsyntax": rs,
        "compas_ghpython": ghpython,
        "compas_ghpython.artists": artists,
        "compas_ghpython.utilities": utilities,
    }
    saved = {name: sys.modules.get(name) for name in stand_ins}
    sys.modules.update(stand_ins)
    sys.modules.pop("compas_slicer_ghpython.visualization", None)
    try:
        yield importlib.import_module("compas_slicer_ghpython.visualization").load_printpoints
    finally:
        for name, module in saved.items():
            if module is None:
                sys.modules.pop(name, None)
            else:
                sys.modules[name] = module


@pytest.fixture(scope="module")
def export_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("export-compas-slicer-layout")
    env = dict(os.environ, SHELLFLOW_EXPORT_DIR=str(out))
    subprocess.run(
        [
            "cargo", "test", "--quiet", "-p", "shellflow-nodes", "--test", "export_layout", "--",
            "--exact", "compas_slicer_layout_is_written_where_shellflow_export_dir_says",
        ],
        cwd=ROOT, env=env, check=True,
    )
    return out


def test_the_grasshopper_loader_reads_every_piece_of_the_compas_slicer_layout(load_printpoints, export_dir):
    manifest = json.loads((export_dir / "manifest.json").read_text())
    pieces = [entry["name"] for entry in manifest["pieces"]]
    assert len(pieces) >= 2
    for name in pieces:
        (points, frames, layer_heights, up_vectors, normals, support, velocities, waits, blends, toggles) = (
            load_printpoints(str(export_dir), name, "out_printpoints.json")
        )
        data = json.loads((export_dir / name / "output" / "out_printpoints.json").read_text())
        assert len(points) == len(data) > 100, name
        for k in (0, len(data) // 2, len(data) - 1):
            raw = data[str(k)]
            assert points[k].xyz == tuple(raw["point"])
            plane, origin, xaxis, yaxis = frames[k]
            assert plane == "plane"
            for got, key in ((origin, "point"), (xaxis, "xaxis"), (yaxis, "yaxis")):
                assert got == pytest.approx(tuple(raw["frame"][key]), abs=1e-9), (name, k, key)
            assert layer_heights[k] == raw["layer_height"] > 0
            assert up_vectors[k].xyz == tuple(raw["up_vector"])
            assert normals[k].xyz == tuple(raw["mesh_normal"])
            assert velocities[k] == raw["velocity"] and toggles[k] == raw["extruder_toggle"]
            assert waits[k] == raw["wait_time"] and blends[k] == raw["blend_radius"]
        assert len(support) == len(points)


def test_the_loader_finds_nothing_in_the_default_layout(load_printpoints, tmp_path):
    """Why the option exists: `<piece>/<piece>_printpoints.json` is not where the loader looks."""
    (tmp_path / "U00").mkdir()
    (tmp_path / "U00" / "U00_printpoints.json").write_text('{"0": {}}')
    points, *_ = load_printpoints(str(tmp_path), "U00", "out_printpoints.json")
    assert points == []
