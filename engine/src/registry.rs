//! The node kinds a graph may use, by name.

use std::collections::BTreeMap;
use std::sync::Arc;

use crate::kind::NodeKind;

/// Kinds by name. Built once at start-up; graphs are checked against it.
///
/// The registry also names the build of the code behind its kinds ([`Registry::build_id`]):
/// every node identity of a graph loaded with it includes that id, so results computed by
/// other code (another commit, an edited source tree) are never taken from a shared cache.
#[derive(Clone, Default)]
pub struct Registry {
    kinds: BTreeMap<&'static str, Arc<dyn NodeKind>>,
    build_id: String,
}

impl Registry {
    pub fn new() -> Registry {
        Registry::default()
    }

    /// Adds a kind. A second kind with the same name replaces the first.
    pub fn register(&mut self, kind: impl NodeKind) -> &mut Registry {
        let kind: Arc<dyn NodeKind> = Arc::new(kind);
        self.kinds.insert(kind.spec().name, kind);
        self
    }

    /// Names the build of the code behind the kinds (empty by default). Whoever assembles a
    /// registry from compiled kinds sets it, e.g. from a digest of their sources.
    pub fn set_build_id(&mut self, build_id: impl Into<String>) -> &mut Registry {
        self.build_id = build_id.into();
        self
    }

    /// The build of the code behind the kinds, folded into every node identity.
    pub fn build_id(&self) -> &str {
        &self.build_id
    }

    pub fn get(&self, name: &str) -> Option<&Arc<dyn NodeKind>> {
        self.kinds.get(name)
    }

    /// Every kind, sorted by name.
    pub fn kinds(&self) -> impl Iterator<Item = &Arc<dyn NodeKind>> {
        self.kinds.values()
    }

    /// Kind names close to `name`, for "did you mean" hints.
    pub fn similar(&self, name: &str) -> Option<&'static str> {
        closest(name, self.kinds.keys().copied())
    }
}

/// The candidate most similar to `name`, if any is similar enough to suggest: within an edit
/// distance (with transpositions) of a third of its length, or sharing a long prefix.
pub fn closest<'a>(name: &str, candidates: impl Iterator<Item = &'a str>) -> Option<&'a str> {
    let name = name.to_lowercase();
    let allowed = (name.chars().count() / 3).max(1);
    candidates
        .filter_map(|c| {
            let lower = c.to_lowercase();
            let distance = strsim::damerau_levenshtein(&name, &lower);
            let similarity = strsim::jaro_winkler(&name, &lower);
            (distance <= allowed || similarity > 0.9).then_some((distance, -similarity, c))
        })
        .min_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)))
        .map(|(_, _, c)| c)
}
