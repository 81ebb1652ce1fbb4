//! `shellflow_fab._native`: shellflow's engine and node kinds for Python.
//!
//! Graphs run exactly as `shellflow run` and `shellflow compare` run them (`shellflow_session`):
//! the same registry (so the same build id in every node identity), the same cache folder beside
//! the graph, the same load checks and messages. What Python gets back:
//!
//! - `run(...)` → a `Run`: the report (per node status, time, error), each node's output as
//!   plain data (numpy arrays, dicts), the Table 1 rows;
//! - `compare(...)` → a `Comparison`: one Table 1 row per variant, as the command line prints;
//! - `GraphError` with the `file:line:column` diagnostics of a graph that does not load, and
//!   `NodeFailedError` for the failed nodes of a run.
//!
//! The Python package (`shellflow_fab/`) adds the documented signatures and the compas helpers;
//! this module holds no geometry and converts nothing itself (`shellflow_session::plain` does).

mod convert;

use std::path::PathBuf;
use std::sync::OnceLock;

use pyo3::exceptions::{PyException, PyKeyError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use shellflow_engine::{
    load_file_with, Diagnostics, LoadOptions, Override, Registry, RunOptions, RunReport, Status, Value,
};
use shellflow_nodes::stats::{self, Stats};
use shellflow_session::{compare::Comparison as CompareRequest, overrides, plain, CacheSettings, Plain};

pyo3::create_exception!(
    shellflow_fab,
    ShellflowError,
    PyException,
    "Anything shellflow refuses or that failed in a run."
);
pyo3::create_exception!(
    shellflow_fab,
    GraphError,
    ShellflowError,
    "The graph does not load: `diagnostics` lists every problem (code, file, line, column, node, message, hint); \
     the message is what `shellflow check` prints."
);
pyo3::create_exception!(
    shellflow_fab,
    NodeFailedError,
    ShellflowError,
    "A node failed (or was blocked by a failed input): `nodes` names them; the message is what `shellflow run` prints."
);

fn registry() -> &'static Registry {
    static REGISTRY: OnceLock<Registry> = OnceLock::new();
    REGISTRY.get_or_init(shellflow_nodes::registry)
}

/// A `GraphError` carrying the diagnostics as data and the command line's text as message.
fn graph_error(py: Python<'_>, diagnostics: &Diagnostics) -> PyErr {
    let err = GraphError::new_err(diagnostics.to_string());
    let rows = Plain::of_serde(&diagnostics.0);
    if let Ok(rows) = convert::to_python(py, rows) {
        let _ = err.value(py).setattr("diagnostics", rows);
    }
    err
}

/// The overrides of `set` (a dict `{"NODE.PARAM": value}`), in its order.
fn overrides_of(set: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<Override>> {
    let Some(set) = set else { return Ok(Vec::new()) };
    set.iter()
        .map(|(target, value)| {
            let target: String = target.extract()?;
            let value = convert::set_value(&value)?;
            overrides::override_of(&target, &value).map_err(|e| PyValueError::new_err(format!("set: {e}")))
        })
        .collect()
}

/// The `--set` lists of `set` for comparing: each value a list (one variant per item) or a
/// single value.
fn set_lists(set: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<String>> {
    let Some(set) = set else { return Ok(Vec::new()) };
    set.iter()
        .map(|(target, values)| {
            let target: String = target.extract()?;
            let values = if values.is_instance_of::<PyList>() {
                values.try_iter()?.map(|v| convert::set_value(&v?)).collect::<PyResult<Vec<_>>>()?
            } else {
                vec![convert::set_value(&values)?]
            };
            if values.is_empty() {
                return Err(PyValueError::new_err(format!("set: `{target}` has no values to compare")));
            }
            Ok(overrides::set_list(&target, &values))
        })
        .collect()
}

fn cache_settings(cache: bool, cache_dir: Option<PathBuf>) -> CacheSettings {
    CacheSettings { disk: cache, dir: cache_dir, ..CacheSettings::default() }
}

fn run_options(threads: Option<usize>, targets: Option<Vec<String>>) -> RunOptions {
    let mut options = RunOptions { progress: false, targets, ..RunOptions::default() };
    if let Some(threads) = threads {
        options.threads = threads.max(1);
    }
    options
}

fn table_text(rows: &[(String, Stats)]) -> String {
    if rows.is_empty() {
        return String::new();
    }
    format!("{}{}", stats::markdown_table(rows), stats::failures_text(rows))
}

fn rows_dict<'py>(py: Python<'py>, rows: &[(String, Stats)]) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    for (label, s) in rows {
        dict.set_item(label, convert::to_python(py, Plain::of_serde(s))?)?;
    }
    Ok(dict)
}

/// What a run did, and its nodes' outputs.
#[pyclass(frozen, module = "shellflow_fab")]
struct Run {
    report: RunReport,
    /// The kept outputs by node id (`None` for a node without one).
    outputs: Vec<(String, Option<Value>)>,
    rows: Vec<(String, Stats)>,
    /// What opening the cache had to say (as the command line prints it).
    notes: Vec<String>,
}

#[pymethods]
impl Run {
    /// The report as `shellflow run --report json` prints it: `graph`, `nodes` (each `id`,
    /// `kind`, `status`, `ms`, `error`, `from_cache`, `wrote`, `removed`, `notes`, `output`),
    /// `total_ms`, `threads`.
    #[getter]
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::to_python(py, Plain::of_serde(&self.report))
    }

    /// Whether no node failed.
    #[getter]
    fn ok(&self) -> bool {
        !self.report.failed()
    }

    /// Node ids in the graph's order.
    #[getter]
    fn nodes(&self) -> Vec<String> {
        self.report.nodes.iter().map(|n| n.id.clone()).collect()
    }

    /// `ran`, `cached`, `failed`, `blocked` or `skipped`.
    fn status(&self, node: &str) -> PyResult<&'static str> {
        let report = self.report.node(node).ok_or_else(|| unknown_node(node))?;
        Ok(report.status.name())
    }

    /// The node's error message, or None.
    fn error(&self, node: &str) -> PyResult<Option<String>> {
        Ok(self.report.node(node).ok_or_else(|| unknown_node(node))?.error.clone())
    }

    /// One line: what ran, what came from the cache, failures, the time.
    #[getter]
    fn summary(&self) -> String {
        self.report.summary()
    }

    /// The failed nodes' errors as `shellflow run` prints them (empty when none failed).
    #[getter]
    fn errors(&self) -> String {
        self.report.errors()
    }

    /// What opening the cache folder said (removed temporary files; a folder it cannot use).
    #[getter]
    fn cache_notes(&self) -> Vec<String> {
        self.notes.clone()
    }

    /// Raises `NodeFailedError` when a node failed.
    fn raise_for_failures(&self, py: Python<'_>) -> PyResult<()> {
        let failed: Vec<&str> = self.report.with_status(Status::Failed);
        if failed.is_empty() {
            return Ok(());
        }
        let err = NodeFailedError::new_err(self.report.errors().trim_end().to_string());
        err.value(py).setattr("nodes", failed)?;
        Err(err)
    }

    /// The node's output as plain data: a Mesh as `(vertices, faces)` arrays, a Partition as a
    /// dict of per-side patch arrays, pieces (Paths … Pieces) as a dict with per-point arrays
    /// per piece, an Export as its files and stats, a Number as a float.
    fn output<'py>(&self, py: Python<'py>, node: &str) -> PyResult<Bound<'py, PyAny>> {
        let report = self.report.node(node).ok_or_else(|| unknown_node(node))?;
        match report.status {
            Status::Failed => {
                let err = NodeFailedError::new_err(self.report_error(node));
                err.value(py).setattr("nodes", vec![node])?;
                return Err(err);
            }
            Status::Blocked => {
                let err = NodeFailedError::new_err(format!(
                    "node \"{node}\" ({}) is blocked: an input failed\n{}",
                    report.kind,
                    self.report.errors().trim_end()
                ));
                err.value(py).setattr("nodes", self.report.with_status(Status::Failed))?;
                return Err(err);
            }
            Status::Skipped => {
                return Err(PyValueError::new_err(format!("node \"{node}\" was not part of this run (see `nodes=`)")))
            }
            Status::Ran | Status::Cached => {}
        }
        let kept = self.outputs.iter().find(|(id, _)| id == node).map(|(_, v)| v);
        let Some(Some(value)) = kept else {
            return Err(PyValueError::new_err(format!(
                "node \"{node}\"'s output was not kept: run(..., outputs=[...]) keeps only the nodes it names"
            )));
        };
        let value = value.clone();
        let plain = py.detach(|| plain::of_value(&value));
        match plain {
            Ok(plain) => convert::to_python(py, plain),
            Err(err) => Err(pyo3::exceptions::PyTypeError::new_err(format!("node \"{node}\": {err}"))),
        }
    }

    /// The Table 1 rows of the final nodes that are finished chains, by label (as `shellflow
    /// run` labels them), each the `stats.json` document as a dict.
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        rows_dict(py, &self.rows)
    }

    /// The Table 1 rows as the markdown table `shellflow run` prints after its node table
    /// (with the failed checks of a `strict: false` export), or "" without a finished chain.
    #[getter]
    fn table(&self) -> String {
        table_text(&self.rows)
    }

    fn __repr__(&self) -> String {
        format!("<shellflow_fab.Run {} · {}>", self.report.graph, self.report.summary())
    }
}

impl Run {
    fn report_error(&self, node: &str) -> String {
        let n = self.report.node(node).expect("asked for a known node");
        let cached = if n.from_cache { " (cached)" } else { "" };
        shellflow_engine::escape_controls(&format!(
            "error in node \"{}\" ({}){cached}: {}",
            n.id,
            n.kind,
            n.error.as_deref().unwrap_or("")
        ))
        .into_owned()
    }
}

fn unknown_node(node: &str) -> PyErr {
    PyKeyError::new_err(format!("the run has no node \"{node}\""))
}

/// Loads the graph (with its overrides), reporting problems as a `GraphError`.
fn load(
    py: Python<'_>,
    graph: &std::path::Path,
    overrides: Vec<Override>,
    allow_outside: bool,
) -> PyResult<shellflow_engine::Graph> {
    let options = LoadOptions { overrides, allow_outside, outputs_under: None };
    load_file_with(graph, registry(), &options).map_err(|d| graph_error(py, &d))
}

/// Runs a graph file as `shellflow run` does; see the Python package for the documentation.
#[pyfunction]
#[pyo3(signature = (graph, set=None, cache=true, nodes=None, outputs=None, threads=None, allow_outside=false, cache_dir=None))]
#[allow(clippy::too_many_arguments)]
fn run(
    py: Python<'_>,
    graph: PathBuf,
    set: Option<&Bound<'_, PyDict>>,
    cache: bool,
    nodes: Option<Vec<String>>,
    outputs: Option<Vec<String>>,
    threads: Option<usize>,
    allow_outside: bool,
    cache_dir: Option<PathBuf>,
) -> PyResult<Run> {
    let loaded = load(py, &graph, overrides_of(set)?, allow_outside)?;
    let asked = nodes.unwrap_or_default();
    for id in asked.iter().chain(outputs.iter().flatten()) {
        if loaded.index_of(id).is_none() {
            return Err(PyKeyError::new_err(format!("the graph has no node \"{id}\"")));
        }
    }
    let kept: Vec<usize> = match &outputs {
        Some(ids) => ids.iter().filter_map(|id| loaded.index_of(id)).collect(),
        None => (0..loaded.nodes.len()).collect(),
    };
    let settings = cache_settings(cache, cache_dir);
    let options = run_options(threads, (!asked.is_empty()).then(|| asked.clone()));
    let (report, values, rows, note) = py.detach(|| {
        let (engine, note) = shellflow_session::open_engine(&graph, &settings);
        let finals = shellflow_session::final_nodes(&loaded, &asked);
        let mut wanted = kept.clone();
        wanted.extend(&finals);
        let (report, values) = engine.run_with_outputs(&loaded, &options, &wanted);
        let final_values = &values[kept.len()..];
        let rows =
            shellflow_session::stats_rows(&loaded, &finals, final_values, &shellflow_session::model_name(&graph));
        (report, values[..kept.len()].to_vec(), rows, note)
    });
    let outputs = kept.iter().zip(values).map(|(&i, v)| (loaded.nodes[i].id.clone(), v)).collect();
    Ok(Run { report, outputs, rows, notes: note.map(|n| n.to_string()).into_iter().collect() })
}

/// The variants of a comparison, as `shellflow compare` prints them.
#[pyclass(frozen, module = "shellflow_fab")]
struct Comparison {
    variants: Vec<shellflow_session::Variant>,
    notes: Vec<String>,
}

#[pymethods]
impl Comparison {
    /// Per variant: `label`, `graph`, `folder` (its outputs' folder for `set=` variants, else
    /// None), `report` (as `Run.report`) and `stats` (its Table 1 rows by label).
    #[getter]
    fn variants<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let items = self
            .variants
            .iter()
            .map(|v| {
                let d = PyDict::new(py);
                d.set_item("label", &v.label)?;
                d.set_item("graph", v.graph.clone())?;
                d.set_item("folder", v.outputs_in.clone())?;
                d.set_item("report", convert::to_python(py, Plain::of_serde(&v.report))?)?;
                d.set_item("stats", rows_dict(py, &v.rows)?)?;
                Ok(d)
            })
            .collect::<PyResult<Vec<_>>>()?;
        PyList::new(py, items)
    }

    /// Every variant's Table 1 rows by label.
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        rows_dict(py, &self.all_rows())
    }

    /// The markdown table `shellflow compare` prints.
    #[getter]
    fn table(&self) -> String {
        stats::markdown_table(&self.all_rows())
    }

    /// The CSV `shellflow compare --csv` prints.
    #[getter]
    fn csv(&self) -> String {
        stats::csv_table(&self.all_rows())
    }

    /// Whether no node of any variant failed.
    #[getter]
    fn ok(&self) -> bool {
        self.variants.iter().all(|v| !v.report.failed())
    }

    #[getter]
    fn cache_notes(&self) -> Vec<String> {
        self.notes.clone()
    }

    fn __repr__(&self) -> String {
        format!("<shellflow_fab.Comparison of {} variants>", self.variants.len())
    }
}

impl Comparison {
    fn all_rows(&self) -> Vec<(String, Stats)> {
        self.variants.iter().flat_map(|v| v.rows.iter().cloned()).collect()
    }
}

/// Compares variants as `shellflow compare` does; see the Python package for the documentation.
#[pyfunction]
#[pyo3(signature = (graphs, set=None, nodes=None, cache=true, threads=None, allow_outside=false, cache_dir=None))]
#[allow(clippy::too_many_arguments)]
fn compare(
    py: Python<'_>,
    graphs: Vec<PathBuf>,
    set: Option<&Bound<'_, PyDict>>,
    nodes: Option<Vec<String>>,
    cache: bool,
    threads: Option<usize>,
    allow_outside: bool,
    cache_dir: Option<PathBuf>,
) -> PyResult<Comparison> {
    let Some(first) = graphs.first().cloned() else {
        return Err(PyValueError::new_err("compare needs at least one graph"));
    };
    let request = CompareRequest { graphs, sets: set_lists(set)?, nodes: nodes.unwrap_or_default(), allow_outside };
    let settings = cache_settings(cache, cache_dir);
    let options = run_options(threads, None);
    let (result, note) = py.detach(|| {
        let (engine, note) = shellflow_session::open_engine(&first, &settings);
        (shellflow_session::compare(registry(), &engine, &request, &options, |_| {}), note)
    });
    let notes = note.map(|n| n.to_string()).into_iter().collect();
    match result {
        Ok(variants) => Ok(Comparison { variants, notes }),
        Err(shellflow_session::CompareError::Load { diagnostics, .. }) => Err(graph_error(py, &diagnostics)),
        Err(other) => Err(PyValueError::new_err(other.to_string())),
    }
}

/// Loads and checks a graph without running it (`shellflow check`): its number of nodes, or a
/// `GraphError`.
#[pyfunction]
#[pyo3(signature = (graph, set=None, allow_outside=false))]
fn check(py: Python<'_>, graph: PathBuf, set: Option<&Bound<'_, PyDict>>, allow_outside: bool) -> PyResult<usize> {
    Ok(load(py, &graph, overrides_of(set)?, allow_outside)?.nodes.len())
}

/// The build of the node kinds, part of every node identity (`shellflow --version` says it too).
#[pyfunction]
fn build_id() -> &'static str {
    shellflow_nodes::BUILD_ID
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(compare, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(build_id, m)?)?;
    m.add_class::<Run>()?;
    m.add_class::<Comparison>()?;
    m.add("ShellflowError", py.get_type::<ShellflowError>())?;
    m.add("GraphError", py.get_type::<GraphError>())?;
    m.add("NodeFailedError", py.get_type::<NodeFailedError>())?;
    m.add("MOVE_TYPES", shellflow_nodes::fab::SegmentType::ALL.map(|s| s.name()).to_vec())?;
    Ok(())
}
