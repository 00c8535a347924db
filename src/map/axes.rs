//! Which parameters a run varies, read from its cases table (every registry parameter
//! whose column takes more than one value), and the choice of what `map` plots: one or two
//! numeric parameters as axes, any other varied one as facets. A varied parameter that is
//! neither is an error that names it.

use std::collections::HashMap;
use std::path::Path;

use crate::output::columns::column_name;
use crate::output::read::{Column, ReadError, scan};
use crate::study::registry::{Check, PARAMS, Param, Registry, find};

/// A parameter that takes more than one value in the run.
#[derive(Clone)]
pub struct Varied {
    pub param: &'static Param,
    /// Its cases-table column (`diameter_m`).
    pub column: String,
    /// A number (an axis), not a name or a switch (a facet only).
    pub numeric: bool,
    /// How many distinct values it takes.
    pub values: usize,
}

impl std::fmt::Debug for Varied {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.describe())
    }
}

impl Varied {
    /// `diameter (diameter_m, 10 values)`.
    pub fn describe(&self) -> String {
        let kind = if self.numeric { "" } else { ", a name" };
        format!(
            "{} ({}, {} values{kind})",
            self.param.path, self.column, self.values
        )
    }
}

/// What a map plots.
#[derive(Debug, Clone)]
pub struct Axes {
    pub x: Varied,
    pub y: Option<Varied>,
    pub facets: Vec<Varied>,
}

fn numeric(param: &Param) -> bool {
    !matches!(
        param.check,
        Check::Name | Check::OneOf(_) | Check::Bool | Check::Reals(_)
    )
}

/// A small id per distinct value of one column (numbers by their bits, the rest by
/// text; a text is copied only the first time it is seen).
#[derive(Default)]
struct Ids {
    bits: HashMap<u64, u32>,
    texts: HashMap<String, u32>,
}

impl Ids {
    fn len(&self) -> usize {
        self.bits.len() + self.texts.len()
    }

    fn of_bits(&mut self, bits: u64) -> u32 {
        let next = self.len() as u32;
        *self.bits.entry(bits).or_insert(next)
    }

    fn of_text(&mut self, text: &str) -> u32 {
        if let Some(&id) = self.texts.get(text) {
            return id;
        }
        let next = self.len() as u32;
        self.texts.insert(text.to_string(), next);
        next
    }
}

/// Every varied parameter of the cases table in `dir`, in registry order (one pass over
/// the parameter columns, keeping a small id per value). A parameter whose default derives
/// from another (the piston diameter from the limb diameter, the platform inertia from its
/// mass) and whose values follow a varied one's is not counted: it is no axis of its own.
pub fn varied(dir: &Path, registry: &Registry) -> Result<Vec<Varied>, ReadError> {
    let params: Vec<&'static Param> = registry.iter().map(|(_, p)| p).collect();
    let columns: Vec<String> = params.iter().map(|p| column_name(p)).collect();
    let names: Vec<&str> = columns.iter().map(String::as_str).collect();
    let mut ids: Vec<Ids> = (0..params.len()).map(|_| Ids::default()).collect();
    let mut rows: Vec<Vec<u32>> = vec![Vec::new(); params.len()];
    scan(dir, Some(&names), None, |part, _| {
        for (k, name) in names.iter().enumerate() {
            let Some(column) = part.columns.get(*name) else {
                continue;
            };
            let ids = &mut ids[k];
            rows[k].extend((0..part.rows).map(|r| match column {
                Column::Number(v) => ids.of_bits(v[r].to_bits()),
                Column::Text(v) => ids.of_text(&v[r]),
                Column::Bool(v) => ids.of_text(&format!("{:?}", v[r])),
                Column::Lists(v) => ids.of_text(&format!("{:?}", v[r])),
            }));
        }
        Ok(())
    })?;
    let varies = |k: usize| ids[k].len() > 1;
    // Whether column `d`'s value is a function of column `p`'s.
    let follows = |d: usize, p: usize| {
        let mut image: HashMap<u32, u32> = HashMap::new();
        rows[p].len() == rows[d].len()
            && rows[p]
                .iter()
                .zip(&rows[d])
                .all(|(a, b)| *image.entry(*a).or_insert(*b) == *b)
    };
    Ok((0..params.len())
        .filter(|&k| varies(k))
        .filter(|&k| {
            params[k].derived.is_none()
                || !(0..params.len())
                    .any(|p| p != k && varies(p) && params[p].derived.is_none() && follows(k, p))
        })
        .map(|k| Varied {
            param: params[k],
            column: columns[k].clone(),
            numeric: numeric(params[k]),
            values: ids[k].len(),
        })
        .collect())
}

fn list(varied: &[Varied]) -> String {
    if varied.is_empty() {
        return "none: every case has the same parameters".into();
    }
    varied
        .iter()
        .map(Varied::describe)
        .collect::<Vec<_>>()
        .join("; ")
}

/// The varied parameter a command-line name means (a path as in the study file, or its
/// column name), or a message saying what is valid.
fn pick(varied: &[Varied], name: &str, flag: &str) -> Result<Varied, String> {
    if let Some(v) = varied
        .iter()
        .find(|v| v.param.path == name || v.param.toml_path == name || v.column == name)
    {
        return Ok(v.clone());
    }
    let param = find(name)
        .map(|(_, p)| p)
        .or_else(|| PARAMS.iter().find(|p| column_name(p) == name));
    let Some(param) = param else {
        return Err(format!(
            "{flag} {name}: no such parameter; varied in this run: {}",
            list(varied)
        ));
    };
    varied
        .iter()
        .find(|v| v.param.path == param.path)
        .cloned()
        .ok_or_else(|| {
            format!(
                "{flag} {name}: `{}` is not varied in this run (one value for every case); varied: {}",
                param.path,
                list(varied)
            )
        })
}

/// The axes and facets of a map from the command line's `--x`, `--y` and `--facet`
/// (defaults: the one — or two — varied numeric parameters; facets: every other varied
/// one).
pub fn choose(
    varied: &[Varied],
    x: Option<&str>,
    y: Option<&str>,
    facets: &[String],
) -> Result<Axes, String> {
    let facets: Vec<Varied> = facets
        .iter()
        .map(|f| pick(varied, f, "--facet"))
        .collect::<Result<_, _>>()?;
    let axis = |name: &str, flag: &str| -> Result<Varied, String> {
        let v = pick(varied, name, flag)?;
        if !v.numeric {
            return Err(format!(
                "{flag} {name}: `{}` is a name, not a number; it can be a --facet",
                v.param.path
            ));
        }
        if facets.iter().any(|f| f.param.path == v.param.path) {
            return Err(format!("{flag} {name}: it is also a --facet"));
        }
        Ok(v)
    };
    let (x, y) = match (x, y) {
        (Some(x), y) => {
            let x = axis(x, "--x")?;
            let y = y.map(|y| axis(y, "--y")).transpose()?;
            if y.as_ref().is_some_and(|y| y.param.path == x.param.path) {
                return Err("--y: the same parameter as --x".into());
            }
            (x, y)
        }
        (None, Some(_)) => return Err("--y needs --x".into()),
        (None, None) => {
            let free: Vec<&Varied> = varied
                .iter()
                .filter(|v| v.numeric && !facets.iter().any(|f| f.param.path == v.param.path))
                .collect();
            match free[..] {
                [x] => (x.clone(), None),
                [x, y] => (x.clone(), Some(y.clone())),
                _ => {
                    return Err(format!(
                        "choose the map's axis with --x (and --y): {} numeric parameters vary; varied: {}",
                        free.len(),
                        list(varied)
                    ));
                }
            }
        }
    };
    let plotted = |v: &Varied| {
        v.param.path == x.param.path || y.as_ref().is_some_and(|y| y.param.path == v.param.path)
    };
    let rest: Vec<Varied> = varied
        .iter()
        .filter(|v| !plotted(v) && !facets.iter().any(|f| f.param.path == v.param.path))
        .cloned()
        .collect();
    let facets = if facets.is_empty() {
        rest
    } else if let Some(left) = rest.first() {
        return Err(format!(
            "`{}` varies ({} values) but is neither plotted nor a facet: add --facet {} (or plot it)",
            left.param.path, left.values, left.param.path
        ));
    } else {
        facets
    };
    Ok(Axes { x, y, facets })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(path: &str, values: usize) -> Varied {
        let param = find(path).unwrap().1;
        Varied {
            param,
            column: column_name(param),
            numeric: numeric(param),
            values,
        }
    }

    #[test]
    fn axes_default_to_the_varied_numbers_and_facets_to_the_rest() {
        let all = [
            v("trajectory", 2),
            v("diameter", 10),
            v("platform_mass", 10),
        ];
        let a = choose(&all, None, None, &[]).unwrap();
        assert_eq!(a.x.param.path, "diameter");
        assert_eq!(a.y.unwrap().param.path, "platform_mass");
        assert_eq!(a.facets[0].param.path, "trajectory");
        // One axis given: the other number becomes a facet.
        let a = choose(&all, Some("platform_mass_kg"), None, &[]).unwrap();
        assert!(a.y.is_none());
        assert_eq!(a.facets.len(), 2);
        // Facets named: a varied parameter left out is named in the error.
        let e = choose(&all, Some("diameter"), None, &["trajectory".into()]).unwrap_err();
        assert!(e.contains("`platform_mass` varies (10 values)"), "{e}");
        let e = choose(&all, Some("trajectory"), None, &[]).unwrap_err();
        assert!(e.contains("is a name, not a number"), "{e}");
        let e = choose(&all, Some("simulation.dt"), None, &[]).unwrap_err();
        assert!(e.contains("not varied in this run"), "{e}");
        let e = choose(&all, Some("nope"), None, &[]).unwrap_err();
        assert!(
            e.contains("no such parameter") && e.contains("diameter (diameter_m"),
            "{e}"
        );
        let three = [
            v("diameter", 3),
            v("platform_mass", 3),
            v("simulation.dt", 2),
        ];
        let e = choose(&three, None, None, &[]).unwrap_err();
        assert!(e.contains("3 numeric parameters vary"), "{e}");
    }
}
