//! Variants compared in one table, as the paper's Table 1: graph files, each combined with every
//! point of a grid of `--set` values, or branches of one graph, all run on one engine so they
//! share their cached upstream nodes.
//!
//! Variants of `--set` values would all write the same paths, so each writes its outputs into a
//! folder of its own ([`variant_folder`]).

use std::path::{Path, PathBuf};

use shellflow_engine::{load_file_with, Diagnostics, Engine, LoadOptions, Override, Registry, RunOptions, RunReport};
use shellflow_nodes::stats::Stats;

use crate::rows::{final_nodes, model_name, stats_rows_from_report};

/// Why variants could not be compared (nothing after the problem ran).
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    #[error("--set `{0}` is not NODE.PARAM=V1,V2,...")]
    NotAList(String),
    #[error("--set {0}")]
    BadOverride(String),
    #[error("{diagnostics}")]
    Load { graph: PathBuf, diagnostics: Diagnostics },
    #[error("--node {node}: {} has no node \"{node}\"", graph.display())]
    UnknownNode { graph: PathBuf, node: String },
}

/// One variant that ran.
#[derive(Clone, Debug)]
pub struct Variant {
    /// The graph's name and its overrides, `g angle.gamma_deg=45`.
    pub label: String,
    pub graph: PathBuf,
    /// Its outputs' folder relative to the graph's ([`variant_folder`]), for `--set` variants.
    pub folder: Option<PathBuf>,
    /// The same, resolved against the graph's folder.
    pub outputs_in: Option<PathBuf>,
    pub report: RunReport,
    /// Its Table 1 rows (none when no final node is a finished chain).
    pub rows: Vec<(String, Stats)>,
}

/// Splits `V1,V2,…` at top-level commas (not inside parentheses, brackets or quotes).
pub fn split_values(text: &str) -> Vec<String> {
    let (mut depth, mut quoted, mut start, mut out) = (0i32, false, 0usize, Vec::new());
    for (i, c) in text.char_indices() {
        match c {
            '"' => quoted = !quoted,
            '(' | '[' if !quoted => depth += 1,
            ')' | ']' if !quoted => depth -= 1,
            ',' if !quoted && depth == 0 => {
                out.push(text[start..i].trim().to_string());
                start = i + 1;
            }
            _ => {}
        }
    }
    out.push(text[start..].trim().to_string());
    out.into_iter().filter(|v| !v.is_empty()).collect()
}

/// Every combination of the `NODE.PARAM=V1,V2,…` lists, in order (one empty combination
/// without lists).
pub fn variant_grid(sets: &[String]) -> Result<Vec<Vec<Override>>, CompareError> {
    let mut grid: Vec<Vec<Override>> = vec![Vec::new()];
    for set in sets {
        let (target, values) = set.split_once('=').ok_or_else(|| CompareError::NotAList(set.clone()))?;
        let mut next = Vec::new();
        for combination in &grid {
            for value in split_values(values) {
                let o = Override::parse(&format!("{target}={value}")).map_err(CompareError::BadOverride)?;
                let mut c = combination.clone();
                c.push(o);
                next.push(c);
            }
        }
        grid = next;
    }
    Ok(grid)
}

/// The folder (relative to the graph's) where a variant writes its outputs:
/// `out/variants/STEM-SETTINGS`, SETTINGS its overrides `NODE.PARAM=VALUE` joined by `_`, with
/// every character but letters, digits and `.=-+` made `_` (runs of them one `_`), and `-2`,
/// `-3`, … added when that name is `taken` already.
pub fn variant_folder(graph: &Path, overrides: &[Override], taken: &[&PathBuf]) -> PathBuf {
    let settings: Vec<String> = overrides.iter().map(|o| format!("{}.{}={}", o.node, o.param, o.value)).collect();
    let raw = format!("{}-{}", model_name(graph), settings.join("_"));
    let mut name = String::with_capacity(raw.len());
    for c in raw.chars() {
        let keep = c.is_ascii_alphanumeric() || ".=-+".contains(c);
        if keep {
            name.push(c);
        } else if !name.ends_with('_') {
            name.push('_');
        }
    }
    let name = name.trim_matches('_').to_string();
    let base = PathBuf::from("out").join("variants");
    let mut folder = base.join(&name);
    let mut k = 2;
    while taken.contains(&&folder) {
        folder = base.join(format!("{name}-{k}"));
        k += 1;
    }
    folder
}

/// What to compare.
#[derive(Clone, Debug, Default)]
pub struct Comparison {
    pub graphs: Vec<PathBuf>,
    /// `NODE.PARAM=V1,V2,…` lists; several make a grid.
    pub sets: Vec<String>,
    /// Compare these nodes of each graph (branches) instead of its final nodes.
    pub nodes: Vec<String>,
    pub allow_outside: bool,
}

/// Runs every variant of `comparison` on `engine`, calling `ran` after each (to report as it
/// goes), and returns them in order.
pub fn compare(
    registry: &Registry,
    engine: &Engine,
    comparison: &Comparison,
    options: &RunOptions,
    mut ran: impl FnMut(&Variant),
) -> Result<Vec<Variant>, CompareError> {
    let grid = variant_grid(&comparison.sets)?;
    let mut variants: Vec<Variant> = Vec::new();
    for graph_path in &comparison.graphs {
        for overrides in &grid {
            let mut label = model_name(graph_path);
            for o in overrides {
                label.push_str(&format!(" {}.{}={}", o.node, o.param, o.value));
            }
            let folder = (!comparison.sets.is_empty()).then(|| {
                let taken: Vec<&PathBuf> = variants.iter().filter_map(|v| v.folder.as_ref()).collect();
                variant_folder(graph_path, overrides, &taken)
            });
            let load = LoadOptions {
                overrides: overrides.clone(),
                allow_outside: comparison.allow_outside,
                outputs_under: folder.clone(),
            };
            let graph = load_file_with(graph_path, registry, &load)
                .map_err(|diagnostics| CompareError::Load { graph: graph_path.clone(), diagnostics })?;
            if let Some(node) = comparison.nodes.iter().find(|id| graph.index_of(id).is_none()) {
                return Err(CompareError::UnknownNode { graph: graph_path.clone(), node: node.clone() });
            }
            let finals = final_nodes(&graph, &comparison.nodes);
            let report = engine.run(&graph, options);
            let rows = stats_rows_from_report(&graph, &finals, &report, &label);
            let outputs_in = folder.as_ref().map(|f| graph.base_dir.join(f));
            let variant = Variant { label, graph: graph_path.clone(), folder, outputs_in, report, rows };
            ran(&variant);
            variants.push(variant);
        }
    }
    Ok(variants)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_split_at_top_level_commas_only() {
        assert_eq!(split_values("45, 60,90"), ["45", "60", "90"]);
        assert_eq!(split_values("(1.0, 2.0, 3.0),(4, 5, 6)"), ["(1.0, 2.0, 3.0)", "(4, 5, 6)"]);
        assert_eq!(split_values(r#""a,b", "c""#), [r#""a,b""#, r#""c""#]);
        assert_eq!(split_values(" , 1,"), ["1"]);
    }

    #[test]
    fn several_lists_make_a_grid_in_order() {
        let grid = variant_grid(&["a.x=1,2".into(), "b.y=true,false".into()]).unwrap();
        let text: Vec<Vec<String>> =
            grid.iter().map(|c| c.iter().map(|o| format!("{}.{}={}", o.node, o.param, o.value)).collect()).collect();
        assert_eq!(
            text,
            [["a.x=1", "b.y=true"], ["a.x=1", "b.y=false"], ["a.x=2", "b.y=true"], ["a.x=2", "b.y=false"]]
        );
        assert_eq!(variant_grid(&[]).unwrap(), vec![Vec::<Override>::new()]);
    }

    #[test]
    fn a_list_without_its_target_is_refused_with_the_command_lines_words() {
        let err = variant_grid(&["45,60".into()]).unwrap_err();
        assert_eq!(err.to_string(), "--set `45,60` is not NODE.PARAM=V1,V2,...");
        let err = variant_grid(&["gamma=45".into()]).unwrap_err();
        assert!(err.to_string().starts_with("--set `gamma` is not NODE.PARAM"), "{err}");
    }

    #[test]
    fn variant_folders_name_their_settings_and_never_collide() {
        let o = |v: &str| vec![Override::parse(&format!("angle.gamma_deg={v}")).unwrap()];
        let g = Path::new("dir/g.ron");
        assert_eq!(variant_folder(g, &o("45"), &[]), Path::new("out/variants/g-angle.gamma_deg=45"));
        let path = vec![Override::parse("surface.path=\"a b/c.obj\"").unwrap()];
        assert_eq!(variant_folder(g, &path, &[]), Path::new("out/variants/g-surface.path=_a_b_c.obj"));
        let first = variant_folder(g, &o("45"), &[]);
        assert_eq!(variant_folder(g, &o("45"), &[&first]), Path::new("out/variants/g-angle.gamma_deg=45-2"));
    }
}
