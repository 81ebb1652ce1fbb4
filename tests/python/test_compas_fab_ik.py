"""shellflow's UR kinematics checked against compas_fab's analytic UR solver.

1. Sampled poses. The Rust spec `ik_solutions_of_sampled_poses_are_written_where_shellflow_ik_samples_says`
   (nodes/tests/export_kinematics.rs) writes 300 reachable flange poses per model (UR10, UR10e)
   with every solution shellflow finds. For each pose, compas_fab's forward kinematics of every
   one of those solutions must give the pose back, and compas_fab's inverse kinematics must find
   the same solutions (the same joint values up to 2π, none more, none fewer).
2. An export. Every pose of the Enneper D6 export's programs (written by the Rust spec
   `export_folder_is_written_where_shellflow_export_dir_says`, nodes/tests/export_files.rs) is
   solved with compas_fab, starting from the joint values of each part's `movej` and taking the
   solution nearest the previous pose: no joint may turn by more than 60° between consecutive
   poses and wrist 2 must stay 5° from its singularity, as the export's preflight claims.

compas_fab's solver is the ur_kinematics one: its base frame is UR's DH base turned by π about
z, and its end frame has x along the flange's z axis, y = −x₆ and z = −y₆. `to_compas` maps
shellflow's flange frame (DH frame 6 in the DH base, which is the controller's Base) to it; the
FK check of step 1 confirms the mapping on every solution.

Needs compas >= 2 (compas_fab 2), so a venv of its own beside the compas_slicer one (compas < 2):
    python -m venv target/py-compas-fab
    target/py-compas-fab/bin/pip install -r tests/python/requirements-compas-fab.txt
    target/py-compas-fab/bin/python -m pytest tests/python/test_compas_fab_ik.py
Set SHELLFLOW_IK_SAMPLES or SHELLFLOW_EXPORT_DIR to read existing files instead of running cargo.
"""

import json
import math
import os
import pathlib
import re
import subprocess

import pytest

compas_fab_solvers = pytest.importorskip(
    "compas_fab.backends.kinematics.solvers", reason="compas_fab (compas >= 2) is not installed in this venv"
)
from compas.geometry import Frame  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
SOLVERS = {"UR10": compas_fab_solvers.UR10Kinematics, "UR10e": compas_fab_solvers.UR10eKinematics}


def cargo_test(test_file, name, env):
    subprocess.run(
        ["cargo", "test", "--quiet", "-p", "shellflow-nodes", "--test", test_file, "--", "--exact", name],
        cwd=ROOT, env=dict(os.environ, **env), check=True,
    )


@pytest.fixture(scope="session")
def samples(tmp_path_factory):
    given = os.environ.get("SHELLFLOW_IK_SAMPLES")
    path = pathlib.Path(given) if given else tmp_path_factory.mktemp("ik") / "samples.json"
    if not path.is_file():
        cargo_test(
            "export_kinematics",
            "ik_solutions_of_sampled_poses_are_written_where_shellflow_ik_samples_says",
            {"SHELLFLOW_IK_SAMPLES": str(path)},
        )
    with open(path) as f:
        doc = json.load(f)
    assert doc["format"] == "shellflow.ik-samples/1"
    return doc["models"]


def rz_pi(v):
    return [-v[0], -v[1], v[2]]


def to_compas(point, xaxis, zaxis):
    """shellflow's flange frame (DH base) as compas_fab's UR solver frames it (module docs)."""
    return Frame(rz_pi(point), rz_pi(zaxis), [-c for c in rz_pi(xaxis)])


def frame_error(a, b):
    return max(
        max(abs(x - y) for x, y in zip(a.point, b.point)),
        max(abs(x - y) for x, y in zip(a.xaxis, b.xaxis)),
        max(abs(x - y) for x, y in zip(a.yaxis, b.yaxis)),
    )


def wrapped(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def same_joints(a, b, tol=1e-6):
    return all(abs(wrapped(x - y)) < tol for x, y in zip(a, b))


@pytest.mark.parametrize("model", ["UR10", "UR10e"])
def test_compas_fab_forward_kinematics_of_every_shellflow_solution_gives_the_pose(samples, model):
    solver = SOLVERS[model]()
    worst, count = 0.0, 0
    for s in samples[model]["samples"]:
        f = s["flange"]
        want = to_compas(f["point"], f["xaxis"], f["zaxis"])
        assert s["solutions"], "every sampled pose is reachable"
        for sol in s["solutions"]:
            err = frame_error(solver.forward(sol["joints"]), want)
            worst = max(worst, err)
            assert err < 1e-9, (model, sol)
            count += 1
    print(f"{model}: FK(shellflow IK) = pose for {count} solutions, within {worst:.1e}")


@pytest.mark.parametrize("model", ["UR10", "UR10e"])
def test_shellflow_finds_the_solutions_compas_fab_finds_and_no_others(samples, model):
    solver = SOLVERS[model]()
    poses, total = 0, 0
    for s in samples[model]["samples"]:
        f = s["flange"]
        theirs = [q for q in solver.inverse(to_compas(f["point"], f["xaxis"], f["zaxis"])) if q is not None]
        ours = [sol["joints"] for sol in s["solutions"]]
        for q in ours:
            assert sum(same_joints(q, t) for t in theirs) == 1, (model, q, theirs)
        for t in theirs:
            assert sum(same_joints(t, q) for q in ours) == 1, (model, t, ours)
        assert len(ours) == len(theirs)
        poses += 1
        total += len(ours)
    assert poses == 300
    print(f"{model}: {poses} poses, the same {total} solutions")


@pytest.fixture(scope="session")
def export_dir(tmp_path_factory):
    given = os.environ.get("SHELLFLOW_EXPORT_DIR")
    if given and any(pathlib.Path(given).glob("*/*.script")):
        return pathlib.Path(given)
    out = tmp_path_factory.mktemp("export")
    cargo_test(
        "export_files", "export_folder_is_written_where_shellflow_export_dir_says", {"SHELLFLOW_EXPORT_DIR": str(out)}
    )
    return out


NUMBERS = r"\[([^\]]*)\]"


def parse_program(text):
    """(tool length, the joint values the movej's pose is solved near, the TCP poses of every
    movel/movep in order)."""
    tcp = float(re.search(r"set_tcp\(p" + NUMBERS, text).group(1).split(",")[2])
    start = [float(x) for x in re.search(r"^\s*movej\(get_inverse_kin\(p" + NUMBERS + r",\s*" + NUMBERS, text, re.M).group(2).split(",")]
    poses = [[float(x) for x in m.group(1).split(",")] for m in re.finditer(r"^\s*move[lp]\(p" + NUMBERS, text, re.M)]
    return tcp, start, poses


def flange_frame(pose, tcp):
    tool = Frame.from_axis_angle_vector(pose[3:], pose[:3])
    point = [p - tcp * z for p, z in zip(pose[:3], tool.zaxis)]
    return to_compas(point, list(tool.xaxis), list(tool.zaxis))


def test_every_exported_pose_solves_with_compas_fab_continuously_from_the_movej_without_flips(export_dir):
    manifest = json.loads((export_dir / "manifest.json").read_text())
    solver = SOLVERS[manifest["robot"]["robot"]]()
    checked, largest, least_wrist = 0, 0.0, 90.0
    for piece in manifest["pieces"]:
        assert piece["preflight"]["passed"], piece["name"]
        for script in sorted((export_dir / piece["name"]).glob("*.script")):
            tcp, prev, poses = parse_program(script.read_text())
            for pose in poses:
                sols = [q for q in solver.inverse(flange_frame(pose, tcp)) if q is not None]
                assert sols, f"{script.name}: compas_fab finds no solution for {pose}"
                steps = [max(abs(wrapped(a - b)) for a, b in zip(q, prev)) for q in sols]
                k = min(range(len(sols)), key=steps.__getitem__)
                step = math.degrees(steps[k])
                assert step <= 60.0, f"{script.name}: a joint turns {step:.1f} deg to {pose}"
                wrist = math.degrees(math.asin(min(1.0, abs(math.sin(sols[k][4])))))
                assert wrist >= 5.0, f"{script.name}: wrist 2 is {wrist:.1f} deg from its singularity at {pose}"
                largest, least_wrist = max(largest, step), min(least_wrist, wrist)
                prev = [p + wrapped(q - p) for q, p in zip(sols[k], prev)]
                checked += 1
    assert checked > 1000
    print(f"{checked} exported poses: largest joint step {largest:.1f} deg, wrist 2 at least {least_wrist:.1f} deg away")
