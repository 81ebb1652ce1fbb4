"""compas_slicer reads shellflow's print points.

Every `<piece>/<piece>_printpoints.json` of the Enneper D6 export is loaded point by point with
`compas_slicer.geometry.PrintPoint.from_data` (the class compas_slicer's own loaders and its
Grasshopper components build), and a few values are checked against what the export promises.

The files are written by the Rust spec `export_folder_is_written_where_shellflow_export_dir_says`
(nodes/tests/export_files.rs), which this test runs with `cargo test` into a temporary folder.
To read an existing export instead, set SHELLFLOW_EXPORT_DIR to a folder that holds one.

Install (Python 3.11; see requirements.txt for why two steps):
    pip install -r tests/python/requirements.txt
    pip install --no-deps compas-slicer==0.7.0
Run from the repository root:
    python -m pytest tests/python
"""

import json
import math
import os
import pathlib
import subprocess

import pytest
from compas_slicer.geometry import PrintPoint

ROOT = pathlib.Path(__file__).resolve().parents[2]
SEGMENTS = {"start", "wall", "rib", "transition", "platform", "scaffold", "support_transition"}


@pytest.fixture(scope="session")
def export_dir(tmp_path_factory):
    given = os.environ.get("SHELLFLOW_EXPORT_DIR")
    if given and any(pathlib.Path(given).glob("*/*_printpoints.json")):
        return pathlib.Path(given)
    out = tmp_path_factory.mktemp("export")
    env = dict(os.environ, SHELLFLOW_EXPORT_DIR=str(out))
    subprocess.run(
        [
            "cargo", "test", "--quiet", "-p", "shellflow-nodes", "--test", "export_files", "--",
            "--exact", "export_folder_is_written_where_shellflow_export_dir_says",
        ],
        cwd=ROOT, env=env, check=True,
    )
    return out


@pytest.fixture(scope="session")
def files(export_dir):
    found = sorted(export_dir.glob("*/*_printpoints.json"))
    assert len(found) >= 2, f"no print points in {export_dir}"
    return found


def read(path):
    with open(path) as f:
        data = json.load(f)
    keys = [str(i) for i in range(len(data))]
    assert sorted(data, key=int) == keys, "a flat dict '0'..'N', as out_printpoints.json"
    return data, [PrintPoint.from_data(data[k]) for k in keys]


@pytest.fixture(scope="session")
def loaded(files):
    """Per file: (path, the JSON, the PrintPoints)."""
    return [(path, *read(path)) for path in files]


def close(a, b, tol=1e-9):
    return all(abs(x - y) <= tol for x, y in zip(a, b))


def test_every_print_point_loads_with_compas_slicer(loaded):
    total = 0
    for path, data, points in loaded:
        assert len(points) > 100, path.name
        for k, pp in enumerate(points):
            raw = data[str(k)]
            assert close(pp.pt, raw["pt"]) and close(pp.pt, raw["point"])
            assert pp.layer_height > 0
            # 15 mm/s on the piece, 23 on support, or slower where the export slows a move that
            # turns the tool too fast (to at most a tenth).
            assert any(0.1 * v - 1e-9 <= pp.velocity <= v for v in (15.0, 23.0)), pp.velocity
            assert pp.wait_time == 0.0
            assert pp.blend_radius >= 0.0
            assert isinstance(pp.extruder_toggle, bool)
            assert pp.is_feasible is True
            assert pp.attributes["segment_type"] in SEGMENTS
        total += len(points)
    print(f"{total} print points in {len(loaded)} files")


def test_frames_point_their_z_axis_against_up_and_support_points_lie_one_layer_below(loaded):
    for _, _, points in loaded:
        for pp in points[::25]:
            up = pp.up_vector
            assert abs(up.length - 1.0) < 1e-9
            # frame z = -up (compas_slicer's convention), or the tool leaned from it (at most 45°)
            # where its body would touch the print, by the angle the attributes give
            lean = math.degrees(math.acos(max(-1.0, min(1.0, -pp.frame.zaxis.dot(up)))))
            assert abs(lean - pp.attributes["lean_deg"]) < 1e-3 and lean <= 45.0 + 1e-9
            below = [p - pp.layer_height * u for p, u in zip(pp.pt, up)]
            assert close(pp.closest_support_pt, below, 1e-6)
            assert abs(pp.distance_to_support - pp.layer_height) < 1e-9


def test_support_is_printed_first_at_23_mm_s_or_slower_and_flow_is_h_w_v(loaded):
    for _, _, points in loaded:
        kinds = [pp.attributes["path_kind"] for pp in points]
        first_wall = kinds.index("wall")
        assert first_wall > 0 and all(k != "wall" for k in kinds[:first_wall])
        assert all(k == "wall" for k in kinds[first_wall:]), "support first, then the piece"
        for pp in points:
            a = pp.attributes
            if a["segment_type"] in ("platform", "scaffold"):
                assert 0.1 * 23.0 <= pp.velocity <= 23.0
            if a["segment_type"] in ("wall", "rib"):
                assert 0.1 * 15.0 <= pp.velocity <= 15.0
            if a["extrudes"]:
                assert math.isclose(a["flow"], pp.layer_height * a["width"] * pp.velocity, rel_tol=1e-9)
                assert 0.0 < a["flow_fraction"] <= 1.0
            else:
                assert a["flow"] == 0.0
        assert points[-1].extruder_toggle is False, "the extruder is off after the last point"
