"""``shellflow_fab.run``: the run report (per node status, time, error), overrides, the cache."""

import pytest

import shellflow_fab as sf


def test_a_run_reports_every_node_with_its_status_and_time(numbers):
    result = sf.run(numbers, cache=False)
    assert result.ok
    assert result.nodes == ["a", "r", "top"]
    report = result.report
    assert [(n["id"], n["kind"], n["status"]) for n in report["nodes"]] == [
        ("a", "Constant", "ran"),
        ("r", "Round", "ran"),
        ("top", "Multiply", "ran"),
    ]
    assert all(n["ms"] >= 0 and n["error"] is None for n in report["nodes"])
    assert report["total_ms"] >= 0
    assert [result.status(n) for n in result.nodes] == ["ran", "ran", "ran"]
    assert result.output("top") == 4.0
    assert (numbers.parent / "out" / "r.txt").read_text().strip() == "2"


def test_overrides_change_parameters_and_early_cut_off_keeps_the_rest(numbers):
    first = sf.run(numbers)
    assert first.output("top") == 4.0
    # 1.6 rounds to 2 as 1.5 did: Round reruns, its output is unchanged, Multiply is not rerun.
    second = sf.run(numbers, set={"a.value": 1.6})
    assert [second.status(n) for n in second.nodes] == ["ran", "ran", "cached"]
    assert second.output("top") == 4.0
    third = sf.run(numbers, set={"a.value": 2.6, "top.factor": 10})
    assert third.output("top") == 30.0


def test_a_second_run_comes_from_the_cache_beside_the_graph(numbers):
    sf.run(numbers)
    assert (numbers.parent / ".shellflow-cache" / "entries").is_dir()
    again = sf.run(numbers)
    assert [again.status(n) for n in again.nodes] == ["cached"] * 3
    assert again.output("top") == 4.0


def test_without_the_cache_nothing_is_kept_on_disk(numbers):
    sf.run(numbers, cache=False)
    assert not (numbers.parent / ".shellflow-cache").exists()
    assert [sf.run(numbers, cache=False).status(n) for n in ["a", "r", "top"]] == ["ran"] * 3


def test_nodes_runs_only_what_they_need_and_outputs_keeps_only_those_named(numbers):
    result = sf.run(numbers, cache=False, nodes=["r"], outputs=["r"])
    assert [result.status(n) for n in result.nodes] == ["ran", "ran", "skipped"]
    assert result.output("r") == 2.0
    with pytest.raises(ValueError, match="not kept"):
        result.output("a")
    with pytest.raises(ValueError, match="not part of this run"):
        result.output("top")
    with pytest.raises(KeyError, match="no node \"zz\""):
        result.status("zz")


def test_check_counts_the_nodes_of_a_good_graph(numbers):
    assert sf.check(numbers) == 3
