//! The graph file's syntax: a versioned RON document, parsed into borrowed declarations that
//! remember where every piece of text was.
//!
//! ```ron
//! Graph(
//!     version: 1,
//!     nodes: {
//!         "surface": Enneper(order: 2, size_mm: 300.0),
//!         "topo":    TopologicalCut(mesh: "surface", d_q: 3),
//!     },
//!     allow_outside: false, // optional: true lets saves and export folders leave the graph's folder
//! )
//! ```
//!
//! These are serialization types, not engine types: nothing here knows node kinds or checks
//! parameters (that is `load`'s job). Parameter values stay raw RON text so that `load` can
//! interpret them against each kind's declared types and point at them precisely.

use std::borrow::Cow;
use std::fmt;

use ron::value::RawValue;
use serde::de::{self, Deserialize, Deserializer, EnumAccess, MapAccess, VariantAccess, Visitor};

/// The graph format this engine reads.
pub const FORMAT_VERSION: u32 = 1;

#[derive(Debug, serde::Deserialize)]
#[serde(rename = "Graph", deny_unknown_fields)]
pub struct GraphDecl<'a> {
    #[serde(borrow)]
    pub version: &'a RawValue,
    #[serde(borrow)]
    pub nodes: NodeList<'a>,
    /// Lets the graph write outside its own folder (off unless set).
    #[serde(default)]
    pub allow_outside: bool,
}

/// Node declarations in file order (a plain map would hide duplicate ids).
#[derive(Debug, Default)]
pub struct NodeList<'a>(pub Vec<(Text<'a>, NodeDecl<'a>)>);

/// `Kind(param: value, ...)`.
#[derive(Debug)]
pub struct NodeDecl<'a> {
    pub kind: &'a str,
    pub params: Vec<(&'a str, &'a RawValue)>,
}

/// A string from the file; `source` is the borrowed slice when it had no escapes, which gives
/// its position.
#[derive(Debug, Clone)]
pub struct Text<'a> {
    pub value: Cow<'a, str>,
    pub source: Option<&'a str>,
}

/// Parses the document. Syntax errors carry RON's line and column.
pub fn parse(text: &str) -> Result<GraphDecl<'_>, ron::error::SpannedError> {
    ron::from_str(text)
}

struct Ident<'a>(&'a str);

impl<'de: 'a, 'a> Deserialize<'de> for Ident<'a> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct IdentVisitor;
        impl<'de> Visitor<'de> for IdentVisitor {
            type Value = &'de str;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("an identifier")
            }
            fn visit_borrowed_str<E: de::Error>(self, v: &'de str) -> Result<&'de str, E> {
                Ok(v)
            }
        }
        deserializer.deserialize_identifier(IdentVisitor).map(Ident)
    }
}

impl<'de: 'a, 'a> Deserialize<'de> for Text<'a> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct TextVisitor;
        impl<'de> Visitor<'de> for TextVisitor {
            type Value = Text<'de>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a node id (a string)")
            }
            fn visit_borrowed_str<E: de::Error>(self, v: &'de str) -> Result<Text<'de>, E> {
                Ok(Text { value: Cow::Borrowed(v), source: Some(v) })
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Text<'de>, E> {
                Ok(Text { value: Cow::Owned(v.to_string()), source: None })
            }
            fn visit_string<E: de::Error>(self, v: String) -> Result<Text<'de>, E> {
                Ok(Text { value: Cow::Owned(v), source: None })
            }
        }
        deserializer.deserialize_str(TextVisitor)
    }
}

impl<'de: 'a, 'a> Deserialize<'de> for NodeList<'a> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct ListVisitor;
        impl<'de> Visitor<'de> for ListVisitor {
            type Value = NodeList<'de>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a map of node ids to nodes, like { \"surface\": Enneper(order: 2) }")
            }
            fn visit_map<M: MapAccess<'de>>(self, mut map: M) -> Result<NodeList<'de>, M::Error> {
                let mut nodes = Vec::new();
                while let Some(id) = map.next_key::<Text<'de>>()? {
                    let decl = map.next_value::<NodeDecl<'de>>()?;
                    nodes.push((id, decl));
                }
                Ok(NodeList(nodes))
            }
        }
        deserializer.deserialize_map(ListVisitor)
    }
}

impl<'de: 'a, 'a> Deserialize<'de> for NodeDecl<'a> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct DeclVisitor;
        impl<'de> Visitor<'de> for DeclVisitor {
            type Value = NodeDecl<'de>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a node like Kind(param: value, ...)")
            }
            fn visit_enum<A: EnumAccess<'de>>(self, access: A) -> Result<NodeDecl<'de>, A::Error> {
                let (Ident(kind), variant): (Ident<'de>, _) = access.variant()?;
                let params = variant.struct_variant(&[], ParamsVisitor)?;
                Ok(NodeDecl { kind, params })
            }
        }
        struct ParamsVisitor;
        impl<'de> Visitor<'de> for ParamsVisitor {
            type Value = Vec<(&'de str, &'de RawValue)>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("parameters like (name: value, ...)")
            }
            fn visit_map<M: MapAccess<'de>>(self, mut map: M) -> Result<Self::Value, M::Error> {
                let mut params = Vec::new();
                while let Some(Ident(name)) = map.next_key::<Ident<'de>>()? {
                    let value: &'de RawValue = map.next_value()?;
                    params.push((name, value));
                }
                Ok(params)
            }
        }
        deserializer.deserialize_enum("Node", &[], DeclVisitor)
    }
}
