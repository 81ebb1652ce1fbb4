"""The compas helpers (compas >= 2): a mesh as a ``Mesh``, a piece's paths as ``Polyline``s, its
print points as ``Frame``s (z along T), layer heights as colours."""

import numpy as np
import pytest

compas = pytest.importorskip("compas", minversion="2")

from compas.datastructures import Mesh  # noqa: E402
from compas.geometry import Frame, Polyline  # noqa: E402

from shellflow_fab import compas as sfc  # noqa: E402


def test_a_mesh_output_is_a_compas_mesh_with_the_same_vertices_and_faces(pipeline_run):
    vertices, faces = pipeline_run.output("surface")
    mesh = sfc.mesh((vertices, faces))
    assert isinstance(mesh, Mesh)
    assert (mesh.number_of_vertices(), mesh.number_of_faces()) == (len(vertices), len(faces))
    keys = list(mesh.vertices())
    np.testing.assert_allclose([mesh.vertex_coordinates(k) for k in keys], vertices)
    assert [mesh.face_vertices(f) for f in mesh.faces()] == faces.tolist()
    assert sfc.mesh(None) is None


def test_a_pieces_paths_are_polylines_in_print_order(pipeline_run):
    piece = pipeline_run.output("ribs")["pieces"][0]
    lines = sfc.polylines(piece)
    assert all(isinstance(line, Polyline) for line in lines)
    assert len(lines) == len(piece["paths"]["start"])
    assert sum(len(line.points) for line in lines) == len(piece["position"])
    np.testing.assert_allclose([list(p) for p in lines[0].points], piece["position"][: len(lines[0].points)])


def test_print_points_are_frames_along_t_and_the_travel(pipeline_run):
    piece = pipeline_run.output("ribs")["pieces"][1]
    frames = sfc.frames(piece)
    assert len(frames) == len(piece["position"]) and isinstance(frames[0], Frame)
    for k in range(0, len(frames), 37):
        frame = frames[k]
        np.testing.assert_allclose(list(frame.point), piece["position"][k], atol=1e-9)
        np.testing.assert_allclose(list(frame.zaxis), piece["t"][k], atol=1e-9)
        nxt = piece["position"][k + 1] - piece["position"][k] if k + 1 < len(frames) else None
        if nxt is not None and piece["path"][k + 1] == piece["path"][k]:
            along = nxt - np.dot(nxt, piece["t"][k]) * piece["t"][k]
            if np.linalg.norm(along) > 1e-6:
                assert np.dot(list(frame.xaxis), along / np.linalg.norm(along)) == pytest.approx(1.0)


def test_model_coordinates_map_the_wall_back_onto_the_surface(pipeline_run):
    piece = pipeline_run.output("ribs")["pieces"][2]
    wall = sfc.mesh(piece["wall"], piece=piece)
    print_frame = sfc.mesh(piece["wall"])
    a = np.array([wall.vertex_coordinates(k) for k in wall.vertices()])
    b = np.array([print_frame.vertex_coordinates(k) for k in print_frame.vertices()])
    # A rigid motion: distances are kept, the points move.
    np.testing.assert_allclose(np.linalg.norm(a - a[0], axis=1), np.linalg.norm(b - b[0], axis=1), atol=1e-9)
    assert not np.allclose(a, b)
    frame = sfc.frames(piece, model=True)[0]
    np.testing.assert_allclose(list(frame.point), sfc.to_model(piece, piece["position"][:1])[0], atol=1e-9)


def test_layer_heights_colour_every_path_on_one_scale(pipeline_run):
    pieces = pipeline_run.output("ribs")["pieces"]
    colors, (low, high) = sfc.layer_height_colors(pieces)
    assert [len(c) for c in colors] == [len(p["paths"]["start"]) for p in pieces]
    heights = np.concatenate([p["layer_height"] for p in pieces])
    assert heights.min() - 1e-9 <= low <= high <= heights.max() + 1e-9
    assert low < high, "adaptive layers: the paths' heights differ"
    flat = [c for per_piece in colors for c in per_piece]
    assert len({(round(c.r, 6), round(c.g, 6), round(c.b, 6)) for c in flat}) > 2
