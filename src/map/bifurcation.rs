//! The one-parameter map: per facet and section, the section values of every ok case
//! after its transient against the parameter, above λ₁. The sections table is streamed
//! twice (its value ranges, then its points into rasters and `--data` files), so memory
//! is the rasters', not the run's.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::PathBuf;

use super::cases::MapCase;
use super::data::{Cell, DataFile, Kind};
use super::{Context, MapError, slug};
use crate::output::read::{Column, scan};
use crate::output::schema::{CASE_ID, T_S, sections, table};
use crate::plot::bifurcation::{BifurcationFigure, LambdaPoint, Raster, draw_bifurcation};
use crate::plot::canvas::range;

/// The coordinate a section is of (`velocity-zero x` → x, `hyperplane z=0.001 up` → z)
/// and its unit.
fn coordinate_of(section: &str) -> (String, String) {
    let c = match section.strip_prefix("hyperplane ") {
        Some(rest) => rest.split('=').next().unwrap_or(rest),
        None => section.rsplit(' ').next().unwrap_or(section),
    };
    let unit = if c.starts_with('r') { "rad" } else { "m" };
    (c.to_string(), unit.to_string())
}

/// One point of the sections table that a figure keeps: (figure key, case, t, value).
type Visit<'a> = dyn FnMut((usize, usize), usize, f64, f64) -> Result<(), MapError> + 'a;

/// Streams the kept section points: of ok cases, at or after their threshold, of the
/// chosen section; `names` collects every section name seen (for the error message).
fn each_point(
    ctx: &Context,
    cases: &[MapCase],
    group_of: &[usize],
    names: &mut Vec<String>,
    visit: &mut Visit,
) -> Result<(), MapError> {
    let by_id: HashMap<&str, usize> = cases
        .iter()
        .enumerate()
        .map(|(i, c)| (c.case_id.as_str(), i))
        .collect();
    let after = |c: &MapCase| {
        ctx.after.unwrap_or(if c.transient_s.is_finite() {
            c.transient_s
        } else {
            0.0
        })
    };
    let columns = [CASE_ID, sections::SECTION, T_S, sections::VALUE];
    let dir = ctx.run.join(table::SECTIONS);
    let mut failure = None;
    scan(&dir, Some(&columns), None, |part, _| {
        let (Some(Column::Text(ids)), Some(Column::Text(section)), Some(t), Some(value)) = (
            part.columns.get(CASE_ID),
            part.columns.get(sections::SECTION),
            part.numbers(T_S),
            part.numbers(sections::VALUE),
        ) else {
            return Ok(());
        };
        for r in 0..part.rows {
            let Some(&i) = by_id.get(ids[r].as_str()) else {
                continue;
            };
            let s = match names.iter().position(|n| *n == section[r]) {
                Some(s) => s,
                None => {
                    names.push(section[r].clone());
                    names.len() - 1
                }
            };
            let chosen = ctx.section.as_ref().is_none_or(|c| *c == section[r]);
            if !chosen || !cases[i].ok() || t[r] < after(&cases[i]) || failure.is_some() {
                continue;
            }
            if let Err(e) = visit((group_of[i], s), i, t[r], value[r]) {
                failure = Some(e);
            }
        }
        Ok(())
    })?;
    failure.map_or(Ok(()), Err)
}

/// Draws the bifurcation figures of every facet group and section.
pub(super) fn draw(
    ctx: &Context,
    cases: &[MapCase],
    groups: &BTreeMap<Vec<String>, Vec<usize>>,
    files: &mut Vec<PathBuf>,
) -> Result<(), MapError> {
    let mut group_of = vec![0; cases.len()];
    for (g, members) in groups.values().enumerate() {
        for &i in members {
            group_of[i] = g;
        }
    }
    // Pass 1: the value range of each figure.
    let mut names = Vec::new();
    let mut ranges: BTreeMap<(usize, usize), (f64, f64)> = BTreeMap::new();
    each_point(ctx, cases, &group_of, &mut names, &mut |key, _, _, v| {
        let r = ranges
            .entry(key)
            .or_insert((f64::INFINITY, f64::NEG_INFINITY));
        *r = (r.0.min(v), r.1.max(v));
        Ok(())
    })?;
    if let Some(s) = &ctx.section
        && !names.contains(s)
    {
        let valid: BTreeSet<&String> = names.iter().collect();
        return Err(MapError::Input(format!(
            "--section {s:?}: the run has no such section; its sections: {}",
            if valid.is_empty() {
                "none".into()
            } else {
                valid
                    .into_iter()
                    .map(|n| format!("{n:?}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            }
        )));
    }
    if ranges.is_empty() {
        return Err(MapError::Input(format!(
            "{}: no section point of an ok case after the transient (--after); nothing to draw",
            ctx.run.display()
        )));
    }
    let keys: Vec<Vec<String>> = groups.keys().cloned().collect();
    let members: Vec<&Vec<usize>> = groups.values().collect();
    let x_range = |g: usize| range(members[g].iter().map(|&i| cases[i].x));
    let stem = |(g, s): (usize, usize)| {
        let mut stem = format!(
            "bifurcation-{}-{}",
            slug(ctx.axes.x.param.path),
            slug(&names[s])
        );
        stem.push_str(&ctx.facet_suffix(&keys[g]));
        stem
    };
    // Pass 2: the points into rasters and data files.
    let mut rasters: BTreeMap<(usize, usize), Raster> = ranges
        .iter()
        .map(|(&k, &(lo, hi))| (k, Raster::new(x_range(k.0), range([lo, hi].into_iter()))))
        .collect();
    let x_column = ctx.axes.x.column.clone();
    let mut data: BTreeMap<(usize, usize), DataFile> = BTreeMap::new();
    if ctx.data {
        let columns = [
            (CASE_ID, Kind::Text),
            ("label", Kind::Text),
            (x_column.as_str(), Kind::Number),
            (sections::SECTION, Kind::Text),
            (T_S, Kind::Number),
            (sections::VALUE, Kind::Number),
            ("valid", Kind::Bool),
        ];
        for &k in ranges.keys() {
            let path = ctx.figures.join(format!("{}.parquet", stem(k)));
            let file = DataFile::create(&path, &columns).map_err(|e| ctx.write_error(&path, e))?;
            data.insert(k, file);
        }
    }
    let mut names_again = Vec::new();
    each_point(
        ctx,
        cases,
        &group_of,
        &mut names_again,
        &mut |key, i, t, v| {
            let c = &cases[i];
            if let Some(r) = rasters.get_mut(&key) {
                r.add(c.x, v, c.valid);
            }
            if let Some(file) = data.get_mut(&key) {
                let section = &names[key.1];
                file.push(&[
                    Cell::Text(&c.case_id),
                    Cell::Text(&c.label),
                    Cell::Number(c.x),
                    Cell::Text(section),
                    Cell::Number(t),
                    Cell::Number(v),
                    Cell::Bool(c.valid),
                ])
                .map_err(|e| ctx.write_error(file.path(), e))?;
            }
            Ok(())
        },
    )?;
    for file in data.into_values() {
        let at = file.path().to_path_buf();
        let path = file.finish().map_err(|e| ctx.write_error(&at, e))?;
        files.push(path);
    }
    // The figures: each raster above its group's λ panel.
    for (&key, raster) in &rasters {
        let group: Vec<&MapCase> = members[key.0].iter().map(|&i| &cases[i]).collect();
        let lambda: Vec<LambdaPoint> = group
            .iter()
            .filter(|c| c.ok())
            .map(|c| LambdaPoint {
                x: c.x,
                exponents: if c.spectrum.len() > 1 {
                    c.spectrum.clone()
                } else {
                    vec![c.lle_per_s]
                },
                converged: c.lle_converged,
                valid: c.valid,
                regime: c.regime.clone(),
            })
            .collect();
        let not_run: Vec<(f64, String)> = group
            .iter()
            .filter(|c| !c.ok())
            .map(|c| (c.x, c.status.clone()))
            .collect();
        let section = &names[key.1];
        let figure = BifurcationFigure {
            title: ctx.title(
                &format!("bifurcation diagram in {}", ctx.axes.x.param.path),
                group.len(),
                &keys[key.0],
            ),
            x_name: (
                ctx.axes.x.param.path.to_string(),
                ctx.axes.x.param.unit.to_string(),
            ),
            panels: vec![(section.clone(), coordinate_of(section), raster)],
            lambda: &lambda,
            not_run: &not_run,
        };
        let path = ctx.figures.join(format!("{}.png", stem(key)));
        draw_bifurcation(&path, &figure)?;
        files.push(path);
        if ctx.data {
            let path = ctx.figures.join(format!("{}.cases.parquet", stem(key)));
            super::write_case_data(ctx, &path, &group)?;
            files.push(path);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_section_names_its_coordinate_and_unit() {
        assert_eq!(coordinate_of("velocity-zero x"), ("x".into(), "m".into()));
        assert_eq!(
            coordinate_of("stroboscopic rz"),
            ("rz".into(), "rad".into())
        );
        assert_eq!(
            coordinate_of("hyperplane z=0.001 up"),
            ("z".into(), "m".into())
        );
    }
}
