"""Run shellflow graphs from Python.

shellflow turns a strip-decomposable quad (SDQ) mesh into double-shell pieces for non-planar
robotic 3D printing. This package runs its graph files with the same engine, node kinds and
cache as the ``shellflow`` command line::

    import shellflow_fab as sf

    result = sf.run("graphs/default.ron", set={"angle.gamma_deg": 60})
    print(result.summary)                 # what ran, what came from the cache
    vertices, faces = result.output("surface")
    pieces = result.output("ribs")["pieces"]
    pieces[0]["layer_height"]             # one number per print point (numpy array)
    result.stats                          # the Table 1 row(s) as dicts

A graph that does not load raises :class:`GraphError`, whose message is what ``shellflow check``
prints (``file:line:column`` for every problem) and whose ``diagnostics`` lists them as dicts.
A node that failed does not raise by itself: ``result.ok`` is False, ``result.error(node)`` says
why, and ``result.raise_for_failures()`` or ``result.output(node)`` raise
:class:`NodeFailedError` with the message ``shellflow run`` prints.

The results are cached in ``.shellflow-cache/`` beside the graph, the folder the command line
uses: a graph run from Python and from ``shellflow run`` reuses the other's results, and both
may run at once. Results made by other code (another commit of shellflow) are never reused:
every node identity includes :func:`build_id`.

With compas (>= 2) installed, :mod:`shellflow_fab.compas` turns outputs into compas objects.
"""

import os as _os

from . import _native
from ._native import (
    MOVE_TYPES,
    Comparison,
    GraphError,
    NodeFailedError,
    Run,
    ShellflowError,
    build_id,
)

__all__ = [
    "run",
    "compare",
    "check",
    "build_id",
    "Run",
    "Comparison",
    "ShellflowError",
    "GraphError",
    "NodeFailedError",
    "MOVE_TYPES",
]


def run(
    graph_path,
    set=None,
    cache=True,
    *,
    nodes=None,
    outputs=None,
    threads=None,
    allow_outside=False,
    cache_dir=None,
):
    """Run the graph file ``graph_path`` as ``shellflow run`` does and return a :class:`Run`.

    - ``set``: parameter overrides ``{"NODE.PARAM": value}`` (``--set NODE.PARAM=VALUE``); a value
      is a bool, int, float, str (also for choices such as ``"V"``), None, or a tuple of numbers
      (``(500.0, 500.0, 500.0)``). They are checked as the command line checks them: a wrong name,
      type or range raises :class:`GraphError` naming the override.
    - ``cache``: keep results in ``.shellflow-cache/`` beside the graph (or ``cache_dir``); False
      runs with a memory cache only (``--no-cache``).
    - ``nodes``: run only these nodes and what they need (``--node``).
    - ``outputs``: the node ids whose outputs :meth:`Run.output` can return (default: every node).
    - ``threads``: worker threads (default: one per core).
    - ``allow_outside``: let paths in the graph leave its folder (``--allow-outside``).

    Files the graph saves (``save:``, ``RobotExport(dir: ...)``) are written as by the command line.
    """
    return _native.run(
        _os.fspath(graph_path),
        set=set,
        cache=cache,
        nodes=nodes,
        outputs=outputs,
        threads=threads,
        allow_outside=allow_outside,
        cache_dir=None if cache_dir is None else _os.fspath(cache_dir),
    )


def compare(
    graphs,
    set=None,
    *,
    nodes=None,
    cache=True,
    threads=None,
    allow_outside=False,
    cache_dir=None,
):
    """Compare variants as ``shellflow compare`` does and return a :class:`Comparison`.

    ``graphs`` is one graph file or a list of them. ``set`` maps ``"NODE.PARAM"`` to a list of
    values (every combination of the lists is a variant, each writing its outputs into its own
    folder ``out/variants/...`` below the graph's) or to a single value. ``nodes`` compares these
    nodes of each graph (branches) instead of its final nodes. ``Comparison.table`` is the
    markdown table the command line prints, ``Comparison.stats`` the rows as dicts.
    """
    if isinstance(graphs, (str, bytes)) or hasattr(graphs, "__fspath__"):
        graphs = [graphs]
    return _native.compare(
        [_os.fspath(g) for g in graphs],
        set=set,
        nodes=nodes,
        cache=cache,
        threads=threads,
        allow_outside=allow_outside,
        cache_dir=None if cache_dir is None else _os.fspath(cache_dir),
    )


def check(graph_path, set=None, *, allow_outside=False):
    """Load and check the graph without running it (``shellflow check``).

    Returns its number of nodes; raises :class:`GraphError` with every problem.
    """
    return _native.check(_os.fspath(graph_path), set=set, allow_outside=allow_outside)
