# r: compas>=2, numpy
"""shellflow in Grasshopper: a Rhino 8 Python 3 script component.

Inputs (set their type hints in the component):
    mesh            a quad mesh (Mesh): the SDQ surface, in millimetres
    gamma_deg       slider: AngleCut's largest angle variation γ per piece (angle.gamma_deg)
    layer_height_mm slider: the target layer height (paths.layer_height_mm)
    folder          text: where the mesh, the graph, its cache and the export go
    run             toggle: run when True
Outputs:
    walls           the pieces' walls (meshes, model coordinates)
    paths           every print path (polylines, model coordinates)
    colors          one colour per path: its mean layer height (blue-yellow-red, batlow)
    heights         the scale of the colours: (lowest, highest) mean layer height in mm
    table           the run's Table 1 row (markdown) and the node summary

The component writes the mesh as `mesh.obj` into `folder`, a graph `shellflow.ron` beside it
(the pipeline of graphs/default.ron from `Import`), and runs it with the `shellflow_fab`
package (`pip install ./python` from the shellflow repository into Rhino's Python 3:
`~/.rhinocode/py39-rh8/python3.9 -m pip install ./python`). Its results are cached in
`folder/.shellflow-cache/`, so moving a slider reruns only what depends on it.

Everything but the last lines is plain Python and compas: `run_headless.py` runs the same loop
outside Rhino.
"""

import importlib.metadata
import os
import tempfile

import numpy as np

# The pipeline from an imported mesh: graphs/default.ron's nodes after its surface. The export's
# print points are in compas_slicer's layout, which its Grasshopper loader reads.
GRAPH = """Graph(
    version: 1,
    nodes: {
        "surface": Import(path: "mesh.obj"),
        "topo":    TopologicalCut(mesh: "surface", d_q: 3),
        "size":    SizeCut(partition: "topo", box_mm: (500.0, 500.0, 500.0)),
        "angle":   AngleCut(partition: "size", gamma_deg: 90.0),
        "paths":   Paths(partition: "angle", layer_height_mm: 2.0),
        "offset":  Offset(paths: "paths", nozzle_mm: 2.5, thickness_mm: 10.0),
        "gaps":    Tolerance(shells: "offset", side: V),
        "orient":  Orient(shells: "gaps"),
        "support": Support(pieces: "orient"),
        "ribs":    Ribs(pieces: "support", every: 4),
        "robot":   RobotExport(pieces: "ribs", dir: "export", model: "grasshopper", strict: false, layout: "CompasSlicer"),
    },
)
"""


def import_shellflow():
    """This project's `shellflow_fab` (distribution `shellflow-fab`), not a namesake."""
    try:
        import shellflow_fab
    except ImportError as err:
        raise ImportError(
            "shellflow_fab is not installed in this Python: install it from the shellflow repository with "
            "`python -m pip install ./python` (PyPI's `shellflow` is an unrelated package)"
        ) from err
    try:
        distribution = importlib.metadata.distribution("shellflow-fab")
    except importlib.metadata.PackageNotFoundError:
        distribution = None
    if distribution is None or not hasattr(shellflow_fab, "build_id") or not hasattr(shellflow_fab, "run"):
        raise ImportError(
            "the module shellflow_fab found at {} is not shellflow's (distribution shellflow-fab)".format(
                getattr(shellflow_fab, "__file__", "?")
            )
        )
    return shellflow_fab


def write_atomically(path, text):
    folder = os.path.dirname(os.path.abspath(path))
    fd, temporary = tempfile.mkstemp(dir=folder, prefix=".", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", newline="\n") as f:
            f.write(text)
        os.replace(temporary, path)
    except BaseException:
        if os.path.exists(temporary):
            os.remove(temporary)
        raise


def obj_text(vertices, faces):
    """An OBJ of the mesh (1-based faces)."""
    lines = ["v {:.9g} {:.9g} {:.9g}".format(*v) for v in vertices]
    lines += ["f " + " ".join(str(int(i) + 1) for i in face) for face in faces]
    return "\n".join(lines) + "\n"


def overrides(gamma_deg=None, layer_height_mm=None):
    """The sliders as graph overrides (unset sliders keep the graph's values)."""
    given = {"angle.gamma_deg": gamma_deg, "paths.layer_height_mm": layer_height_mm}
    return {target: float(value) for target, value in given.items() if value is not None}


def run_loop(vertices, faces, folder, settings):
    """Writes the mesh and the graph into `folder`, runs it, and returns what the component shows:
    a dict of `walls` (compas Meshes), `paths` (compas Polylines), `colors` (one compas Color per
    path), `heights` ((low, high) in mm), `table` (text), `row` (the Table 1 row as a dict) and
    `run` (the shellflow_fab.Run)."""
    sf = import_shellflow()
    from shellflow_fab import compas as sfc

    os.makedirs(folder, exist_ok=True)
    write_atomically(os.path.join(folder, "mesh.obj"), obj_text(vertices, faces))
    graph = os.path.join(folder, "shellflow.ron")
    write_atomically(graph, GRAPH)
    result = sf.run(graph, set=settings, outputs=["ribs"])
    result.raise_for_failures()
    pieces = result.output("ribs")["pieces"]
    colors, heights = sfc.layer_height_colors(pieces)
    return {
        "walls": [sfc.mesh(p["wall"], piece=p) for p in pieces if p["wall"] is not None],
        "paths": [line for p in pieces for line in sfc.polylines(p, model=True)],
        "colors": [c for per_piece in colors for c in per_piece],
        "heights": heights,
        "table": result.table + "\n" + result.summary,
        "row": next(iter(result.stats.values())),
        "run": result,
    }


def mesh_arrays(compas_mesh):
    """A compas Mesh as (vertices, faces) arrays in vertex order."""
    index = {key: i for i, key in enumerate(compas_mesh.vertices())}
    vertices = np.array([compas_mesh.vertex_coordinates(key) for key in compas_mesh.vertices()])
    faces = [[index[key] for key in compas_mesh.face_vertices(face)] for face in compas_mesh.faces()]
    return vertices, faces


# In Grasshopper: the component's inputs are globals, its outputs are assigned below.
if "ghenv" in globals() and run:  # noqa: F821 (Grasshopper's globals)
    import System.Drawing
    from compas_rhino.conversions import mesh_to_compas, mesh_to_rhino, polyline_to_rhino_curve

    vertices, faces = mesh_arrays(mesh_to_compas(mesh))  # noqa: F821
    shown = run_loop(vertices, faces, folder, overrides(gamma_deg, layer_height_mm))  # noqa: F821
    walls = [mesh_to_rhino(m) for m in shown["walls"]]
    paths = [polyline_to_rhino_curve(p) for p in shown["paths"]]
    colors = [System.Drawing.Color.FromArgb(*c.rgb255) for c in shown["colors"]]
    heights = shown["heights"]
    table = shown["table"]
