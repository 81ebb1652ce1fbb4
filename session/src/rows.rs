//! Which nodes a run summarizes, and the Table 1 row of each that is a finished chain.

use std::path::Path;

use shellflow_engine::{Graph, RunReport, Value};
use shellflow_nodes::stats::{self, Stats};

/// The nodes whose results a run summarizes: those asked for, else the graph's sinks.
pub fn final_nodes(graph: &Graph, asked: &[String]) -> Vec<usize> {
    if !asked.is_empty() {
        return asked.iter().filter_map(|id| graph.index_of(id)).collect();
    }
    (0..graph.nodes.len()).filter(|&i| graph.dependants[i].is_empty()).collect()
}

/// The model's name in tables: the graph file's name without extension.
pub fn model_name(graph: &Path) -> String {
    graph.file_stem().map(|s| s.to_string_lossy().to_string()).unwrap_or_else(|| "model".into())
}

/// Table 1 rows for the final nodes (`finals`, with their `outputs`) that are finished chains,
/// labelled `label`, or `label / NODE` when there are several final nodes.
pub fn stats_rows(graph: &Graph, finals: &[usize], outputs: &[Option<Value>], label: &str) -> Vec<(String, Stats)> {
    let several = finals.len() > 1;
    finals
        .iter()
        .zip(outputs)
        .filter_map(|(&i, value)| {
            let row_label = if several { format!("{label} / {}", graph.nodes[i].id) } else { label.to_string() };
            value.as_ref().and_then(|v| stats::of_value(v, label)).map(|s| (row_label, s))
        })
        .collect()
}

/// [`stats_rows`] from the summaries a run reports (kept beside the values in the cache), so no
/// value is loaded for them.
pub fn stats_rows_from_report(
    graph: &Graph,
    finals: &[usize],
    report: &RunReport,
    label: &str,
) -> Vec<(String, Stats)> {
    let several = finals.len() > 1;
    finals
        .iter()
        .filter_map(|&i| {
            let id = &graph.nodes[i].id;
            let row_label = if several { format!("{label} / {id}") } else { label.to_string() };
            let summary = report.node(id)?.summary.as_ref()?;
            stats::from_summary(summary, label).map(|s| (row_label, s))
        })
        .collect()
}
