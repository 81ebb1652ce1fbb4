"""Shared set-up of the package's specs: graphs written into a temporary folder, and the
command line built from the same sources (for the specs that compare the two or share a cache).

The command line is found as ``$SHELLFLOW_BIN`` or built with ``cargo build --bin shellflow``
into the workspace's target folder (``$CARGO_TARGET_DIR`` if set).
"""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]

# A few numbers: quick, with a save, an early cut-off (Round) and a sink.
NUMBERS = """Graph(
    version: 1,
    nodes: {
        "a":   Constant(value: 1.5),
        "r":   Round(x: "a", save: "out/r.txt"),
        "top": Multiply(x: "r", factor: 2.0),
    },
)
"""

# The whole pipeline on a small generated surface, print points in compas_slicer's layout.
PIPELINE = """Graph(
    version: 1,
    nodes: {
        "surface": Enneper(order: 2, size_mm: 200.0, resolution: 6, save: "out/surface.obj"),
        "topo":    TopologicalCut(mesh: "surface", d_q: 3),
        "size":    SizeCut(partition: "topo", box_mm: (500.0, 500.0, 500.0)),
        "angle":   AngleCut(partition: "size", gamma_deg: 90.0),
        "paths":   Paths(partition: "angle", layer_height_mm: 2.0),
        "offset":  Offset(paths: "paths", nozzle_mm: 2.5, thickness_mm: 10.0),
        "gaps":    Tolerance(shells: "offset", side: V),
        "orient":  Orient(shells: "gaps"),
        "support": Support(pieces: "orient"),
        "ribs":    Ribs(pieces: "support", every: 4),
        "robot":   RobotExport(pieces: "ribs", dir: "out/export", model: "enneper", strict: false, layout: "CompasSlicer"),
    },
)
"""


def write_graph(folder, text, name="g.ron"):
    path = pathlib.Path(folder) / name
    path.write_text(text)
    return path


@pytest.fixture
def numbers(tmp_path):
    return write_graph(tmp_path, NUMBERS)


@pytest.fixture(scope="session")
def pipeline_dir(tmp_path_factory):
    folder = tmp_path_factory.mktemp("pipeline")
    write_graph(folder, PIPELINE)
    return folder


@pytest.fixture(scope="session")
def pipeline_run(pipeline_dir):
    """One run of the whole pipeline, shared by the specs that read its outputs."""
    import shellflow_fab

    result = shellflow_fab.run(pipeline_dir / "g.ron")
    assert result.ok, result.errors
    return result


def _target_dir():
    if os.environ.get("CARGO_TARGET_DIR"):
        return pathlib.Path(os.environ["CARGO_TARGET_DIR"])
    meta = subprocess.run(
        ["cargo", "metadata", "--format-version", "1", "--no-deps"],
        cwd=ROOT, check=True, capture_output=True, text=True,
    )
    return pathlib.Path(json.loads(meta.stdout)["target_directory"])


@pytest.fixture(scope="session")
def shellflow_bin():
    given = os.environ.get("SHELLFLOW_BIN")
    if given:
        return pathlib.Path(given)
    subprocess.run(["cargo", "build", "--quiet", "--bin", "shellflow"], cwd=ROOT, check=True)
    return _target_dir() / "debug" / ("shellflow.exe" if os.name == "nt" else "shellflow")


@pytest.fixture
def cli(shellflow_bin):
    """``cli(folder, *args)``: the command line run in ``folder``."""

    def run(folder, *args):
        return subprocess.run([str(shellflow_bin), *map(str, args)], cwd=folder, capture_output=True, text=True)

    return run
