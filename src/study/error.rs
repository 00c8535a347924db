//! Study errors: what is wrong, where (file:line:column and key path), what would be
//! valid, and a "did you mean" for misspelled keys and names.

use std::fmt;

use super::source::{KeyPath, Location, SourceMap};

/// A study file that cannot be used as written. Displayed as
///
/// ```text
/// studies/x.toml:12:12: grid[0].diameter: -0.01 is not a valid diameter
///   valid: a limb diameter in m, > 0
///   did you mean `diameter`?
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct StudyError(Box<StudyErrorDetail>);

/// The parts of a [`StudyError`].
#[derive(Debug, Clone, PartialEq)]
pub struct StudyErrorDetail {
    pub location: Option<Location>,
    pub key: Option<String>,
    pub problem: String,
    pub valid: Option<String>,
    pub suggestion: Option<String>,
}

impl std::ops::Deref for StudyError {
    type Target = StudyErrorDetail;
    fn deref(&self) -> &StudyErrorDetail {
        &self.0
    }
}

impl std::ops::DerefMut for StudyError {
    fn deref_mut(&mut self) -> &mut StudyErrorDetail {
        &mut self.0
    }
}

impl StudyError {
    /// An error at a key of the study file.
    pub fn at(source: &SourceMap, key: &KeyPath, problem: impl Into<String>) -> Self {
        StudyError(Box::new(StudyErrorDetail {
            location: Some(source.locate(key)),
            key: Some(key.to_string()).filter(|k| !k.is_empty()),
            problem: problem.into(),
            valid: None,
            suggestion: None,
        }))
    }

    /// An error that concerns no one place (e.g. an unreadable file).
    pub fn general(problem: impl Into<String>) -> Self {
        StudyError(Box::new(StudyErrorDetail {
            location: None,
            key: None,
            problem: problem.into(),
            valid: None,
            suggestion: None,
        }))
    }

    pub fn valid(mut self, valid: impl Into<String>) -> Self {
        self.0.valid = Some(valid.into());
        self
    }

    /// Adds "did you mean" with the closest of `candidates`, if one is close enough.
    pub fn suggest<'a>(
        mut self,
        word: &str,
        candidates: impl IntoIterator<Item = &'a str>,
    ) -> Self {
        self.0.suggestion = closest(word, candidates).map(str::to_string);
        self
    }

    /// The same with `suggestion` as the did-you-mean (a key's home, found by its name).
    pub fn suggesting(mut self, suggestion: impl Into<String>) -> Self {
        self.0.suggestion = Some(suggestion.into());
        self
    }
}

impl fmt::Display for StudyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(location) = &self.location {
            write!(f, "{location}: ")?;
        }
        if let Some(key) = &self.key {
            write!(f, "{key}: ")?;
        }
        write!(f, "{}", self.problem)?;
        if let Some(valid) = &self.valid {
            write!(f, "\n  valid: {valid}")?;
        }
        if let Some(suggestion) = &self.suggestion {
            write!(f, "\n  did you mean `{suggestion}`?")?;
        }
        Ok(())
    }
}

impl std::error::Error for StudyError {}

impl StudyError {
    /// The same error at `location`.
    pub fn located(mut self, location: Option<Location>) -> Self {
        self.0.location = location;
        self
    }
}

/// The candidate closest to `word` by normalised Damerau–Levenshtein similarity, if it is
/// similar enough to be a plausible typo.
pub fn closest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    candidates
        .into_iter()
        .map(|c| (strsim::normalized_damerau_levenshtein(word, c), c))
        .filter(|(score, _)| *score >= 0.6)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, c)| c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_finds_typos_and_ignores_strangers() {
        let names = ["steel", "aluminium"];
        assert_eq!(closest("aluminum", names), Some("aluminium"));
        assert_eq!(closest("stel", names), Some("steel"));
        assert_eq!(closest("titanium", names), None);
    }
}
