//! Every command's exit code, under the real binary: success (0), bad input
//! (1), a file that cannot be read and an output that cannot be written
//! (3), as `--help` and the README document them.

mod common;

use common::{ejecta, root, text};
use std::path::{Path, PathBuf};

/// Runs `ejecta ARGS` and checks its exit code; the message must contain
/// `says` (a path, a cause).
fn expect(args: &[&str], code: i32, says: &str) -> String {
    let o = ejecta(args);
    let out = text(&o);
    assert_eq!(o.status.code(), Some(code), "ejecta {}:\n{out}", args.join(" "));
    assert!(out.contains(says), "ejecta {}: lacks `{says}`:\n{out}", args.join(" "));
    assert!(!out.contains("panicked"), "{out}");
    out
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// A path that cannot be created: its parent is a regular file (root
/// ignores permissions; ENOTDIR stops everyone).
fn unwritable(dir: &Path) -> PathBuf {
    let file = dir.join("a_file");
    std::fs::write(&file, "not a directory").unwrap();
    file.join("out")
}

/// The quick start to t = 0.1 into `dir`/out, checkpoints in `dir`/ck.
fn sod(dir: &Path) -> (PathBuf, PathBuf) {
    let (out, ck) = (dir.join("out"), dir.join("ck"));
    let args = [
        "run",
        "-q",
        "workflows/quickstart.ej",
        "--output",
        s(&out),
        "--checkpoint-dir",
        s(&ck),
        "--set",
        "run.end_time=0.1",
    ];
    expect(&args, 0, "snapshots in");
    (out, ck)
}

#[test]
fn check_exit_codes() {
    expect(&["check", "workflows/quickstart.ej"], 0, "is valid");
    expect(
        &["check", "tests/data/bad/stray_character.ej"],
        1,
        "stray_character.ej:",
    );
    expect(
        &["check", "no/such/file.ej"],
        3,
        "cannot read workflow no/such/file.ej: No such file",
    );
    expect(
        &["check", "workflows/quickstart.ej", "--set", "run.cfl=-1"],
        1,
        "run.cfl",
    );
}

#[test]
fn run_exit_codes() {
    let dir = tempfile::tempdir().unwrap();
    sod(dir.path());
    expect(
        &["run", "tests/data/bad/negative_density.ej"],
        1,
        "negative_density.ej:",
    );
    expect(&["run", "no/such/file.ej"], 3, "no/such/file.ej");
    let out = unwritable(dir.path());
    let (ck, o3) = (dir.path().join("ck2"), dir.path().join("o3"));
    let args = [
        "run",
        "-q",
        "workflows/quickstart.ej",
        "--output",
        s(&out),
        "--checkpoint-dir",
        s(&ck),
    ];
    expect(&args, 3, &format!("cannot write snapshot {}", out.display()));
    let args = [
        "run",
        "-q",
        "workflows/quickstart.ej",
        "--output",
        s(&o3),
        "--checkpoint-dir",
        s(&out),
    ];
    expect(&args, 3, &out.display().to_string());
    expect(&["run", "workflows/quickstart.ej", "--threads", "0"], 2, "--threads");
}

#[test]
fn resume_exit_codes() {
    let dir = tempfile::tempdir().unwrap();
    let (_, ck) = sod(dir.path());
    expect(
        &["resume", "-q", s(&ck), "--set", "run.end_time=0.15"],
        0,
        "t = 1.5e-1 s",
    );
    expect(
        &["resume", "-q", s(&ck), "--set", "simulation.scheme=ssph"],
        1,
        "simulation.scheme",
    );
    let empty = dir.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    expect(&["resume", s(&empty)], 1, "no checkpoint");
    let out = unwritable(dir.path());
    let args = ["resume", "-q", s(&ck), "--set", "run.end_time=0.2", "--output", s(&out)];
    expect(&args, 3, &format!("cannot write snapshot {}", out.display()));
}

#[test]
fn inspect_exit_codes() {
    let dir = tempfile::tempdir().unwrap();
    let (out, _) = sod(dir.path());
    expect(
        &["inspect", s(&out.join("snapshot_0001.h5"))],
        0,
        "checksums: all verified",
    );
    let text_file = dir.path().join("notes.h5");
    std::fs::write(&text_file, "not HDF5").unwrap();
    expect(&["inspect", s(&text_file)], 1, "notes.h5");
    expect(
        &["inspect", s(&dir.path().join("missing.h5"))],
        3,
        "No such file or directory",
    );
}

#[test]
fn render_exit_codes() {
    let dir = tempfile::tempdir().unwrap();
    let (out, _) = sod(dir.path());
    let snap = out.join("snapshot_0002.h5");
    let png = dir.path().join("a.png");
    expect(&["render", s(&snap), "--out", s(&png)], 0, "wrote");
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    expect(&["render", s(&snap), "--out", s(&png), "--width", "100000"], 2, "8192");
    expect(
        &["render", s(&out.join("snapshot_0002.h5.xdmf")), "--out", s(&png)],
        3,
        ".xdmf",
    );
    let text_file = dir.path().join("notes.h5");
    std::fs::write(&text_file, "not HDF5").unwrap();
    expect(&["render", s(&text_file), "--out", s(&png)], 1, "notes.h5");
    let bad = unwritable(dir.path()).join("a.png");
    expect(
        &["render", s(&snap), "--out", s(&bad)],
        3,
        &format!("cannot write {}", bad.display()),
    );
}

#[test]
fn analyze_exit_codes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("impact");
    let ck = dir.path().join("ck");
    let args = [
        "run",
        "-q",
        "workflows/impacts/al_on_al_rz.ej",
        "--output",
        s(&out),
        "--checkpoint-dir",
        s(&ck),
        "--set",
        "run.end_time=0.02",
        "--set",
        "output.every=0.01",
    ];
    expect(&args, 0, "snapshots in");
    expect(&["analyze", s(&out)], 0, "| P_cc (mean peak pressure");
    crater_against_an_experiment(&out, dir.path());
    // Not an impact scene: the wrong input.
    let (sod_out, _) = sod(&dir.path().join("sod"));
    expect(&["analyze", s(&sod_out)], 1, "projectile");
    expect(
        &["analyze", s(&dir.path().join("missing"))],
        3,
        "No such file or directory",
    );
    // Without its initial snapshot a run cannot be measured.
    let later = dir.path().join("later");
    std::fs::create_dir(&later).unwrap();
    for k in 1..3 {
        let name = format!("snapshot_{k:04}.h5");
        std::fs::copy(out.join(&name), later.join(&name)).unwrap();
    }
    expect(&["analyze", s(&later)], 1, "holds no initial snapshot");
    // A report that cannot be written.
    std::fs::remove_file(out.join("impact_frames.csv")).unwrap();
    std::fs::create_dir_all(out.join("impact_frames.csv/x")).unwrap();
    expect(&["analyze", s(&out)], 3, "impact_frames.csv");
}

/// scripts/crater_experiment.py on an analysed run: each measured point
/// against the run's crater, interpolated between its snapshots, the
/// phase means, and a bad file named with its line.
fn crater_against_an_experiment(out: &Path, dir: &Path) {
    let Some(python) = common::python("crater against an experiment") else {
        return;
    };
    let script = root().join("scripts/crater_experiment.py");
    let compare = |file: &Path| {
        let o = std::process::Command::new(&python)
            .arg(&script)
            .arg(out)
            .arg(file)
            .output()
            .expect("python runs");
        (o.status.code(), text(&o))
    };
    let file = dir.join("shots.csv");
    let shots = "# Test shots.\nquantity,time_s,length_m,phase\nradius,0.015,0.1,growth\ndepth,0.005,0.2,plateau\n\
                 depth,0.5,0.2,plateau\n";
    std::fs::write(&file, shots).unwrap();
    let (code, report) = compare(&file);
    assert_eq!(code, Some(0), "{report}");
    assert!(report.contains("> Test shots."), "{report}");
    assert!(
        report.contains("| depth | plateau | 1 (1 more past the run's end) |"),
        "{report}"
    );
    // The run's radius at 0.015 s, between its snapshots near 0.01 and 0.02 s.
    let frames = std::fs::read_to_string(out.join("impact_frames.csv")).unwrap();
    let column = |k: usize| -> Vec<f64> {
        frames
            .lines()
            .skip(1)
            .map(|l| l.split(',').nth(k).unwrap().parse().unwrap())
            .collect()
    };
    let (t, r) = (column(0), column(6));
    let expected = r[1] + (r[2] - r[1]) * (0.015 - t[1]) / (t[2] - t[1]);
    let points = std::fs::read_to_string(out.join("impact_experiment.csv")).unwrap();
    let row: Vec<&str> = points.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(row[..4], ["radius", "growth", "0.015", "0.1"]);
    let simulated: f64 = row[4].parse().unwrap();
    assert_eq!(simulated, expected, "{row:?} {t:?} {r:?}");
    assert_eq!(points.lines().nth(3).unwrap(), "depth,plateau,0.5,0.2,");
    assert!(out.join("impact_crater_experiment.png").exists());
    std::fs::write(
        &file,
        "quantity,time_s,length_m,phase\nradius,0.015,0.1,growth\nrim,1,1,-\n",
    )
    .unwrap();
    let (code, report) = compare(&file);
    assert_eq!(code, Some(1), "{report}");
    let bad = format!("{}:3: the quantity `rim`", file.display());
    assert!(report.contains(&bad), "{report}");
}

/// A one-member Sod campaign (and study plan) that runs in a fraction of
/// a second.
fn tiny_campaign(dir: &Path, name: &str) -> PathBuf {
    let file = dir.join(format!("{name}.ejc"));
    let workflow = root().join("workflows/verification/sod_1d.ej");
    std::fs::write(
        &file,
        format!(
            "campaign \"{name}\" {{\n  workflow \"{}\"\n  measure sod_1d\n  set \"output.every=0.2\"\n  \
             set \"body.left.lattice.spacing=1/200\"\n  set \"body.right.lattice.spacing=1/25\"\n  \
             sweep \"simulation.scheme\" {{ values [disph] }}\n}}\n",
            workflow.display()
        ),
    )
    .unwrap();
    file
}

#[test]
fn campaign_exit_codes() {
    let dir = tempfile::tempdir().unwrap();
    let file = tiny_campaign(dir.path(), "tiny");
    let out = dir.path().join("runs");
    expect(&["campaign", s(&file), "--output", s(&out)], 0, "1 members, 0 failed");
    let bad = dir.path().join("bad.ejc");
    std::fs::write(&bad, "campaign \"bad\" {\n  workflow 12\n}\n").unwrap();
    expect(&["campaign", s(&bad)], 1, "bad.ejc:2:");
    expect(
        &["campaign", s(&dir.path().join("missing.ejc"))],
        3,
        "cannot read campaign",
    );
    let nowhere = unwritable(dir.path());
    expect(
        &["campaign", s(&file), "--output", s(&nowhere)],
        3,
        &nowhere.display().to_string(),
    );
    expect(&["campaign", s(&file), "--jobs", "0"], 2, "--jobs");
}

#[test]
fn study_exit_codes() {
    let dir = tempfile::tempdir().unwrap();
    let plan = dir.path().join("plan");
    std::fs::create_dir(&plan).unwrap();
    tiny_campaign(&plan, "sod_1d");
    let (out, report) = (dir.path().join("runs"), dir.path().join("report"));
    let args = ["study", "--plan", s(&plan), "--output", s(&out), "--report", s(&report)];
    expect(&args, 0, "1 runs, 0 failed");
    let md = std::fs::read_to_string(report.join("speed-accuracy.md")).unwrap();
    let provenance = md
        .lines()
        .find(|l| l.starts_with("Provenance: revision "))
        .expect("a provenance line");
    assert!(
        provenance.contains(" cores (") && provenance.contains("command: `ejecta study --plan"),
        "{provenance}"
    );
    let empty = dir.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    expect(
        &["study", "--plan", s(&empty), "--output", s(&out)],
        1,
        "holds no campaign files",
    );
    expect(
        &["study", "--plan", s(&dir.path().join("missing"))],
        3,
        "cannot read the study plan",
    );
    let nowhere = unwritable(dir.path());
    let args = [
        "study",
        "--plan",
        s(&plan),
        "--output",
        s(&out),
        "--report",
        s(&nowhere),
    ];
    expect(&args, 3, &nowhere.display().to_string());
}
