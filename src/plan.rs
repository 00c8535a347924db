//! `kedsweep plan`: the expanded cases of a study, as a table or one JSON object.

use std::fmt::Write as _;

use crate::study::Study;
use crate::study::registry::PARAMS;

/// `{ "study", "model", "count", "varied", "cases": [{ "index", "case_id", "label",
/// "parameters": { path: value } }] }`.
pub fn to_json(study: &Study) -> serde_json::Value {
    let cases: Vec<serde_json::Value> = study
        .cases
        .iter()
        .map(|case| {
            let parameters: serde_json::Map<String, serde_json::Value> = case
                .parameters()
                .into_iter()
                .map(|(path, value)| (path.to_string(), value.to_json()))
                .collect();
            serde_json::json!({
                "index": case.index,
                "case_id": case.case_id,
                "label": case.label,
                "parameters": parameters,
            })
        })
        .collect();
    serde_json::json!({
        "study": study.name,
        "model": study.model.name(),
        "count": study.cases.len(),
        "varied": study.varied.iter().map(|&i| PARAMS[i].path).collect::<Vec<_>>(),
        "cases": cases,
    })
}

/// A table: index, case id, label and every varied parameter.
pub fn to_text(study: &Study) -> String {
    let mut header = vec!["index".to_string(), "case_id".into(), "label".into()];
    header.extend(study.varied.iter().map(|&i| PARAMS[i].path.to_string()));
    let mut rows = vec![header];
    for case in &study.cases {
        let mut row = vec![
            case.index.to_string(),
            case.case_id.clone(),
            case.label.clone(),
        ];
        row.extend(
            study
                .varied
                .iter()
                .map(|&i| match (PARAMS[i].get)(&case.params) {
                    crate::study::value::Value::Text(s) => s,
                    v => v.to_string(),
                }),
        );
        rows.push(row);
    }
    let widths: Vec<usize> = (0..rows[0].len())
        .map(|c| rows.iter().map(|r| r[c].chars().count()).max().unwrap_or(0))
        .collect();
    let mut out = format!(
        "study \"{}\" (model {}): {} case{}\n",
        study.name,
        study.model.name(),
        study.cases.len(),
        if study.cases.len() == 1 { "" } else { "s" }
    );
    for row in &rows {
        let cells: Vec<String> = row
            .iter()
            .zip(&widths)
            .map(|(cell, w)| format!("{cell:<w$}"))
            .collect();
        let _ = writeln!(out, "{}", cells.join("  ").trim_end());
    }
    out
}
