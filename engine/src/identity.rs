//! Node identities.
//!
//! Two hashes per node, both over the build of the code behind the kinds (the graph's
//! `build_id`, from its registry), its kind, the kind's version and its parameters:
//! - the **definition identity** adds the content hash of every file the node reads and the
//!   definition identities of its inputs. It is a Merkle hash of everything the output depends
//!   on, computed before anything runs.
//! - the **execution key** adds, instead of the inputs' definitions, the content hashes of the
//!   inputs' *outputs*. A node whose inputs were recomputed but came out equal has an unchanged
//!   execution key and is not rerun: that is early cut-off.
//!
//! The build id makes a cache shared by several programs safe across versions: a result made by
//! other code (another commit, an edited source tree) has another identity, so it is never
//! reused, whichever program (the command line, the Python package) made it.
//!
//! A file is identified by its content, never by its time stamp. `save` paths and the folders
//! a node writes (`PathRole::Write` parameters) are not part of any identity: writing a file
//! elsewhere does not change the output.

use std::collections::BTreeMap;
use std::sync::Arc;

use crate::graph::{Graph, Node};
use crate::kind::{InputFile, NodeError, ParamType, ParamValue, PathRole};
use crate::value::Hash;

/// Bump when the identity scheme or the cache entry layout changes.
pub const IDENTITY_SCHEME: u32 = 3;

/// The files a node reads (by parameter), or why they could not be read.
pub type NodeFiles = Result<BTreeMap<&'static str, InputFile>, NodeError>;

/// Reads every file `node` reads.
pub fn read_files(graph: &Graph, node: &Node) -> NodeFiles {
    let mut files = BTreeMap::new();
    for param in &node.kind.spec().params {
        if !crate::load::is_read_path(param) {
            continue;
        }
        let Some(written) = node.params.opt_text(param.name) else { continue };
        let path = graph.base_dir.join(written);
        let bytes = std::fs::read(&path)
            .map_err(|err| NodeError::new(format!("cannot read `{}` ({}): {err}", written, path.display())))?;
        files.insert(param.name, InputFile { written: written.to_string(), path, bytes: Arc::new(bytes) });
    }
    Ok(files)
}

fn common(
    hasher: &mut blake3::Hasher,
    tag: &[u8],
    build_id: &str,
    node: &Node,
    files: &BTreeMap<&'static str, InputFile>,
) {
    let spec = node.kind.spec();
    hasher.update(tag);
    hasher.update(&IDENTITY_SCHEME.to_le_bytes());
    update_str(hasher, build_id);
    update_str(hasher, spec.name);
    hasher.update(&spec.version.to_le_bytes());
    for (name, value) in node.params.iter() {
        if spec.param_spec(name).is_some_and(|p| p.ty == ParamType::Path(PathRole::Write)) {
            continue;
        }
        update_str(hasher, name);
        update_param(hasher, value);
    }
    for (name, file) in files {
        update_str(hasher, name);
        hasher.update(blake3::hash(&file.bytes).as_bytes());
    }
}

/// The definition identity from the build, the node's own description and its inputs'
/// definitions.
pub fn definition_id(
    build_id: &str,
    node: &Node,
    files: &BTreeMap<&'static str, InputFile>,
    input_ids: &[Hash],
) -> Hash {
    let mut hasher = blake3::Hasher::new();
    common(&mut hasher, b"definition", build_id, node, files);
    for id in input_ids {
        hasher.update(&id.0);
    }
    Hash(*hasher.finalize().as_bytes())
}

/// The execution key from the build, the node's own description and its inputs' output hashes.
pub fn execution_key(
    build_id: &str,
    node: &Node,
    files: &BTreeMap<&'static str, InputFile>,
    input_outputs: &[Hash],
) -> Hash {
    let mut hasher = blake3::Hasher::new();
    common(&mut hasher, b"execution", build_id, node, files);
    for id in input_outputs {
        hasher.update(&id.0);
    }
    Hash(*hasher.finalize().as_bytes())
}

fn update_str(hasher: &mut blake3::Hasher, text: &str) {
    hasher.update(&(text.len() as u64).to_le_bytes());
    hasher.update(text.as_bytes());
}

fn update_param(hasher: &mut blake3::Hasher, value: &ParamValue) {
    match value {
        ParamValue::Int(v) => {
            hasher.update(b"i");
            hasher.update(&v.to_le_bytes());
        }
        ParamValue::Float(v) => {
            hasher.update(b"f");
            // -0.0 and 0.0 mean the same parameter.
            let v = if *v == 0.0 { 0.0 } else { *v };
            hasher.update(&v.to_bits().to_le_bytes());
        }
        ParamValue::Bool(v) => {
            hasher.update(if *v { b"T" } else { b"F" });
        }
        ParamValue::Text(v) => {
            hasher.update(b"s");
            update_str(hasher, v);
        }
        ParamValue::Choice(v) => {
            hasher.update(b"c");
            update_str(hasher, v);
        }
        ParamValue::Path(v) => {
            hasher.update(b"p");
            update_str(hasher, v);
        }
        ParamValue::Vec3(v) => {
            hasher.update(b"3");
            for x in v {
                let x = if *x == 0.0 { 0.0 } else { *x };
                hasher.update(&x.to_bits().to_le_bytes());
            }
        }
        ParamValue::Absent => {
            hasher.update(b"-");
        }
    }
}

/// Definition identities of every node, for graphs whose files are already read (benchmarks and
/// `check`). Nodes whose files failed to read get `None`, and so do their dependants.
pub fn definition_ids(graph: &Graph, files: &[NodeFiles]) -> Vec<Option<Hash>> {
    let mut ids: Vec<Option<Hash>> = vec![None; graph.nodes.len()];
    for &i in &graph.order {
        let node = &graph.nodes[i];
        let Ok(node_files) = &files[i] else { continue };
        let inputs: Option<Vec<Hash>> = node.inputs.iter().map(|&j| ids[j]).collect();
        ids[i] = inputs.map(|inputs| definition_id(&graph.build_id, node, node_files, &inputs));
    }
    ids
}
