"""Outputs as plain data, checked against the files the same run wrote (read here on their own):
a mesh as ``(vertices, faces)`` arrays, a partition as per-side patch arrays, pieces with
per-point arrays, the Table 1 stats as a dict. On the whole pipeline of a small Enneper surface
whose export is in compas_slicer's layout (``conftest.PIPELINE``)."""

import json

import numpy as np
import pytest

import shellflow_fab as sf


def read_obj(path):
    vertices, faces = [], []
    for line in path.read_text().splitlines():
        parts = line.split()
        if parts and parts[0] == "v":
            vertices.append([float(x) for x in parts[1:4]])
        elif parts and parts[0] == "f":
            faces.append([int(p.split("/")[0]) - 1 for p in parts[1:]])
    return np.array(vertices), np.array(faces)


def test_a_mesh_is_a_pair_of_vertex_and_face_arrays_equal_to_its_saved_obj(pipeline_run, pipeline_dir):
    vertices, faces = pipeline_run.output("surface")
    assert vertices.dtype == np.float64 and vertices.ndim == 2 and vertices.shape[1] == 3
    assert faces.dtype == np.int64 and faces.shape[1] == 4
    saved_vertices, saved_faces = read_obj(pipeline_dir / "out" / "surface.obj")
    np.testing.assert_allclose(vertices, saved_vertices, rtol=0, atol=1e-6)
    np.testing.assert_array_equal(faces, saved_faces)


def test_a_partition_gives_each_side_its_patches_as_face_arrays(pipeline_run):
    partition = pipeline_run.output("angle")
    vertices, faces = partition["mesh"]
    assert np.array_equal(faces, pipeline_run.output("surface")[1])
    edges = partition["edges"]
    assert edges.shape[1] == 2 and edges.max() < len(vertices)
    for side in ("U", "V"):
        data = partition[side]
        face_patch = data["face_patch"]
        assert face_patch.shape == (len(faces),)
        assert len(data["patches"]) == face_patch.max() + 1
        for k, patch in enumerate(data["patches"]):
            assert np.array_equal(np.sort(patch["faces"]), np.flatnonzero(face_patch == k)), (side, k)
            strip_faces = np.concatenate(patch["strips"]) if patch["strips"] else np.array([], dtype=np.int64)
            assert set(strip_faces) | set(patch["unsupported"]) <= set(patch["faces"])
            assert len(patch["closed"]) == len(patch["strips"])
        assert np.all(data["cut_edges"] < len(edges))


def test_pieces_carry_per_point_arrays_equal_to_their_exported_print_points(pipeline_run, pipeline_dir):
    pieces = pipeline_run.output("ribs")["pieces"]
    assert len(pieces) == 6
    export = pipeline_dir / "out" / "export"
    for piece in pieces:
        n = len(piece["position"])
        assert piece["position"].shape == (n, 3) and piece["t"].shape == (n, 3)
        for key in ("layer_height", "width", "speed", "flow", "move_type", "extrudes", "path"):
            assert piece[key].shape == (n,), key
        assert set(piece["move_type"]) <= set(sf.MOVE_TYPES)
        np.testing.assert_allclose(np.linalg.norm(piece["t"], axis=1), 1.0, atol=1e-9)
        # compas_slicer's layout (RobotExport(layout: "CompasSlicer")): <piece>/output/out_printpoints.json.
        written = json.loads((export / piece["name"] / "output" / "out_printpoints.json").read_text())
        written = [written[str(i)] for i in range(len(written))]
        # The export prints the piece's points in order, with the points its motion rules add
        # between them (moves split where T turns fast, lifted travels): match them in order.
        points, k = [], 0
        for i in range(n):
            while k < len(written) and np.linalg.norm(np.subtract(written[k]["point"], piece["position"][i])) > 1e-9:
                k += 1
            assert k < len(written), (piece["name"], i)
            points.append(written[k])
            k += 1
        assert len(written) - n <= n // 2, piece["name"]
        np.testing.assert_allclose(piece["position"], [p["point"] for p in points], atol=1e-9)
        np.testing.assert_allclose(piece["layer_height"], [p["layer_height"] for p in points], atol=1e-9)
        # The export may slow a move that turns the tool too fast, its flow with it: the flow per
        # mm (h·w) is the piece's.
        velocity = np.array([p["velocity"] for p in points])
        assert np.all(velocity <= piece["speed"] + 1e-9) and np.all(velocity >= 0.1 * piece["speed"] - 1e-9)
        np.testing.assert_allclose(
            piece["flow"] / piece["speed"], [p["attributes"]["flow"] for p in points] / velocity, atol=1e-9
        )
        assert list(piece["move_type"]) == [p["attributes"]["segment_type"] for p in points]
        assert list(piece["extrudes"]) == [p["attributes"]["extrudes"] for p in points]
        assert list(piece["path"]) == [p["attributes"]["path"] for p in points]
        starts = piece["paths"]["start"]
        assert starts[0] == 0 and np.all(np.diff(starts) > 0) and starts[-1] < n
        assert np.array_equal(np.searchsorted(starts, np.arange(n), side="right") - 1, piece["path"])
        walls = piece["paths"]["kind"] == "wall"
        assert walls.any() and set(piece["paths"]["kind"]) <= {"wall", "platform", "scaffold"}
        wall_vertices, wall_faces = piece["wall"]
        assert wall_vertices.shape[1] == 3 and wall_faces.max() < len(wall_vertices)


def test_the_model_coordinates_of_a_piece_are_its_motion_back(pipeline_run):
    pieces = pipeline_run.output("ribs")["pieces"]
    surface, _ = pipeline_run.output("surface")
    low, high = surface.min(axis=0), surface.max(axis=0)
    for piece in pieces:
        rotation = piece["to_model"]["rotation"]
        np.testing.assert_allclose(rotation @ rotation.T, np.eye(3), atol=1e-9)
        wall, _ = piece["wall"]
        in_model = wall @ rotation.T + piece["to_model"]["translation"]
        # The walls are offsets of the surface by at most the shell thickness (10 mm).
        assert np.all(in_model.min(axis=0) > low - 15) and np.all(in_model.max(axis=0) < high + 15), piece["name"]


def test_stats_are_the_table_1_row_as_a_dict_equal_to_stats_json(pipeline_run, pipeline_dir):
    assert list(pipeline_run.stats) == ["g"]
    row = pipeline_run.stats["g"]
    written = json.loads((pipeline_dir / "out" / "export" / "stats.json").read_text())
    # The row is labelled by the graph's name, as `shellflow run` labels it; stats.json by `model:`.
    assert (row.pop("model"), written.pop("model")) == ("g", "enneper")
    assert row == written
    assert row["pieces"] == {"U": 3, "V": 3} or sum(row["pieces"].values()) == 6
    assert "| g |" in pipeline_run.table
    assert pipeline_run.output("ribs")["stats"]["print_time_h"] == pytest.approx(row["print_time_h"])
    export = pipeline_run.output("robot")
    assert "manifest.json" in export["files"] and "V00/output/out_printpoints.json" in export["files"]


def test_overrides_reach_the_pipeline_and_reuse_what_comes_before(pipeline_dir):
    result = sf.run(pipeline_dir / "g.ron", set={"angle.gamma_deg": 60}, outputs=["angle"])
    assert result.ok, result.errors
    assert [result.status(n) for n in ("surface", "topo", "size")] == ["cached"] * 3
    assert result.status("angle") == "ran"
    gamma_60 = result.stats["g"]
    gamma_90 = sf.run(pipeline_dir / "g.ron", outputs=[]).stats["g"]
    assert gamma_60["max_angle_variation_deg"]["U"] <= 60 + 1e-9
    assert gamma_60 != gamma_90


def test_compare_prints_one_row_per_variant_as_the_command_line_does(pipeline_dir, cli):
    comparison = sf.compare(pipeline_dir / "g.ron", set={"angle.gamma_deg": [60, 90]})
    assert comparison.ok
    labels = list(comparison.stats)
    assert labels == ["g angle.gamma_deg=60", "g angle.gamma_deg=90"]
    assert [v["folder"].name for v in comparison.variants] == ["g-angle.gamma_deg=60", "g-angle.gamma_deg=90"]
    printed = cli(pipeline_dir, "compare", "g.ron", "--set", "angle.gamma_deg=60,90", "--csv")
    assert printed.returncode == 0, printed.stderr
    assert printed.stdout == comparison.csv
