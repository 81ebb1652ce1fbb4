"""The Grasshopper component's loop without Rhino: a mesh in, the pieces' walls and paths
coloured by layer height and the Table 1 row out, for two positions of the γ slider.

    python examples/grasshopper/run_headless.py [--mesh surface.obj] [--folder out/gh] [--gamma 90 60]

Without `--mesh` the surface is a saddle z = (x² − y²) / 400 on a 9 × 9 grid of quads, 160 mm
wide. Needs shellflow_fab (`pip install ./python`), compas >= 2 and numpy.
"""

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import shellflow_component as component  # noqa: E402


def saddle(n=9, width_mm=160.0):
    """A quad grid on a saddle: (vertices, faces)."""
    xs = np.linspace(-width_mm / 2, width_mm / 2, n + 1)
    vertices = [(x, y, (x * x - y * y) / 400.0) for y in xs for x in xs]
    faces = [
        (j * (n + 1) + i, j * (n + 1) + i + 1, (j + 1) * (n + 1) + i + 1, (j + 1) * (n + 1) + i)
        for j in range(n)
        for i in range(n)
    ]
    return np.array(vertices), faces


def read_obj(path):
    vertices, faces = [], []
    with open(path) as f:
        for line in f:
            parts = line.split()
            if parts and parts[0] == "v":
                vertices.append([float(x) for x in parts[1:4]])
            elif parts and parts[0] == "f":
                faces.append([int(p.split("/")[0]) - 1 for p in parts[1:]])
    return np.array(vertices), faces


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mesh", help="an OBJ quad mesh (default: a saddle)")
    parser.add_argument("--folder", default=os.path.join("out", "grasshopper"), help="where the run's files go")
    parser.add_argument("--gamma", type=float, nargs="+", default=[90.0, 30.0], help="γ slider positions")
    parser.add_argument("--layer-height", type=float, default=None, help="the target layer height slider (mm)")
    args = parser.parse_args(argv)
    vertices, faces = read_obj(args.mesh) if args.mesh else saddle()
    for gamma in args.gamma:
        shown = component.run_loop(vertices, faces, args.folder, component.overrides(gamma, args.layer_height))
        low, high = shown["heights"]
        print("γ = {:g}°: {} walls, {} paths, layer heights {:.2f}–{:.2f} mm".format(
            gamma, len(shown["walls"]), len(shown["paths"]), low, high))
        print(shown["table"])
    return 0


if __name__ == "__main__":
    sys.exit(main())
