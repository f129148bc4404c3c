//! Shared helpers of the integration tests: run the `ejecta` binary on a
//! workflow and read what it wrote.
#![allow(dead_code)]

use ejecta::io::{read_snapshot, Snapshot};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The analysis environment's Python (scripts/python-env.sh makes it), or
/// None with a note when it is missing; EJECTA_REQUIRE_PYTHON=1 (set by
/// scripts/test.sh) turns its absence into a failure.
pub fn python(check: &str) -> Option<PathBuf> {
    let python = root().join(".venv/bin/python");
    if python.exists() {
        return Some(python);
    }
    assert!(
        std::env::var_os("EJECTA_REQUIRE_PYTHON").is_none(),
        "EJECTA_REQUIRE_PYTHON is set but .venv is missing"
    );
    println!("note: no .venv (scripts/python-env.sh creates it); {check} skipped");
    None
}

pub fn ejecta(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ejecta"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("the binary runs")
}

pub fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Runs `workflow` with overrides into a fresh directory (snapshots in
/// `out`, checkpoints in `checkpoints` beside it), whatever the outcome.
pub fn launch(workflow: &str, sets: &[&str], extra: &[&str]) -> (tempfile::TempDir, PathBuf, Output) {
    let dir = tempfile::tempdir().expect("temporary directory");
    let out = dir.path().join("out");
    let checkpoints = dir.path().join("checkpoints");
    let mut args = vec![
        "run",
        "-q",
        workflow,
        "--output",
        out.to_str().expect("utf-8"),
        "--checkpoint-dir",
        checkpoints.to_str().expect("utf-8"),
    ];
    for s in sets {
        args.push("--set");
        args.push(s);
    }
    args.extend_from_slice(extra);
    let o = ejecta(&args);
    (dir, out, o)
}

/// `launch` that must succeed; returns the snapshot directory.
pub fn run(workflow: &str, sets: &[&str], extra: &[&str]) -> (tempfile::TempDir, PathBuf) {
    let (dir, out, o) = launch(workflow, sets, extra);
    assert_eq!(
        o.status.code(),
        Some(0),
        "ejecta run {workflow} {sets:?} failed:\n{}",
        text(&o)
    );
    (dir, out)
}

pub fn snapshot(dir: &Path, index: u32) -> Snapshot {
    read_snapshot(&dir.join(format!("snapshot_{index:04}.h5"))).expect("snapshot reads")
}

pub fn f64s<'a>(s: &'a Snapshot, name: &str) -> &'a [f64] {
    s.f64_field(name).unwrap_or_else(|| panic!("snapshot has {name}")).0
}

/// Component `axis` of an N×3 dataset.
pub fn column(s: &Snapshot, name: &str, axis: usize) -> Vec<f64> {
    f64s(s, name).chunks(3).map(|c| c[axis]).collect()
}

/// The snapshot file names in `dir`, sorted.
pub fn snapshot_files(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("output exists")
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.starts_with("snapshot_") && n.ends_with(".h5"))
        .collect();
    names.sort();
    names
}

pub fn snapshots(dir: &Path) -> usize {
    std::fs::read_dir(dir)
        .expect("output exists")
        .filter(|e| e.as_ref().expect("entry").path().extension().is_some_and(|x| x == "h5"))
        .count()
}

/// The `key value` figures of `--stats` on a run's stdout.
pub fn stats(o: &Output) -> std::collections::HashMap<String, f64> {
    String::from_utf8_lossy(&o.stdout)
        .lines()
        .filter_map(|l| {
            let (k, v) = l.split_once(' ')?;
            Some((k.to_string(), v.parse().ok()?))
        })
        .collect()
}

/// `run` with `--stats`: also returns the run's figures.
pub fn run_stats(
    workflow: &str,
    sets: &[&str],
) -> (tempfile::TempDir, PathBuf, std::collections::HashMap<String, f64>) {
    let (dir, out, o) = launch(workflow, sets, &["--stats"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "ejecta run {workflow} {sets:?} failed:\n{}",
        text(&o)
    );
    let figures = stats(&o);
    (dir, out, figures)
}

/// The library's aluminium with negative pressures kept: the Tillotson set
/// the Hugoniot references are computed with.
pub fn aluminium() -> ejecta::eos::Tillotson {
    ejecta::materials::preset("aluminium")
        .expect("in the library")
        .tillotson(ejecta::eos::Tension::Allow, 0.0)
}

/// Copies the files of `from` into `to` (created if missing).
pub fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        if e.file_type().unwrap().is_file() {
            std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
}

/// Flips one bit of the byte at `offset` of the file at `path`.
pub fn flip_byte(path: &Path, offset: u64) {
    use std::io::{Read, Seek, SeekFrom, Write};
    let mut f = std::fs::OpenOptions::new().read(true).write(true).open(path).unwrap();
    f.seek(SeekFrom::Start(offset)).unwrap();
    let mut b = [0u8; 1];
    f.read_exact(&mut b).unwrap();
    f.seek(SeekFrom::Start(offset)).unwrap();
    f.write_all(&[b[0] ^ 0x40]).unwrap();
}

/// `ejecta ARGS` in the background, its output kept.
pub fn spawn_piped(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_ejecta"))
        .args(args)
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("ejecta starts")
}

/// Waits for `child` at most `secs` seconds; a process still running then
/// is killed and the test fails (a hang).
pub fn wait_within(mut child: Child, secs: u64) -> std::process::Output {
    let deadline = Instant::now() + Duration::from_secs(secs);
    while child.try_wait().unwrap().is_none() {
        if Instant::now() > deadline {
            child.kill().unwrap();
            let o = child.wait_with_output().unwrap();
            panic!("still running after {secs} s:\n{}", text(&o));
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}
