//! What a scene error says, and where its words come from: the scene file's text and TOML tree
//! turn a span into a line, the path of a key (`object[1].material.kd`) and the value as written.

use std::fmt::Write as _;
use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// What is wrong with a scene file, naming the file, the line and the key (all bad input).
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file cannot be read (missing, a folder, too large, not UTF-8).
    #[error("{}: cannot read: {message}", file.display())]
    Io {
        /// The scene file.
        file: PathBuf,
        /// The system's reason.
        message: String,
    },
    /// The text is not TOML; `message` is the toml crate's.
    #[error("{}: {message}", location(.file, .line, .column))]
    Syntax {
        /// The scene file.
        file: PathBuf,
        /// The 1-based line of the key or value, where known.
        line: Option<usize>,
        /// The 1-based column, where known.
        column: Option<usize>,
        /// The toml crate's message.
        message: String,
    },
    /// A key the format does not have. `key` is its full path (`camera.fov`), `name` the key
    /// itself and `table` the path of the table holding it (empty for the top level).
    #[error("{}: unknown key '{name}' {}", location(.file, .line, &None), table_phrase(.table))]
    UnknownKey {
        /// The scene file.
        file: PathBuf,
        /// The 1-based line of the key or value, where known.
        line: Option<usize>,
        /// The key's full path.
        key: String,
        /// The key's own name.
        name: String,
        /// The path of the table holding it.
        table: String,
    },
    /// A value of the wrong type or out of range, or a missing or contradictory key. `value` is
    /// the offending value as written, where there is one.
    #[error("{}: {}{message}", location(.file, .line, &None), key_prefix(.key, .value))]
    Invalid {
        /// The scene file.
        file: PathBuf,
        /// The 1-based line of the key or value, where known.
        line: Option<usize>,
        /// The key's full path, where the error is about one.
        key: Option<String>,
        /// The value as written.
        value: Option<String>,
        /// What is wrong, and what the key accepts.
        message: String,
    },
}

impl SceneError {
    /// The full path of the key the error is about (`object[1].material.kd`), where there is one.
    pub fn key(&self) -> Option<&str> {
        match self {
            SceneError::UnknownKey { key, .. } => Some(key),
            SceneError::Invalid { key, .. } => key.as_deref(),
            SceneError::Io { .. } | SceneError::Syntax { .. } => None,
        }
    }

    /// The 1-based line the error is about, where known.
    pub fn line(&self) -> Option<usize> {
        match self {
            SceneError::Syntax { line, .. }
            | SceneError::UnknownKey { line, .. }
            | SceneError::Invalid { line, .. } => *line,
            SceneError::Io { .. } => None,
        }
    }
}

/// `file`, `file:line` or `file:line:column`.
fn location(file: &Path, line: &Option<usize>, column: &Option<usize>) -> String {
    match (line, column) {
        (Some(l), Some(c)) => format!("{}:{l}:{c}", file.display()),
        (Some(l), None) => format!("{}:{l}", file.display()),
        _ => file.display().to_string(),
    }
}

fn table_phrase(table: &str) -> String {
    if table.is_empty() {
        "at the top level".to_string()
    } else if table.contains(['.', '[']) {
        format!("in {table}")
    } else {
        format!("in [{table}]")
    }
}

/// `key = value: `, `key: ` or nothing.
fn key_prefix(key: &Option<String>, value: &Option<String>) -> String {
    match (key, value) {
        (Some(k), Some(v)) => format!("{k} = {v}: "),
        (Some(k), None) => format!("{k}: "),
        _ => String::new(),
    }
}

// ---------------------------------------------------------------------------------------------
// The document: its text and TOML tree, kept for the words of its errors.

/// A scene file's text, parsed as TOML: errors name its file, turn byte offsets into lines and
/// find the key and value a span belongs to.
pub(super) struct Source<'a> {
    file: &'a Path,
    text: &'a str,
    root: Spanned<DeTable<'a>>,
}

impl<'a> Source<'a> {
    /// Parses the text as TOML; a syntax error keeps the toml crate's words, with line and
    /// column.
    pub fn parse(text: &'a str, file: &'a Path) -> Result<Source<'a>, SceneError> {
        let root = DeTable::parse(text).map_err(|e| {
            let position = e.span().map(|s| position(text, s.start));
            SceneError::Syntax {
                file: file.to_path_buf(),
                line: position.map(|p| p.0),
                column: position.map(|p| p.1),
                message: e.message().to_string(),
            }
        })?;
        Ok(Source { file, text, root })
    }

    pub fn file(&self) -> &'a Path {
        self.file
    }

    /// The document as `T` reads it (serde, with the toml crate's spans), its errors given the
    /// key they are about.
    pub fn deserialize<T: Deserialize<'a>>(&self) -> Result<T, SceneError> {
        T::deserialize(toml::de::Deserializer::from(self.root.clone()))
            .map_err(|e| self.serde_error(&e))
    }

    /// The 1-based line of a span.
    pub fn line(&self, span: &Range<usize>) -> usize {
        position(self.text, span.start).0
    }

    /// The value written at `span`, as TOML writes it (abbreviated), for messages.
    pub fn written(&self, span: &Range<usize>) -> Option<String> {
        find_in_table(self.root.get_ref(), span, Match::Values).and_then(|hit| hit.value.map(show))
    }

    pub fn invalid(
        &self,
        line: Option<usize>,
        key: Option<String>,
        value: Option<String>,
        message: impl Into<String>,
    ) -> SceneError {
        SceneError::Invalid {
            file: self.file.to_path_buf(),
            line,
            key,
            value,
            message: message.into(),
        }
    }

    /// Serde's errors carry a span but no key; find the key or value the span belongs to.
    fn serde_error(&self, e: &toml::de::Error) -> SceneError {
        let line = e.span().map(|s| self.line(&s));
        let hit = e
            .span()
            .and_then(|span| find_in_table(self.root.get_ref(), &span, Match::KeysAndValues));
        match hit {
            // Serde only reports a key's own span for a key the struct does not have.
            Some(Hit { path, value: None }) => {
                let name = match path.last() {
                    Some(Segment::Key(k)) => k.to_string(),
                    _ => String::new(),
                };
                SceneError::UnknownKey {
                    file: self.file.to_path_buf(),
                    line,
                    key: path_string(&path),
                    table: path_string(&path[..path.len().saturating_sub(1)]),
                    name,
                }
            }
            Some(Hit { path, .. }) => self.invalid(line, Some(path_string(&path)), None, plain(e)),
            None => self.invalid(line, None, None, plain(e)),
        }
    }
}

/// 1-based line and column (in characters) of a byte offset (past the end: the end; inside a
/// character: its start). A scene error's and a shader message's `LINE:COL`.
pub(crate) fn position(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..text.floor_char_boundary(offset)];
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let line = before.matches('\n').count() + 1;
    (line, before[line_start..].chars().count() + 1)
}

/// Serde's words for TOML's things.
fn plain(e: &toml::de::Error) -> String {
    e.message()
        .replace("a sequence", "an array")
        .replace("invalid type: map", "invalid type: table")
        .replace("invalid type: sequence", "invalid type: array")
}

#[derive(Clone, Copy)]
enum Segment<'t> {
    Key(&'t str),
    Index(usize),
}

fn path_string(path: &[Segment<'_>]) -> String {
    let mut out = String::new();
    for segment in path {
        let _ = match segment {
            Segment::Key(k) if out.is_empty() => write!(out, "{k}"),
            Segment::Key(k) => write!(out, ".{k}"),
            Segment::Index(i) => write!(out, "[{i}]"),
        };
    }
    out
}

/// The path to a key or value, and the value (None where the span was the key's).
struct Hit<'t> {
    path: Vec<Segment<'t>>,
    value: Option<&'t DeValue<'t>>,
}

/// What a span is looked for among.
#[derive(Clone, Copy, PartialEq)]
enum Match {
    KeysAndValues,
    /// Values only: an implicit table (`far.x = 1`) can share the span of a key inside it.
    Values,
}

/// The key or value whose span is exactly `span` (the innermost one).
fn find_in_table<'t>(table: &'t DeTable<'t>, span: &Range<usize>, m: Match) -> Option<Hit<'t>> {
    table.iter().find_map(|(key, value)| {
        let here = Segment::Key(key.get_ref().as_ref());
        if m == Match::KeysAndValues && key.span() == *span {
            return Some(Hit {
                path: vec![here],
                value: None,
            });
        }
        find_in_value(value, span, m).map(|hit| prepend(here, hit))
    })
}

fn find_in_value<'t>(
    value: &'t Spanned<DeValue<'t>>,
    span: &Range<usize>,
    m: Match,
) -> Option<Hit<'t>> {
    let inside = match value.get_ref() {
        DeValue::Table(t) => find_in_table(t, span, m),
        DeValue::Array(a) => a.iter().enumerate().find_map(|(i, v)| {
            find_in_value(v, span, m).map(|hit| prepend(Segment::Index(i), hit))
        }),
        _ => None,
    };
    inside.or_else(|| {
        (value.span() == *span).then(|| Hit {
            path: Vec::new(),
            value: Some(value.get_ref()),
        })
    })
}

fn prepend<'t>(segment: Segment<'t>, mut hit: Hit<'t>) -> Hit<'t> {
    hit.path.insert(0, segment);
    hit
}

/// How many characters of a value a message shows before "...".
const SHOWN_CHARS: usize = 60;

/// A value as TOML writes it, for messages; tables and long values are abbreviated.
fn show(v: &DeValue<'_>) -> String {
    let mut s = String::new();
    write_value(&mut s, v);
    match s.char_indices().nth(SHOWN_CHARS) {
        Some((cut, _)) => format!("{}...", &s[..cut]),
        None => s,
    }
}

/// Appends `v`, stopping once more than SHOWN_CHARS characters are written (a char is at most
/// 4 bytes), so that a huge or deeply nested value costs no more than its first characters.
fn write_value(out: &mut String, v: &DeValue<'_>) {
    if out.len() > 4 * SHOWN_CHARS {
        return;
    }
    let _ = match v {
        DeValue::String(s) => write!(out, "{:?}", s.as_ref()),
        // The serde step read every value: the numbers parse as i64 and f64 here.
        DeValue::Integer(i) => match i64::from_str_radix(i.as_str(), i.radix()) {
            Ok(n) => write!(out, "{n}"),
            Err(_) => write!(out, "{i}"),
        },
        // TOML's `nan`; Rust's own `inf`, `-inf` and shortest round-trip digits.
        DeValue::Float(x) => match x.as_str().parse::<f64>() {
            Ok(x) if x.is_nan() => write!(out, "nan"),
            Ok(x) => write!(out, "{x:?}"),
            Err(_) => write!(out, "{x}"),
        },
        DeValue::Boolean(b) => write!(out, "{b}"),
        DeValue::Datetime(d) => write!(out, "{d}"),
        DeValue::Array(a) => {
            out.push('[');
            for (i, item) in a.iter().enumerate() {
                if i > 0 {
                    out.push_str(", ");
                }
                write_value(out, item.get_ref());
            }
            out.push(']');
            Ok(())
        }
        DeValue::Table(_) => write!(out, "{{...}}"),
    };
}
