//! The `ejecta` binary against the shipped workflows and the corpus of
//! broken inputs in tests/data/bad/.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn ejecta(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ejecta"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the binary runs")
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn workflows(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("workflows/ exists") {
        let p = entry.expect("readable").path();
        if p.is_dir() {
            workflows(&p, out);
        } else if p.extension().is_some_and(|e| e == "ej") {
            out.push(p);
        }
    }
}

#[test]
fn every_shipped_workflow_passes_check() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    workflows(&root.join("workflows"), &mut files);
    assert!(files.iter().any(|f| f.ends_with("quickstart.ej")));
    for f in files {
        let o = ejecta(&["check", f.to_str().expect("utf-8 path")]);
        assert_eq!(o.status.code(), Some(0), "{}:\n{}", f.display(), text(&o));
        assert!(text(&o).contains("is valid"));
    }
}

#[test]
fn every_broken_input_fails_with_a_located_helpful_error() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bad");
    let expectations = std::fs::read_to_string(dir.join("EXPECTATIONS")).expect("EXPECTATIONS exists");
    let mut checked = 0;
    for line in expectations
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
    {
        let (file, expect) = line.split_once(": ").expect("`file: substring` lines");
        let rel = format!("tests/data/bad/{file}");
        let o = ejecta(&["check", &rel]);
        let out = text(&o);
        assert_eq!(o.status.code(), Some(1), "{file} must fail with exit 1:\n{out}");
        assert!(!out.contains("panicked"), "{file} panicked:\n{out}");
        let located = out.lines().any(|l| {
            l.strip_prefix(&format!("{rel}:"))
                .and_then(|rest| rest.split_once(": error: "))
                .is_some_and(|(pos, _)| {
                    let mut parts = pos.split(':');
                    let ok = |p: Option<&str>| p.is_some_and(|n| n.parse::<usize>().is_ok_and(|n| n >= 1));
                    ok(parts.next()) && ok(parts.next()) && parts.next().is_none()
                })
        });
        assert!(located, "{file}: no FILE:LINE:COL location:\n{out}");
        assert!(out.contains(expect), "{file}: report lacks `{expect}`:\n{out}");
        checked += 1;
    }
    let on_disk = std::fs::read_dir(&dir)
        .unwrap()
        .filter(|e| e.as_ref().unwrap().path().extension().is_some_and(|x| x == "ej"))
        .count();
    assert_eq!(checked, on_disk, "every file in tests/data/bad has an expectation");
    assert!(checked >= 25);
}

#[test]
fn overrides_are_checked_like_the_file() {
    let q = "workflows/quickstart.ej";
    let o = ejecta(&[
        "check",
        "--resolved",
        q,
        "--set",
        "simulation.scheme=ssph",
        "--set",
        "body.left.density=2.0",
        "--set",
        "run.end_time=100 ms",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let ron = String::from_utf8_lossy(&o.stdout);
    let config = ejecta::config::Config::from_ron(&ron).expect("resolved RON parses back");
    assert_eq!(
        config.scheme,
        ejecta::config::Scheme::Ssph {
            density: ejecta::config::SsphDensity::Summation
        }
    );
    assert_eq!(config.bodies[0].density, ejecta::config::Profile::Uniform(2.0));
    assert!((config.run.end_time - 0.1).abs() < 1e-15);

    // An override replaces the key it excludes instead of conflicting with it.
    let o = ejecta(&[
        "check",
        "--resolved",
        q,
        "--set",
        "output.every_steps=7",
        "--set",
        "body.left.internal_energy=2.5",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let config = ejecta::config::Config::from_ron(&String::from_utf8_lossy(&o.stdout)).expect("parses");
    assert_eq!(config.output.cadence, ejecta::config::OutputCadence::Steps(7));

    let cases: &[(&str, &str)] = &[
        ("body.left.densty=2.0", "did you mean `density`?"),
        ("run.end_time=5 km/s", "`end_time` expects a time, found a velocity"),
        ("body.middle.density=1", "no body named `middle`"),
        ("run.end_time", "PATH=VALUE"),
        ("simulation.kernel=cubic_splin", "did you mean `cubic_spline`?"),
        ("sim.scheme=ssph", "did you mean `simulation`?"),
        ("run.cfl=", "no value"),
        ("run.cfl=0.1 0.2", "unexpected text after the value"),
        (
            "simulation.scheme=ssph { density continuity }",
            "then `simulation.scheme.density=continuity`",
        ),
    ];
    for (set, expect) in cases {
        let o = ejecta(&["check", q, "--set", set]);
        let out = text(&o);
        assert_eq!(o.status.code(), Some(1), "--set {set}:\n{out}");
        assert!(out.contains(expect), "--set {set}: report lacks `{expect}`:\n{out}");
        assert!(out.contains("--set "), "--set {set}: the override is named:\n{out}");
    }
}

#[test]
fn exit_codes_follow_the_documented_contract() {
    assert_eq!(ejecta(&["frobnicate"]).status.code(), Some(2));
    assert_eq!(ejecta(&["check"]).status.code(), Some(2));
    let missing = ejecta(&["check", "no/such/file.ej"]);
    assert_eq!(missing.status.code(), Some(3), "a file that cannot be read");
    assert!(text(&missing).contains("no/such/file.ej"));
    let help = ejecta(&["--help"]);
    assert_eq!(help.status.code(), Some(0));
    for code in [
        "0  success",
        "1  invalid input",
        "2  usage error",
        "3  failure",
        "4  the run stopped early",
    ] {
        assert!(text(&help).contains(code), "--help documents `{code}`");
    }
}

/// Under `mpirun -n 2` a run is refused on every rank (exit 2) before it
/// writes anything, instead of running two copies into the same files;
/// `mpirun -n 1` runs. Where no launcher is installed, the variable MPICH's
/// launcher sets stands in for it.
#[test]
fn several_mpi_ranks_are_refused_and_one_runs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let checkpoints = dir.path().join("checkpoints");
    let bin = env!("CARGO_BIN_EXE_ejecta");
    let args = [
        "run",
        "-q",
        "workflows/quickstart.ej",
        "--output",
        out.to_str().unwrap(),
        "--checkpoint-dir",
        checkpoints.to_str().unwrap(),
        "--set",
        "run.end_time=0.01",
    ];
    let have_mpirun = Command::new("mpirun")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    let launch = |ranks: &str| {
        let mut c = if have_mpirun {
            let mut c = Command::new("mpirun");
            c.args(["-n", ranks, bin]);
            c
        } else {
            let mut c = Command::new(bin);
            c.env("PMI_SIZE", ranks);
            c
        };
        c.args(args).current_dir(env!("CARGO_MANIFEST_DIR")).output().unwrap()
    };
    let o = launch("2");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_ne!(o.status.code(), Some(0), "{err}");
    let processes = if have_mpirun { 2 } else { 1 };
    assert_eq!(err.matches("is one of 2 MPI ranks").count(), processes, "{err}");
    assert!(!out.exists(), "a refused run wrote {}", out.display());
    let o = launch("1");
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("snapshot_0000.h5").exists());
}
