//! What a node kind declares and what it is given when it runs.
//!
//! A kind registers its typed input ports, its output type, its parameters (with types and
//! defaults), a version and a one-line doc ([`KindSpec`]), and implements [`NodeKind::run`] as a
//! pure function of its inputs, parameters and the files it reads. The engine checks graphs
//! against these specs at load time and never calls `run` with anything that does not match.
//! This module does not parse graph files (see `load`) nor schedule anything (see `run`).

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::value::{Data, DataType, Value};

/// An input port: a named edge from another node whose output has type `ty`.
#[derive(Clone, Debug)]
pub struct PortSpec {
    pub name: &'static str,
    pub ty: &'static str,
    pub doc: &'static str,
}

/// What a path parameter is for; read paths are hashed by content into the node's identity.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PathRole {
    /// A file the node reads.
    Read,
    /// A file or folder the node writes (never part of the identity).
    Write,
}

/// The type of a parameter, as users write it in RON.
#[derive(Clone, Debug, PartialEq)]
pub enum ParamType {
    Int {
        min: i64,
        max: i64,
    },
    Float {
        min: f64,
        max: f64,
    },
    Bool,
    Text,
    /// One of a fixed set of bare identifiers, e.g. `side: V`.
    Choice(&'static [&'static str]),
    /// A tuple of three numbers, e.g. `box_mm: (500.0, 500.0, 500.0)`, each in `min..=max`.
    Vec3 {
        min: f64,
        max: f64,
    },
    Path(PathRole),
}

impl ParamType {
    pub const INT: ParamType = ParamType::Int { min: i64::MIN, max: i64::MAX };
    pub const NATURAL: ParamType = ParamType::Int { min: 0, max: i64::MAX };
    pub const POSITIVE_INT: ParamType = ParamType::Int { min: 1, max: i64::MAX };
    pub const FLOAT: ParamType = ParamType::Float { min: f64::NEG_INFINITY, max: f64::INFINITY };
    pub const POSITIVE: ParamType = ParamType::Float { min: f64::MIN_POSITIVE, max: f64::INFINITY };
    pub const NON_NEGATIVE: ParamType = ParamType::Float { min: 0.0, max: f64::INFINITY };
    pub const VEC3: ParamType = ParamType::Vec3 { min: f64::NEG_INFINITY, max: f64::INFINITY };
    pub const POSITIVE_VEC3: ParamType = ParamType::Vec3 { min: f64::MIN_POSITIVE, max: f64::INFINITY };

    /// A short description with its article, for messages and `shellflow nodes`: "a number ≥ 0",
    /// "an integer", "one of U, V".
    pub fn describe(&self) -> String {
        match self {
            ParamType::Int { min, max } => {
                range_text("an integer", *min as f64, *max as f64, i64::MIN as f64, i64::MAX as f64)
            }
            ParamType::Float { min, max } => range_text("a number", *min, *max, f64::NEG_INFINITY, f64::INFINITY),
            ParamType::Bool => "true or false".into(),
            ParamType::Text => "a string".into(),
            ParamType::Choice(options) => format!("one of {}", options.join(", ")),
            ParamType::Vec3 { min, max } => match range_text("", *min, *max, f64::NEG_INFINITY, f64::INFINITY).trim() {
                "" => "a triple (x, y, z)".into(),
                range => format!("a triple (x, y, z) of numbers {range}"),
            },
            ParamType::Path(PathRole::Read) => "a path to read".into(),
            ParamType::Path(PathRole::Write) => "a path to write".into(),
        }
    }
}

fn range_text(name: &str, min: f64, max: f64, lowest: f64, highest: f64) -> String {
    match (min > lowest, max < highest) {
        (false, false) => name.to_string(),
        (true, false) if min == f64::MIN_POSITIVE => format!("{name} > 0"),
        (true, false) => format!("{name} ≥ {min}"),
        (false, true) => format!("{name} ≤ {max}"),
        (true, true) if min == f64::MIN_POSITIVE => format!("{name} in (0, {max}]"),
        (true, true) => format!("{name} in {min}..={max}"),
    }
}

/// A parameter's checked value. `Absent` is the value of an optional parameter nobody set.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum ParamValue {
    Int(i64),
    Float(f64),
    Bool(bool),
    Text(String),
    Choice(String),
    Vec3([f64; 3]),
    Path(String),
    Absent,
}

impl fmt::Display for ParamValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamValue::Int(v) => write!(f, "{v}"),
            ParamValue::Float(v) => write!(f, "{v:?}"),
            ParamValue::Bool(v) => write!(f, "{v}"),
            ParamValue::Text(v) | ParamValue::Path(v) => write!(f, "{v:?}"),
            ParamValue::Choice(v) => write!(f, "{v}"),
            ParamValue::Vec3([x, y, z]) => write!(f, "({x:?}, {y:?}, {z:?})"),
            ParamValue::Absent => write!(f, "None"),
        }
    }
}

/// The default of a parameter.
#[derive(Clone, Debug, PartialEq)]
pub enum Default {
    /// The graph must set it.
    Required,
    /// Unset means [`ParamValue::Absent`].
    Optional,
    Value(ParamValue),
}

#[derive(Clone, Debug)]
pub struct ParamSpec {
    pub name: &'static str,
    pub ty: ParamType,
    pub default: Default,
    pub doc: &'static str,
}

impl ParamSpec {
    pub fn required(name: &'static str, ty: ParamType, doc: &'static str) -> ParamSpec {
        ParamSpec { name, ty, default: Default::Required, doc }
    }
    pub fn optional(name: &'static str, ty: ParamType, doc: &'static str) -> ParamSpec {
        ParamSpec { name, ty, default: Default::Optional, doc }
    }
    pub fn float(name: &'static str, ty: ParamType, default: f64, doc: &'static str) -> ParamSpec {
        ParamSpec { name, ty, default: Default::Value(ParamValue::Float(default)), doc }
    }
    pub fn int(name: &'static str, ty: ParamType, default: i64, doc: &'static str) -> ParamSpec {
        ParamSpec { name, ty, default: Default::Value(ParamValue::Int(default)), doc }
    }
    pub fn bool(name: &'static str, default: bool, doc: &'static str) -> ParamSpec {
        ParamSpec { name, ty: ParamType::Bool, default: Default::Value(ParamValue::Bool(default)), doc }
    }
    pub fn text(name: &'static str, default: &str, doc: &'static str) -> ParamSpec {
        ParamSpec { name, ty: ParamType::Text, default: Default::Value(ParamValue::Text(default.into())), doc }
    }
    pub fn choice(name: &'static str, options: &'static [&'static str], default: &str, doc: &'static str) -> ParamSpec {
        ParamSpec {
            name,
            ty: ParamType::Choice(options),
            default: Default::Value(ParamValue::Choice(default.into())),
            doc,
        }
    }
    /// A triple of any finite numbers.
    pub fn vec3(name: &'static str, default: [f64; 3], doc: &'static str) -> ParamSpec {
        ParamSpec::vec3_in(name, ParamType::VEC3, default, doc)
    }
    /// A triple whose numbers lie in the range of `ty` (a [`ParamType::Vec3`]).
    pub fn vec3_in(name: &'static str, ty: ParamType, default: [f64; 3], doc: &'static str) -> ParamSpec {
        ParamSpec { name, ty, default: Default::Value(ParamValue::Vec3(default)), doc }
    }
}

/// A parameter value a kind refuses given the others (beyond each parameter's own range).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParamProblem {
    /// The parameter to point at.
    pub param: String,
    pub message: String,
}

/// A rule over several parameters of a kind: `doc` says it in words (for `shellflow nodes`),
/// `check` is the very function the kind's run applies, so a graph that loads is a graph the
/// kind accepts.
#[derive(Clone, Debug)]
pub struct ParamCheck {
    pub doc: &'static str,
    pub check: fn(&Params) -> Result<(), ParamProblem>,
}

/// Everything the engine needs to know about a kind before running it.
#[derive(Clone, Debug)]
pub struct KindSpec {
    pub name: &'static str,
    /// Bump when the kind's results change for the same inputs: it invalidates every cache entry.
    pub version: u32,
    pub doc: &'static str,
    pub inputs: Vec<PortSpec>,
    pub output: DataType,
    pub params: Vec<ParamSpec>,
    /// Rules over several parameters, checked at load after every parameter passed its range.
    pub checks: Vec<ParamCheck>,
    /// Bounds on the work a run does where it depends on the data, not only on the parameters
    /// (such as the most moves of one piece): past one the node fails with an error saying so.
    /// Shown by `shellflow nodes`.
    pub limits: Vec<&'static str>,
}

impl KindSpec {
    pub fn new<T: Data>(name: &'static str, version: u32, doc: &'static str) -> KindSpec {
        KindSpec {
            name,
            version,
            doc,
            inputs: Vec::new(),
            output: DataType::of::<T>(),
            params: Vec::new(),
            checks: Vec::new(),
            limits: Vec::new(),
        }
    }
    pub fn check(mut self, doc: &'static str, check: fn(&Params) -> Result<(), ParamProblem>) -> KindSpec {
        self.checks.push(ParamCheck { doc, check });
        self
    }
    /// Declares a bound on the work a run does (see [`KindSpec::limits`]); the kind enforces it.
    pub fn limit(mut self, doc: &'static str) -> KindSpec {
        self.limits.push(doc);
        self
    }
    pub fn input(mut self, name: &'static str, ty: &'static str, doc: &'static str) -> KindSpec {
        self.inputs.push(PortSpec { name, ty, doc });
        self
    }
    pub fn param(mut self, spec: ParamSpec) -> KindSpec {
        self.params.push(spec);
        self
    }
    pub fn param_spec(&self, name: &str) -> Option<&ParamSpec> {
        self.params.iter().find(|p| p.name == name)
    }
}

/// A node's parameters after checking: every declared parameter has a value (defaults filled in).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Params {
    values: BTreeMap<&'static str, ParamValue>,
}

impl Params {
    pub fn new(values: BTreeMap<&'static str, ParamValue>) -> Params {
        Params { values }
    }
    pub fn get(&self, name: &str) -> &ParamValue {
        self.values.get(name).unwrap_or(&ParamValue::Absent)
    }
    pub fn iter(&self) -> impl Iterator<Item = (&'static str, &ParamValue)> {
        self.values.iter().map(|(k, v)| (*k, v))
    }
    pub fn set(&mut self, name: &'static str, value: ParamValue) {
        self.values.insert(name, value);
    }
    /// The number, with integers converted. Panics only on a kind/spec mismatch (a bug).
    pub fn f64(&self, name: &str) -> f64 {
        match self.get(name) {
            ParamValue::Float(v) => *v,
            ParamValue::Int(v) => *v as f64,
            other => panic!("parameter `{name}` is not a number: {other:?}"),
        }
    }
    pub fn opt_f64(&self, name: &str) -> Option<f64> {
        match self.get(name) {
            ParamValue::Absent => None,
            _ => Some(self.f64(name)),
        }
    }
    pub fn i64(&self, name: &str) -> i64 {
        match self.get(name) {
            ParamValue::Int(v) => *v,
            other => panic!("parameter `{name}` is not an integer: {other:?}"),
        }
    }
    pub fn bool(&self, name: &str) -> bool {
        match self.get(name) {
            ParamValue::Bool(v) => *v,
            other => panic!("parameter `{name}` is not a bool: {other:?}"),
        }
    }
    pub fn text(&self, name: &str) -> &str {
        match self.get(name) {
            ParamValue::Text(v) | ParamValue::Choice(v) | ParamValue::Path(v) => v,
            other => panic!("parameter `{name}` is not text: {other:?}"),
        }
    }
    pub fn opt_text(&self, name: &str) -> Option<&str> {
        match self.get(name) {
            ParamValue::Absent => None,
            _ => Some(self.text(name)),
        }
    }
    pub fn vec3(&self, name: &str) -> [f64; 3] {
        match self.get(name) {
            ParamValue::Vec3(v) => *v,
            other => panic!("parameter `{name}` is not a triple: {other:?}"),
        }
    }
}

/// A node's failure: a message for people, kept with the cache so it shows again.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct NodeError {
    pub message: String,
}

impl NodeError {
    pub fn new(message: impl Into<String>) -> NodeError {
        NodeError { message: message.into() }
    }
}

/// The message often quotes a file's bytes or a path, so it is shown through
/// [`crate::text::escape_controls`]; `message` keeps the text as it was made.
impl fmt::Display for NodeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&crate::text::escape_controls(&self.message))
    }
}

impl std::error::Error for NodeError {}

impl From<String> for NodeError {
    fn from(message: String) -> NodeError {
        NodeError { message }
    }
}

/// A file a node reads, with the bytes the engine hashed into the node's identity.
#[derive(Clone, Debug)]
pub struct InputFile {
    /// As written in the graph.
    pub written: String,
    /// Resolved against the graph's folder.
    pub path: PathBuf,
    pub bytes: Arc<Vec<u8>>,
}

/// What `run` is given. Everything a node may depend on is in here, so results are a pure
/// function of it.
pub struct RunContext<'a> {
    pub node_id: &'a str,
    pub params: &'a Params,
    pub inputs: &'a [Value],
    pub files: &'a BTreeMap<&'static str, InputFile>,
    /// The graph file's folder; relative paths resolve against it.
    pub base_dir: &'a Path,
    /// What the kind tells the user about this run besides its value (see [`RunContext::note`]).
    pub notes: &'a std::sync::Mutex<Vec<String>>,
}

impl RunContext<'_> {
    /// Tells the user something about this run that is not an error (e.g. how a file was
    /// read): it appears in the run's report as a note on the node, when the node runs.
    pub fn note(&self, text: impl Into<String>) {
        self.notes.lock().unwrap_or_else(|e| e.into_inner()).push(text.into());
    }

    /// The input on port `index`, downcast to the port's type (checked at load).
    pub fn input<T: Data>(&self, index: usize) -> Result<Arc<T>, NodeError> {
        let value = self.inputs.get(index).ok_or_else(|| NodeError::new(format!("input {index} missing")))?;
        value
            .arc::<T>()
            .ok_or_else(|| NodeError::new(format!("input {index} is a {}, not a {}", value.type_name(), T::TYPE)))
    }

    /// The content of the file named by the read-path parameter `param`.
    pub fn file(&self, param: &str) -> Result<&InputFile, NodeError> {
        self.files.get(param).ok_or_else(|| NodeError::new(format!("no file was read for parameter `{param}`")))
    }

    pub fn resolve(&self, path: &str) -> PathBuf {
        self.base_dir.join(path)
    }
}

/// A file a node wants written, relative to the graph's folder (for `save` or folders of exports).
/// Its bytes may be borrowed from the node's output, so writing a large export copies nothing,
/// or made only when the engine writes the file ([`Content::Made`]), so a folder of large files
/// never has to be in memory at once.
pub struct Artifact<'v> {
    pub path: PathBuf,
    pub content: Content<'v>,
}

/// What an [`Artifact`] holds.
pub enum Content<'v> {
    /// The bytes (borrowed from the node's output, or owned).
    Bytes(std::borrow::Cow<'v, [u8]>),
    /// A function making them, called once when the file is written, possibly on another
    /// thread than the kind's `artifacts` (for example decompressing what the output stores).
    Made(Box<dyn Fn() -> Result<Vec<u8>, NodeError> + Send + Sync + 'v>),
}

impl<'v> Artifact<'v> {
    /// A file of these bytes.
    pub fn new(path: impl Into<PathBuf>, bytes: impl Into<std::borrow::Cow<'v, [u8]>>) -> Artifact<'v> {
        Artifact { path: path.into(), content: Content::Bytes(bytes.into()) }
    }

    /// A file whose bytes `make` makes when the engine writes it.
    pub fn made(
        path: impl Into<PathBuf>,
        make: impl Fn() -> Result<Vec<u8>, NodeError> + Send + Sync + 'v,
    ) -> Artifact<'v> {
        Artifact { path: path.into(), content: Content::Made(Box::new(make)) }
    }

    /// The file's bytes (made now for [`Content::Made`]).
    pub fn bytes(&self) -> Result<std::borrow::Cow<'_, [u8]>, NodeError> {
        match &self.content {
            Content::Bytes(bytes) => Ok(std::borrow::Cow::Borrowed(bytes.as_ref())),
            Content::Made(make) => make().map(std::borrow::Cow::Owned),
        }
    }
}

impl std::fmt::Debug for Artifact<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let content = match &self.content {
            Content::Bytes(bytes) => format!("{} bytes", bytes.len()),
            Content::Made(_) => "made when written".to_string(),
        };
        f.debug_struct("Artifact").field("path", &self.path).field("content", &content).finish()
    }
}

/// A node kind. Implementations must be deterministic: the same context gives the same output.
pub trait NodeKind: Send + Sync + 'static {
    fn spec(&self) -> &KindSpec;

    fn run(&self, ctx: &RunContext<'_>) -> Result<Value, NodeError>;

    /// The node's output in its natural file format, for `save: "path"` (partition.json for a
    /// partition, OBJ for a mesh, …). `path` says which file, so a kind can pick a format by
    /// extension.
    fn save(&self, value: &Value, path: &Path) -> Result<Vec<u8>, NodeError> {
        let _ = (value, path);
        Err(NodeError::new(format!("{} has no file format to save", self.spec().output.name)))
    }

    /// Files the node writes besides `save` (for example a folder of robot programs), derived
    /// from its output. The engine writes them atomically and skips unchanged ones.
    fn artifacts<'v>(&self, value: &'v Value, params: &Params) -> Result<Vec<Artifact<'v>>, NodeError> {
        let _ = (value, params);
        Ok(Vec::new())
    }

    /// A small JSON description of the output (a few kilobytes at most, such as a table row),
    /// made when the node runs and kept beside the output in the cache, so a run can report it
    /// (`NodeReport::summary`) without loading the output. `None`: the kind has none.
    fn summary(&self, value: &Value) -> Option<serde_json::Value> {
        let _ = value;
        None
    }
}

/// A node's `run` as a plain function.
pub type RunFn = fn(&RunContext<'_>) -> Result<Value, NodeError>;
/// A node's `save` as a plain function.
pub type SaveFn = fn(&Value, &Path) -> Result<Vec<u8>, NodeError>;
/// A node's `artifacts` as a plain function.
pub type ArtifactsFn = for<'v> fn(&'v Value, &Params) -> Result<Vec<Artifact<'v>>, NodeError>;

/// A node's `summary` as a plain function.
pub type SummaryFn = fn(&Value) -> Option<serde_json::Value>;

/// A kind made of a spec and plain functions: what most kinds are.
pub struct FnKind {
    pub spec: KindSpec,
    pub run: RunFn,
    pub save: Option<SaveFn>,
    pub artifacts: Option<ArtifactsFn>,
    pub summary: Option<SummaryFn>,
}

impl FnKind {
    pub fn new(spec: KindSpec, run: RunFn) -> FnKind {
        FnKind { spec, run, save: None, artifacts: None, summary: None }
    }
    pub fn with_summary(mut self, summary: SummaryFn) -> FnKind {
        self.summary = Some(summary);
        self
    }
    pub fn with_save(mut self, save: SaveFn) -> FnKind {
        self.save = Some(save);
        self
    }
    pub fn with_artifacts(mut self, artifacts: ArtifactsFn) -> FnKind {
        self.artifacts = Some(artifacts);
        self
    }
}

impl NodeKind for FnKind {
    fn spec(&self) -> &KindSpec {
        &self.spec
    }
    fn run(&self, ctx: &RunContext<'_>) -> Result<Value, NodeError> {
        (self.run)(ctx)
    }
    fn save(&self, value: &Value, path: &Path) -> Result<Vec<u8>, NodeError> {
        match self.save {
            Some(save) => save(value, path),
            None => Err(NodeError::new(format!("{} has no file format to save", self.spec.output.name))),
        }
    }
    fn artifacts<'v>(&self, value: &'v Value, params: &Params) -> Result<Vec<Artifact<'v>>, NodeError> {
        match self.artifacts {
            Some(artifacts) => artifacts(value, params),
            None => Ok(Vec::new()),
        }
    }
    fn summary(&self, value: &Value) -> Option<serde_json::Value> {
        self.summary.and_then(|summary| summary(value))
    }
}
