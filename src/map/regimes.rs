//! The two-parameter map: per facet, λ₁ as a heat map beside the regime of each case,
//! from the cases table alone.

use std::collections::BTreeMap;
use std::path::PathBuf;

use super::cases::MapCase;
use super::{Context, MapError, slug};
use crate::plot::regimes::{Cell, RegimeFigure, draw_regimes};

/// Draws the λ₁ / regime figure of every facet group.
pub(super) fn draw(
    ctx: &Context,
    cases: &[MapCase],
    groups: &BTreeMap<Vec<String>, Vec<usize>>,
    files: &mut Vec<PathBuf>,
) -> Result<(), MapError> {
    let y = ctx.axes.y.as_ref().expect("a two-parameter map has --y");
    for (facet, members) in groups {
        let group: Vec<&MapCase> = members.iter().map(|&i| &cases[i]).collect();
        let cells: Vec<Cell> = group
            .iter()
            .map(|c| Cell {
                x: c.x,
                y: c.y,
                lambda: c.lle_per_s,
                converged: c.lle_converged,
                regime: c.regime.clone(),
                ran: c.ok(),
                valid: c.valid,
            })
            .collect();
        let stem = format!(
            "lambda-{}-{}{}",
            slug(ctx.axes.x.param.path),
            slug(y.param.path),
            ctx.facet_suffix(facet)
        );
        let figure = RegimeFigure {
            title: ctx.title(
                &format!(
                    "λ₁ and regimes over {} × {}",
                    ctx.axes.x.param.path, y.param.path
                ),
                group.len(),
                facet,
            ),
            x_name: (ctx.axes.x.param.path.into(), ctx.axes.x.param.unit.into()),
            y_name: (y.param.path.into(), y.param.unit.into()),
            cells: &cells,
        };
        let path = ctx.figures.join(format!("{stem}.png"));
        draw_regimes(&path, &figure)?;
        files.push(path);
        if ctx.data {
            let path = ctx.figures.join(format!("{stem}.parquet"));
            super::write_case_data(ctx, &path, &group)?;
            files.push(path);
        }
    }
    Ok(())
}
