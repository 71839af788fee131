//! No call that only Linux has outside `cfg(target_os = "linux")` code, and nothing Unix- or
//! Windows-only outside its own `cfg`, anywhere in `src/` or `build.rs`; in `tests/` and
//! `benches/`, nothing that would fail their build on another system (`std::os::unix`,
//! `libc::`: a test that reads /proc renders on lavapipe, on Linux). So that gouraud builds
//! and behaves on macOS and Windows, where this project's machines cannot compile it (no
//! toolchains for those targets here). Needs no Vulkan device.
//!
//! The scan reads the source as Rust: comments are left out, a `#[cfg(...)]` gates the item,
//! statement or block that follows it, `#![cfg(...)]` its whole file, and `#[cfg(...)] mod x;`
//! the file of `x` and the files below it. A gate counts where its predicate implies the
//! system: `target_os = "linux"` implies Linux (and Unix), `unix` Unix, `windows` Windows;
//! `all(..)` where one part does, `any(..)` where every part does, `not(..)` never.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum System {
    Linux,
    Unix,
    Windows,
}

/// What only one system has, and which: paths and calls of the Linux kernel and glibc, the
/// Linux display variables and font folder, Unix's and Windows' own standard-library modules
/// and the C library's calls.
const RULES: &[(&str, System)] = &[
    ("/proc/", System::Linux),
    ("/sys/", System::Linux),
    ("madvise", System::Linux),
    ("MADV_", System::Linux),
    ("malloc_trim", System::Linux),
    ("malloc_stats", System::Linux),
    ("mallopt", System::Linux),
    ("std::os::linux", System::Linux),
    ("O_DIRECT", System::Linux),
    ("O_TMPFILE", System::Linux),
    ("epoll", System::Linux),
    ("inotify", System::Linux),
    ("prctl", System::Linux),
    ("sched_setaffinity", System::Linux),
    ("WAYLAND_DISPLAY", System::Linux),
    ("/usr/share/fonts", System::Linux),
    ("std::os::unix", System::Unix),
    ("std::os::fd", System::Unix),
    ("libc::", System::Unix),
    ("std::os::windows", System::Windows),
    ("windows_sys::", System::Windows),
    ("winapi::", System::Windows),
];

/// A cfg predicate.
#[derive(Clone, Debug, PartialEq)]
enum Cfg {
    Word(String),
    Pair(String, String),
    All(Vec<Cfg>),
    Any(Vec<Cfg>),
    Not(Box<Cfg>),
}

impl Cfg {
    fn parse(text: &str) -> Option<Cfg> {
        let tokens = tokenize(text)?;
        let mut at = 0;
        let cfg = parse_cfg(&tokens, &mut at)?;
        (at == tokens.len()).then_some(cfg)
    }

    /// Whether code under this predicate compiles only for `system`.
    fn implies(&self, system: System) -> bool {
        match self {
            Cfg::Word(w) => match system {
                System::Unix => w == "unix",
                System::Windows => w == "windows",
                System::Linux => false,
            },
            Cfg::Pair(key, value) => match (key.as_str(), system) {
                ("target_os", System::Linux) => value == "linux",
                ("target_os", System::Unix) => [
                    "linux", "macos", "ios", "android", "freebsd", "netbsd", "openbsd",
                ]
                .contains(&value.as_str()),
                ("target_os", System::Windows) => value == "windows",
                ("target_family", System::Unix) => value == "unix",
                ("target_family", System::Windows) => value == "windows",
                _ => false,
            },
            Cfg::All(parts) => parts.iter().any(|p| p.implies(system)),
            Cfg::Any(parts) => !parts.is_empty() && parts.iter().all(|p| p.implies(system)),
            Cfg::Not(_) => false,
        }
    }
}

#[derive(Debug, PartialEq)]
enum Token {
    Word(String),
    Str(String),
    Open,
    Close,
    Comma,
    Equals,
}

fn tokenize(text: &str) -> Option<Vec<Token>> {
    let mut out = Vec::new();
    let mut chars = text.chars().peekable();
    while let Some(&c) = chars.peek() {
        match c {
            c if c.is_whitespace() => {
                chars.next();
            }
            '(' | ')' | ',' | '=' => {
                chars.next();
                out.push(match c {
                    '(' => Token::Open,
                    ')' => Token::Close,
                    ',' => Token::Comma,
                    _ => Token::Equals,
                });
            }
            '"' => {
                chars.next();
                let mut s = String::new();
                for c in chars.by_ref() {
                    if c == '"' {
                        break;
                    }
                    s.push(c);
                }
                out.push(Token::Str(s));
            }
            c if c.is_alphanumeric() || c == '_' => {
                let mut w = String::new();
                while let Some(&c) = chars.peek() {
                    if !(c.is_alphanumeric() || c == '_') {
                        break;
                    }
                    w.push(c);
                    chars.next();
                }
                out.push(Token::Word(w));
            }
            _ => return None,
        }
    }
    Some(out)
}

fn parse_cfg(tokens: &[Token], at: &mut usize) -> Option<Cfg> {
    let Token::Word(word) = tokens.get(*at)? else {
        return None;
    };
    *at += 1;
    match tokens.get(*at) {
        Some(Token::Equals) => {
            let Some(Token::Str(value)) = tokens.get(*at + 1) else {
                return None;
            };
            *at += 2;
            Some(Cfg::Pair(word.clone(), value.clone()))
        }
        Some(Token::Open) => {
            *at += 1;
            let mut parts = Vec::new();
            while tokens.get(*at) != Some(&Token::Close) {
                parts.push(parse_cfg(tokens, at)?);
                if tokens.get(*at) == Some(&Token::Comma) {
                    *at += 1;
                }
            }
            *at += 1;
            match word.as_str() {
                "all" => Some(Cfg::All(parts)),
                "any" => Some(Cfg::Any(parts)),
                "not" if parts.len() == 1 => Some(Cfg::Not(Box::new(parts.pop()?))),
                _ => None,
            }
        }
        _ => Some(Cfg::Word(word.clone())),
    }
}

/// The source with comments blanked (`code`), and also with the insides of string and char
/// literals blanked (`shape`, for matching brackets); both keep every byte's position.
fn blank(source: &str) -> (String, String) {
    let b = source.as_bytes();
    let mut code = b.to_vec();
    let mut shape = b.to_vec();
    let mut i = 0;
    let blank_at = |v: &mut Vec<u8>, k: usize| {
        if v[k] != b'\n' {
            v[k] = b' ';
        }
    };
    while i < b.len() {
        if b[i..].starts_with(b"//") {
            while i < b.len() && b[i] != b'\n' {
                blank_at(&mut code, i);
                blank_at(&mut shape, i);
                i += 1;
            }
        } else if b[i..].starts_with(b"/*") {
            let mut depth = 0;
            loop {
                if b[i..].starts_with(b"/*") {
                    depth += 1;
                    for k in i..i + 2 {
                        blank_at(&mut code, k);
                        blank_at(&mut shape, k);
                    }
                    i += 2;
                } else if b[i..].starts_with(b"*/") {
                    depth -= 1;
                    for k in i..i + 2 {
                        blank_at(&mut code, k);
                        blank_at(&mut shape, k);
                    }
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else if i < b.len() {
                    blank_at(&mut code, i);
                    blank_at(&mut shape, i);
                    i += 1;
                } else {
                    break;
                }
            }
        } else if b[i] == b'r'
            && (b[i + 1..].starts_with(b"\"") || b[i + 1..].starts_with(b"#"))
            && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'))
        {
            // A raw string r"..." or r#"..."#.
            let hashes = b[i + 1..].iter().take_while(|&&c| c == b'#').count();
            let open = i + 1 + hashes;
            if b.get(open) != Some(&b'"') {
                i += 1;
                continue;
            }
            let close: Vec<u8> = std::iter::once(b'"')
                .chain(std::iter::repeat_n(b'#', hashes))
                .collect();
            let mut k = open + 1;
            while k < b.len() && !b[k..].starts_with(&close) {
                blank_at(&mut shape, k);
                k += 1;
            }
            i = k + close.len();
        } else if b[i] == b'"' {
            let mut k = i + 1;
            while k < b.len() && b[k] != b'"' {
                if b[k] == b'\\' {
                    blank_at(&mut shape, k);
                    k += 1;
                }
                blank_at(&mut shape, k);
                k += 1;
            }
            i = k + 1;
        } else if b[i] == b'\'' {
            // A char literal ('x', '\n', '\u{..}'), not a lifetime ('a).
            let end = if b.get(i + 1) == Some(&b'\\') {
                b[i + 2..]
                    .iter()
                    .position(|&c| c == b'\'')
                    .map(|p| i + 2 + p)
            } else {
                let len = source[i + 1..].chars().next().map_or(1, char::len_utf8);
                (b.get(i + 1 + len) == Some(&b'\'')).then_some(i + 1 + len)
            };
            match end {
                Some(end) => {
                    for k in i + 1..end {
                        blank_at(&mut shape, k);
                    }
                    i = end + 1;
                }
                None => i += 1,
            }
        } else {
            i += 1;
        }
    }
    (
        String::from_utf8_lossy(&code).into_owned(),
        String::from_utf8_lossy(&shape).into_owned(),
    )
}

/// The index just past the bracket that closes the one at `open`.
fn close_of(shape: &[u8], open: usize) -> usize {
    let mut depth = 0i32;
    for (k, &c) in shape.iter().enumerate().skip(open) {
        match c {
            b'(' | b'[' | b'{' => depth += 1,
            b')' | b']' | b'}' => {
                depth -= 1;
                if depth == 0 {
                    return k + 1;
                }
            }
            _ => {}
        }
    }
    shape.len()
}

/// The end of the item, statement or expression that starts at `from` (after an attribute):
/// its block's closing brace, or the `;` or `,` that ends it, whichever comes first at its
/// own depth.
fn item_end(shape: &[u8], from: usize) -> usize {
    let mut k = from;
    let mut depth = 0i32;
    // An item (fn, struct, impl, use, let, ...) is not ended by a comma at its depth: its
    // generic arguments hold commas between angle brackets, which are not counted.
    let mut start = from;
    loop {
        while start < shape.len() && shape[start].is_ascii_whitespace() {
            start += 1;
        }
        if shape[start..].starts_with(b"#[") {
            start = close_of(shape, start + 1);
        } else {
            break;
        }
    }
    let rest = String::from_utf8_lossy(&shape[start..(start + 80).min(shape.len())]);
    let first = rest
        .split(|c: char| !c.is_alphanumeric() && c != '_')
        .find(|w| !w.is_empty() && *w != "pub" && *w != "crate")
        .unwrap_or("");
    let commas_end = ![
        "fn", "struct", "enum", "impl", "trait", "mod", "use", "const", "static", "type", "let",
        "unsafe", "extern", "async",
    ]
    .contains(&first);
    while k < shape.len() {
        match shape[k] {
            b'#' if depth == 0 && shape.get(k + 1) == Some(&b'[') => {
                k = close_of(shape, k + 1);
                continue;
            }
            b'{' if depth == 0 => return close_of(shape, k),
            b'(' | b'[' | b'{' => depth += 1,
            b')' | b']' | b'}' => {
                if depth == 0 {
                    return k;
                }
                depth -= 1;
            }
            b';' if depth == 0 => return k + 1,
            b',' if depth == 0 && commas_end => return k + 1,
            _ => {}
        }
        k += 1;
    }
    shape.len()
}

/// One file's gates: the byte ranges each `#[cfg]` covers, with its predicate; the file's own
/// (`#![cfg]`); and the modules declared under a gate (`#[cfg(..)] mod x;`).
struct Scanned {
    code: String,
    ranges: Vec<(usize, usize, Cfg)>,
    whole: Vec<Cfg>,
    gated_modules: Vec<(String, Cfg)>,
}

fn scan(source: &str) -> Scanned {
    let (code, shape) = blank(source);
    let sb = shape.as_bytes();
    let mut ranges = Vec::new();
    let mut whole = Vec::new();
    let mut gated_modules = Vec::new();
    let mut from = 0;
    while let Some(p) = shape[from..].find("cfg(").map(|p| from + p) {
        from = p + 4;
        // `#[cfg(` or `#![cfg(`, with any spaces.
        let before = shape[..p].trim_end();
        let inner = before.ends_with("#![");
        if !(before.ends_with("#[") || inner) {
            continue;
        }
        let open = p + 3;
        let close = close_of(sb, open);
        let Some(cfg) = Cfg::parse(&code[open + 1..close - 1]) else {
            continue;
        };
        let attr_end = close_of(sb, before.len() - 1);
        if inner {
            whole.push(cfg);
            continue;
        }
        let end = item_end(sb, attr_end);
        let item = code[attr_end..end].trim();
        let item = item.strip_prefix("pub ").unwrap_or(item).trim();
        if let Some(name) = item
            .strip_prefix("mod ")
            .and_then(|m| m.trim().strip_suffix(';'))
        {
            gated_modules.push((name.trim().to_string(), cfg.clone()));
        }
        ranges.push((attr_end, end, cfg));
    }
    Scanned {
        code,
        ranges,
        whole,
        gated_modules,
    }
}

/// Whether a rule's pattern is a module path, which fails the build where it is missing
/// (rather than a file or call that fails when run).
fn breaks_the_build(pattern: &str) -> bool {
    pattern.starts_with("std::os::") || pattern.ends_with("::")
}

/// Each line of `source` that uses what only one system has outside a gate for it:
/// (line, the pattern); with `build_only`, only what fails the build elsewhere.
fn offences(source: &str, file_gates: &[&Cfg], build_only: bool) -> Vec<(usize, &'static str)> {
    let scanned = scan(source);
    let mut out = Vec::new();
    for &(pattern, system) in RULES {
        if build_only && !breaks_the_build(pattern) {
            continue;
        }
        if file_gates
            .iter()
            .chain(scanned.whole.iter().collect::<Vec<_>>().iter())
            .any(|g| g.implies(system))
        {
            continue;
        }
        let mut from = 0;
        while let Some(p) = scanned.code[from..].find(pattern).map(|p| from + p) {
            from = p + pattern.len();
            let gated = scanned
                .ranges
                .iter()
                .any(|(start, end, cfg)| *start <= p && p < *end && cfg.implies(system));
            if !gated {
                out.push((scanned.code[..p].matches('\n').count() + 1, pattern));
            }
        }
    }
    out.sort();
    out
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap().flatten() {
        let path = entry.path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The folder a module file's own `mod x;` declarations are found in.
fn children_dir(file: &Path) -> PathBuf {
    let parent = file.parent().unwrap().to_path_buf();
    match file.file_name().and_then(|n| n.to_str()) {
        Some("mod.rs" | "lib.rs" | "main.rs") => parent,
        _ => parent.join(file.file_stem().unwrap()),
    }
}

#[test]
fn nothing_only_one_system_has_is_used_outside_its_cfg() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = vec![root.join("build.rs")];
    rust_files(&root.join("src"), &mut files);
    // Tests and benches run where they are built: only what would fail their build counts.
    let mut built_elsewhere = Vec::new();
    rust_files(&root.join("tests"), &mut built_elsewhere);
    rust_files(&root.join("benches"), &mut built_elsewhere);
    // This file names every pattern.
    built_elsewhere.retain(|f| !f.ends_with("tests/platform_gate.rs"));
    files.extend(built_elsewhere.iter().cloned());
    files.sort();
    let sources: BTreeMap<PathBuf, String> = files
        .iter()
        .map(|f| (f.clone(), std::fs::read_to_string(f).unwrap()))
        .collect();
    // Gates on whole files and their folders, from `#[cfg(..)] mod x;`.
    let mut folder_gates: Vec<(PathBuf, Cfg)> = Vec::new();
    for (file, source) in &sources {
        for (name, cfg) in scan(source).gated_modules {
            let dir = children_dir(file);
            // x.rs and x/ (x/mod.rs and what x declares) are both x's.
            folder_gates.push((dir.join(format!("{name}.rs")), cfg.clone()));
            folder_gates.push((dir.join(&name), cfg));
        }
    }
    let mut report = Vec::new();
    for (file, source) in &sources {
        let gates: Vec<&Cfg> = folder_gates
            .iter()
            .filter(|(path, _)| file.starts_with(path))
            .map(|(_, cfg)| cfg)
            .collect();
        let build_only = built_elsewhere.contains(file);
        for (line, pattern) in offences(source, &gates, build_only) {
            let system = RULES.iter().find(|r| r.0 == pattern).unwrap().1;
            report.push(format!(
                "{}:{line}: `{pattern}` outside cfg for {system:?}",
                file.strip_prefix(root).unwrap().display()
            ));
        }
    }
    assert!(
        report.is_empty(),
        "platform-only code outside its cfg (move it into src/platform/, behind \
         #[cfg(target_os = \"linux\")] or the system's own cfg, with a behaviour for the others):\n{}",
        report.join("\n")
    );
    assert!(sources.len() > 150, "scanned {} files", sources.len());
}

#[test]
fn the_scan_finds_what_is_not_gated_and_passes_what_is() {
    let lines = |source: &str| -> Vec<usize> {
        offences(source, &[], false)
            .into_iter()
            .map(|(l, _)| l)
            .collect()
    };
    // Not gated, or gated for another system: found.
    assert_eq!(
        lines("fn f() {\n    read(\"/proc/self/status\");\n}\n"),
        [2]
    );
    assert_eq!(
        lines("#[cfg(unix)]\nfn f() { read(\"/proc/self/status\"); }\n"),
        [2]
    );
    assert_eq!(
        lines("#[cfg(not(target_os = \"linux\"))]\nfn f() { madvise(); }\n"),
        [2]
    );
    assert_eq!(
        lines(
            "#[cfg(any(target_os = \"linux\", target_os = \"macos\"))]\nfn f() { malloc_trim(0); }\n"
        ),
        [2]
    );
    assert_eq!(
        lines("#[cfg(target_env = \"gnu\")]\nfn f() { malloc_stats(); }\n"),
        [2]
    );
    // The gate covers its item only.
    assert_eq!(
        lines("#[cfg(target_os = \"linux\")]\nfn f() { g(\"}\", '{'); }\nfn h() { madvise(); }\n"),
        [3]
    );
    assert_eq!(
        lines(
            "#[cfg(target_os = \"linux\")]\nconst A: &str = \"/proc/x\";\nconst B: &str = \"/proc/y\";\n"
        ),
        [3]
    );
    // A signature's generic arguments do not end the item.
    assert!(
        lines(
            "#[cfg(unix)]\nfn f(m: &M) -> Result<T, String> {\n    use std::os::unix::fs::FileTypeExt as _;\n}\n"
        )
        .is_empty()
    );
    // Gated: passes; comments are not code.
    assert!(lines("// reads /proc/self/status\n/* madvise */\nfn f() {}\n").is_empty());
    assert!(
        lines("#[cfg(all(test, target_os = \"linux\"))]\nmod tests {\n  fn f() { read(\"/proc/self/status\"); }\n}\n")
            .is_empty()
    );
    assert!(
        lines("fn f() {\n    #[cfg(target_os = \"linux\")]\n    {\n        madvise();\n    }\n}\n")
            .is_empty()
    );
    assert!(lines("#[cfg(unix)]\nuse std::os::unix::fs::PermissionsExt as _;\n").is_empty());
    assert!(lines("#![cfg(target_os = \"linux\")]\nfn f() { madvise(); }\n").is_empty());
    assert_eq!(
        lines("fn f() { use std::os::windows::ffi::OsStrExt; }\n"),
        [1]
    );
    // A module declared under a gate.
    let scanned = scan("#[cfg(target_os = \"linux\")]\nmod linux;\nmod other;\n");
    assert_eq!(scanned.gated_modules.len(), 1);
    assert_eq!(scanned.gated_modules[0].0, "linux");
    let gate = Cfg::parse("target_os = \"linux\"").unwrap();
    assert!(offences("fn f() { madvise(); }", &[&gate], false).is_empty());
    // Tests and benches: only what fails the build elsewhere.
    let test_source = "fn f() { read(\"/proc/self/status\"); use std::os::unix::fs::MetadataExt; }";
    assert_eq!(offences(test_source, &[], true), [(1, "std::os::unix")]);
}

#[test]
fn cfg_predicates_imply_their_systems() {
    let implies = |text: &str, system| Cfg::parse(text).unwrap().implies(system);
    assert!(implies("target_os = \"linux\"", System::Linux));
    assert!(implies("target_os = \"linux\"", System::Unix));
    assert!(implies(
        "all(target_os = \"linux\", target_env = \"gnu\")",
        System::Linux
    ));
    assert!(implies(
        "any(target_os = \"linux\", target_os = \"macos\")",
        System::Unix
    ));
    assert!(!implies(
        "any(target_os = \"linux\", target_os = \"macos\")",
        System::Linux
    ));
    assert!(!implies("unix", System::Linux));
    assert!(implies("unix", System::Unix));
    assert!(!implies("not(windows)", System::Unix));
    assert!(implies("windows", System::Windows));
    assert!(Cfg::parse("all(test, ").is_none());
}
