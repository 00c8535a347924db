//! A parameter value as a study writes it and a case resolves it.

use std::fmt;

/// One resolved parameter value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i64),
    Text(String),
    Bool(bool),
    /// A fixed-length vector (angles, gravity, a row-major 3×3 inertia).
    Reals(Vec<f64>),
}

impl Value {
    /// As a TOML value of the parameter at `path` (the platform inertia as rows of 3).
    pub fn to_toml(self, path: &str) -> toml::Value {
        use toml::Value as Toml;
        match self {
            Value::Real(x) => Toml::Float(x),
            Value::Integer(i) => Toml::Integer(i),
            Value::Text(s) => Toml::String(s),
            Value::Bool(b) => Toml::Boolean(b),
            Value::Reals(r) if path == "mechanism.platform_inertia" => Toml::Array(
                r.chunks(3)
                    .map(|row| Toml::Array(row.iter().map(|x| Toml::Float(*x)).collect()))
                    .collect(),
            ),
            Value::Reals(r) => Toml::Array(r.into_iter().map(Toml::Float).collect()),
        }
    }

    /// Short type name for messages.
    pub fn type_name(&self) -> &'static str {
        match self {
            Value::Real(_) => "a number",
            Value::Integer(_) => "an integer",
            Value::Text(_) => "a string",
            Value::Bool(_) => "a boolean",
            Value::Reals(_) => "an array of numbers",
        }
    }

    /// Canonical text for hashing: exact (shortest round-trip) floats, `-0` folded to `0`.
    pub fn canonical(&self) -> String {
        fn real(x: f64) -> String {
            let x = if x == 0.0 { 0.0 } else { x };
            format!("{x:?}")
        }
        match self {
            Value::Real(x) => real(*x),
            Value::Integer(i) => i.to_string(),
            Value::Text(s) => format!("{s:?}"),
            Value::Bool(b) => b.to_string(),
            Value::Reals(v) => {
                let parts: Vec<String> = v.iter().map(|x| real(*x)).collect();
                format!("[{}]", parts.join(","))
            }
        }
    }

    pub fn to_json(&self) -> serde_json::Value {
        match self {
            Value::Real(x) => serde_json::json!(x),
            Value::Integer(i) => serde_json::json!(i),
            Value::Text(s) => serde_json::json!(s),
            Value::Bool(b) => serde_json::json!(b),
            Value::Reals(v) => serde_json::json!(v),
        }
    }

    /// Reads a TOML value; integers are accepted where numbers are expected by the caller.
    pub fn from_toml(value: &toml::Value) -> Option<Value> {
        Some(match value {
            toml::Value::Float(x) => Value::Real(*x),
            toml::Value::Integer(i) => Value::Integer(*i),
            toml::Value::String(s) => Value::Text(s.clone()),
            toml::Value::Boolean(b) => Value::Bool(*b),
            toml::Value::Array(items) => Value::Reals(
                items
                    .iter()
                    .map(|v| match v {
                        toml::Value::Float(x) => Some(*x),
                        toml::Value::Integer(i) => Some(*i as f64),
                        _ => None,
                    })
                    .collect::<Option<Vec<f64>>>()?,
            ),
            _ => return None,
        })
    }
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Real(x) => write!(f, "{x}"),
            Value::Integer(i) => write!(f, "{i}"),
            Value::Text(s) => write!(f, "\"{s}\""),
            Value::Bool(b) => write!(f, "{b}"),
            Value::Reals(v) => {
                let parts: Vec<String> = v.iter().map(|x| x.to_string()).collect();
                write!(f, "[{}]", parts.join(", "))
            }
        }
    }
}
