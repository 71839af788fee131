//! The global declarations of a GLSL 330 shader, found by a small lexer: each `in`, `out` and
//! `uniform` at file scope with its qualifiers, type, names and where it lies in the text
//! (byte ranges), and the `#version` line. Function bodies, comments and other preprocessor
//! lines are skipped; the GLSL itself is checked by naga afterwards.

use std::ops::Range;

/// A token: its kind and its byte range in the source.
#[derive(Clone, Debug, PartialEq)]
struct Token {
    kind: Kind,
    span: Range<usize>,
}

#[derive(Clone, Debug, PartialEq)]
enum Kind {
    Ident(String),
    /// A number, as written.
    Number(String),
    Punct(char),
    /// A whole preprocessor line (`#...`, continuation lines included).
    Directive(String),
}

/// Splits `text` into tokens, dropping whitespace and comments.
fn tokens(text: &str) -> Vec<Token> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    // Whether only whitespace precedes `i` on its line (where a directive may start).
    let mut line_start = true;
    while i < bytes.len() {
        let c = bytes[i];
        if c.is_ascii_whitespace() {
            line_start |= c == b'\n';
            i += 1;
            continue;
        }
        if c == b'/' && bytes.get(i + 1) == Some(&b'/') {
            i += bytes[i..].iter().take_while(|&&b| b != b'\n').count();
            continue;
        }
        if c == b'/' && bytes.get(i + 1) == Some(&b'*') {
            // To the first `*/` after the `/*`, or the end.
            i = text[i + 2..]
                .find("*/")
                .map_or(bytes.len(), |end| i + 2 + end + 2);
            continue;
        }
        let start = i;
        let kind = if c == b'#' && line_start {
            while i < bytes.len() && bytes[i] != b'\n' {
                if bytes[i] == b'\\' && bytes.get(i + 1) == Some(&b'\n') {
                    i += 1;
                }
                i += 1;
            }
            Kind::Directive(text[start..i].to_string())
        } else if c.is_ascii_alphabetic() || c == b'_' {
            i += bytes[i..]
                .iter()
                .take_while(|&&b| b.is_ascii_alphanumeric() || b == b'_')
                .count();
            Kind::Ident(text[start..i].to_string())
        } else if c.is_ascii_digit()
            || (c == b'.' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit))
        {
            i += bytes[i..]
                .iter()
                .take_while(|&&b| b.is_ascii_alphanumeric() || b == b'.')
                .count();
            Kind::Number(text[start..i].to_string())
        } else {
            // One character (any UTF-8 sequence whole, so that spans stay on boundaries).
            let ch = text[i..].chars().next().expect("not at the end");
            i += ch.len_utf8();
            Kind::Punct(ch)
        };
        // A directive runs to the line's end, where the next line starts.
        line_start = false;
        out.push(Token {
            kind,
            span: start..i,
        });
    }
    out
}

/// Where a global lives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Storage {
    In,
    Out,
    Uniform,
}

impl Storage {
    pub fn keyword(self) -> &'static str {
        match self {
            Storage::In => "in",
            Storage::Out => "out",
            Storage::Uniform => "uniform",
        }
    }
}

/// One name of a declaration (`uniform vec3 a, b[2];` has two).
#[derive(Clone, Debug, PartialEq)]
pub struct Declared {
    pub name: String,
    /// `name[N]`: an array of N.
    pub array: Option<u32>,
    /// Byte range of the name in the source.
    pub span: Range<usize>,
    /// It has an initializer (`= ...`), legal for a GLSL 330 uniform, not in a block.
    pub initialized: bool,
}

/// A file-scope `in`, `out` or `uniform` declaration.
#[derive(Clone, Debug, PartialEq)]
pub struct Declaration {
    pub storage: Storage,
    /// The other qualifiers as written (flat, smooth, noperspective, centroid, invariant,
    /// precision), without any `layout(...)`.
    pub qualifiers: Vec<String>,
    /// The type as written (`vec3`, `mat4`, ...).
    pub type_name: String,
    pub names: Vec<Declared>,
    /// The whole statement, `;` included.
    pub span: Range<usize>,
}

/// What the scan found.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Scan {
    pub declarations: Vec<Declaration>,
    /// The `#version` line's byte range, if there is one.
    pub version: Option<Range<usize>>,
}

/// Something the scan refuses, at a byte offset of the source.
#[derive(Clone, Debug, PartialEq)]
pub struct ScanError {
    pub at: usize,
    pub message: String,
}

const OTHER_QUALIFIERS: [&str; 8] = [
    "flat",
    "smooth",
    "noperspective",
    "centroid",
    "invariant",
    "highp",
    "mediump",
    "lowp",
];

/// Finds the file-scope `in`, `out` and `uniform` declarations of `text`.
pub fn scan(text: &str) -> Result<Scan, ScanError> {
    let tokens = tokens(text);
    let mut scan = Scan::default();
    let mut i = 0;
    while i < tokens.len() {
        if let Kind::Directive(d) = &tokens[i].kind {
            if d[1..].split_whitespace().next() == Some("version") {
                scan.version = Some(tokens[i].span.clone());
            }
            i += 1;
            continue;
        }
        // One statement at file scope: to a `;` at depth 0, or a function body's closing `}`.
        let start = i;
        let mut depth = 0i32;
        let Some(last) = (start..tokens.len()).find(|&k| match tokens[k].kind {
            Kind::Punct('}') if depth == 1 && is_function_body_end(&tokens[start..=k]) => true,
            Kind::Punct(';') if depth == 0 => true,
            ref kind => {
                depth += nesting(kind);
                false
            }
        }) else {
            break;
        };
        let declaration = tokens[last].kind == Kind::Punct(';');
        if declaration && let Some(d) = declaration_of(&tokens[start..=last])? {
            scan.declarations.push(d);
        }
        i = last + 1;
    }
    Ok(scan)
}

/// Whether a statement ending in `}` is a function definition: its outermost `{` follows a
/// `)` (a struct's or a block's follows a name).
fn is_function_body_end(statement: &[Token]) -> bool {
    let mut depth = 0;
    for (j, t) in statement.iter().enumerate() {
        if depth == 0 && t.kind == Kind::Punct('{') {
            return j > 0 && statement[j - 1].kind == Kind::Punct(')');
        }
        depth += nesting(&t.kind);
    }
    false
}

/// How a token changes the depth of brackets: `(`, `[` and `{` open one, `)`, `]` and `}`
/// close one.
fn nesting(kind: &Kind) -> i32 {
    match kind {
        Kind::Punct('(' | '[' | '{') => 1,
        Kind::Punct(')' | ']' | '}') => -1,
        _ => 0,
    }
}

fn ident(t: &Token) -> Option<&str> {
    match &t.kind {
        Kind::Ident(s) => Some(s),
        _ => None,
    }
}

fn error(t: &Token, message: String) -> ScanError {
    ScanError {
        at: t.span.start,
        message,
    }
}

fn kind_at(statement: &[Token], j: usize) -> Option<&Kind> {
    statement.get(j).map(|t| &t.kind)
}

/// The declaration a statement (`;` included) makes, if it is a file-scope `in`, `out` or
/// `uniform`.
fn declaration_of(statement: &[Token]) -> Result<Option<Declaration>, ScanError> {
    let Some((storage, qualifiers, mut j)) = storage_of(statement)? else {
        return Ok(None);
    };
    let type_name = type_of(statement, j, storage)?;
    j += 1;
    let mut names = Vec::new();
    while j < statement.len() {
        let (declared, next) = declared_at(statement, j, &type_name)?;
        let name_at = declared.span.start;
        names.push(declared);
        j = next;
        match kind_at(statement, j) {
            Some(Kind::Punct(',')) => j += 1,
            Some(Kind::Punct(';')) => break,
            _ => {
                return Err(ScanError {
                    at: statement.get(j).map_or(name_at, |t| t.span.start),
                    message: "`,` or `;` after a declared name".to_string(),
                });
            }
        }
    }
    Ok(Some(Declaration {
        storage,
        qualifiers,
        type_name,
        names,
        span: statement[0].span.start..statement[statement.len() - 1].span.end,
    }))
}

/// The storage and the other qualifiers a statement starts with (`layout(...)` skipped), and
/// the index of the token after them; None where it declares no `in`, `out` or `uniform`.
fn storage_of(statement: &[Token]) -> Result<Option<(Storage, Vec<String>, usize)>, ScanError> {
    let mut j = 0;
    let mut storage = None;
    let mut qualifiers = Vec::new();
    loop {
        let Some(t) = statement.get(j) else {
            return Ok(None);
        };
        match ident(t) {
            Some("layout") => {
                // Skip `layout ( ... )`: locations and bindings are assigned by name.
                j += 1;
                if kind_at(statement, j) != Some(&Kind::Punct('(')) {
                    return Ok(None);
                }
                // To just after the `)` that closes the `(` at `j` (or past the end).
                let mut depth = 0;
                let close = statement[j..].iter().position(|t| {
                    match t.kind {
                        Kind::Punct('(') => depth += 1,
                        Kind::Punct(')') => depth -= 1,
                        _ => {}
                    }
                    depth == 0
                });
                j += close.unwrap_or(statement.len() - j) + 1;
            }
            Some(word @ ("in" | "out" | "uniform")) => {
                storage = [Storage::In, Storage::Out, Storage::Uniform]
                    .into_iter()
                    .find(|s| s.keyword() == word);
                j += 1;
            }
            Some(word @ ("attribute" | "varying" | "buffer" | "inout")) => {
                return Err(error(
                    t,
                    format!(
                        "`{word}` at file scope is not GLSL 330 core: use `in`, `out` or `uniform`"
                    ),
                ));
            }
            Some(q) if OTHER_QUALIFIERS.contains(&q) => {
                qualifiers.push(q.to_string());
                j += 1;
            }
            _ => break,
        }
    }
    Ok(storage.map(|storage| (storage, qualifiers, j)))
}

/// The type at `j`, which must be a plain type (not a struct, a block or an array type).
fn type_of(statement: &[Token], j: usize, storage: Storage) -> Result<String, ScanError> {
    let type_token = &statement[j];
    let keyword = storage.keyword();
    let Some(type_name) = ident(type_token) else {
        return Err(error(type_token, format!("a type after `{keyword}`")));
    };
    if type_name == "struct" {
        let message = format!(
            "a struct declared `{keyword}` is not supported here: declare each value on its own"
        );
        return Err(error(type_token, message));
    }
    match kind_at(statement, j + 1) {
        Some(Kind::Punct('{')) => Err(error(
            type_token,
            format!(
                "the {keyword} block `{type_name}` is not supported here: declare each {keyword} \
                 on its own, as the course does (they are bound by name)"
            ),
        )),
        Some(Kind::Punct('[')) => Err(error(
            &statement[j + 1],
            "an array size belongs after the name here (`vec3 posFocus[2];`)".to_string(),
        )),
        _ => Ok(type_name.to_string()),
    }
}

/// The name declared at `j`, with its array size and initializer (skipped), and the index of
/// the token after it.
fn declared_at(
    statement: &[Token],
    mut j: usize,
    type_name: &str,
) -> Result<(Declared, usize), ScanError> {
    let t = &statement[j];
    let Some(name) = ident(t) else {
        return Err(error(t, format!("a name after `{type_name}`")));
    };
    let mut declared = Declared {
        name: name.to_string(),
        array: None,
        span: t.span.clone(),
        initialized: false,
    };
    j += 1;
    if kind_at(statement, j) == Some(&Kind::Punct('[')) {
        match (kind_at(statement, j + 1), kind_at(statement, j + 2)) {
            (Some(Kind::Number(n)), Some(Kind::Punct(']'))) => {
                let n: u32 = n.trim_end_matches(['u', 'U']).parse().map_err(|_| {
                    error(
                        &statement[j + 1],
                        format!("array size `{n}`: a whole number"),
                    )
                })?;
                declared.array = Some(n);
                j += 3;
            }
            _ => {
                return Err(error(
                    &statement[j],
                    format!("`{name}[...]`: the array size must be a number here"),
                ));
            }
        }
    }
    if kind_at(statement, j) == Some(&Kind::Punct('=')) {
        declared.initialized = true;
        // Skip the initializer up to the next `,` or `;` at depth 0.
        let mut depth = 0;
        while let Some(t) = statement.get(j) {
            if depth == 0 && matches!(t.kind, Kind::Punct(',' | ';')) {
                break;
            }
            depth += nesting(&t.kind);
            j += 1;
        }
    }
    Ok((declared, j))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_globals_and_skips_functions_comments_and_locals() {
        let text = "#version 330 core\n\
            // uniform mat4 commented;\n\
            in vec3 vertex;\nlayout (location = 3) in vec3 normal;\n\
            /* out vec3 no; */ uniform mat4 TG, view;\nuniform vec3 posFocus[2];\n\
            uniform float k = 2.0;\n\
            struct S { vec3 a; };\n\
            flat out vec3 fcolor;\n\
            vec3 f(vec3 x) { in_body(); return x; }\n\
            void main() { vec3 in_main = vec3(0); if (true) { fcolor = in_main; } }\n";
        let scan = scan(text).unwrap();
        assert_eq!(scan.version, Some(0..17));
        type Summary<'a> = (
            Storage,
            &'a str,
            Vec<(&'a str, Option<u32>, bool)>,
            Vec<String>,
        );
        let summary: Vec<Summary> = scan
            .declarations
            .iter()
            .map(|d| {
                (
                    d.storage,
                    d.type_name.as_str(),
                    d.names
                        .iter()
                        .map(|n| (n.name.as_str(), n.array, n.initialized))
                        .collect(),
                    d.qualifiers.clone(),
                )
            })
            .collect();
        assert_eq!(
            summary,
            vec![
                (Storage::In, "vec3", vec![("vertex", None, false)], vec![]),
                (Storage::In, "vec3", vec![("normal", None, false)], vec![]),
                (
                    Storage::Uniform,
                    "mat4",
                    vec![("TG", None, false), ("view", None, false)],
                    vec![]
                ),
                (
                    Storage::Uniform,
                    "vec3",
                    vec![("posFocus", Some(2), false)],
                    vec![]
                ),
                (Storage::Uniform, "float", vec![("k", None, true)], vec![]),
                (
                    Storage::Out,
                    "vec3",
                    vec![("fcolor", None, false)],
                    vec!["flat".to_string()]
                ),
            ]
        );
        let normal = &scan.declarations[1];
        assert_eq!(
            &text[normal.span.clone()],
            "layout (location = 3) in vec3 normal;"
        );
    }

    #[test]
    fn refuses_blocks_and_old_storage_words_where_they_are() {
        let e = scan("uniform Lights { vec3 p; };").unwrap_err();
        assert_eq!(e.at, 8);
        assert!(e.message.contains("block `Lights`"), "{}", e.message);
        let e = scan("\nattribute vec3 v;").unwrap_err();
        assert_eq!(e.at, 1);
    }
}
