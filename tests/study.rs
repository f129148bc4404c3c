//! `ejecta study --quick`: the shipped accuracy campaigns run, every
//! member is measured, and the report's numbers hold what the problems'
//! exact answers and the verification suite say they must. Started again
//! on the same directory, the study reruns nothing and reports the same.

mod common;

use common::{ejecta, text};
use std::collections::HashMap;
use std::path::Path;

/// `speed-accuracy.csv`, one map per row.
fn rows(path: &Path) -> Vec<HashMap<String, String>> {
    let csv = std::fs::read_to_string(path).expect("the study wrote its CSV");
    let mut lines = csv.lines();
    let header: Vec<String> = lines.next().expect("a header").split(',').map(str::to_string).collect();
    lines
        .map(|l| {
            // Quoted fields hold no commas that matter here except settings.
            let mut fields = Vec::new();
            let mut cur = String::new();
            let mut quoted = false;
            for c in l.chars() {
                match c {
                    '"' => quoted = !quoted,
                    ',' if !quoted => fields.push(std::mem::take(&mut cur)),
                    _ => cur.push(c),
                }
            }
            fields.push(cur);
            header.iter().cloned().zip(fields).collect()
        })
        .collect()
}

fn num(r: &HashMap<String, String>, k: &str) -> f64 {
    r[k].parse().unwrap_or(f64::NAN)
}

#[test]
fn the_quick_study_measures_every_problem_and_marks_the_pareto_front() {
    let dir = tempfile::tempdir().expect("temporary directory");
    let (runs, report) = (dir.path().join("runs"), dir.path().join("report"));
    let args = [
        "-q",
        "study",
        "--quick",
        "--jobs",
        "2",
        "--output",
        runs.to_str().expect("utf-8"),
        "--report",
        report.to_str().expect("utf-8"),
    ];
    let o = ejecta(&args);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let csv_path = report.join("speed-accuracy.csv");
    let table = rows(&csv_path);
    let problems = [
        "sod_1d",
        "sedov_2d",
        "square_2d",
        "kelvin_helmholtz",
        "hugoniot_al",
        "impact_al_rz",
    ];
    for p in problems {
        let n = table.iter().filter(|r| r["problem"] == p).count();
        assert_eq!(n, 4, "{p}: 2 schemes x 2 resolutions in the quick plan");
        let png = std::fs::read(report.join("speed-accuracy").join(format!("{p}.png"))).expect("a plot");
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{p}: the plot is a PNG");
    }
    assert!(table.iter().all(|r| r["failed"].is_empty()), "no run fails");

    // The Pareto marks mean what they say: a marked run is beaten by none,
    // an unmarked one with an error by some run of its problem.
    for r in &table {
        let (c, e) = (num(r, "cpu_seconds"), num(r, "error"));
        let beaten = table.iter().any(|q| {
            q["problem"] == r["problem"]
                && num(q, "cpu_seconds") <= c
                && num(q, "error") <= e
                && (num(q, "cpu_seconds") < c || num(q, "error") < e)
        });
        if e.is_finite() {
            assert_eq!(r["pareto"] == "1", !beaten, "{}/{}", r["problem"], r["member"]);
        }
    }

    // The errors against the problems' answers.
    let of = |problem: &str, settings: &str| {
        let r = table
            .iter()
            .find(|r| r["problem"] == problem && r["settings"] == settings)
            .unwrap_or_else(|| panic!("{problem}: no row {settings}"));
        num(r, "error")
    };
    for s in ["ssph", "disph"] {
        let coarse = of(
            "sod_1d",
            &format!("scheme {s}, kernel wendland_c4, cfl 0.3, resolution 400"),
        );
        let fine = of(
            "sod_1d",
            &format!("scheme {s}, kernel wendland_c4, cfl 0.3, resolution 800"),
        );
        // Shock capturing converges at first order in L1 (measured 0.93 / 0.98).
        let order = (coarse / fine).log2();
        assert!(
            fine < 0.0055 && (0.7..1.3).contains(&order),
            "{s}: sod L1 {coarse} -> {fine}"
        );
        let blast = of(
            "sedov_2d",
            &format!("scheme {s}, kernel wendland_c2, neighbours 20, resolution 100"),
        );
        assert!(blast < 0.04, "{s}: sedov radius error {blast}");
        let plateau = of(
            "hugoniot_al",
            &format!("scheme {s}, kernel cubic_spline, cfl 0.3, resolution 100"),
        );
        assert!(plateau < 0.01, "{s}: Hugoniot plateau error {plateau}");
        let kh = of(
            "kelvin_helmholtz",
            &format!("scheme {s}, kernel wendland_c4, neighbours 60, resolution 64"),
        );
        assert!(kh < 0.6, "{s}: KH growth rate {kh} below linear theory");
    }
    // DISPH keeps the contact's pressure uniform; SSPH does not (measured
    // 0.032 against 0.125 at 32).
    for res in [16, 32] {
        let d = of(
            "square_2d",
            &format!("scheme disph, kernel wendland_c2, resolution {res}"),
        );
        let s = of(
            "square_2d",
            &format!("scheme ssph, kernel wendland_c2, resolution {res}"),
        );
        assert!(d < 0.5 * s, "square at {res}: disph {d} vs ssph {s}");
    }
    // The impact's reference is the finest run; the coarse runs differ from
    // it by about the benchmark's own spread (measured 0.14 / 0.17).
    let impact: Vec<&HashMap<String, String>> = table.iter().filter(|r| r["problem"] == "impact_al_rz").collect();
    assert_eq!(impact.iter().filter(|r| r["reference"] == "1").count(), 1);
    let reference = impact.iter().find(|r| r["reference"] == "1").expect("one");
    assert!(
        reference["settings"].ends_with("resolution 10"),
        "{}",
        reference["settings"]
    );
    for r in impact.iter().filter(|r| r["settings"].ends_with("resolution 5")) {
        assert!(num(r, "error") < 0.3, "{}: {}", r["settings"], r["error"]);
    }
    let md = std::fs::read_to_string(report.join("speed-accuracy.md")).expect("the report");
    for p in problems {
        assert!(md.contains(&format!("## {p} (")), "the report has a section for {p}");
    }
    assert!(
        md.contains("disph matches ssph's best error"),
        "the square's recommendation"
    );

    // Started again, the study reruns nothing: the same table, bit for bit.
    let before = std::fs::read(&csv_path).expect("csv");
    let o = ejecta(&args);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_eq!(std::fs::read(&csv_path).expect("csv"), before);
}

#[test]
fn a_study_campaign_without_a_measure_is_refused() {
    let dir = tempfile::tempdir().expect("temporary directory");
    let plan = dir.path().join("plan");
    std::fs::create_dir(&plan).expect("plan dir");
    let workflow = common::root().join("workflows/verification/sod_1d.ej");
    std::fs::write(
        plan.join("a.ejc"),
        format!(
            "campaign \"a\" {{\n  workflow \"{}\"\n  sweep \"simulation.scheme\" {{ values [ssph] }}\n}}\n",
            workflow.display()
        ),
    )
    .expect("write");
    let o = ejecta(&[
        "study",
        "--plan",
        plan.to_str().expect("utf-8"),
        "--output",
        dir.path().join("runs").to_str().expect("utf-8"),
        "--report",
        dir.path().join("report").to_str().expect("utf-8"),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        text(&o).contains("a study campaign needs `measure PROBLEM`"),
        "{}",
        text(&o)
    );
    assert!(!dir.path().join("runs").exists(), "nothing ran");
}
