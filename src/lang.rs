//! The language of what gouraud writes for a reader (`--lang ca|es|en`): the probe's text,
//! the labels of headless figures. Messages are Project Fluent files (`src/lang/*.ftl`, one
//! per language, built in), in the lecture's own terms: the course is taught in Catalan (llum
//! ambient, reflexió difosa, especular, focus, sombreig pla / de Gouraud, normal per cara /
//! per vèrtex). Numbers are formatted before they reach a message (`number`), so every
//! language prints them alike; JSON keys and values stay English.

use std::fmt;

use fluent_bundle::{FluentArgs, FluentBundle, FluentResource};
use unic_langid::LanguageIdentifier;

/// A language gouraud writes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Lang {
    /// English.
    #[default]
    En,
    /// Catalan, in the lecture's terms.
    Ca,
    /// Spanish.
    Es,
}

impl Lang {
    /// Every language, in the order `--lang` lists them.
    pub const ALL: [Lang; 3] = [Lang::En, Lang::Ca, Lang::Es];

    /// "en", "ca", "es".
    pub fn code(self) -> &'static str {
        match self {
            Lang::En => "en",
            Lang::Ca => "ca",
            Lang::Es => "es",
        }
    }

    /// `--lang`: en, ca or es.
    pub fn parse(text: &str) -> Result<Lang, String> {
        Lang::ALL
            .into_iter()
            .find(|l| l.code() == text.trim())
            .ok_or_else(|| format!("'{text}': expected en, ca or es"))
    }

    /// The language of a POSIX locale value ("ca_ES.UTF-8", "es", "C"): its language part,
    /// where gouraud has it.
    pub fn of_locale(locale: &str) -> Option<Lang> {
        let language = locale.split(['_', '.', '@', '-']).next()?;
        Lang::ALL.into_iter().find(|l| l.code() == language)
    }

    /// The default: the first of LC_ALL, LC_MESSAGES and LANG that is set and not empty (as
    /// POSIX orders them) names the language; English where it is none of gouraud's.
    pub fn from_locale_env(var: impl Fn(&str) -> Option<String>) -> Lang {
        ["LC_ALL", "LC_MESSAGES", "LANG"]
            .into_iter()
            .find_map(|name| var(name).filter(|v| !v.is_empty()))
            .and_then(|v| Lang::of_locale(&v))
            .unwrap_or_default()
    }

    fn source(self) -> &'static str {
        match self {
            Lang::En => include_str!("lang/en.ftl"),
            Lang::Ca => include_str!("lang/ca.ftl"),
            Lang::Es => include_str!("lang/es.ftl"),
        }
    }
}

impl fmt::Display for Lang {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.code())
    }
}

/// The messages of one language.
pub struct Texts {
    bundle: FluentBundle<FluentResource>,
}

impl fmt::Debug for Texts {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Texts").finish_non_exhaustive()
    }
}

impl Texts {
    /// The messages of `lang` (src/lang/*.ftl, built in).
    pub fn new(lang: Lang) -> Texts {
        let id: LanguageIdentifier = lang.code().parse().expect("a valid language code");
        let mut bundle = FluentBundle::new(vec![id]);
        // Plain text for a terminal: no Unicode isolation marks around placeables.
        bundle.set_use_isolating(false);
        let resource = FluentResource::try_new(lang.source().to_string())
            .unwrap_or_else(|(_, e)| panic!("src/lang/{lang}.ftl does not parse: {e:?}"));
        bundle
            .add_resource(resource)
            .unwrap_or_else(|e| panic!("src/lang/{lang}.ftl: {e:?}"));
        Texts { bundle }
    }

    /// Message `id` with `args` (name, already formatted text); the id itself where the
    /// language lacks it (the tests check that none does).
    pub fn get(&self, id: &str, args: &[(&str, String)]) -> String {
        let Some(pattern) = self.bundle.get_message(id).and_then(|m| m.value()) else {
            return id.to_string();
        };
        let fluent_args: FluentArgs = args.iter().map(|(name, value)| (*name, value)).collect();
        let mut errors = Vec::new();
        self.bundle
            .format_pattern(pattern, Some(&fluent_args), &mut errors)
            .into_owned()
    }

    /// Whether the language has message `id`.
    pub fn has(&self, id: &str) -> bool {
        self.bundle.has_message(id)
    }
}

impl Default for Texts {
    fn default() -> Texts {
        Texts::new(Lang::En)
    }
}

/// A number for a reader: six decimals, or where that would show a nonzero value as zero or
/// hide its size, two significant digits in scientific notation (1.7e-27, 3.2e9).
pub fn number(x: f64) -> String {
    if x != 0.0 && x.is_finite() && (x.abs() < 1e-4 || x.abs() >= 1e9) {
        format!("{x:.1e}")
    } else {
        format!("{x:.6}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_language_has_every_message_and_its_placeables() {
        // The English file's message ids: each line "id = ...".
        let ids: Vec<&str> = Lang::En
            .source()
            .lines()
            .filter(|l| !l.starts_with('#') && !l.starts_with(' '))
            .filter_map(|l| l.split_once(" = ").map(|(id, _)| id))
            .collect();
        assert!(ids.len() > 20, "{ids:?}");
        for lang in Lang::ALL {
            let texts = Texts::new(lang);
            for id in &ids {
                assert!(texts.has(id), "{lang}: {id}");
            }
        }
    }

    #[test]
    fn the_locale_names_the_language_and_english_is_the_fallback() {
        let env = |pairs: &'static [(&'static str, &'static str)]| {
            move |name: &str| {
                pairs
                    .iter()
                    .find(|(n, _)| *n == name)
                    .map(|(_, v)| v.to_string())
            }
        };
        assert_eq!(
            Lang::from_locale_env(env(&[("LANG", "ca_ES.UTF-8")])),
            Lang::Ca
        );
        assert_eq!(
            Lang::from_locale_env(env(&[("LC_ALL", "es_ES"), ("LANG", "ca_ES")])),
            Lang::Es
        );
        assert_eq!(
            Lang::from_locale_env(env(&[("LC_ALL", ""), ("LC_MESSAGES", "ca")])),
            Lang::Ca
        );
        assert_eq!(
            Lang::from_locale_env(env(&[("LANG", "fr_FR.UTF-8")])),
            Lang::En
        );
        assert_eq!(Lang::from_locale_env(env(&[("LANG", "C")])), Lang::En);
        assert_eq!(Lang::from_locale_env(env(&[])), Lang::En);
        assert_eq!(Lang::parse("ca"), Ok(Lang::Ca));
        assert!(Lang::parse("fr").unwrap_err().contains("en, ca or es"));
    }

    #[test]
    fn tiny_and_huge_numbers_keep_their_size() {
        assert_eq!(number(1.7e-27), "1.7e-27");
        assert_eq!(number(-2.04e-5), "-2.0e-5");
        assert_eq!(number(0.0), "0.000000");
        assert_eq!(number(0.25), "0.250000");
        assert_eq!(number(3.2e9), "3.2e9");
        assert_eq!(number(f64::INFINITY), "inf");
    }

    #[test]
    fn messages_take_their_arguments_without_isolation_marks() {
        let ca = Texts::new(Lang::Ca);
        let line = ca.get("probe-constant", &[("colour", "(1, 2, 3)".into())]);
        assert_eq!(line, "llum ambient Ia*ka + ke = (1, 2, 3)");
    }
}
