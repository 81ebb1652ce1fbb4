//! From graph file text to a checked [`Graph`], or every problem in it at once.
//!
//! Checks, each reported with file:line:column and the node: RON syntax, format version,
//! duplicate ids, unknown kinds, unknown, mistyped, out-of-range and missing parameters,
//! parameter combinations a kind refuses, inputs naming missing nodes or of the wrong type,
//! cycles (named), and where the graph writes (`write_rules`: not onto its own inputs, one
//! writer per path, inside its folder unless it opts out). `--set` overrides are applied here
//! too, so an override is checked exactly like a value in the file. Loading runs nothing and
//! reads no input files.

use std::collections::{BTreeMap, BTreeSet, HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use petgraph::graph::{DiGraph, NodeIndex};

use crate::diagnostic::{Code, Diagnostic, Diagnostics, SourceMap};
use crate::graph::{Graph, Node, NodeSource};
use crate::graph_file::{self, NodeDecl, FORMAT_VERSION};
use crate::kind::{Default, ParamSpec, ParamType, ParamValue, Params, PathRole};
use crate::registry::{closest, Registry};
use crate::value::Hash;
use crate::write_rules::{self, Verdict, Writer};

/// The parameter every node accepts: write the output to this file in its natural format.
pub const SAVE_PARAM: &str = "save";

/// `--set NODE.PARAM=VALUE`, with VALUE in RON syntax.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    pub node: String,
    pub param: String,
    pub value: String,
}

impl Override {
    /// Parses `NODE.PARAM=VALUE`.
    pub fn parse(text: &str) -> Result<Override, String> {
        let (target, value) =
            text.split_once('=').ok_or_else(|| format!("`{text}` is not NODE.PARAM=VALUE (no `=`)"))?;
        let (node, param) = target.rsplit_once('.').ok_or_else(|| format!("`{target}` is not NODE.PARAM (no `.`)"))?;
        if node.is_empty() || param.is_empty() {
            return Err(format!("`{text}` is not NODE.PARAM=VALUE"));
        }
        Ok(Override { node: node.to_string(), param: param.to_string(), value: value.to_string() })
    }
}

/// How to load a graph besides its text.
#[derive(Clone, Debug, Default)]
pub struct LoadOptions {
    /// `--set` overrides.
    pub overrides: Vec<Override>,
    /// Lets the graph write outside its folder, as `allow_outside: true` in the file does.
    pub allow_outside: bool,
    /// Writes every output under this folder (relative to the graph's) instead of where the
    /// graph says, as a variant of it: see [`relocated`].
    pub outputs_under: Option<PathBuf>,
}

/// Where a path the graph writes goes when its outputs are put under `root` (see
/// [`LoadOptions::outputs_under`]): a path inside the graph's folder keeps its place relative to
/// it below `root`, without a leading `out/` (`out/export` → `root/export`, `res/a.obj` →
/// `root/res/a.obj`); a path outside keeps only its last name (`/elsewhere/x.obj` → `root/x.obj`).
pub fn relocated(graph_dir: &Path, written: &Path, root: &Path) -> PathBuf {
    let dir = crate::write_rules::lexical(graph_dir);
    let path = crate::write_rules::lexical(&graph_dir.join(written));
    match path.strip_prefix(&dir) {
        Ok(rel) => root.join(rel.strip_prefix("out").unwrap_or(rel)),
        Err(_) => root.join(path.file_name().unwrap_or_default()),
    }
}

/// Reads and checks the graph file at `path`.
pub fn load_file(path: &Path, registry: &Registry, overrides: &[Override]) -> Result<Graph, Diagnostics> {
    load_file_with(path, registry, &LoadOptions { overrides: overrides.to_vec(), ..LoadOptions::default() })
}

/// [`load_file`] with every option.
pub fn load_file_with(path: &Path, registry: &Registry, options: &LoadOptions) -> Result<Graph, Diagnostics> {
    match std::fs::read_to_string(path) {
        Ok(text) => load_str_with(path, &text, registry, options),
        Err(err) => Err(Diagnostics(vec![Diagnostic {
            code: Code::Io,
            file: path.to_path_buf(),
            line: 0,
            column: 0,
            node: None,
            message: format!("cannot read the graph file: {err}"),
            hint: None,
        }])),
    }
}

/// Checks graph text that was read from `path` (which names the file in messages and anchors
/// relative paths).
pub fn load_str(path: &Path, text: &str, registry: &Registry, overrides: &[Override]) -> Result<Graph, Diagnostics> {
    load_str_with(path, text, registry, &LoadOptions { overrides: overrides.to_vec(), ..LoadOptions::default() })
}

/// [`load_str`] with every option.
pub fn load_str_with(
    path: &Path,
    text: &str,
    registry: &Registry,
    options: &LoadOptions,
) -> Result<Graph, Diagnostics> {
    let overrides = &options.overrides;
    let map = SourceMap::new(path, text);
    let mut problems = Vec::new();
    let decl = match graph_file::parse(text) {
        Ok(decl) => decl,
        Err(err) => {
            let mut d = map.diagnostic(Code::Syntax, 0, None, err.code.to_string());
            d.line = err.span.start.line;
            d.column = err.span.start.col;
            return Err(Diagnostics(vec![d]));
        }
    };

    let version_text = decl.version.get_ron().trim();
    match version_text.parse::<u32>() {
        Ok(FORMAT_VERSION) => {}
        _ => problems.push(map.diagnostic(
            Code::UnsupportedVersion,
            map.offset_of(decl.version.get_ron()),
            None,
            format!("graph format version {version_text} is not supported; expected version: {FORMAT_VERSION}"),
        )),
    }

    let base_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let base_dir = if base_dir.as_os_str().is_empty() { PathBuf::from(".") } else { base_dir };

    // First pass: ids, kinds and parameters, node by node.
    let mut index_of: HashMap<String, usize> = HashMap::new();
    let mut pending: Vec<PendingNode> = Vec::new();
    for (id, node_decl) in &decl.nodes.0 {
        let id_offset =
            id.source.map(|s| map.offset_of(s).saturating_sub(1)).unwrap_or_else(|| map.offset_of(node_decl.kind));
        if index_of.contains_key(id.value.as_ref()) {
            let first = &pending[index_of[id.value.as_ref()]];
            let (line, col) = (first.source.line, first.source.column);
            problems.push(map.diagnostic(
                Code::DuplicateId,
                id_offset,
                Some(&id.value),
                format!("node id \"{}\" is used twice; its first use is at line {line}, column {col}", id.value),
            ));
            continue;
        }
        let (line, column) = map.line_column(id_offset);
        index_of.insert(id.value.to_string(), pending.len());
        pending.push(check_node(&map, registry, &id.value, node_decl, NodeSource { line, column }, &mut problems));
    }

    // Overrides from the command line, checked against the same specs.
    for ov in overrides {
        apply_override(path, registry, ov, &index_of, &mut pending, &mut problems);
    }

    // Rules over several parameters, for nodes whose parameters each passed.
    let with_problems: HashSet<String> = problems.iter().filter_map(|d| d.node.clone()).collect();
    for node in pending.iter().filter(|p| !with_problems.contains(&p.id)) {
        let Some(kind) = &node.kind else { continue };
        for rule in &kind.spec().checks {
            if let Err(problem) = (rule.check)(&node.params) {
                let param = kind.spec().param_spec(&problem.param).map(|p| p.name).unwrap_or("");
                let message = format!("{} refuses this: {}", kind.spec().name, problem.message);
                problems.push(at_value(&map, path, Code::InvalidParam, node, param, message));
            }
        }
    }

    // Second pass: inputs name existing nodes of the right type.
    let mut inputs_of: Vec<Vec<Option<usize>>> = Vec::with_capacity(pending.len());
    for node in &pending {
        let mut inputs = Vec::new();
        if let Some(kind) = &node.kind {
            for port in &kind.spec().inputs {
                let Some(reference) = node.input_refs.get(port.name) else {
                    inputs.push(None);
                    continue;
                };
                match index_of.get(&reference.target) {
                    None => {
                        let mut d = map.diagnostic(
                            Code::UnknownInput,
                            reference.offset,
                            Some(&node.id),
                            format!("input `{}` names node \"{}\", which does not exist", port.name, reference.target),
                        );
                        d.hint = closest(&reference.target, index_of.keys().map(String::as_str))
                            .map(|s| format!("did you mean \"{s}\"?"));
                        problems.push(d);
                        inputs.push(None);
                    }
                    Some(&source) => {
                        if let Some(source_kind) = &pending[source].kind {
                            let found = source_kind.spec().output.name;
                            if found != port.ty {
                                problems.push(map.diagnostic(
                                    Code::InputType,
                                    reference.offset,
                                    Some(&node.id),
                                    format!(
                                        "input `{}` expects a {}, but node \"{}\" ({}) produces a {}",
                                        port.name,
                                        port.ty,
                                        reference.target,
                                        source_kind.spec().name,
                                        found
                                    ),
                                ));
                            }
                        }
                        inputs.push(Some(source));
                    }
                }
            }
        }
        inputs_of.push(inputs);
    }

    // Cycles, each named once. Both petgraph algorithms used here are iterative, so a graph's
    // depth costs no stack.
    let mut dag: DiGraph<usize, ()> = DiGraph::with_capacity(pending.len(), pending.len());
    let indices: Vec<NodeIndex> = (0..pending.len()).map(|i| dag.add_node(i)).collect();
    for (i, inputs) in inputs_of.iter().enumerate() {
        for source in inputs.iter().flatten() {
            dag.add_edge(indices[*source], indices[i], ());
        }
    }
    for component in petgraph::algo::kosaraju_scc(&dag) {
        let members: Vec<usize> = component.iter().map(|n| dag[*n]).collect();
        let self_loop = members.len() == 1 && inputs_of[members[0]].contains(&Some(members[0]));
        if members.len() < 2 && !self_loop {
            continue;
        }
        let cycle = name_cycle(&members, &inputs_of);
        let names: Vec<String> = cycle.iter().map(|&i| format!("\"{}\"", pending[i].id)).collect();
        let first = cycle[0];
        let previous = cycle[cycle.len() - 1];
        let offset = pending[first]
            .input_refs
            .values()
            .find(|r| r.target == pending[previous].id)
            .map(|r| r.offset)
            .unwrap_or(pending[first].kind_offset);
        problems.push(map.diagnostic(
            Code::Cycle,
            offset,
            Some(&pending[first].id),
            format!("the graph has a cycle: {} → {}", names.join(" → "), names[0]),
        ));
    }

    let allow_outside = options.allow_outside || decl.allow_outside;
    check_writes(&map, path, &base_dir, &pending, allow_outside, &mut problems);
    if let Some(root) = &options.outputs_under {
        relocate_writes(&map, path, &base_dir, root, &mut pending, &mut problems);
    }

    if !problems.is_empty() {
        problems.sort_by_key(|d| (d.line == 0, d.line, d.column));
        return Err(Diagnostics(problems));
    }

    let order: Vec<usize> =
        petgraph::algo::toposort(&dag, None).expect("cycles were reported above").into_iter().map(|n| dag[n]).collect();
    let nodes = pending
        .into_iter()
        .zip(inputs_of)
        .map(|(p, inputs)| Node {
            id: p.id,
            kind: p.kind.expect("unknown kinds were reported above"),
            params: p.params,
            inputs: inputs.into_iter().map(|i| i.expect("missing inputs were reported above")).collect(),
            save: p.save.map(|s| (s.clone(), base_dir.join(s))),
            source: p.source,
        })
        .collect();
    let mut graph = Graph::new(path.to_path_buf(), base_dir, Hash::of_bytes(text.as_bytes()), nodes, order);
    graph.build_id = registry.build_id().to_string();
    Ok(graph)
}

struct InputRef {
    target: String,
    offset: usize,
}

struct PendingNode {
    id: String,
    kind: Option<Arc<dyn crate::kind::NodeKind>>,
    kind_offset: usize,
    params: Params,
    input_refs: BTreeMap<&'static str, InputRef>,
    save: Option<String>,
    /// Where each parameter's value (and `save`'s) is in the file; an override has none.
    value_offsets: BTreeMap<&'static str, usize>,
    /// Parameters given by `--set`.
    overridden: BTreeSet<&'static str>,
    source: NodeSource,
}

/// Every path the pending nodes write, with the files they read.
fn writers_and_reads(base_dir: &Path, pending: &[PendingNode]) -> (Vec<Writer>, Vec<(usize, PathBuf)>) {
    let mut writers = Vec::new();
    let mut reads = Vec::new();
    for (node, p) in pending.iter().enumerate() {
        if let Some(save) = &p.save {
            writers.push(Writer { node, param: SAVE_PARAM, path: base_dir.join(save), folder: false });
        }
        let Some(kind) = &p.kind else { continue };
        for param in &kind.spec().params {
            let ParamType::Path(role) = param.ty else { continue };
            let Some(written) = p.params.opt_text(param.name) else { continue };
            match role {
                PathRole::Write => {
                    writers.push(Writer { node, param: param.name, path: base_dir.join(written), folder: true })
                }
                PathRole::Read => reads.push((node, base_dir.join(written))),
            }
        }
    }
    (writers, reads)
}

/// A diagnostic about the value of `param` of `node`: at the value in the file, or naming the
/// `--set` that gave it.
fn at_value(
    map: &SourceMap<'_>,
    graph_path: &Path,
    code: Code,
    node: &PendingNode,
    param: &str,
    message: String,
) -> Diagnostic {
    match node.value_offsets.get(param) {
        Some(&offset) => map.diagnostic(code, offset, Some(&node.id), message),
        None if node.overridden.contains(param) => Diagnostic {
            code,
            file: graph_path.to_path_buf(),
            line: 0,
            column: 0,
            node: Some(node.id.clone()),
            message: format!("--set {}.{param}: {message}", node.id),
            hint: None,
        },
        None => map.diagnostic(code, node.kind_offset, Some(&node.id), message),
    }
}

/// The rules of `write_rules`, as diagnostics at each offending value.
fn check_writes(
    map: &SourceMap<'_>,
    graph_path: &Path,
    base_dir: &Path,
    pending: &[PendingNode],
    allow_outside: bool,
    problems: &mut Vec<Diagnostic>,
) {
    let (writers, reads) = writers_and_reads(base_dir, pending);
    // A writer as the user wrote it: `save: "…"`, or folder `…` (param).
    let describe = |w: &Writer| {
        let node = &pending[w.node];
        if w.folder {
            format!("folder `{}` ({})", node.params.text(w.param), w.param)
        } else {
            format!("`save: \"{}\"`", node.save.as_deref().unwrap_or_default())
        }
    };
    for (k, verdict) in write_rules::check(graph_path, base_dir, &reads, &writers, allow_outside) {
        let writer = &writers[k];
        let node = &pending[writer.node];
        let what = describe(writer);
        let (code, message, hint) = match verdict {
            Verdict::GraphFile => (
                Code::WritesInput,
                if writer.folder {
                    format!("{what} holds the graph file `{}`: the node's files would land beside it and could replace it", graph_path.display())
                } else {
                    format!("{what} would write onto the graph file itself")
                },
                None,
            ),
            Verdict::ReadFile { reader, path } => (
                Code::WritesInput,
                if writer.folder {
                    format!("{what} holds `{}`, which node \"{}\" reads", path.display(), pending[reader].id)
                } else {
                    format!("{what} would write onto `{}`, which node \"{}\" reads", path.display(), pending[reader].id)
                },
                None,
            ),
            Verdict::SecondWriter { first } => {
                let other = &writers[first];
                let other_node = &pending[other.node];
                let place = match other_node.value_offsets.get(other.param) {
                    Some(&offset) => {
                        let (line, column) = map.line_column(offset);
                        format!(" (line {line}, column {column})")
                    }
                    None => String::new(),
                };
                let theirs = describe(other);
                (
                    Code::TwoWriters,
                    format!("{what} overlaps {theirs} of node \"{}\"{place}: one path, two writers, and the last to run would win", other_node.id),
                    Some("give each node its own file or folder".to_string()),
                )
            }
            Verdict::Outside { resolved } => (
                Code::OutsideGraphFolder,
                format!("{what} is outside the graph's folder (it resolves to `{}`)", resolved.display()),
                Some("write below the graph's folder, or allow it with `allow_outside: true` in the graph or --allow-outside".to_string()),
            ),
        };
        let mut d = at_value(map, graph_path, code, node, writer.param, message);
        d.hint = hint;
        problems.push(d);
    }
}

/// Puts every written path under `root` ([`relocated`]) and checks that the variant's paths
/// still have one writer each.
fn relocate_writes(
    map: &SourceMap<'_>,
    graph_path: &Path,
    base_dir: &Path,
    root: &Path,
    pending: &mut [PendingNode],
    problems: &mut Vec<Diagnostic>,
) {
    for node in pending.iter_mut() {
        if let Some(save) = &node.save {
            node.save = Some(relocated(base_dir, Path::new(save), root).to_string_lossy().to_string());
        }
        let Some(kind) = node.kind.clone() else { continue };
        for param in &kind.spec().params {
            if param.ty != ParamType::Path(PathRole::Write) {
                continue;
            }
            if let Some(written) = node.params.opt_text(param.name) {
                let moved = relocated(base_dir, Path::new(written), root).to_string_lossy().to_string();
                node.params.set(param.name, ParamValue::Path(moved));
            }
        }
    }
    let (writers, _) = writers_and_reads(base_dir, pending);
    let paths: Vec<PathBuf> = writers.iter().map(|w| write_rules::on_disk(&w.path)).collect();
    for (k, first) in write_rules::second_writers(&writers, &paths) {
        let (writer, other) = (&writers[k], &writers[first]);
        let message = format!(
            "under `{}`, `{}` ({}) and node \"{}\"'s `{}` ({}) would be one path",
            root.display(),
            writer.path.display(),
            writer.param,
            pending[other.node].id,
            other.path.display(),
            other.param
        );
        problems.push(at_value(map, graph_path, Code::TwoWriters, &pending[writer.node], writer.param, message));
    }
}

fn check_node(
    map: &SourceMap<'_>,
    registry: &Registry,
    id: &str,
    decl: &NodeDecl<'_>,
    source: NodeSource,
    problems: &mut Vec<Diagnostic>,
) -> PendingNode {
    let kind_offset = map.offset_of(decl.kind);
    let mut node = PendingNode {
        id: id.to_string(),
        kind: None,
        kind_offset,
        params: Params::default(),
        input_refs: BTreeMap::new(),
        save: None,
        value_offsets: BTreeMap::new(),
        overridden: BTreeSet::new(),
        source,
    };
    let Some(kind) = registry.get(decl.kind) else {
        let mut d =
            map.diagnostic(Code::UnknownKind, kind_offset, Some(id), format!("unknown node kind `{}`", decl.kind));
        d.hint = Some(match registry.similar(decl.kind) {
            Some(s) => format!("did you mean `{s}`? (`shellflow nodes` lists every kind)"),
            None => "`shellflow nodes` lists every kind".to_string(),
        });
        problems.push(d);
        return node;
    };
    let spec = kind.spec();
    let mut seen: BTreeMap<&str, usize> = BTreeMap::new();
    for (name, raw) in &decl.params {
        let name_offset = map.offset_of(name);
        let raw_text = raw.get_ron();
        let value_offset = map.offset_of(raw_text);
        if let Some(first) = seen.insert(name, name_offset) {
            let (line, col) = map.line_column(first);
            problems.push(map.diagnostic(
                Code::UnknownParam,
                name_offset,
                Some(id),
                format!("`{name}` is given twice; its first value is at line {line}, column {col}"),
            ));
            continue;
        }
        if let Some(port) = spec.inputs.iter().find(|p| p.name == *name) {
            match ron::from_str::<String>(raw_text) {
                Ok(target) => {
                    node.input_refs.insert(port.name, InputRef { target, offset: value_offset });
                }
                Err(_) => problems.push(map.diagnostic(
                    Code::MistypedParam,
                    value_offset,
                    Some(id),
                    format!(
                        "input `{name}` expects the id of a node producing a {} (a string), found `{}`",
                        port.ty,
                        raw_text.trim()
                    ),
                )),
            }
            continue;
        }
        if *name == SAVE_PARAM {
            match ron::from_str::<String>(raw_text) {
                Ok(path) => {
                    node.save = Some(path);
                    node.value_offsets.insert(SAVE_PARAM, value_offset);
                }
                Err(_) => problems.push(map.diagnostic(
                    Code::MistypedParam,
                    value_offset,
                    Some(id),
                    format!("`save` expects a path to write (a string), found `{}`", raw_text.trim()),
                )),
            }
            continue;
        }
        let Some(param) = spec.param_spec(name) else {
            let mut d = map.diagnostic(
                Code::UnknownParam,
                name_offset,
                Some(id),
                format!("{} has no parameter or input `{name}`", spec.name),
            );
            let names = spec.params.iter().map(|p| p.name).chain(spec.inputs.iter().map(|p| p.name));
            d.hint = Some(match closest(name, names.clone().chain([SAVE_PARAM])) {
                Some(s) => format!("did you mean `{s}`?"),
                None => format!("{} takes: {}", spec.name, names.chain([SAVE_PARAM]).collect::<Vec<_>>().join(", ")),
            });
            problems.push(d);
            continue;
        };
        match parse_param(param, raw_text) {
            Ok(value) => {
                node.params.set(param.name, value);
                node.value_offsets.insert(param.name, value_offset);
            }
            Err(message) => problems.push(map.diagnostic(Code::MistypedParam, value_offset, Some(id), message)),
        }
    }
    for port in &spec.inputs {
        if !node.input_refs.contains_key(port.name) && !seen.contains_key(port.name) {
            problems.push(map.diagnostic(
                Code::MissingInput,
                kind_offset,
                Some(id),
                format!("{} needs input `{}` (the id of a node producing a {})", spec.name, port.name, port.ty),
            ));
        }
    }
    for param in &spec.params {
        if seen.contains_key(param.name) {
            continue;
        }
        match &param.default {
            Default::Required => problems.push(map.diagnostic(
                Code::MissingParam,
                kind_offset,
                Some(id),
                format!("{} needs parameter `{}` ({}): {}", spec.name, param.name, param.ty.describe(), param.doc),
            )),
            Default::Optional => node.params.set(param.name, ParamValue::Absent),
            Default::Value(value) => node.params.set(param.name, value.clone()),
        }
    }
    node.kind = Some(kind.clone());
    node
}

fn apply_override(
    graph_path: &Path,
    registry: &Registry,
    ov: &Override,
    index_of: &HashMap<String, usize>,
    pending: &mut [PendingNode],
    problems: &mut Vec<Diagnostic>,
) {
    let problem = |message: String, node: Option<&str>| Diagnostic {
        code: Code::BadOverride,
        file: graph_path.to_path_buf(),
        line: 0,
        column: 0,
        node: node.map(str::to_string),
        message,
        hint: None,
    };
    let Some(&index) = index_of.get(&ov.node) else {
        let mut d = problem(format!("--set {}.{}: the graph has no node \"{}\"", ov.node, ov.param, ov.node), None);
        d.hint = closest(&ov.node, index_of.keys().map(String::as_str)).map(|s| format!("did you mean \"{s}\"?"));
        problems.push(d);
        return;
    };
    let node = &mut pending[index];
    let _ = registry;
    let Some(kind) = node.kind.clone() else {
        return; // the unknown kind is already reported
    };
    let spec = kind.spec();
    let Some(param) = spec.param_spec(&ov.param) else {
        let mut d = problem(
            format!("--set {}.{}: {} has no parameter `{}`", ov.node, ov.param, spec.name, ov.param),
            Some(&ov.node),
        );
        d.hint = closest(&ov.param, spec.params.iter().map(|p| p.name)).map(|s| format!("did you mean `{s}`?"));
        problems.push(d);
        return;
    };
    match parse_param(param, &ov.value) {
        Ok(value) => {
            node.params.set(param.name, value);
            node.value_offsets.remove(param.name);
            node.overridden.insert(param.name);
        }
        Err(message) => problems.push(problem(format!("--set {}.{}: {message}", ov.node, ov.param), Some(&ov.node))),
    }
}

/// Interprets raw RON text as a value of the parameter's type.
pub fn parse_param(spec: &ParamSpec, raw: &str) -> Result<ParamValue, String> {
    let text = raw.trim();
    if !matches!(spec.default, Default::Required | Default::Value(_)) || text == "None" || text.starts_with("Some(") {
        if text == "None" {
            return match spec.default {
                Default::Optional => Ok(ParamValue::Absent),
                _ => Err(format!("parameter `{}` cannot be None; expected {}", spec.name, spec.ty.describe())),
            };
        }
        if let Some(inner) = text.strip_prefix("Some(").and_then(|t| t.strip_suffix(')')) {
            return parse_plain(spec, inner.trim());
        }
    }
    parse_plain(spec, text)
}

fn parse_plain(spec: &ParamSpec, text: &str) -> Result<ParamValue, String> {
    let mistyped = || format!("parameter `{}` expects {}, found `{text}`", spec.name, spec.ty.describe());
    match &spec.ty {
        ParamType::Int { min, max } => {
            let value = ron::from_str::<i64>(text).map_err(|_| mistyped())?;
            if value < *min || value > *max {
                return Err(format!("parameter `{}` must be {}, found {value}", spec.name, spec.ty.describe()));
            }
            Ok(ParamValue::Int(value))
        }
        ParamType::Float { min, max } => {
            let value = parse_number(text).ok_or_else(mistyped)?;
            if !value.is_finite() || value < *min || value > *max {
                return Err(format!("parameter `{}` must be {}, found {value}", spec.name, spec.ty.describe()));
            }
            Ok(ParamValue::Float(value))
        }
        ParamType::Bool => ron::from_str::<bool>(text).map(ParamValue::Bool).map_err(|_| mistyped()),
        ParamType::Text => ron::from_str::<String>(text).map(ParamValue::Text).map_err(|_| mistyped()),
        ParamType::Path(_) => ron::from_str::<String>(text).map(ParamValue::Path).map_err(|_| mistyped()),
        ParamType::Choice(options) => {
            let word = ron::from_str::<String>(text).unwrap_or_else(|_| text.to_string());
            match options.iter().find(|o| **o == word) {
                Some(o) => Ok(ParamValue::Choice(o.to_string())),
                None => Err(mistyped()),
            }
        }
        ParamType::Vec3 { min, max } => {
            let inner = text
                .strip_prefix('(')
                .and_then(|t| t.strip_suffix(')'))
                .or_else(|| text.strip_prefix('[').and_then(|t| t.strip_suffix(']')))
                .ok_or_else(mistyped)?;
            let parts: Vec<&str> = inner.split(',').map(str::trim).filter(|s| !s.is_empty()).collect();
            if parts.len() != 3 {
                return Err(mistyped());
            }
            let mut v = [0.0; 3];
            for (slot, part) in v.iter_mut().zip(&parts) {
                *slot = parse_number(part).filter(|x| x.is_finite()).ok_or_else(mistyped)?;
            }
            if v.iter().any(|x| x < min || x > max) {
                return Err(format!(
                    "parameter `{}` must be {}, found {}",
                    spec.name,
                    spec.ty.describe(),
                    ParamValue::Vec3(v)
                ));
            }
            Ok(ParamValue::Vec3(v))
        }
    }
}

fn parse_number(text: &str) -> Option<f64> {
    ron::from_str::<f64>(text).ok().or_else(|| ron::from_str::<i64>(text).ok().map(|i| i as f64))
}

/// Follows in-cycle inputs from the smallest member until a node repeats; returns that loop.
fn name_cycle(members: &[usize], inputs_of: &[Vec<Option<usize>>]) -> Vec<usize> {
    let in_component: HashSet<usize> = members.iter().copied().collect();
    let start = *members.iter().min().expect("non-empty component");
    let mut path = vec![start];
    let mut position_in_path: HashMap<usize, usize> = HashMap::from([(start, 0)]);
    loop {
        let last = *path.last().expect("non-empty path");
        let next =
            inputs_of[last].iter().flatten().copied().find(|i| in_component.contains(i)).expect("strongly connected");
        if let Some(&pos) = position_in_path.get(&next) {
            // Inputs point upstream; reverse so the cycle reads in the direction data flows, and
            // start it at the node declared first.
            let mut cycle: Vec<usize> = path[pos..].to_vec();
            cycle.reverse();
            let start = cycle.iter().enumerate().min_by_key(|(_, &n)| n).map(|(i, _)| i).unwrap_or(0);
            cycle.rotate_left(start);
            return cycle;
        }
        position_in_path.insert(next, path.len());
        path.push(next);
    }
}

/// Whether `role` files are hashed into identities (used by `identity`).
pub fn is_read_path(spec: &ParamSpec) -> bool {
    spec.ty == ParamType::Path(PathRole::Read)
}
