"""The Grasshopper example (examples/grasshopper): the component's script run as Grasshopper runs
it (its inputs as globals; Rhino's conversions and System.Drawing replaced by stand-ins, there is
no Rhino here), its parts, and the headless script running the same loop."""

import pathlib
import re
import runpy
import subprocess
import sys
import types

import numpy as np
import pytest

pytest.importorskip("compas", minversion="2")
from compas.datastructures import Mesh  # noqa: E402
from compas.geometry import Polyline  # noqa: E402

EXAMPLE = pathlib.Path(__file__).resolve().parents[2] / "examples" / "grasshopper"
COMPONENT = EXAMPLE / "shellflow_component.py"
sys.path.insert(0, str(EXAMPLE))
import run_headless  # noqa: E402
import shellflow_component as component  # noqa: E402


def test_the_requirement_line_lists_compas_and_numpy():
    first = COMPONENT.read_text().splitlines()[0]
    assert re.fullmatch(r"# r: .+", first), first
    required = [name.strip().split(">")[0].split("=")[0] for name in first[len("# r:"):].split(",")]
    assert required == ["compas", "numpy"]


def test_the_script_refuses_a_module_that_is_not_this_projects(monkeypatch):
    assert component.import_shellflow().build_id().startswith("shellflow-nodes ")
    monkeypatch.setitem(sys.modules, "shellflow_fab", types.ModuleType("shellflow_fab"))
    with pytest.raises(ImportError, match="not shellflow's"):
        component.import_shellflow()


def test_the_mesh_is_written_as_an_obj_that_reads_back():
    vertices, faces = run_headless.saddle(3, 60.0)
    text = component.obj_text(vertices, faces)
    path_vertices = [line for line in text.splitlines() if line.startswith("v ")]
    assert len(path_vertices) == 16 and text.count("\nf ") == 9
    assert "f 1 2 6 5" in text


def test_sliders_become_graph_overrides():
    assert component.overrides(60, 1.5) == {"angle.gamma_deg": 60.0, "paths.layer_height_mm": 1.5}
    assert component.overrides(None, None) == {}


class Stand_ins:
    """Rhino's conversions and System.Drawing, recording what they are given."""

    def __init__(self, monkeypatch):
        conversions = types.ModuleType("compas_rhino.conversions")
        conversions.mesh_to_compas = lambda mesh: mesh
        conversions.mesh_to_rhino = lambda mesh: ("rhino mesh", mesh)
        conversions.polyline_to_rhino_curve = lambda line: ("rhino curve", line)
        drawing = types.ModuleType("System.Drawing")
        drawing.Color = types.SimpleNamespace(FromArgb=lambda r, g, b: ("argb", r, g, b))
        system = types.ModuleType("System")
        system.Drawing = drawing
        for name, module in {
            "compas_rhino.conversions": conversions,
            "System": system,
            "System.Drawing": drawing,
        }.items():
            monkeypatch.setitem(sys.modules, name, module)


def test_the_component_runs_the_graph_and_outputs_walls_paths_colours_and_the_table(tmp_path, monkeypatch):
    Stand_ins(monkeypatch)
    vertices, faces = run_headless.saddle()
    inputs = {
        "ghenv": object(),
        "mesh": Mesh.from_vertices_and_faces(vertices.tolist(), faces),
        "gamma_deg": 90.0,
        "layer_height_mm": 2.0,
        "folder": str(tmp_path),
        "run": True,
    }
    outputs = runpy.run_path(str(COMPONENT), init_globals=inputs)
    assert (tmp_path / "mesh.obj").exists() and (tmp_path / "shellflow.ron").exists()
    assert (tmp_path / "export" / "U00" / "output" / "out_printpoints.json").exists()
    walls, paths, colors = outputs["walls"], outputs["paths"], outputs["colors"]
    assert walls and all(kind == "rhino mesh" and isinstance(m, Mesh) for kind, m in walls)
    assert paths and all(kind == "rhino curve" and isinstance(p, Polyline) for kind, p in paths)
    assert len(colors) == len(paths) and all(c[0] == "argb" and all(0 <= v <= 255 for v in c[1:]) for c in colors)
    low, high = outputs["heights"]
    # Adaptive layers: each path's mean layer height lies within the layer bounds (1–2.5 mm; a
    # support wall's last layers are adapted to end at its top, so a short one may be thin).
    assert 1.0 - 1e-9 <= low < 2.0 < high <= 2.5 + 1e-9
    assert "| shellflow |" in outputs["table"]

    # A slider moved: only what depends on it runs again.
    inputs["gamma_deg"] = 30.0
    again = runpy.run_path(str(COMPONENT), init_globals=inputs)
    assert "ran: angle ·" in again["table"] or "ran: angle," in again["table"]
    assert len(again["walls"]) > len(walls), "a smaller γ cuts the saddle into more pieces"


def test_without_the_run_toggle_nothing_runs(tmp_path):
    outputs = runpy.run_path(str(COMPONENT), init_globals={"ghenv": object(), "run": False, "folder": str(tmp_path)})
    assert "walls" not in outputs and not list(tmp_path.iterdir())


def test_the_headless_script_runs_the_same_loop(tmp_path):
    out = subprocess.run(
        [sys.executable, str(EXAMPLE / "run_headless.py"), "--folder", str(tmp_path), "--gamma", "90", "30"],
        capture_output=True, text=True, timeout=600,
    )
    assert out.returncode == 0, out.stderr
    lines = [line for line in out.stdout.splitlines() if line.startswith("γ = ")]
    assert len(lines) == 2, out.stdout
    counts = [tuple(map(int, re.findall(r"(\d+) (?:walls|paths)", line))) for line in lines]
    assert all(walls >= 1 and paths > walls for walls, paths in counts), lines
    assert out.stdout.count("| shellflow |") == 2
    rows = [line for line in out.stdout.splitlines() if line.startswith("| shellflow |")]
    assert rows[0] != rows[1], "γ = 30° is a different row"
    assert np.isfinite(float(re.search(r"heights ([\d.]+)", lines[0]).group(1)))
