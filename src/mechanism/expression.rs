//! One scalar expression in `t` (MODEL.md §2 grammar), parsed by exmex and
//! differentiated symbolically twice, so values, first and second derivatives are exact.
//!
//! Names: `t`, `pi` (also exmex's `PI`, `π`) and the trajectory's declared parameters
//! (numbers bound per case; derivatives are in `t` only). exmex cannot differentiate `abs`, so
//! `abs(u)` is rewritten to `sqrt((u)^2)` before parsing: the same value everywhere, and
//! the exact derivative `sign(u)·u'` wherever u ≠ 0 (at u = 0 the derivative of |u| does
//! not exist; the evaluation there is non-finite and validation reports it).

use exmex::prelude::*;
use exmex::{Differentiate, FlatEx};

/// A parsed expression with its exact first and second derivatives in `t`. exmex's
/// `FlatEx` keeps its nodes inline (about 20 kB each), so they are boxed.
#[derive(Debug, Clone)]
pub struct Expression {
    text: String,
    value: Box<FlatEx<f64>>,
    /// (d/dt, d²/dt²), absent when the expression does not contain `t`.
    derivatives: Option<Box<(FlatEx<f64>, FlatEx<f64>)>>,
    /// What fills each of exmex's variables, in its sorted order.
    slots: Vec<Slot>,
}

/// What one exmex variable of an expression is.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Slot {
    Time,
    Pi,
    /// The declared parameter at this position.
    Parameter(usize),
}

/// The most parameters one trajectory may declare.
pub const MAX_PARAMETERS: usize = 16;

/// Names a parameter may not take: the time, π, exmex's constants and every function
/// name of the grammar.
pub const RESERVED: &[&str] = &[
    "t", "pi", "PI", "E", "TAU", "sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh",
    "tanh", "asinh", "acosh", "atanh", "exp", "ln", "log", "log2", "log10", "sqrt", "cbrt", "abs",
    "signum", "floor", "ceil", "round", "trunc", "fract", "min", "max",
];

/// Why an expression was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExpressionError {
    #[error("`{text}` does not parse: {reason}")]
    Parse { text: String, reason: String },
    #[error("`{text}` uses the unknown name `{name}`")]
    UnknownName { text: String, name: String },
    #[error("`{text}` cannot be differentiated: {reason}")]
    Derivative { text: String, reason: String },
}

/// The names an expression may use besides numbers and operators.
pub const VALID_NAMES: &str =
    "t (time, s), pi; operators + - * / ^ and sin cos tan exp ln sqrt abs";

impl Expression {
    /// Parses an expression in `t` and `pi` only.
    pub fn parse(text: &str) -> Result<Self, ExpressionError> {
        Self::parse_with(text, &[])
    }

    /// Parses an expression in `t`, `pi` and the named parameters.
    pub fn parse_with(text: &str, parameters: &[&str]) -> Result<Self, ExpressionError> {
        let rewritten = rewrite_abs(text);
        let value = FlatEx::<f64>::parse(&rewritten).map_err(|e| ExpressionError::Parse {
            text: text.to_string(),
            reason: e.to_string(),
        })?;
        let names: Vec<String> = value.var_names().to_vec();
        let mut slots = Vec::with_capacity(names.len());
        for name in &names {
            slots.push(match name.as_str() {
                "t" => Slot::Time,
                "pi" => Slot::Pi,
                other => match parameters.iter().position(|p| *p == other) {
                    Some(i) => Slot::Parameter(i),
                    None => {
                        return Err(ExpressionError::UnknownName {
                            text: text.into(),
                            name: name.clone(),
                        });
                    }
                },
            });
        }
        let slot_t = slots.iter().position(|s| *s == Slot::Time);
        let derivatives = match slot_t {
            None => None,
            Some(i) => {
                let fail = |e: exmex::ExError| ExpressionError::Derivative {
                    text: text.to_string(),
                    reason: e.to_string(),
                };
                let first = value.clone().partial(i).map_err(fail)?;
                let second = first.clone().partial(i).map_err(fail)?;
                Some(Box::new((first, second)))
            }
        };
        Ok(Expression {
            text: text.to_string(),
            value: Box::new(value),
            derivatives,
            slots,
        })
    }

    /// The positions, among the declared parameters, of those this expression uses.
    pub fn parameters_used(&self) -> impl Iterator<Item = usize> + '_ {
        self.slots.iter().filter_map(|s| match s {
            Slot::Parameter(i) => Some(*i),
            _ => None,
        })
    }

    /// The expression as written.
    pub fn text(&self) -> &str {
        &self.text
    }

    fn vars(&self, t: f64, parameters: &[f64]) -> [f64; MAX_PARAMETERS + 2] {
        let mut vars = [0.0; MAX_PARAMETERS + 2];
        for (var, slot) in vars.iter_mut().zip(&self.slots) {
            *var = match slot {
                Slot::Time => t,
                Slot::Pi => std::f64::consts::PI,
                Slot::Parameter(i) => parameters.get(*i).copied().unwrap_or(f64::NAN),
            };
        }
        vars
    }

    /// The value at time t (NaN if exmex fails to evaluate).
    pub fn value(&self, t: f64) -> f64 {
        let vars = self.vars(t, &[]);
        self.value
            .eval(&vars[..self.slots.len()])
            .unwrap_or(f64::NAN)
    }

    /// `[f(t), f'(t), f''(t)]`, all exact.
    pub fn jet(&self, t: f64) -> [f64; 3] {
        self.jet_with(t, &[])
    }

    /// `[f(t), f'(t), f''(t)]` with the declared parameters at `parameters` (in
    /// declaration order), all exact.
    pub fn jet_with(&self, t: f64, parameters: &[f64]) -> [f64; 3] {
        let vars = self.vars(t, parameters);
        let vars = &vars[..self.slots.len()];
        let eval = |e: &FlatEx<f64>| e.eval(vars).unwrap_or(f64::NAN);
        match self.derivatives.as_deref() {
            None => [eval(&self.value), 0.0, 0.0],
            Some((d1, d2)) => [eval(&self.value), eval(d1), eval(d2)],
        }
    }
}

/// Rewrites every `abs(u)` to `sqrt((u)^2)`, innermost included.
fn rewrite_abs(text: &str) -> String {
    let chars: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len() + 16);
    let mut i = 0;
    while i < chars.len() {
        let is_word_start = i == 0 || !(chars[i - 1].is_alphanumeric() || chars[i - 1] == '_');
        let rest: String = chars[i..].iter().take(3).collect();
        if is_word_start && rest == "abs" {
            let mut j = i + 3;
            while j < chars.len() && chars[j].is_whitespace() {
                j += 1;
            }
            if j < chars.len() && chars[j] == '(' {
                if let Some(close) = matching_paren(&chars, j) {
                    let inner: String = chars[j + 1..close].iter().collect();
                    out.push_str(&format!("sqrt(({})^2)", rewrite_abs(&inner)));
                    i = close + 1;
                    continue;
                }
            }
        }
        out.push(chars[i]);
        i += 1;
    }
    out
}

fn matching_paren(chars: &[char], open: usize) -> Option<usize> {
    let mut depth = 0usize;
    for (k, c) in chars.iter().enumerate().skip(open) {
        match c {
            '(' => depth += 1,
            ')' => {
                depth -= 1;
                if depth == 0 {
                    return Some(k);
                }
            }
            _ => {}
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Tolerance: the derivatives are symbolic, so they agree with the analytic ones to
    /// a few ulps of the values involved.
    const TOL: f64 = 1e-13;

    #[test]
    fn derivatives_are_exact_for_the_paper_forms() {
        let e = Expression::parse("-0.15*cos(2*t)").unwrap();
        for t in [0.0, 0.3, 1.0] {
            let [v, d1, d2] = e.jet(t);
            assert!((v + 0.15 * (2.0 * t).cos()).abs() < TOL);
            assert!((d1 - 0.3 * (2.0 * t).sin()).abs() < TOL);
            assert!((d2 - 0.6 * (2.0 * t).cos()).abs() < TOL);
        }
        let e = Expression::parse("-pi/36 + pi*t/72").unwrap();
        let [v, d1, d2] = e.jet(0.5);
        let pi = std::f64::consts::PI;
        assert!((v - (-pi / 36.0 + pi * 0.5 / 72.0)).abs() < TOL);
        assert!((d1 - pi / 72.0).abs() < TOL && d2.abs() < TOL);
    }

    #[test]
    fn constants_have_zero_derivatives() {
        assert_eq!(Expression::parse("1.20").unwrap().jet(0.7), [1.2, 0.0, 0.0]);
    }

    #[test]
    fn abs_gets_the_derivative_of_its_argument_times_its_sign() {
        let e = Expression::parse("abs(t - 0.5)^3 + abs (sin(t))").unwrap();
        let t = 0.2_f64;
        let [v, d1, d2] = e.jet(t);
        let u = t - 0.5;
        assert!((v - (u.abs().powi(3) + t.sin().abs())).abs() < TOL);
        assert!((d1 - (3.0 * u * u.abs() + t.cos())).abs() < TOL);
        assert!((d2 - (6.0 * u.abs() - t.sin())).abs() < TOL);
    }

    #[test]
    fn unknown_names_and_bad_syntax_are_refused() {
        assert!(matches!(
            Expression::parse("0.1*sin(2*x)"),
            Err(ExpressionError::UnknownName { name, .. }) if name == "x"
        ));
        assert!(matches!(
            Expression::parse("0.1*sin(2*t"),
            Err(ExpressionError::Parse { .. })
        ));
    }

    #[test]
    fn declared_parameters_are_numbers_and_derivatives_stay_in_t() {
        let e = Expression::parse_with("r*sin(2*pi*f*t)", &["f", "r"]).unwrap();
        let mut used: Vec<usize> = e.parameters_used().collect();
        used.sort();
        assert_eq!(used, vec![0, 1]);
        let (f, r, t) = (1.5_f64, 0.05_f64, 0.3_f64);
        let w = 2.0 * std::f64::consts::PI * f;
        let [v, d1, d2] = e.jet_with(t, &[f, r]);
        assert!((v - r * (w * t).sin()).abs() < TOL);
        assert!((d1 - r * w * (w * t).cos()).abs() < TOL);
        assert!((d2 + r * w * w * (w * t).sin()).abs() < TOL);
        assert!(matches!(
            Expression::parse_with("r*sin(omega*t)", &["r"]),
            Err(ExpressionError::UnknownName { name, .. }) if name == "omega"
        ));
    }

    #[test]
    fn abs_rewrite_respects_word_boundaries() {
        assert_eq!(rewrite_abs("abs(abs(t)-1)"), "sqrt((sqrt((t)^2)-1)^2)");
        assert_eq!(rewrite_abs("tabs(t)"), "tabs(t)");
    }
}
