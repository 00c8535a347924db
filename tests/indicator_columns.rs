//! What issue 14's first part writes: the Lyapunov spectrum (`lyapunov.vectors = k`: the
//! cases table's k exponents, their sum and the Kaplan–Yorke dimension, the lyapunov
//! table's running spectrum), `lyapunov.series = false` switching Rosenstein's estimate
//! off, and every per-case table carrying the case's label.

mod common;

use common::batches;

use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, Int32Type};
use arrow_array::{Array, ArrayAccessor, RecordBatch, StringArray};

fn number(b: &RecordBatch, name: &str, row: usize) -> Option<f64> {
    let c = b.column_by_name(name).unwrap();
    (!c.is_null(row)).then(|| c.as_primitive::<Float64Type>().value(row))
}

fn list(b: &RecordBatch, name: &str, row: usize) -> Option<Vec<f64>> {
    let c = b.column_by_name(name).unwrap().as_list::<i32>();
    (!c.is_null(row)).then(|| c.value(row).as_primitive::<Float64Type>().values().to_vec())
}

#[test]
fn the_spectrum_of_the_chaotic_duffing_is_written_and_contracts_at_c_over_m() {
    // m = 1, c = 0.2: the flow contracts phase space at trace = −c/m, so λ₁ + λ₂ = −0.2 1/s.
    // Newmark's step map contracts by (1 − ch/2 + kh²/4)/(1 + ch/2 + kh²/4) with k the local
    // stiffness: (1/h) ln of it is −c/m to a relative O(h² k / 4) ≈ 3e−4 at h = 2π/200, so
    // the written sum is asserted to 1e−3 1/s.
    let (_dir, out) = common::run_study_text(
        r#"
name = "spectrum"
model = "duffing"
[simulation]
dt = 0.031415926535897934
time_unit = 0.031415926535897934
duration = 1884.9555921538758
initial = "rest"
[indicators.lyapunov]
vectors = 2
series = false
[duffing]
forcing_amplitude = 0.3
"#,
    );
    let cases = &batches(&out.join("cases"))[0];
    let spectrum = list(cases, "lyapunov_spectrum_per_s", 0).expect("two exponents");
    assert_eq!(spectrum.len(), 2);
    assert_eq!(
        Some(spectrum[0]),
        number(cases, "lle_per_s", 0),
        "λ₁ is the first"
    );
    let sum = number(cases, "lyapunov_sum_per_s", 0).unwrap();
    assert_eq!(sum, spectrum[0] + spectrum[1]);
    println!("spectrum {spectrum:?}, sum {sum}");
    assert!((sum + 0.2).abs() < 1e-3, "λ₁ + λ₂ = {sum}, −c/m = −0.2");
    // Chaos: λ₁ ≈ 0.158 > 0 > λ₂, D_KY = 1 + λ₁/|λ₂| (of the (x, ẋ) section map).
    assert!(spectrum[0] > 0.1 && spectrum[1] < 0.0, "{spectrum:?}");
    let dimension = number(cases, "kaplan_yorke_dimension", 0).unwrap();
    println!("Kaplan–Yorke dimension {dimension}");
    assert!(
        (dimension - (1.0 + spectrum[0] / spectrum[1].abs())).abs() < 1e-12,
        "{dimension}"
    );
    // The lyapunov table: the running spectrum beside the running λ₁, the last = the final.
    let running: Vec<RecordBatch> = batches(&out.join("lyapunov"));
    let last_batch = running.last().unwrap();
    let last = last_batch.num_rows() - 1;
    let final_spectrum = list(last_batch, "spectrum_per_s", last).unwrap();
    assert_eq!(final_spectrum, spectrum);
    assert_eq!(number(last_batch, "lle_per_s", last), Some(spectrum[0]));
    // lyapunov.series = false: no Rosenstein estimate, and the notes say why.
    assert_eq!(number(cases, "lle_series_per_s", 0), None);
    let notes = cases
        .column_by_name("indicator_notes")
        .unwrap()
        .as_string::<i32>()
        .value(0)
        .to_string();
    assert!(
        notes.contains("lle_series: off (lyapunov.series = false)"),
        "{notes}"
    );
}

#[test]
fn one_vector_writes_a_one_exponent_spectrum_and_rosenstein_by_default() {
    let (_dir, out) = common::run_study_text(
        r#"
name = "one"
model = "duffing"
[simulation]
duration = 628.3185307179586
[duffing]
forcing_amplitude = 0.3
"#,
    );
    let cases = &batches(&out.join("cases"))[0];
    let spectrum = list(cases, "lyapunov_spectrum_per_s", 0).unwrap();
    assert_eq!(spectrum, vec![number(cases, "lle_per_s", 0).unwrap()]);
    assert!(
        number(cases, "lle_series_per_s", 0).is_some(),
        "Rosenstein on by default"
    );
    let running = &batches(&out.join("lyapunov"))[0];
    assert!(
        running.column_by_name("spectrum_per_s").unwrap().is_null(0),
        "k = 1: no list"
    );
}

#[test]
fn every_per_case_table_carries_the_case_label_beside_its_id() {
    // A plot of one table needs no join: series, sections, lyapunov and limbs repeat the
    // cases table's label (dictionary-encoded) next to case_id, row for row.
    let (_dir, out) = common::run_study_text(
        r#"
name = "labels"
[simulation]
duration = 0.02
[[grid]]
diameter = [0.02, 0.03]
"#,
    );
    let label_of = |b: &RecordBatch| -> Vec<(String, String)> {
        let ids = b.column_by_name("case_id").unwrap().as_string::<i32>();
        let labels = b
            .column_by_name("label")
            .expect("a label column")
            .as_dictionary::<Int32Type>();
        let words = labels
            .downcast_dict::<StringArray>()
            .expect("string labels");
        (0..b.num_rows())
            .map(|i| (ids.value(i).to_string(), words.value(i).to_string()))
            .collect()
    };
    let truth: std::collections::BTreeMap<String, String> = batches(&out.join("cases"))
        .iter()
        .flat_map(label_of)
        .collect();
    assert_eq!(truth.len(), 2);
    for table in ["series", "sections", "lyapunov", "limbs"] {
        let rows: Vec<(String, String)> = batches(&out.join(table))
            .iter()
            .flat_map(label_of)
            .collect();
        assert!(!rows.is_empty(), "{table} has rows");
        for (id, label) in rows {
            assert_eq!(truth.get(&id), Some(&label), "{table}: {id}");
        }
    }
}

#[test]
fn a_repeating_stroboscopic_section_makes_the_duffing_periodic_with_its_period() {
    // F = 0.2: the period-1 orbit in one well; F = 0.4: the large period-1 orbit around
    // both (labelled quasi-periodic before the section's period counted); F = 0.3: chaos,
    // no period ≤ 16. 500 forcing periods, the section's points after 100.
    let (_dir, out) = common::run_study_text(
        r#"
name = "periods"
model = "duffing"
[simulation]
dt = 0.031415926535897934
time_unit = 0.031415926535897934
duration = 3141.592653589793
initial = "rest"
[indicators.lyapunov]
transient = 628.3185307179586
[indicators]
sections = [{ kind = "stroboscopic" }]
[[grid]]
duffing.forcing_amplitude = [0.2, 0.3, 0.4]
"#,
    );
    let cases = kedsweep::output::read::read_table(&out.join("cases"))
        .unwrap()
        .sorted_by("index");
    let period = cases.numbers("period_x").unwrap();
    let labels = cases.texts("label_x").unwrap();
    assert_eq!(period[0], 1.0, "{period:?}");
    assert!(period[1].is_nan(), "chaos has no period: {period:?}");
    assert_eq!(period[2], 1.0, "{period:?}");
    assert_eq!(labels, ["periodic", "chaotic", "periodic"]);
    // Its spectral peaks: the period-1 orbit's strongest line is the forcing, Ω/2π =
    // 0.15915 Hz, within the bin width 1/T (T: the analysed 90 % of 3142 s, 3.5e−4 Hz);
    // the shares are fractions that sum to at most 1.
    let all = batches(&out.join("cases"));
    let index = all[0]
        .column_by_name("index")
        .unwrap()
        .as_primitive::<arrow_array::types::Int64Type>();
    let row = (0..all[0].num_rows())
        .find(|&i| index.value(i) == 0)
        .unwrap();
    let freqs = list(&all[0], "peak_freqs_x_hz", row).unwrap();
    let shares = list(&all[0], "peak_shares_x", row).unwrap();
    assert!(
        (freqs[0] - 1.0 / std::f64::consts::TAU).abs() < 3.6e-4,
        "{freqs:?}"
    );
    assert!(
        freqs.len() <= 3 && freqs.len() == shares.len(),
        "{freqs:?} {shares:?}"
    );
    assert!(
        shares[0] > 0.5 && shares.iter().sum::<f64>() <= 1.0 + 1e-12,
        "{shares:?}"
    );
    // The period-1 section is one point to the tolerance: its later half spreads at most
    // 1e−6 of its size.
    let sections = kedsweep::output::read::read_table(&out.join("sections")).unwrap();
    let ids = sections.texts("case_id").unwrap();
    let (t, x) = (
        sections.numbers("t_s").unwrap(),
        sections.numbers("value").unwrap(),
    );
    let first = &cases.texts("case_id").unwrap()[0];
    let late: Vec<f64> = (0..ids.len())
        .filter(|&i| &ids[i] == first && t[i] > 1900.0)
        .map(|i| x[i])
        .collect();
    let (lo, hi) = late
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
    assert!(
        late.len() > 150 && hi - lo < 1e-6 * hi.abs().max(lo.abs()),
        "{lo} … {hi}"
    );
    // What a per-case sheet draws of it: x alone (y and z are not recorded for the Duffing
    // model), and its stroboscopic section as the Poincaré map.
    let run = kedsweep::output::run::Run::open(&out).unwrap();
    let phases = run.phases(0).unwrap();
    let drawn: Vec<bool> = phases.iter().map(|p| p.recorded()).collect();
    assert_eq!(drawn, [true, false, false]);
    assert_eq!(phases[0].section_kind, Some("stroboscopic"));
    let points = ids.iter().filter(|id| *id == &run.case_ids()[0]).count();
    assert_eq!(phases[0].sections.len(), points);
}

#[test]
fn a_section_after_a_time_keeps_exactly_the_later_points() {
    // The same Duffing run twice: once with every stroboscopic point, once from 300 s on.
    let study = |after: &str| {
        format!(
            "name = \"after\"\nmodel = \"duffing\"\n[simulation]\nduration = 628.3185307179586\n[indicators]\nsections = [{{ kind = \"stroboscopic\"{after} }}]\n[duffing]\nforcing_amplitude = 0.3\n"
        )
    };
    let points = |out: &std::path::Path| -> Vec<(u64, u64)> {
        let t = kedsweep::output::read::read_table(&out.join("sections")).unwrap();
        let (time, x) = (t.numbers("t_s").unwrap(), t.numbers("value").unwrap());
        time.iter()
            .zip(x)
            .map(|(a, b)| (a.to_bits(), b.to_bits()))
            .collect()
    };
    let (_a, all) = common::run_study_text(&study(""));
    let (_b, late) = common::run_study_text(&study(", after = 300.0"));
    let all = points(&all);
    let late = points(&late);
    let expected: Vec<(u64, u64)> = all
        .iter()
        .copied()
        .filter(|(t, _)| f64::from_bits(*t) >= 300.0)
        .collect();
    assert!(
        !late.is_empty() && late.len() < all.len(),
        "{} of {}",
        late.len(),
        all.len()
    );
    assert_eq!(
        late, expected,
        "bit for bit the later points of the full section"
    );
}
