//! Where things are in a study file: key paths (`grid[1].diameter`) and their
//! line/column, found from the spans of toml's spanned parse.

use std::fmt;
use std::path::{Path, PathBuf};

use toml::de::{DeTable, DeValue};

/// One step of a key path: a table key or an array index.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Segment {
    Key(String),
    Index(usize),
}

/// A dotted key path into the study file, e.g. `grid[1].diameter`.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct KeyPath(pub Vec<Segment>);

impl KeyPath {
    /// Parses `a.b[2].c` (keys without dots or brackets, as all kedsweep keys are).
    pub fn parse(text: &str) -> Self {
        let mut segments = Vec::new();
        for part in text.split('.') {
            let mut rest = part;
            if let Some(open) = rest.find('[') {
                if open > 0 {
                    segments.push(Segment::Key(rest[..open].to_string()));
                }
                rest = &rest[open..];
                while let Some(stripped) = rest.strip_prefix('[') {
                    let close = stripped.find(']').unwrap_or(stripped.len());
                    if let Ok(i) = stripped[..close].parse() {
                        segments.push(Segment::Index(i));
                    }
                    rest = stripped.get(close + 1..).unwrap_or("");
                }
            } else if !rest.is_empty() {
                segments.push(Segment::Key(rest.to_string()));
            }
        }
        KeyPath(segments)
    }

    pub fn key(mut self, key: &str) -> Self {
        self.0.push(Segment::Key(key.to_string()));
        self
    }

    pub fn index(mut self, index: usize) -> Self {
        self.0.push(Segment::Index(index));
        self
    }
}

impl fmt::Display for KeyPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, segment) in self.0.iter().enumerate() {
            match segment {
                Segment::Key(k) if i == 0 => write!(f, "{k}")?,
                Segment::Key(k) => write!(f, ".{k}")?,
                Segment::Index(n) => write!(f, "[{n}]")?,
            }
        }
        Ok(())
    }
}

/// A place in a file, 1-based line and column.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    pub file: PathBuf,
    pub line: usize,
    pub column: usize,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.file.display(), self.line, self.column)
    }
}

/// The text of a study file, to turn key paths and byte offsets into locations.
#[derive(Debug, Clone)]
pub struct SourceMap {
    pub file: PathBuf,
    pub text: String,
}

impl SourceMap {
    pub fn new(file: &Path, text: String) -> Self {
        SourceMap {
            file: file.to_path_buf(),
            text,
        }
    }

    /// Location of a byte offset.
    pub fn at_offset(&self, offset: usize) -> Location {
        let offset = offset.min(self.text.len());
        let before = &self.text[..offset];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let column = before[line_start..].chars().count() + 1;
        Location {
            file: self.file.clone(),
            line,
            column,
        }
    }

    /// Location of the value at `path`, or of its deepest existing ancestor; the file
    /// alone (line 1) when the path is not written in the file at all.
    pub fn locate(&self, path: &KeyPath) -> Location {
        let Ok(root) = DeTable::parse(&self.text) else {
            return self.at_offset(0);
        };
        let mut offset = None;
        let mut table: Option<&DeTable> = Some(root.get_ref());
        let mut value: Option<&DeValue> = None;
        for segment in &path.0 {
            let next = match (segment, table, value) {
                (Segment::Key(k), Some(t), _) => t.get(k.as_str()),
                (Segment::Key(k), None, Some(v)) => v.get(k.as_str()),
                (Segment::Index(i), _, Some(v)) => v.get(*i),
                _ => None,
            };
            let Some(next) = next else { break };
            offset = Some(next.span().start);
            table = None;
            value = Some(next.get_ref());
        }
        match offset {
            Some(o) => self.at_offset(o),
            None => Location {
                file: self.file.clone(),
                line: 1,
                column: 1,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn key_paths_round_trip_through_text() {
        for text in [
            "grid[1].diameter",
            "simulation.dt",
            "case[0].material",
            "a[2][3].b",
        ] {
            assert_eq!(KeyPath::parse(text).to_string(), text);
        }
    }

    #[test]
    fn locate_finds_values_in_arrays_of_tables() {
        let text =
            "name = \"x\"\n[[grid]]\ndiameter = [0.01]\n[[grid]]\nplatform_mass = [1.0, 2.0]\n";
        let map = SourceMap::new(Path::new("s.toml"), text.to_string());
        let loc = map.locate(&KeyPath::parse("grid[1].platform_mass[1]"));
        assert_eq!((loc.line, loc.column), (5, 23));
        let loc = map.locate(&KeyPath::parse("grid[0].diameter"));
        assert_eq!((loc.line, loc.column), (3, 12));
    }
}
