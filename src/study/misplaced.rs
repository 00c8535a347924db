//! Messages for study files that TOML reads but our schema does not: a known key in the
//! wrong section (`duration` at the top is `simulation.duration`, `[lyapunov]` is
//! `[indicators.lyapunov]`), `[grid]` written for `[[grid]]`, and a value of the wrong
//! type, named by its key path with what is valid.

use super::error::{StudyError, closest};
use super::registry::PARAMS;
use super::source::{KeyPath, SourceMap};

/// Turns a toml/serde deserialisation error into a located study error, adding "did you
/// mean" to serde's "unknown field/variant `x`, expected one of `a`, `b`" messages.
pub fn from_toml(source: &SourceMap, error: &toml::de::Error) -> StudyError {
    let message = error.message().trim().to_string();
    let mut result = StudyError::general(message.clone());
    result.location = error.span().map(|span| source.at_offset(span.start));
    if let Some((word, expected)) = unknown_word(&message) {
        result.problem = message
            .split(", expected")
            .next()
            .unwrap_or(&message)
            .to_string();
        result = result.valid(expected.join(", "));
        // A known key in the wrong section says where it belongs (before any look-alike:
        // `duration` at the top is `simulation.duration`, not `simulation`).
        result.suggestion = match home_of(&word) {
            Some(home) => Some(home),
            None => closest(&word, expected.iter().map(String::as_str)).map(str::to_string),
        };
    } else if let Some(span) = error.span() {
        if let Some(better) = typed(source, span.start, &message) {
            return better.located(result.location.clone());
        }
    }
    result
}

/// Parses serde's "unknown field `w`, expected one of `a`, `b`" (or "expected `a` or `b`").
fn unknown_word(message: &str) -> Option<(String, Vec<String>)> {
    let rest = message
        .strip_prefix("unknown field ")
        .or_else(|| message.strip_prefix("unknown variant "))?;
    let mut quoted = rest.split('`').skip(1).step_by(2).map(str::to_string);
    let word = quoted.next()?;
    Some((word, quoted.collect()))
}

/// Keys of the study file's own tables that are no case parameters, by where they belong.
const OWN_KEYS: &[(&str, &str)] = &[
    ("lyapunov", "indicators.lyapunov"),
    ("sections", "indicators.sections"),
    ("zero_one", "indicators.zero_one"),
    ("every", "output.every"),
    ("series", "output.series"),
];

/// Where a key written in the wrong place belongs, if it is a known one.
pub fn home_of(word: &str) -> Option<String> {
    PARAMS
        .iter()
        .find(|p| p.toml_path.rsplit('.').next() == Some(word))
        .map(|p| p.toml_path.to_string())
        .or_else(|| {
            OWN_KEYS
                .iter()
                .find(|(k, _)| *k == word)
                .map(|(_, home)| home.to_string())
        })
}

/// The `[section]` (or `[[section]]`) an offset lies under, and the key its line sets.
fn context(text: &str, offset: usize) -> (Option<String>, Option<String>, String) {
    let offset = offset.min(text.len());
    let start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let end = text[offset..].find('\n').map_or(text.len(), |i| offset + i);
    let line = text[start..end].trim().to_string();
    let section = text[..start]
        .lines()
        .chain(line.starts_with('[').then_some(line.as_str()))
        .rfind(|l| l.trim_start().starts_with('['))
        .map(|l| {
            l.trim()
                .trim_start_matches('[')
                .split(']')
                .next()
                .unwrap_or("")
                .trim()
                .to_string()
        });
    let key = (!line.starts_with('['))
        .then(|| {
            line.split_once('=')
                .map(|(k, _)| k.trim().trim_matches('"').to_string())
        })
        .flatten();
    (section, key, line)
}

/// A better error for serde's "invalid type" messages, if the place says more.
pub fn typed(source: &SourceMap, offset: usize, message: &str) -> Option<StudyError> {
    let (section, key, line) = context(&source.text, offset);
    let section = section.unwrap_or_default();
    if message.starts_with("invalid type: map, expected a sequence")
        && ["grid", "case"].contains(&section.as_str())
        && line.starts_with(&format!("[{section}]"))
    {
        return Some(
            StudyError::general(format!(
                "[{section}] is one table, but {section} entries are a list of tables"
            ))
            .valid(format!(
                "[[{section}]] (two brackets): each [[{section}]] block is one {}",
                if section == "grid" {
                    "factorial product"
                } else {
                    "explicit case"
                }
            )),
        );
    }
    let found = message
        .strip_prefix("invalid type: ")?
        .split(", expected")
        .next()?;
    let key = key?;
    let path = if section.is_empty() || section == "grid" || section == "case" {
        key.clone()
    } else {
        format!("{section}.{key}")
    };
    let param = PARAMS
        .iter()
        .find(|p| p.toml_path == path || p.path == path);
    let valid = match param {
        Some(p) => p.valid_text(),
        None => message
            .split(", expected ")
            .nth(1)
            .map_or("a value of the documented type".into(), |e| {
                format!("{e} (README, \"Study files\")")
            }),
    };
    let mut error = StudyError::at(
        source,
        &KeyPath::parse(&path),
        format!("{found} is not a valid `{path}`"),
    );
    error = error.valid(valid);
    Some(error)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_word_reads_serde_messages() {
        let (w, e) =
            unknown_word("unknown field `diamter`, expected one of `diameter`, `name`").unwrap();
        assert_eq!(w, "diamter");
        assert_eq!(e, vec!["diameter", "name"]);
        let (w, e) = unknown_word("unknown variant `rst`, expected `rest` or `static`").unwrap();
        assert_eq!((w.as_str(), e.len()), ("rst", 2));
    }

    #[test]
    fn context_finds_the_section_and_key_of_an_offset() {
        let text = "name = \"x\"\n[simulation]\ndt = 1e-4\nduration = \"long\"\n";
        let at = text.find("\"long\"").unwrap();
        let (section, key, _) = context(text, at);
        assert_eq!(section.as_deref(), Some("simulation"));
        assert_eq!(key.as_deref(), Some("duration"));
        let (section, key, line) = context("name = \"x\"\n[grid]\n", 12);
        assert_eq!(
            (section.as_deref(), key, line.as_str()),
            (Some("grid"), None, "[grid]")
        );
    }
}
