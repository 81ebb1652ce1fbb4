//! Load-time problems as data: where (file, line, column, node), what, and a hint.
//!
//! Every check of a graph file pushes a [`Diagnostic`] instead of stopping, so a user sees all
//! problems of a file at once. Positions are computed from byte offsets by [`SourceMap`].

use std::fmt;
use std::path::{Path, PathBuf};

use serde::Serialize;

/// Stable names of load problems (tests and tools match on these, not on wording).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Code {
    Io,
    Syntax,
    UnsupportedVersion,
    DuplicateId,
    UnknownKind,
    UnknownParam,
    MistypedParam,
    MissingParam,
    MissingInput,
    UnknownInput,
    InputType,
    Cycle,
    BadOverride,
    /// A parameter value the kind refuses in combination with the others.
    InvalidParam,
    /// A write onto the graph file or onto a file the graph reads.
    WritesInput,
    /// A path written by two nodes (or twice by one).
    TwoWriters,
    /// A path written outside the graph's folder without the graph's opt-in.
    OutsideGraphFolder,
}

impl Code {
    pub fn as_str(self) -> &'static str {
        match self {
            Code::Io => "io",
            Code::Syntax => "syntax",
            Code::UnsupportedVersion => "unsupported-version",
            Code::DuplicateId => "duplicate-id",
            Code::UnknownKind => "unknown-kind",
            Code::UnknownParam => "unknown-param",
            Code::MistypedParam => "mistyped-param",
            Code::MissingParam => "missing-param",
            Code::MissingInput => "missing-input",
            Code::UnknownInput => "unknown-input",
            Code::InputType => "input-type",
            Code::Cycle => "cycle",
            Code::BadOverride => "bad-override",
            Code::InvalidParam => "invalid-param",
            Code::WritesInput => "writes-input",
            Code::TwoWriters => "two-writers",
            Code::OutsideGraphFolder => "outside-graph-folder",
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Diagnostic {
    pub code: Code,
    pub file: PathBuf,
    /// 1-based; 0 when the problem has no place in the file (a `--set` override).
    pub line: usize,
    pub column: usize,
    pub node: Option<String>,
    pub message: String,
    pub hint: Option<String>,
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line > 0 {
            write!(f, "{}:{}:{}: ", self.file.display(), self.line, self.column)?;
        } else {
            write!(f, "{}: ", self.file.display())?;
        }
        write!(f, "error[{}]", self.code.as_str())?;
        if let Some(node) = &self.node {
            write!(f, " in node \"{node}\"")?;
        }
        write!(f, ": {}", self.message)?;
        if let Some(hint) = &self.hint {
            write!(f, "\n  hint: {hint}")?;
        }
        Ok(())
    }
}

/// All problems found in one graph file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Diagnostics(pub Vec<Diagnostic>);

impl Diagnostics {
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
    pub fn len(&self) -> usize {
        self.0.len()
    }
    pub fn iter(&self) -> impl Iterator<Item = &Diagnostic> {
        self.0.iter()
    }
    pub fn with_code(&self, code: Code) -> impl Iterator<Item = &Diagnostic> {
        self.0.iter().filter(move |d| d.code == code)
    }
}

impl fmt::Display for Diagnostics {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, d) in self.0.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{d}")?;
        }
        Ok(())
    }
}

impl std::error::Error for Diagnostics {}

/// Maps byte offsets of one source text to 1-based lines and columns (columns in characters).
pub struct SourceMap<'a> {
    file: &'a Path,
    text: &'a str,
    line_starts: Vec<usize>,
    /// Whether each line is pure ASCII, where a column is a byte offset (no character count).
    line_ascii: Vec<bool>,
}

impl<'a> SourceMap<'a> {
    pub fn new(file: &'a Path, text: &'a str) -> SourceMap<'a> {
        let mut line_starts = vec![0];
        line_starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        let line_ascii = line_starts
            .iter()
            .enumerate()
            .map(|(i, &start)| {
                let end = line_starts.get(i + 1).copied().unwrap_or(text.len());
                text.as_bytes()[start..end].is_ascii()
            })
            .collect();
        SourceMap { file, text, line_starts, line_ascii }
    }

    pub fn line_column(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.text.len());
        let line = self.line_starts.partition_point(|&start| start <= offset) - 1;
        let start = self.line_starts[line];
        let column =
            if self.line_ascii[line] { offset - start + 1 } else { self.text[start..offset].chars().count() + 1 };
        (line + 1, column)
    }

    /// The byte offset of `slice`, which must be a sub-slice of this source text.
    pub fn offset_of(&self, slice: &str) -> usize {
        (slice.as_ptr() as usize).saturating_sub(self.text.as_ptr() as usize).min(self.text.len())
    }

    pub fn diagnostic(&self, code: Code, offset: usize, node: Option<&str>, message: impl Into<String>) -> Diagnostic {
        let (line, column) = self.line_column(offset);
        Diagnostic {
            code,
            file: self.file.to_path_buf(),
            line,
            column,
            node: node.map(str::to_string),
            message: message.into(),
            hint: None,
        }
    }
}
