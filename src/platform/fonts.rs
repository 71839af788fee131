//! Where the report's and the sweep's plots find a TrueType font for their labels (plotters
//! draws text through ab_glyph from a font file read at run time, so no system font library
//! is linked): `GOURAUD_FONT`, then the usual sans-serif fonts of the system, then any font
//! file in its font folders.
//!
//! - Linux: /usr/share/fonts, /usr/local/share/fonts, ~/.local/share/fonts (or
//!   $XDG_DATA_HOME/fonts), ~/.fonts; DejaVu Sans first, then Liberation Sans, Noto Sans.
//! - macOS: /System/Library/Fonts (and its Supplemental), /Library/Fonts, ~/Library/Fonts;
//!   Arial, then Helvetica.
//! - Windows: %WINDIR%\Fonts, %LOCALAPPDATA%\Microsoft\Windows\Fonts; Arial, then Segoe UI.
//!
//! Where none is found the plot is drawn without text and the report says so, naming
//! `GOURAUD_FONT` and the folders searched (`searched`).

use std::path::{Path, PathBuf};

/// The variable naming a font file to use before any of the system's.
pub const FONT_ENV: &str = "GOURAUD_FONT";

/// Font files to try, best first: `GOURAUD_FONT`, the system's usual fonts where they exist,
/// then every other font file in its font folders (sans-serif names first, then by path).
pub fn candidates() -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = env_path(FONT_ENV).into_iter().collect();
    let folders = folders();
    // The usual fonts: fixed paths, then each usual name in every folder.
    let usual = system::USUAL_NAMES
        .iter()
        .flat_map(|name| folders.iter().map(move |f| f.join(name)));
    let usual = system::USUAL_PATHS.iter().map(PathBuf::from).chain(usual);
    out.extend(usual.filter(|p| p.is_file()));
    out.extend(fonts_in(&folders));
    out
}

/// What was searched, for the message of a plot drawn without text.
pub fn searched() -> String {
    let folders: Vec<String> = folders().iter().map(|f| f.display().to_string()).collect();
    format!(
        "{FONT_ENV} unset or unreadable, and no .ttf, .otf or .ttc font in {}",
        folders.join(", ")
    )
}

/// Every font file under `folders` (at most four levels down), sans-serif names first, then
/// in the folders' order and by path.
pub fn fonts_in(folders: &[PathBuf]) -> Vec<PathBuf> {
    let mut found = Vec::new();
    for folder in folders {
        let mut here = Vec::new();
        walk(folder, 4, &mut here);
        here.sort();
        found.extend(here);
    }
    let sans = |p: &PathBuf| {
        let name = p
            .file_name()
            .map(|n| n.to_string_lossy().to_lowercase())
            .unwrap_or_default();
        !(name.contains("sans") || name.starts_with("arial") || name.starts_with("helvetica"))
    };
    // Stable: within each group the folders' order and the paths' order stay.
    found.sort_by_key(sans);
    found
}

fn walk(folder: &Path, depth: u32, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(folder) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        let Ok(kind) = entry.file_type() else {
            continue;
        };
        if kind.is_dir() && depth > 0 {
            walk(&path, depth - 1, out);
        } else if is_font_file(&path) {
            out.push(path);
        }
    }
}

fn is_font_file(path: &Path) -> bool {
    path.extension()
        .map(|e| e.to_string_lossy().to_lowercase())
        .is_some_and(|e| e == "ttf" || e == "otf" || e == "ttc")
}

/// The path an environment variable names (`HOME`, `XDG_DATA_HOME`, ...), where it is set
/// and not empty.
fn env_path(name: &str) -> Option<PathBuf> {
    std::env::var_os(name)
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
}

#[cfg(target_os = "linux")]
use linux as system;
#[cfg(target_os = "macos")]
use macos as system;
#[cfg(not(any(target_os = "linux", target_os = "macos")))]
use windows as system;
// `folders()`: the system's font folders, system-wide first, then the user's.
use system::folders;

#[cfg(target_os = "linux")]
mod linux {
    use std::path::PathBuf;

    /// Where Debian, Ubuntu, Fedora and Arch put DejaVu, Liberation and Noto.
    pub(super) const USUAL_PATHS: &[&str] = &[
        "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
        "/usr/share/fonts/TTF/DejaVuSans.ttf",
        "/usr/share/fonts/dejavu/DejaVuSans.ttf",
        "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
        "/usr/share/fonts/truetype/noto/NotoSans-Regular.ttf",
    ];
    pub(super) const USUAL_NAMES: &[&str] = &["DejaVuSans.ttf"];

    pub(super) fn folders() -> Vec<PathBuf> {
        let mut out = vec![
            PathBuf::from("/usr/share/fonts"),
            PathBuf::from("/usr/local/share/fonts"),
        ];
        let home = super::env_path("HOME");
        let data_home = super::env_path("XDG_DATA_HOME")
            .or_else(|| home.as_ref().map(|h| h.join(".local/share")));
        out.extend(data_home.map(|d| d.join("fonts")));
        out.extend(home.map(|h| h.join(".fonts")));
        out
    }
}

#[cfg(target_os = "macos")]
mod macos {
    use std::path::PathBuf;

    pub(super) const USUAL_PATHS: &[&str] = &[
        "/System/Library/Fonts/Supplemental/Arial.ttf",
        "/Library/Fonts/Arial.ttf",
        "/System/Library/Fonts/Helvetica.ttc",
    ];
    pub(super) const USUAL_NAMES: &[&str] = &["Arial.ttf"];

    pub(super) fn folders() -> Vec<PathBuf> {
        let mut out = vec![
            PathBuf::from("/System/Library/Fonts"),
            PathBuf::from("/Library/Fonts"),
        ];
        out.extend(super::env_path("HOME").map(|h| h.join("Library/Fonts")));
        out
    }
}

#[cfg(not(any(target_os = "linux", target_os = "macos")))]
mod windows {
    use std::path::PathBuf;

    pub(super) const USUAL_PATHS: &[&str] = &[];
    pub(super) const USUAL_NAMES: &[&str] = &["arial.ttf", "segoeui.ttf"];

    pub(super) fn folders() -> Vec<PathBuf> {
        let windir = super::env_path("WINDIR").unwrap_or_else(|| PathBuf::from(r"C:\Windows"));
        let mut out = vec![windir.join("Fonts")];
        out.extend(super::env_path("LOCALAPPDATA").map(|l| l.join(r"Microsoft\Windows\Fonts")));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn font_files_are_found_in_folders_sans_serif_first() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a");
        let deep = a.join("truetype/x");
        std::fs::create_dir_all(&deep).unwrap();
        for name in ["Serif.ttf", "readme.txt"] {
            std::fs::write(a.join(name), b"").unwrap();
        }
        std::fs::write(deep.join("NotoSans-Regular.TTF"), b"").unwrap();
        let b = dir.path().join("b");
        std::fs::create_dir_all(&b).unwrap();
        std::fs::write(b.join("Mono.otf"), b"").unwrap();
        std::fs::write(b.join("Collection.ttc"), b"").unwrap();
        let found = fonts_in(&[a.clone(), b.clone(), dir.path().join("missing")]);
        assert_eq!(
            found,
            [
                deep.join("NotoSans-Regular.TTF"),
                a.join("Serif.ttf"),
                b.join("Collection.ttc"),
                b.join("Mono.otf"),
            ]
        );
    }

    #[test]
    fn the_systems_folders_are_searched_and_named() {
        let folders = folders();
        #[cfg(target_os = "linux")]
        let expected = "/usr/share/fonts";
        #[cfg(target_os = "macos")]
        let expected = "/System/Library/Fonts";
        #[cfg(not(any(target_os = "linux", target_os = "macos")))]
        let expected = "Fonts";
        assert!(
            folders
                .iter()
                .any(|f| f.to_string_lossy().ends_with(expected)),
            "{folders:?}"
        );
        let said = searched();
        assert!(said.starts_with("GOURAUD_FONT unset"), "{said}");
        assert!(said.contains(expected), "{said}");
    }
}
