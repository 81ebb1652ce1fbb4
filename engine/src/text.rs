//! Text that may carry a user's bytes (a line of a mesh file, graph file text, a node id, a
//! path), made safe to show on a terminal: control characters are written out as escapes
//! instead of being sent, so a hostile file cannot clear the screen, move the cursor, retitle
//! the window or hide part of a message.
//!
//! [`escape_controls`] is the one rule, used wherever messages are formatted or printed (a
//! `Diagnostic`, a `NodeError`, a run's error list, the command line's output). It keeps line
//! breaks and tabs, which messages use themselves; it writes every other control character (C0,
//! DEL and C1: ESC, carriage return, backspace, bell, CSI, …) and the Unicode characters that
//! reorder or break displayed text (bidirectional overrides, embeddings, isolates and marks; the
//! line and paragraph separators) as Rust-style escapes (`\u{1b}`, `\r`, `\u{202e}`); everything
//! else is left alone. Its output contains none of those characters, so escaping twice changes
//! nothing and a message escaped where it is built can safely be escaped again where it is
//! printed. It does not quote or escape backslashes, and it does not decide where quotes go.
//! [`escape_controls_json`] applies the same rule to a serialized JSON document, in JSON's own
//! escape syntax.

use std::borrow::Cow;
use std::fmt::Write as _;

/// Whether `c` must not reach a terminal as it is (see the module docs).
fn needs_escape(c: char) -> bool {
    if c == '\n' || c == '\t' {
        return false;
    }
    c.is_control()
        || matches!(c, '\u{061c}' | '\u{200e}' | '\u{200f}' | '\u{2028}' | '\u{2029}' | '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}')
}

/// `text` with its control characters written as escapes (see the module docs); borrowed when
/// there is nothing to escape.
pub fn escape_controls(text: &str) -> Cow<'_, str> {
    let Some(first) = text.find(needs_escape) else {
        return Cow::Borrowed(text);
    };
    let mut out = String::with_capacity(text.len() + 8);
    out.push_str(&text[..first]);
    for c in text[first..].chars() {
        if needs_escape(c) {
            // `escape_debug` gives `\r`, `\0`, `\u{1b}`, … for exactly these characters.
            let _ = write!(out, "{}", c.escape_debug());
        } else {
            out.push(c);
        }
    }
    Cow::Owned(out)
}

/// JSON text (a document already serialized) with the same characters written as JSON escapes
/// (`\u007f`, `\u009b`, `\u202e`): a JSON serializer escapes only C0 controls, and the rest can
/// only occur inside strings, where `\uXXXX` means the same character. So the document decodes
/// to the same values and is safe on a terminal.
pub fn escape_controls_json(json: &str) -> Cow<'_, str> {
    let Some(first) = json.find(needs_escape) else {
        return Cow::Borrowed(json);
    };
    let mut out = String::with_capacity(json.len() + 8);
    out.push_str(&json[..first]);
    for c in json[first..].chars() {
        if needs_escape(c) {
            // every such character is in the Basic Multilingual Plane: one `\uXXXX`
            let _ = write!(out, "\\u{:04x}", c as u32);
        } else {
            out.push(c);
        }
    }
    Cow::Owned(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn terminal_escapes_and_other_control_bytes_are_written_out() {
        let hostile = "v 1 2 \u{1b}[2J\u{1b}]0;owned\u{7}\r\u{8}\u{0}\u{7f}\u{9b}31m x";
        let shown = escape_controls(hostile);
        assert_eq!(shown, "v 1 2 \\u{1b}[2J\\u{1b}]0;owned\\u{7}\\r\\u{8}\\0\\u{7f}\\u{9b}31m x");
        assert!(!shown.chars().any(|c| c.is_control()));
    }

    #[test]
    fn text_reordering_characters_are_written_out() {
        assert_eq!(escape_controls("a\u{202e}b\u{2066}c\u{2028}d"), "a\\u{202e}b\\u{2066}c\\u{2028}d");
    }

    #[test]
    fn line_breaks_tabs_and_ordinary_text_stay_as_they_are() {
        let message = "g.ron:4:14: error in node \"ä\"\n  hint:\tdid you mean `Enneper`? ✓ \\u{1b}";
        assert!(matches!(escape_controls(message), Cow::Borrowed(_)));
    }

    #[test]
    fn json_keeps_its_values_and_loses_its_raw_controls() {
        let value = serde_json::json!({"error": "bad \u{1b}[2J line\u{9b}\u{7f}\u{202e}", "ok": "ä"});
        let text = serde_json::to_string(&value).unwrap();
        let safe = escape_controls_json(&text);
        assert!(!safe.chars().any(needs_escape), "{safe}");
        assert_eq!(serde_json::from_str::<serde_json::Value>(&safe).unwrap(), value);
    }

    #[test]
    fn escaping_twice_changes_nothing() {
        let once = escape_controls("\u{1b}[31mred\r\n").into_owned();
        assert_eq!(escape_controls(&once), once);
    }
}
