//! One grid axis: a list of values, or a linear or logarithmic range built by index
//! (`value(i) = from + i·step`, never accumulated; the last value is exactly `to`).

use super::error::StudyError;
use super::registry::{Check, Param};
use super::source::{KeyPath, SourceMap};
use super::value::Value;

/// The values of one axis, each with the key path it was written at.
pub struct Axis {
    pub param: usize,
    pub values: Vec<(Value, KeyPath)>,
}

/// The largest number of values one range may produce.
pub const MAX_RANGE_STEPS: i64 = 100_000_000;

/// Value `i` of `steps` values from `from` to `to` (linear).
pub fn linear_value(from: f64, to: f64, steps: usize, i: usize) -> f64 {
    if steps <= 1 {
        return from;
    }
    if i + 1 == steps {
        return to;
    }
    from + i as f64 * ((to - from) / (steps - 1) as f64)
}

/// Value `i` of `steps` values from `from` to `to`, equally spaced in log(value).
pub fn log_value(from: f64, to: f64, steps: usize, i: usize) -> f64 {
    if steps <= 1 || i == 0 {
        return from;
    }
    if i + 1 == steps {
        return to;
    }
    (from.ln() + i as f64 * ((to.ln() - from.ln()) / (steps - 1) as f64)).exp()
}

/// How many values an axis spec gives, without building them (for the case-count cap).
pub fn count(spec: &toml::Value) -> u128 {
    match spec {
        toml::Value::Array(items) => items.len() as u128,
        toml::Value::Table(t) => match t.get("steps") {
            Some(toml::Value::Integer(n)) if *n > 0 => *n as u128,
            _ => 1,
        },
        _ => 1,
    }
}

/// Reads one axis spec written at `key`.
pub fn read(
    source: &SourceMap,
    key: &KeyPath,
    param_index: usize,
    param: &Param,
    spec: &toml::Value,
) -> Result<Axis, StudyError> {
    let vector = matches!(param.check, Check::Reals(_));
    let values = match spec {
        toml::Value::Table(range) => read_range(source, key, param, range)?,
        toml::Value::Array(items) if !vector || items.iter().all(|v| v.is_array()) => items
            .iter()
            .enumerate()
            .map(|(i, v)| (v.clone(), key.clone().index(i)))
            .collect(),
        single => vec![(single.clone(), key.clone())],
    };
    if values.is_empty() {
        return Err(StudyError::at(source, key, "an empty list gives no cases")
            .valid("a non-empty list, or { from, to, steps }"));
    }
    let values = values
        .into_iter()
        .map(|(v, at)| {
            let value = Value::from_toml(&v).ok_or_else(|| {
                StudyError::at(source, &at, format!("{v} is not a parameter value"))
                    .valid(param.valid_text())
            })?;
            Ok((value, at))
        })
        .collect::<Result<_, StudyError>>()?;
    Ok(Axis {
        param: param_index,
        values,
    })
}

/// The ends and scale of a range: `{ from = A, to = B [, scale = "log"] }`, for the grid's
/// ranges (with `steps`) and the sample's (without).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Span {
    pub from: f64,
    pub to: f64,
    pub log: bool,
}

/// Reads a range's `from`, `to` and `scale`, refusing keys outside `keys`; `valid` is what
/// a valid range looks like, for the messages.
pub fn read_span(
    source: &SourceMap,
    key: &KeyPath,
    range: &toml::Table,
    keys: &[&'static str],
    valid: &str,
) -> Result<Span, StudyError> {
    for k in range.keys() {
        if !keys.contains(&k.as_str()) {
            return Err(StudyError::at(
                source,
                &key.clone().key(k),
                format!("unknown range key `{k}`"),
            )
            .valid(valid)
            .suggest(k, keys.iter().copied()));
        }
    }
    let number = |name: &str| -> Result<f64, StudyError> {
        match range.get(name) {
            Some(toml::Value::Float(x)) if x.is_finite() => Ok(*x),
            Some(toml::Value::Integer(i)) => Ok(*i as f64),
            _ => Err(StudyError::at(
                source,
                &key.clone().key(name),
                format!("range needs a finite number `{name}`"),
            )
            .valid(valid)),
        }
    };
    let (from, to) = (number("from")?, number("to")?);
    let log = match range.get("scale") {
        None => false,
        Some(toml::Value::String(s)) if s == "linear" => false,
        Some(toml::Value::String(s)) if s == "log" => true,
        Some(other) => {
            return Err(StudyError::at(
                source,
                &key.clone().key("scale"),
                format!("unknown scale {other}"),
            )
            .valid("\"linear\" or \"log\""));
        }
    };
    if log && (from <= 0.0 || to <= 0.0) {
        return Err(StudyError::at(
            source,
            key,
            format!("a log range needs from, to > 0 (got {from}, {to})"),
        )
        .valid("from > 0 and to > 0, or scale = \"linear\""));
    }
    Ok(Span { from, to, log })
}

fn read_range(
    source: &SourceMap,
    key: &KeyPath,
    param: &Param,
    range: &toml::Table,
) -> Result<Vec<(toml::Value, KeyPath)>, StudyError> {
    let valid =
        "{ from = A, to = B, steps = N } or { from = A, to = B, steps = N, scale = \"log\" }";
    if matches!(
        param.check,
        Check::Name | Check::OneOf(_) | Check::Bool | Check::Reals(_)
    ) {
        return Err(
            StudyError::at(source, key, format!("`{}` cannot be a range", param.path))
                .valid("a list of values"),
        );
    }
    let Span { from, to, log } =
        read_span(source, key, range, &["from", "to", "steps", "scale"], valid)?;
    let steps = match range.get("steps") {
        Some(toml::Value::Integer(n)) if (1..=MAX_RANGE_STEPS).contains(n) => *n as usize,
        _ => {
            return Err(StudyError::at(
                source,
                &key.clone().key("steps"),
                "range needs `steps`, the number of values",
            )
            .valid(format!(
                "an integer from 2 to {MAX_RANGE_STEPS} (both ends included)"
            )));
        }
    };
    if steps == 1 && from != to {
        return Err(StudyError::at(
            source,
            &key.clone().key("steps"),
            "steps = 1 gives only `from`",
        )
        .valid("steps ≥ 2 (both ends included), or a list"));
    }
    let integer = matches!(param.check, Check::Integer { .. });
    (0..steps)
        .map(|i| {
            let x = if log {
                log_value(from, to, steps, i)
            } else {
                linear_value(from, to, steps, i)
            };
            let v = if integer {
                if x.fract() != 0.0 {
                    return Err(StudyError::at(
                        source,
                        key,
                        format!("value {i} of the range is {x}, not an integer"),
                    )
                    .valid(param.valid_text()));
                }
                toml::Value::Integer(x as i64)
            } else {
                toml::Value::Float(x)
            };
            Ok((v, key.clone()))
        })
        .collect()
}

/// A grid, case or sample table's entries as `(dotted name, value, key path)`. TOML's
/// dotted keys (`duffing.forcing_amplitude = …`) arrive as nested tables and are joined
/// back; a table with `from`, `to` or `steps` is a range, not a namespace.
pub fn flatten(table: &toml::Table, at: &KeyPath) -> Vec<(String, toml::Value, KeyPath)> {
    let mut out = Vec::new();
    for (name, value) in table {
        let key = at.clone().key(name);
        match value {
            toml::Value::Table(inner)
                if !["from", "to", "steps"]
                    .iter()
                    .any(|k| inner.contains_key(*k)) =>
            {
                for (sub, v, k) in flatten(inner, &key) {
                    out.push((format!("{name}.{sub}"), v, k));
                }
            }
            _ => out.push((name.clone(), value.clone(), key)),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_ranges_do_not_drift_at_ten_thousand_steps() {
        let (from, to, n) = (0.01, 0.04, 10_000);
        let step = (to - from) / (n - 1) as f64;
        let mut accumulated = from;
        let mut worst_accumulated: f64 = 0.0;
        for i in 0..n {
            let v = linear_value(from, to, n, i);
            if i + 1 < n {
                // By index: bit-identical to from + i·step.
                assert_eq!(v, from + i as f64 * step);
            }
            worst_accumulated = worst_accumulated.max((accumulated - v).abs());
            accumulated += step;
        }
        assert_eq!(
            linear_value(from, to, n, n - 1),
            to,
            "the last value is exactly `to`"
        );
        // The accumulated sum does drift; the indexed value is within 1 ulp·i of exact.
        assert!(worst_accumulated > 0.0);
        for i in [1, 4999, 9998] {
            let exact = from + (to - from) * (i as f64) / ((n - 1) as f64);
            assert!((linear_value(from, to, n, i) - exact).abs() <= 4.0 * f64::EPSILON * to);
        }
    }

    #[test]
    fn log_ranges_hit_both_ends_and_are_geometric() {
        let n = 5;
        let v: Vec<f64> = (0..n).map(|i| log_value(1e-5, 1e-3, n, i)).collect();
        assert_eq!((v[0], v[4]), (1e-5, 1e-3));
        for w in v.windows(2) {
            assert!((w[1] / w[0] - 10f64.sqrt()).abs() < 1e-12);
        }
    }
}
