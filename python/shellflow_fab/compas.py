"""shellflow outputs as compas objects (needs compas >= 2: ``pip install "shellflow-fab[compas]"``).

The functions take the plain data :meth:`shellflow_fab.Run.output` returns:

- :func:`mesh` — a ``(vertices, faces)`` pair (a ``Mesh`` output, a piece's ``"wall"``) as a
  ``compas.datastructures.Mesh``;
- :func:`polylines` — a piece's paths, one ``compas.geometry.Polyline`` per path, in print order;
- :func:`frames` — a piece's print points as ``compas.geometry.Frame``: origin the point, z axis
  the print direction T, x axis the direction of travel (made perpendicular to T);
- :func:`layer_height_colors` — a ``compas.colors.Color`` per path (its mean layer height), on one
  scale for all the pieces given.

Points are in the piece's print frame (build plate at z = 0) unless ``model=True``: then they are
mapped back to the model's coordinates with the piece's ``to_model`` motion.
"""

import numpy as np
from compas.colors import ColorMap
from compas.datastructures import Mesh
from compas.geometry import Frame, Polyline

__all__ = ["mesh", "polylines", "frames", "layer_height_colors", "to_model"]


def to_model(piece, points):
    """``points`` (n, 3) of ``piece`` in the model's coordinates."""
    motion = piece["to_model"]
    return np.asarray(points) @ np.asarray(motion["rotation"]).T + np.asarray(motion["translation"])


def _points(piece, points, model):
    return to_model(piece, points) if model else np.asarray(points)


def mesh(vertices_and_faces, piece=None):
    """A ``(vertices, faces)`` pair as a compas ``Mesh``; with ``piece``, in model coordinates.

    Returns None for None (a piece without a wall).
    """
    if vertices_and_faces is None:
        return None
    vertices, faces = vertices_and_faces
    if piece is not None:
        vertices = to_model(piece, vertices)
    return Mesh.from_vertices_and_faces(np.asarray(vertices).tolist(), np.asarray(faces).tolist())


def _path_ranges(piece):
    starts = [int(s) for s in piece["paths"]["start"]]
    ends = starts[1:] + [len(piece["position"])]
    return list(zip(starts, ends))


def polylines(piece, model=False):
    """One ``Polyline`` per path of ``piece`` (walls, platform and scaffold), in print order."""
    points = _points(piece, piece["position"], model)
    return [Polyline(points[a:b].tolist()) for a, b in _path_ranges(piece)]


def frames(piece, model=False):
    """A ``Frame`` per print point of ``piece``: z along T, x along the travel."""
    position = np.asarray(piece["position"], dtype=float)
    t = np.asarray(piece["t"], dtype=float)
    travel = np.zeros_like(position)
    for a, b in _path_ranges(piece):
        if b - a >= 2:
            travel[a : b - 1] = position[a + 1 : b] - position[a : b - 1]
            travel[b - 1] = travel[b - 2]
    # Perpendicular to T; where the travel is along T (or there is none), any perpendicular.
    x = travel - (travel * t).sum(axis=1, keepdims=True) * t
    fallback = np.cross(t, np.where(np.abs(t[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]]))
    short = np.linalg.norm(x, axis=1) < 1e-9
    x[short] = fallback[short]
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    y = np.cross(t, x)
    if model:
        rotation = np.asarray(piece["to_model"]["rotation"])
        position, x, y = to_model(piece, position), x @ rotation.T, y @ rotation.T
    return [Frame(p.tolist(), a.tolist(), b.tolist()) for p, a, b in zip(position, x, y)]


def layer_height_colors(pieces, palette="batlow"):
    """Per piece, a ``Color`` per path: its mean layer height on the scale from the smallest to
    the largest mean over all ``pieces``; and that range ``(low, high)`` in mm. ``palette`` is one of
    compas' ``ColorMap.from_palette`` names."""
    means = [
        [float(np.mean(p["layer_height"][a:b])) if b > a else 0.0 for a, b in _path_ranges(p)] for p in pieces
    ]
    every = [m for per_piece in means for m in per_piece]
    low, high = (min(every), max(every)) if every else (0.0, 0.0)
    colormap = ColorMap.from_palette(palette)
    span = high - low if high > low else 1.0
    colors = [[colormap((m - low) / span) for m in per_piece] for per_piece in means]
    return colors, (low, high)
