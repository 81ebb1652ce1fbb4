//! A checked graph: nodes with their kinds, parameters and resolved inputs, in an order where
//! every node comes after its inputs.
//!
//! A `Graph` only exists when loading found no problem, so the scheduler never re-checks.

use std::path::PathBuf;
use std::sync::Arc;

use crate::kind::{NodeKind, ParamType, Params, PathRole};
use crate::value::Hash;

/// Where a node was declared, for messages at run time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NodeSource {
    pub line: usize,
    pub column: usize,
}

#[derive(Clone)]
pub struct Node {
    pub id: String,
    pub kind: Arc<dyn NodeKind>,
    pub params: Params,
    /// Index (into `Graph::nodes`) of the node feeding each input port, in port order.
    pub inputs: Vec<usize>,
    /// `save: "path"` as written, and resolved against the graph's folder.
    pub save: Option<(String, PathBuf)>,
    pub source: NodeSource,
}

impl std::fmt::Debug for Node {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Node")
            .field("id", &self.id)
            .field("kind", &self.kind.spec().name)
            .field("params", &self.params)
            .field("inputs", &self.inputs)
            .finish()
    }
}

#[derive(Clone, Debug)]
pub struct Graph {
    /// The graph file.
    pub path: PathBuf,
    /// Its folder: relative paths resolve against it.
    pub base_dir: PathBuf,
    /// Hash of the file's text (a save that changes nothing is recognised by it).
    pub source_hash: Hash,
    /// In file order.
    pub nodes: Vec<Node>,
    /// A topological order: every node after its inputs.
    pub order: Vec<usize>,
    /// For each node, the nodes that read it.
    pub dependants: Vec<Vec<usize>>,
    /// The build of the code behind the kinds (the registry's [`crate::Registry::build_id`] at
    /// load), part of every node's identity.
    pub build_id: String,
}

impl Graph {
    pub fn new(path: PathBuf, base_dir: PathBuf, source_hash: Hash, nodes: Vec<Node>, order: Vec<usize>) -> Graph {
        let mut dependants = vec![Vec::new(); nodes.len()];
        for (i, node) in nodes.iter().enumerate() {
            for &input in &node.inputs {
                // Readers are visited in increasing order, so a repeat can only be the last one.
                if dependants[input].last() != Some(&i) {
                    dependants[input].push(i);
                }
            }
        }
        Graph { path, base_dir, source_hash, nodes, order, dependants, build_id: String::new() }
    }

    pub fn index_of(&self, id: &str) -> Option<usize> {
        self.nodes.iter().position(|n| n.id == id)
    }

    pub fn node(&self, id: &str) -> Option<&Node> {
        self.nodes.iter().find(|n| n.id == id)
    }

    /// The node and everything upstream of it, for running one branch.
    pub fn upstream_of(&self, index: usize) -> Vec<bool> {
        let mut keep = vec![false; self.nodes.len()];
        let mut stack = vec![index];
        while let Some(i) = stack.pop() {
            if !std::mem::replace(&mut keep[i], true) {
                stack.extend(&self.nodes[i].inputs);
            }
        }
        keep
    }

    /// Every folder holding a file the graph reads, plus the graph's own folder (what `watch`
    /// watches).
    pub fn watched_dirs(&self) -> Vec<PathBuf> {
        let mut dirs = vec![self.base_dir.clone()];
        for (_, path) in self.read_paths() {
            if let Some(dir) = path.parent() {
                let dir = if dir.as_os_str().is_empty() { PathBuf::from(".") } else { dir.to_path_buf() };
                if !dirs.contains(&dir) {
                    dirs.push(dir);
                }
            }
        }
        dirs
    }

    /// The folders `node`'s artifacts go to: the values of its `PathRole::Write` parameters,
    /// resolved against the graph's folder.
    pub fn artifact_folders(&self, node: &Node) -> Vec<PathBuf> {
        node.kind
            .spec()
            .params
            .iter()
            .filter(|p| p.ty == ParamType::Path(PathRole::Write))
            .filter_map(|p| node.params.opt_text(p.name))
            .map(|dir| self.base_dir.join(dir))
            .collect()
    }

    /// (node index, resolved path) of every file that nodes read.
    pub fn read_paths(&self) -> Vec<(usize, PathBuf)> {
        let mut paths = Vec::new();
        for (i, node) in self.nodes.iter().enumerate() {
            for param in &node.kind.spec().params {
                if crate::load::is_read_path(param) {
                    if let Some(written) = node.params.opt_text(param.name) {
                        paths.push((i, self.base_dir.join(written)));
                    }
                }
            }
        }
        paths
    }
}
