//! `kedsweep figures`: the nine paper figures and REPRODUCTION.md from a paper-like run,
//! per-case sheets, and the errors for runs it cannot use.

mod common;

use std::path::{Path, PathBuf};

use common::{kedsweep, run_study};

/// studies/paper.toml (or another paper study) shortened to `duration` s, written to `dir`.
fn short_study(dir: &Path, source: &str, duration: f64) -> PathBuf {
    let text = std::fs::read_to_string(source).expect("the study file is readable");
    let mut changed = 0;
    let text: String = text
        .lines()
        .map(|line| {
            if line.starts_with("duration = ") {
                changed += 1;
                format!("duration = {duration}")
            } else {
                line.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    assert_eq!(changed, 1, "{source} has one `duration =` line");
    let path = dir.join("study.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// The decoded RGB pixels of a PNG (indexed or RGB) and its size.
fn decode(path: &Path) -> (u32, u32, Vec<[u8; 3]>) {
    let mut decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
    decoder.set_transformations(png::Transformations::EXPAND);
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    let pixels = buf[..info.buffer_size()]
        .chunks_exact(channels)
        .map(|p| [p[0], p[1], p[2]])
        .collect();
    (info.width, info.height, pixels)
}

#[test]
fn figures_draws_the_nine_paper_figures_with_both_variants_and_the_report() {
    let dir = tempfile::tempdir().unwrap();
    // 0.05 s: enough for a phase curve in every panel; the figures need the 18 cases.
    let study = short_study(dir.path(), "studies/paper.toml", 0.05);
    let out = dir.path().join("out");
    run_study(&study, &out);
    let (code, stdout, err) = kedsweep(&["figures", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    for n in 3..=11 {
        let png = out.join(format!("figures/fig{n:02}.png"));
        assert!(stdout.contains(&png.display().to_string()), "{stdout}");
        let (w, h, pixels) = decode(&png);
        assert_eq!(
            (w, h),
            (1800, 70 + 2 * 560),
            "Fig. {n}: two rows of three panels"
        );
        // Both variants drawn: each colour (blue, vermilion; src/figures/phase.rs) covers
        // more than a title's worth of pixels, and the section dots (black) are there.
        let count = |c: [u8; 3]| pixels.iter().filter(|&&p| p == c).count();
        for colour in [[0, 114, 178], [213, 94, 0]] {
            assert!(
                count(colour) > 2000,
                "Fig. {n}: {colour:?} on {} pixels",
                count(colour)
            );
        }
        assert!(
            count([0, 0, 0]) > 1000,
            "Fig. {n}: black text, axes and dots"
        );
    }
    let report = std::fs::read_to_string(out.join("REPRODUCTION.md")).unwrap();
    for n in 3..=11 {
        assert!(
            report.contains(&format!("## Fig. {n} — ")),
            "Fig. {n} section"
        );
        assert!(
            report.contains(&format!("](figures/fig{n:02}.png)")),
            "Fig. {n} image link"
        );
    }
    // The findings say only what the run computed: the exponent sentence follows the
    // counts of the run's own line, and the lowest modes are the run's.
    let line = report
        .lines()
        .find(|l| l.starts_with("- from rest: ") && l.contains("tangent λ₁"))
        .expect("the run's findings line");
    let count = |after: &str, before: &str| -> usize {
        let tail = &line[line.find(after).unwrap() + after.len()..];
        let head = &tail[..tail.find(before).unwrap()];
        head.trim().rsplit(' ').next().unwrap().parse().unwrap()
    };
    let (positive, outside) = (
        count("1/s,", "of them positive"),
        count("positive (", "of those outside"),
    );
    let expected = match (positive, positive - outside) {
        (0, _) => "No case of these runs has a positive exponent.",
        (_, 0) => "Cases outside the model's validity are the only ones with positive exponents.",
        _ => "inside the validity have positive exponents.",
    };
    assert!(
        report.contains(expected),
        "{positive} positive, {outside} outside: {report}"
    );
    assert!(
        line.contains("The lowest natural frequency (K_L at t = 0) is"),
        "{line}"
    );

    // Every claim row of the summary carries a verdict.
    let summary: Vec<&str> = report
        .lines()
        .skip_while(|l| !l.starts_with("## Summary"))
        .take_while(|l| !l.starts_with("## Fig."))
        .filter(|l| l.starts_with("| ") && !l.starts_with("| Fig."))
        .collect();
    assert_eq!(summary.len(), 28, "the nine figures make 28 claims");
    for line in summary {
        assert!(
            ["agrees", "disagrees", "not decidable"]
                .iter()
                .any(|v| line.ends_with(&format!("| {v} |"))),
            "{line}"
        );
    }

    // A per-case sheet by index, into another directory.
    let sheets = dir.path().join("sheets");
    let (code, stdout, err) = kedsweep(&[
        "figures",
        out.to_str().unwrap(),
        "--case",
        "7",
        "--figures",
        sheets.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let sheet = sheets.join("case-7-eq21-steel-d0.040-m36.64.png");
    assert!(stdout.contains(&sheet.display().to_string()), "{stdout}");
    assert_eq!(decode(&sheet).1, 70 + 560, "one row");

    // An unknown case: exit 2, named, nothing drawn.
    let (code, _, err) = kedsweep(&["figures", out.to_str().unwrap(), "--case", "99"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("--case 99") && err.contains("18 cases"),
        "{err}"
    );
}

#[test]
fn figures_refuses_a_run_without_the_paper_cases_and_a_directory_that_is_no_run() {
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("one.toml");
    std::fs::write(
        &study,
        "name = \"one\"\nmodel = \"4-ups-upu\"\n[simulation]\nduration = 0.01\n[mechanism]\ndiameter = 0.03\n",
    )
    .unwrap();
    let out = dir.path().join("out");
    run_study(&study, &out);
    let (code, _, err) = kedsweep(&["figures", out.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(
        err.contains("none of the paper's figure cases") && err.contains("--case"),
        "{err}"
    );
    assert!(!out.join("REPRODUCTION.md").exists());
    // The same run gives a per-case sheet.
    let (code, _, err) = kedsweep(&["figures", out.to_str().unwrap(), "--case", "0"]);
    assert_eq!(code, 0, "{err}");

    let (code, _, err) = kedsweep(&["figures", dir.path().to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("not a finished kedsweep run"), "{err}");
}
