"""One ``.shellflow-cache/`` for Python and the command line: each reuses the other's results
(the same build id in every node identity), and both may run on it at once."""

import json
import subprocess

import shellflow_fab as sf
from conftest import PIPELINE, write_graph


def statuses(report):
    return [n["status"] for n in report["nodes"]]


def test_the_command_line_reuses_what_python_ran_and_python_what_it_ran(numbers, cli):
    sf.run(numbers)
    out = cli(numbers.parent, "run", "g.ron", "--report", "json")
    assert out.returncode == 0, out.stderr
    assert statuses(json.loads(out.stdout)) == ["cached"] * 3
    out = cli(numbers.parent, "run", "g.ron", "--set", "a.value=7.2", "--report", "json")
    assert statuses(json.loads(out.stdout)) == ["ran"] * 3
    from_cli = sf.run(numbers, set={"a.value": 7.2})
    assert [from_cli.status(n) for n in from_cli.nodes] == ["cached"] * 3
    assert from_cli.output("top") == 14.0


def test_both_use_the_same_build_id(shellflow_bin):
    version = subprocess.run([str(shellflow_bin), "--version"], capture_output=True, text=True).stdout
    assert f"node kinds: {sf.build_id()}" in version
    assert sf.build_id().startswith("shellflow-nodes ")


def test_python_and_the_command_line_run_at_once_on_one_cache(tmp_path, shellflow_bin):
    graph = write_graph(tmp_path, PIPELINE)
    with subprocess.Popen(
        [str(shellflow_bin), "run", "g.ron", "--report", "json", "--set", "angle.gamma_deg=75"],
        cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    ) as other:
        mine = sf.run(graph, set={"angle.gamma_deg": 75}, outputs=[])
        out, err = other.communicate(timeout=600)
    assert other.returncode == 0, err
    assert mine.ok, mine.errors
    # Whoever finished a node first stored it; the other's copy is the same. Afterwards everything
    # is in the cache, intact, for both.
    again = sf.run(graph, set={"angle.gamma_deg": 75}, outputs=[])
    assert [again.status(n) for n in again.nodes] == ["cached"] * len(again.nodes)
    assert again.stats == mine.stats
    cli_again = subprocess.run(
        [str(shellflow_bin), "run", "g.ron", "--report", "json", "--set", "angle.gamma_deg=75"],
        cwd=tmp_path, capture_output=True, text=True,
    )
    assert set(statuses(json.loads(cli_again.stdout))) == {"cached"}
    assert (tmp_path / ".shellflow-cache" / "lock").exists()
    assert not list((tmp_path / ".shellflow-cache").glob("*/.shellflow-*.tmp")), "no temporary file left"
