"""Errors as Python exceptions carrying what the command line prints: a graph that does not load
(every problem with its ``file:line:column``), a bad override, a failed node."""

import pytest

import shellflow_fab as sf
from conftest import write_graph

BROKEN = (
    'Graph(\n    version: 1,\n    nodes: {\n        "a": Constnt(value: 1.0),\n'
    '        "b": Multiply(x: "zz"),\n    },\n)\n'
)


def test_a_graph_that_does_not_load_raises_with_every_problem_and_its_place(tmp_path, cli, monkeypatch):
    graph = write_graph(tmp_path, BROKEN)
    monkeypatch.chdir(tmp_path)
    with pytest.raises(sf.GraphError) as caught:
        sf.run("g.ron")
    message = str(caught.value)
    assert 'g.ron:4:14: error[unknown-kind] in node "a": unknown node kind `Constnt`' in message
    assert 'g.ron:5:26: error[unknown-input] in node "b"' in message
    rows = caught.value.diagnostics
    assert [(d["code"], d["line"], d["column"], d["node"]) for d in rows] == [
        ("unknown-kind", 4, 14, "a"),
        ("unknown-input", 5, 26, "b"),
    ]
    # The same text as `shellflow check`, which adds its count line.
    printed = cli(tmp_path, "check", "g.ron").stderr
    assert printed.startswith(message), (printed, message)
    assert isinstance(caught.value, sf.ShellflowError)
    with pytest.raises(sf.GraphError):
        sf.check(graph)
    assert not (tmp_path / ".shellflow-cache").exists(), "nothing ran"


def test_a_bad_override_raises_as_the_command_line_refuses_it(numbers, cli):
    with pytest.raises(sf.GraphError, match='the graph has no node "nope"'):
        sf.run(numbers, set={"nope.value": 1})
    assert 'the graph has no node "nope"' in cli(numbers.parent, "run", "g.ron", "--set", "nope.value=1").stderr
    with pytest.raises(sf.GraphError) as caught:
        sf.run(numbers, set={"a.value": "text"})
    expected = 'error[bad-override] in node "a": --set a.value: parameter `value` expects a number, found `"text"`'
    assert expected in str(caught.value)
    assert expected in cli(numbers.parent, "check", "g.ron", "--set", 'a.value="text"').stderr
    with pytest.raises(sf.GraphError, match="must be a number, found NaN"):
        sf.run(numbers, set={"a.value": float("nan")})
    with pytest.raises(ValueError, match="NODE.PARAM"):
        sf.run(numbers, set={"value": 1})
    with pytest.raises(TypeError, match="parameter value"):
        sf.run(numbers, set={"a.value": object()})


def test_a_failed_node_is_in_the_report_and_raises_when_its_output_is_asked_for(tmp_path, cli):
    graph = write_graph(
        tmp_path,
        'Graph(version: 1, nodes: { "a": Constant(value: 1.0), "f": Fail(x: "a", message: "no good"), '
        '"g": Multiply(x: "f"), "h": Multiply(x: "a") })',
    )
    result = sf.run(graph, cache=False)
    assert not result.ok
    assert [result.status(n) for n in result.nodes] == ["ran", "failed", "blocked", "ran"]
    assert result.error("f") == "no good"
    assert result.output("h") == 1.0
    with pytest.raises(sf.NodeFailedError) as caught:
        result.raise_for_failures()
    assert caught.value.nodes == ["f"]
    assert 'error in node "f" (Fail): no good' in str(caught.value)
    assert 'error in node "f" (Fail): no good' in cli(tmp_path, "run", "g.ron", "--no-cache").stderr
    with pytest.raises(sf.NodeFailedError, match="no good"):
        result.output("f")
    with pytest.raises(sf.NodeFailedError, match='"g" \\(Multiply\\) is blocked'):
        result.output("g")


def test_a_bad_mesh_file_fails_its_node_naming_the_file_and_line(tmp_path):
    (tmp_path / "bad.obj").write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 9\n")
    graph = write_graph(tmp_path, 'Graph(version: 1, nodes: { "m": Import(path: "bad.obj") })')
    result = sf.run(graph, cache=False)
    assert result.status("m") == "failed"
    error = result.error("m")
    assert error.startswith("bad.obj: face 0 (line 4) refers to vertex 9"), error
