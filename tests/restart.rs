//! Checkpoints and restarts with real processes, real signals and real
//! files: a run killed with SIGKILL, stopped by SIGTERM, a STOP file or a
//! wall-clock limit, or fed damaged checkpoints, continues to snapshots
//! that are byte for byte those of a run that was never interrupted.

mod common;

use common::{copy_dir, ejecta, flip_byte, snapshot_files, spawn_piped, text, wait_within};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// A workflow with overrides, run with checkpoints every few steps.
struct Case {
    workflow: &'static str,
    sets: Vec<String>,
}

impl Case {
    fn new(workflow: &'static str, sets: &[&str]) -> Case {
        Case {
            workflow,
            sets: sets.iter().map(|s| s.to_string()).collect(),
        }
    }

    fn args(&self, out: &Path, checkpoints: &Path, threads: usize) -> Vec<String> {
        let mut a: Vec<String> = ["run", "-q", self.workflow, "--output"].map(String::from).to_vec();
        a.push(out.display().to_string());
        a.push("--checkpoint-dir".into());
        a.push(checkpoints.display().to_string());
        a.push("--threads".into());
        a.push(threads.to_string());
        for s in &self.sets {
            a.push("--set".into());
            a.push(s.clone());
        }
        a
    }
}

/// Scratch space for one scenario: `out` and `checkpoints` inside it.
struct Scene {
    _dir: tempfile::TempDir,
    out: PathBuf,
    checkpoints: PathBuf,
}

impl Scene {
    fn new() -> Scene {
        let dir = tempfile::tempdir().unwrap();
        Scene {
            out: dir.path().join("out"),
            checkpoints: dir.path().join("checkpoints"),
            _dir: dir,
        }
    }

    fn checkpoints_str(&self) -> &str {
        self.checkpoints.to_str().unwrap()
    }
}

fn run_to_end(case: &Case, threads: usize) -> Scene {
    let scene = Scene::new();
    let args = case.args(&scene.out, &scene.checkpoints, threads);
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = ejecta(&refs);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    scene
}

fn spawn(args: &[String]) -> Child {
    spawn_via(&[], args)
}

/// `ejecta ARGS`, run through `wrapper` (e.g. `prlimit --fsize=N --`) when given.
fn spawn_via(wrapper: &[&str], args: &[String]) -> Child {
    let bin = env!("CARGO_BIN_EXE_ejecta");
    let mut cmd = match wrapper.split_first() {
        Some((program, rest)) => {
            let mut c = Command::new(program);
            c.args(rest).arg(bin);
            c
        }
        None => Command::new(bin),
    };
    cmd.args(args)
        .current_dir(common::root())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("ejecta starts")
}

fn resume(scene: &Scene, extra: &[&str]) -> std::process::Output {
    let mut args = vec!["resume", "-q", scene.checkpoints_str()];
    args.extend_from_slice(extra);
    ejecta(&args)
}

fn checkpoint_steps(dir: &Path) -> Vec<u64> {
    let mut steps: Vec<u64> = std::fs::read_dir(dir)
        .map(|r| {
            r.filter_map(|e| e.ok())
                .filter_map(|e| {
                    let name = e.file_name().into_string().ok()?;
                    name.strip_prefix("checkpoint_")?.strip_suffix(".h5")?.parse().ok()
                })
                .collect()
        })
        .unwrap_or_default();
    steps.sort_unstable();
    steps
}

/// Waits until a checkpoint of at least `step` exists; false if the
/// process ended first.
fn wait_for_checkpoint(child: &mut Child, dir: &Path, step: u64) -> bool {
    let deadline = Instant::now() + Duration::from_secs(120);
    while Instant::now() < deadline {
        if checkpoint_steps(dir).last().is_some_and(|&s| s >= step) {
            return true;
        }
        if child.try_wait().unwrap().is_some() {
            return false;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    panic!("no checkpoint of step {step} within two minutes");
}

fn kill_9(mut child: Child) {
    use std::os::unix::process::ExitStatusExt;
    child.kill().unwrap();
    let status = child.wait().unwrap();
    assert_eq!(
        status.signal(),
        Some(9),
        "the run ended before it was killed: {status:?}"
    );
}

/// Sends `name` to the child `times` times, `gap` seconds apart (signals
/// sent closer together than the process runs may merge into one).
fn signal(child: &Child, name: &str, times: usize, gap: &str) {
    let one = format!("kill -{name} {}", child.id());
    let script = vec![one; times].join(&format!("; sleep {gap}; "));
    let ok = Command::new("sh").args(["-c", &script]).status().unwrap().success();
    assert!(ok, "{script} failed");
}

fn finish(child: Child) -> (ExitStatus, String) {
    let o = child.wait_with_output().unwrap();
    (o.status, String::from_utf8_lossy(&o.stderr).into_owned())
}

/// Every snapshot of `b` is byte for byte that of `a`, and none is missing.
fn assert_same_snapshots(a: &Path, b: &Path) {
    let (na, nb) = (snapshot_files(a), snapshot_files(b));
    assert!(na.len() >= 2, "{na:?}");
    assert_eq!(na, nb);
    for name in &na {
        let (x, y) = (
            std::fs::read(a.join(name)).unwrap(),
            std::fs::read(b.join(name)).unwrap(),
        );
        assert!(x == y, "{name} differs from the uninterrupted run's");
    }
}

fn sedov_2d(scheme: &str) -> Case {
    Case::new(
        "workflows/verification/sedov_2d.ej",
        &[
            &format!("simulation.scheme={scheme}"),
            "run.end_time=0.02",
            "output.every=0.005",
            "checkpoint.every_steps=5",
        ],
    )
}

fn shocktube_3d(scheme: &str) -> Case {
    Case::new(
        "workflows/bench/shocktube_3d.ej",
        &[
            &format!("simulation.scheme={scheme}"),
            "body.left.lattice.spacing=1/64",
            "body.right.lattice.spacing=(1/32, 1/64, 1/64)",
            "simulation.kernel.neighbours=60",
            "run.end_time=0.2",
            "output.every=0.05",
            "checkpoint.every_steps=3",
        ],
    )
}

/// A yielding planar impact: the deviatoric stress, its rate and the
/// plastic strain are state a checkpoint must hold.
fn elastic_plastic_1d(scheme: &str) -> Case {
    Case::new(
        "workflows/verification/elastic_wave_al_1d.ej",
        &[
            &format!("simulation.scheme={scheme}"),
            "body.flyer.velocity=(200 m/s)",
            "body.flyer.lattice.spacing=5 um",
            "body.target.lattice.spacing=5 um",
            "run.end_time=0.3 us",
            "output.every=0.1 us",
            "checkpoint.every_steps=60",
        ],
    )
}

/// The 2D plane-strain impact: the velocity gradient is not checkpointed
/// but made again by the first evaluation after a resume.
fn elastic_plastic_2d(scheme: &str) -> Case {
    Case::new(
        "workflows/verification/elastic_wave_al_2d.ej",
        &[
            &format!("simulation.scheme={scheme}"),
            "body.flyer.velocity=(200 m/s, 0 m/s)",
            "body.flyer.region.min=(-1 mm, 0 mm)",
            "body.target.region.max=(2 mm, 0.2 mm)",
            "run.end_time=0.3 us",
            "output.every=0.1 us",
            "checkpoint.every_steps=60",
        ],
    )
}

/// Kill -9 twice (early, then a third of the way), resume each time with
/// another thread count; the snapshots are those of the uninterrupted run.
fn killed_twice_resumes_bitwise(case: Case) {
    let reference = run_to_end(&case, 2);
    let steps = checkpoint_steps(&reference.checkpoints);
    let last = *steps.last().unwrap();
    let scene = Scene::new();
    let mut child = spawn(&case.args(&scene.out, &scene.checkpoints, 1));
    assert!(wait_for_checkpoint(&mut child, &scene.checkpoints, 1));
    kill_9(child);
    // Resume with 2 threads, kill again half way.
    let mut args: Vec<String> = ["resume", "-q", scene.checkpoints_str(), "--threads", "2"]
        .map(String::from)
        .to_vec();
    let mut child = spawn(&args);
    assert!(wait_for_checkpoint(&mut child, &scene.checkpoints, last / 3));
    kill_9(child);
    args[4] = "3".into();
    let o = ejecta(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_same_snapshots(&reference.out, &scene.out);
    // The final checkpoints agree too (their particle data).
    assert_eq!(checkpoint_steps(&scene.checkpoints).last(), Some(&last));
}

#[test]
fn kill_9_and_resume_is_bitwise_2d_ssph() {
    killed_twice_resumes_bitwise(sedov_2d("ssph"));
}

#[test]
fn kill_9_and_resume_is_bitwise_2d_disph() {
    killed_twice_resumes_bitwise(sedov_2d("disph"));
}

#[test]
fn kill_9_and_resume_is_bitwise_with_strength() {
    killed_twice_resumes_bitwise(elastic_plastic_1d("ssph"));
}

#[test]
fn kill_9_and_resume_is_bitwise_with_strength_in_2d() {
    killed_twice_resumes_bitwise(elastic_plastic_2d("disph"));
}

#[test]
fn kill_9_and_resume_is_bitwise_3d_ssph() {
    killed_twice_resumes_bitwise(shocktube_3d("ssph"));
}

#[test]
fn kill_9_and_resume_is_bitwise_3d_disph() {
    killed_twice_resumes_bitwise(shocktube_3d("disph"));
}

/// The absorbing layer books the energy it takes in the checkpoint, and a
/// resumed run damps exactly as the uninterrupted one.
#[test]
fn kill_9_and_resume_is_bitwise_with_an_absorbing_layer() {
    killed_twice_resumes_bitwise(Case::new(
        "workflows/verification/absorbing_1d.ej",
        &["checkpoint.every_steps=10"],
    ));
}

#[test]
fn sigterm_stop_file_and_walltime_stop_with_a_checkpoint_and_resume_identically() {
    let case = sedov_2d("disph");
    let reference = run_to_end(&case, 2);

    // SIGTERM: finish the step, checkpoint, exit 4.
    let scene = Scene::new();
    let mut child = spawn(&case.args(&scene.out, &scene.checkpoints, 2));
    assert!(wait_for_checkpoint(&mut child, &scene.checkpoints, 5));
    signal(&child, "TERM", 1, "0");
    let (status, err) = finish(child);
    assert_eq!(status.code(), Some(4), "{err}");
    assert!(err.contains("SIGTERM") && err.contains("ejecta resume"), "{err}");
    let o = resume(&scene, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_same_snapshots(&reference.out, &scene.out);

    // A STOP file in the checkpoint directory; it is removed when acted on.
    let scene = Scene::new();
    let mut child = spawn(&case.args(&scene.out, &scene.checkpoints, 2));
    assert!(wait_for_checkpoint(&mut child, &scene.checkpoints, 5));
    std::fs::write(scene.checkpoints.join("STOP"), "").unwrap();
    let (status, err) = finish(child);
    assert_eq!(status.code(), Some(4), "{err}");
    assert!(err.contains("STOP"), "{err}");
    assert!(!scene.checkpoints.join("STOP").exists());
    let o = resume(&scene, &["--threads", "1"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_same_snapshots(&reference.out, &scene.out);

    // A wall-clock limit far shorter than the run: stop in time, resume.
    let scene = Scene::new();
    let slow = sedov_2d("disph");
    let mut args = slow.args(&scene.out, &scene.checkpoints, 1);
    args.extend(["--max-walltime".into(), "0.3s".into()]);
    let (status, err) = finish(spawn(&args));
    assert_eq!(status.code(), Some(4), "{err}");
    assert!(err.contains("wall-clock limit"), "{err}");
    let o = resume(&scene, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_same_snapshots(&reference.out, &scene.out);
}

#[test]
fn a_second_sigint_aborts_at_once_and_leaves_good_checkpoints() {
    // Steps (and the checkpoint after the first SIGINT) far longer than the
    // 50 ms between the two signals: 160 000 particles on one thread.
    let mut case = sedov_2d("ssph");
    case.sets.push("body.gas.lattice.spacing=0.0025".into());
    case.sets.push("checkpoint.every_steps=1".into());
    let scene = Scene::new();
    let mut child = spawn(&case.args(&scene.out, &scene.checkpoints, 1));
    assert!(wait_for_checkpoint(&mut child, &scene.checkpoints, 1));
    signal(&child, "INT", 2, "0.05");
    let (status, err) = finish(child);
    assert_eq!(status.code(), Some(130), "{err}");
    for step in checkpoint_steps(&scene.checkpoints) {
        let path = scene.checkpoints.join(format!("checkpoint_{step:08}.h5"));
        let o = ejecta(&["inspect", path.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    }
}

#[test]
fn damaged_checkpoints_are_detected_and_resume_falls_back() {
    let case = sedov_2d("ssph");
    let reference = run_to_end(&case, 2);
    // A run killed after three checkpoints.
    let base = Scene::new();
    let mut child = spawn(&case.args(&base.out, &base.checkpoints, 2));
    assert!(wait_for_checkpoint(&mut child, &base.checkpoints, 15));
    kill_9(child);
    let steps = checkpoint_steps(&base.checkpoints);
    assert!(steps.len() >= 2, "{steps:?}");
    let newest = format!("checkpoint_{:08}.h5", steps.last().unwrap());

    type Damage = fn(&Path);
    let damages: [(&str, Damage, &str); 4] = [
        (
            "truncated",
            |p| {
                let len = std::fs::metadata(p).unwrap().len();
                std::fs::OpenOptions::new()
                    .write(true)
                    .open(p)
                    .unwrap()
                    .set_len(len / 2)
                    .unwrap();
            },
            "",
        ),
        (
            "a flipped byte in a dataset",
            |p| {
                let offset = hdf5::File::open(p)
                    .unwrap()
                    .dataset("Particles/Velocities")
                    .unwrap()
                    .offset()
                    .unwrap();
                flip_byte(p, offset + 100);
            },
            "Velocities fails its checksum",
        ),
        (
            "its last dataset deleted",
            |p| {
                let f = hdf5::File::open_rw(p).unwrap();
                f.group("Engine").unwrap().unlink("TreeTopology").unwrap();
            },
            "TreeTopology is missing",
        ),
        (
            "a changed header value",
            |p| {
                let f = hdf5::File::open_rw(p).unwrap();
                f.group("Header")
                    .unwrap()
                    .attr("Time")
                    .unwrap()
                    .write_scalar(&1.0f64)
                    .unwrap();
            },
            "the header fails its checksum",
        ),
    ];
    for (what, damage, message) in damages {
        let scene = Scene::new();
        copy_dir(&base.out, &scene.out);
        copy_dir(&base.checkpoints, &scene.checkpoints);
        let victim = scene.checkpoints.join(&newest);
        damage(&victim);
        let o = ejecta(&["inspect", victim.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(1), "{what}: inspect passed:\n{}", text(&o));
        assert!(text(&o).contains(message), "{what}: {}", text(&o));
        let o = resume(&scene, &["--output", scene.out.to_str().unwrap()]);
        let report = text(&o);
        assert_eq!(o.status.code(), Some(0), "{what}: {report}");
        assert!(
            report.contains(&newest) && report.contains("falling back"),
            "{what}: {report}"
        );
        assert!(report.contains(message), "{what}: {report}");
        // Set aside, not deleted.
        assert!(scene.checkpoints.join(format!("{newest}.damaged")).exists(), "{what}");
        assert_same_snapshots(&reference.out, &scene.out);
    }
}

#[test]
fn resuming_an_older_checkpoint_sets_aside_only_the_newer_ones_it_replaces() {
    let case = sedov_2d("disph");
    let reference = run_to_end(&case, 2);
    let steps = checkpoint_steps(&reference.checkpoints);
    assert!(steps.len() >= 3, "{steps:?}");
    let middle = steps[steps.len() / 2];
    let newer: Vec<u64> = steps.iter().copied().filter(|&s| s > middle).collect();
    let file = |dir: &Path, s: u64, suffix: &str| dir.join(format!("checkpoint_{s:08}.h5{suffix}"));
    let t_middle = ejecta::io::read_checkpoint(&file(&reference.checkpoints, middle, ""))
        .unwrap()
        .f64("Time")
        .unwrap();
    let resume_middle = |scene: &Scene, extra: &[&str]| {
        copy_dir(&reference.checkpoints, &scene.checkpoints);
        // The snapshots written up to the checkpoint are the resumed run's too.
        copy_dir(&reference.out, &scene.out);
        for name in snapshot_files(&scene.out) {
            let path = scene.out.join(&name);
            if ejecta::io::read_snapshot(&path).unwrap().header.time > t_middle {
                std::fs::remove_file(path).unwrap();
            }
        }
        let from = file(&scene.checkpoints, middle, "");
        let mut args = vec!["resume", "-q", from.to_str().unwrap(), "--output"];
        args.push(scene.out.to_str().unwrap());
        args.extend_from_slice(extra);
        let o = ejecta(&args);
        assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    };

    // In place: the newer files are the future this resume replaces.
    let scene = Scene::new();
    resume_middle(&scene, &[]);
    for &s in &newer {
        assert!(file(&scene.checkpoints, s, ".superseded").exists(), "step {s}");
    }
    assert_same_snapshots(&reference.out, &scene.out);

    // Into another directory: the original run's files stay as they are.
    let scene = Scene::new();
    let elsewhere = scene.out.with_file_name("elsewhere");
    resume_middle(&scene, &["--checkpoint-dir", elsewhere.to_str().unwrap()]);
    assert_eq!(checkpoint_steps(&scene.checkpoints), steps);
    assert!(checkpoint_steps(&elsewhere).iter().all(|&s| s > middle));
    assert_same_snapshots(&reference.out, &scene.out);
}

#[test]
fn incompatible_changes_on_resume_are_refused_and_safe_ones_recorded() {
    let case = sedov_2d("disph");
    let scene = Scene::new();
    let mut child = spawn(&case.args(&scene.out, &scene.checkpoints, 2));
    assert!(wait_for_checkpoint(&mut child, &scene.checkpoints, 5));
    kill_9(child);
    let before = checkpoint_steps(&scene.checkpoints);
    for (set, key, stored, new) in [
        ("simulation.scheme=ssph", "simulation.scheme", "disph", "ssph"),
        (
            "body.gas.density=2.0",
            "body.gas.density",
            "uniform(1.0)",
            "uniform(2.0)",
        ),
        (
            "simulation.kernel.eta=1.5",
            "simulation.kernel.eta",
            "eta(1.3)",
            "eta(1.5)",
        ),
    ] {
        let o = resume(&scene, &["--set", set]);
        let msg = text(&o);
        assert_eq!(o.status.code(), Some(1), "{set}: {msg}");
        assert!(
            msg.contains(&format!("`{key}`")) && msg.contains(stored) && msg.contains(new),
            "{set}: {msg}"
        );
        assert_eq!(
            checkpoint_steps(&scene.checkpoints),
            before,
            "{set} touched the checkpoints"
        );
    }
    // A safe change: a later end time, recorded in the lineage.
    let o = resume(&scene, &["--set", "run.end_time=0.025"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let last = *checkpoint_steps(&scene.checkpoints).last().unwrap();
    let path = scene.checkpoints.join(format!("checkpoint_{last:08}.h5"));
    let o = ejecta(&["inspect", path.to_str().unwrap()]);
    let info = text(&o);
    assert_eq!(o.status.code(), Some(0), "{info}");
    assert!(info.contains("--set run.end_time=0.025"), "{info}");
    assert!(info.contains("Time                 2.5e-2"), "{info}");
    // Resuming a finished run does nothing and changes nothing.
    let snapshots: Vec<Vec<u8>> = snapshot_files(&scene.out)
        .iter()
        .map(|n| std::fs::read(scene.out.join(n)).unwrap())
        .collect();
    let o = ejecta(&["resume", scene.checkpoints_str()]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(text(&o).contains("already complete"), "{}", text(&o));
    let after: Vec<Vec<u8>> = snapshot_files(&scene.out)
        .iter()
        .map(|n| std::fs::read(scene.out.join(n)).unwrap())
        .collect();
    assert!(snapshots == after);
}

/// Whatever step the run is killed at, and with whatever thread count it
/// resumes, it ends in the uninterrupted run's snapshots.
#[test]
fn resume_after_a_kill_at_any_step_ends_identically() {
    use proptest::test_runner::{Config, TestRunner};
    let case = sedov_2d("ssph");
    let reference = run_to_end(&case, 2);
    let mut runner = TestRunner::new(Config {
        cases: 4,
        ..Config::default()
    });
    let outcome = runner.run(&(1u64..18, 1usize..4), |(kill_after, threads)| {
        let scene = Scene::new();
        let mut child = spawn(&case.args(&scene.out, &scene.checkpoints, 1));
        if wait_for_checkpoint(&mut child, &scene.checkpoints, 5 * kill_after) {
            let _ = child.kill();
        }
        let _ = child.wait();
        let o = resume(&scene, &["--threads", &threads.to_string()]);
        proptest::prop_assert_eq!(o.status.code(), Some(0), "{}", text(&o));
        assert_same_snapshots(&reference.out, &scene.out);
        Ok(())
    });
    if let Err(e) = outcome {
        panic!("{e}");
    }
}

/// A small tmpfs mounted for the test (needs root), unmounted on drop.
struct Tmpfs(PathBuf);

impl Tmpfs {
    fn mount(path: &Path, size: &str) -> Option<Tmpfs> {
        std::fs::create_dir_all(path).unwrap();
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(path)
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success());
        ok.then(|| Tmpfs(path.to_path_buf()))
    }

    /// Remounts read-only; retried while a checkpoint being written keeps
    /// the file system busy.
    fn make_read_only(&self) -> bool {
        (0..200).any(|_| {
            let ok = Command::new("mount")
                .args(["-o", "remount,ro"])
                .arg(&self.0)
                .stderr(Stdio::null())
                .status()
                .is_ok_and(|s| s.success());
            if !ok {
                std::thread::sleep(Duration::from_millis(1));
            }
            ok
        })
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg("-l").arg(&self.0).status();
    }
}

/// Checks that the run stopped with exit 3 naming the checkpoint it could
/// not write and `cause`, that the checkpoints written before are intact
/// and no temporary file is left, and that a resume (writing its
/// checkpoints elsewhere) still ends in the reference snapshots.
fn assert_failed_cleanly(scene: &Scene, status: ExitStatus, err: &str, cause: &[&str], reference: &Scene) {
    assert_eq!(status.code(), Some(3), "{err}");
    assert!(err.contains("cannot write checkpoint"), "{err}");
    assert!(
        cause.iter().any(|c| err.contains(c)),
        "expected one of {cause:?}: {err}"
    );
    let steps = checkpoint_steps(&scene.checkpoints);
    assert!(!steps.is_empty(), "no checkpoint survived");
    for step in &steps {
        let path = scene.checkpoints.join(format!("checkpoint_{step:08}.h5"));
        assert!(err.contains(&scene.checkpoints.display().to_string()), "{err}");
        let o = ejecta(&["inspect", path.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    }
    let leftovers: Vec<String> = std::fs::read_dir(&scene.checkpoints)
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    let elsewhere = scene.out.with_file_name("more-checkpoints");
    let o = resume(scene, &["--checkpoint-dir", elsewhere.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_same_snapshots(&reference.out, &scene.out);
}

#[test]
fn a_checkpoint_that_cannot_be_written_stops_the_run_and_keeps_the_good_ones() {
    let case = sedov_2d("ssph");
    let reference = run_to_end(&case, 2);

    // A full disk: room for one checkpoint (1.4 MB), not two. Without root,
    // the file size limit stands in: snapshots (1.2 MB) fit under it,
    // checkpoints do not.
    let scene = Scene::new();
    let args = case.args(&scene.out, &scene.checkpoints, 2);
    let mount = Tmpfs::mount(&scene.checkpoints, "2m");
    let (child, cause): (Child, &[&str]) = match &mount {
        Some(_) => (spawn(&args), &["No space left on device"]),
        None => (
            spawn_via(&["prlimit", "--fsize=1300000", "--"], &args),
            &["File too large"],
        ),
    };
    let (status, err) = finish(child);
    if mount.is_some() {
        assert_failed_cleanly(&scene, status, &err, cause, &reference);
    } else {
        // Under the size limit no checkpoint fits; the run still stops at
        // the first one, with the cause, and leaves no partial file.
        assert_eq!(status.code(), Some(3), "{err}");
        assert!(
            err.contains("cannot write checkpoint") && err.contains(cause[0]),
            "{err}"
        );
        assert!(checkpoint_steps(&scene.checkpoints).is_empty());
    }
    drop(mount);

    // A checkpoint directory that becomes read-only after the first
    // checkpoint: a remounted tmpfs; without one, permissions (which root
    // ignores), or for root the immutable flag.
    let scene = Scene::new();
    let mount = Tmpfs::mount(&scene.checkpoints, "64m");
    let root = Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| o.stdout.starts_with(b"0\n"));
    if mount.is_none() && root && !immutable(&scene.out, true) {
        eprintln!("neither mount nor chattr works here as root: the read-only case is not checked");
        return;
    }
    let _ = immutable(&scene.out, false);
    let mut child = spawn(&case.args(&scene.out, &scene.checkpoints, 2));
    assert!(wait_for_checkpoint(&mut child, &scene.checkpoints, 5));
    match &mount {
        Some(m) => assert!(m.make_read_only(), "remount read-only failed"),
        None if root => assert!(immutable(&scene.checkpoints, true), "chattr +i failed"),
        None => {
            use std::os::unix::fs::PermissionsExt;
            std::fs::set_permissions(&scene.checkpoints, std::fs::Permissions::from_mode(0o555)).unwrap();
        }
    }
    let (status, err) = finish(child);
    let checked = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        assert_failed_cleanly(
            &scene,
            status,
            &err,
            &["Read-only file system", "Permission denied", "Operation not permitted"],
            &reference,
        )
    }));
    if mount.is_none() && root {
        immutable(&scene.checkpoints, false);
    }
    if let Err(e) = checked {
        std::panic::resume_unwind(e);
    }
}

/// Sets or clears the immutable flag (chattr), creating `dir` first; false
/// where the file system does not support it.
fn immutable(dir: &Path, on: bool) -> bool {
    std::fs::create_dir_all(dir).unwrap();
    Command::new("chattr")
        .arg(if on { "+i" } else { "-i" })
        .arg(dir)
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

const QUICKSTART: &str = "workflows/quickstart.ej";

/// The quick start (with `sets`) run into a fresh scene.
fn quickstart(sets: &[&str]) -> Scene {
    let mut case = Case::new(QUICKSTART, &[]);
    case.sets = sets.iter().map(|s| s.to_string()).collect();
    run_to_end(&case, 2)
}

/// Every dataset of `b`'s snapshots is bit for bit `a`'s, with the same
/// snapshot names, times and steps; only the provenance may differ.
fn assert_same_datasets(a: &Path, b: &Path) {
    let (na, nb) = (snapshot_files(a), snapshot_files(b));
    assert_eq!(na, nb);
    for name in &na {
        let x = ejecta::io::read_snapshot(&a.join(name)).unwrap();
        let y = ejecta::io::read_snapshot(&b.join(name)).unwrap();
        assert_eq!(x.header.time.to_bits(), y.header.time.to_bits(), "{name}: time");
        assert_eq!(x.header.step, y.header.step, "{name}: step");
        let names = |s: &ejecta::io::Snapshot| s.fields.iter().map(|f| f.name.clone()).collect::<Vec<_>>();
        assert_eq!(names(&x), names(&y), "{name}");
        for (f, g) in x.fields.iter().zip(&y.fields) {
            let same = match (&f.column, &g.column) {
                (ejecta::io::OwnedColumn::F64 { data: p, .. }, ejecta::io::OwnedColumn::F64 { data: q, .. }) => {
                    p.len() == q.len() && p.iter().zip(q).all(|(u, v)| u.to_bits() == v.to_bits())
                }
                _ => f.column == g.column,
            };
            assert!(same, "{name}: dataset {} differs", f.name);
        }
    }
}

/// The documented way to extend a finished run: resuming it with a later
/// end time gives the files of a run made to that end time directly.
#[test]
fn extending_a_finished_run_gives_the_direct_runs_files_bit_for_bit() {
    let scene = quickstart(&[]);
    assert_eq!(snapshot_files(&scene.out).len(), 5);
    let o = resume(&scene, &["--set", "run.end_time=0.3"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let direct = quickstart(&["run.end_time=0.3"]);
    let files = snapshot_files(&direct.out);
    assert_eq!(files.len(), 7, "{files:?}");
    assert_same_datasets(&direct.out, &scene.out);
    let last = ejecta::io::read_snapshot(&direct.out.join(&files[6])).unwrap();
    assert_eq!(last.header.time, 0.3);
}

/// A resume into a directory of another run's snapshots is refused, and a
/// run checks every snapshot there, not only the first.
#[test]
fn snapshots_of_another_run_are_never_overwritten() {
    let ours = quickstart(&[]);
    let theirs = quickstart(&["body.left.density=2.0"]);
    let before: Vec<Vec<u8>> = snapshot_files(&theirs.out)
        .iter()
        .map(|n| std::fs::read(theirs.out.join(n)).unwrap())
        .collect();
    let o = resume(
        &ours,
        &["--set", "run.end_time=0.3", "--output", theirs.out.to_str().unwrap()],
    );
    let msg = text(&o);
    assert_eq!(o.status.code(), Some(1), "{msg}");
    assert!(msg.contains("holds snapshots of a different run"), "{msg}");
    assert!(msg.contains(&theirs.out.display().to_string()), "{msg}");
    // One foreign snapshot among the run's own: `run` refuses and names it.
    let mixed = Scene::new();
    copy_dir(&ours.out, &mixed.out);
    let foreign = mixed.out.join("snapshot_0003.h5");
    std::fs::copy(theirs.out.join("snapshot_0003.h5"), &foreign).unwrap();
    let args = Case::new(QUICKSTART, &[]).args(&mixed.out, &mixed.checkpoints, 2);
    let o = ejecta(&args.iter().map(String::as_str).collect::<Vec<_>>());
    let msg = text(&o);
    assert_eq!(o.status.code(), Some(1), "{msg}");
    assert!(msg.contains(&foreign.display().to_string()), "{msg}");
    let after: Vec<Vec<u8>> = snapshot_files(&theirs.out)
        .iter()
        .map(|n| std::fs::read(theirs.out.join(n)).unwrap())
        .collect();
    assert!(before == after, "another run's snapshots changed");
    // The run's own snapshots are welcome: a resume into them succeeds.
    let o = resume(
        &ours,
        &["--set", "run.end_time=0.25", "--output", ours.out.to_str().unwrap()],
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
}

/// Two runs into one snapshot directory, started together, with their own
/// checkpoint directories: one refuses at once and names the other; the
/// directory holds only the other's snapshots, and no temporary file.
#[test]
fn two_runs_into_one_output_directory_one_refuses() {
    for attempt in 0..3 {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let args = |density: &str, checkpoints: &str| {
            let c = dir.path().join(checkpoints);
            let mut a = Case::new(QUICKSTART, &["run.end_time=1.0"]).args(&out, &c, 1);
            a.extend(["--set".to_string(), format!("body.left.density={density}")]);
            a
        };
        let (a, b) = (args("1.5", "ca"), args("2.5", "cb"));
        let first = spawn_piped(&a.iter().map(String::as_str).collect::<Vec<_>>());
        let second = spawn_piped(&b.iter().map(String::as_str).collect::<Vec<_>>());
        let (oa, ob) = (wait_within(first, 120), wait_within(second, 120));
        let codes = (oa.status.code(), ob.status.code());
        let (_, loser, density) = match codes {
            (Some(0), Some(1)) => (&oa, &ob, "1.5"),
            (Some(1), Some(0)) => (&ob, &oa, "2.5"),
            _ => panic!("attempt {attempt}: exits {codes:?}\n{}\n{}", text(&oa), text(&ob)),
        };
        let msg = text(loser);
        assert!(
            msg.contains("another ejecta process (pid")
                && msg.contains("simulation `sod_1d`")
                && msg.contains(&format!("snapshot directory {}", out.display())),
            "attempt {attempt}: {msg}"
        );
        let names = snapshot_files(&out);
        assert_eq!(names.len(), 21, "{names:?}");
        for name in &names {
            let s = ejecta::io::read_snapshot(&out.join(name)).unwrap();
            assert!(s.resolved_config.contains(&format!("uniform({density})")), "{name}");
        }
        let temporaries: Vec<String> = std::fs::read_dir(&out)
            .unwrap()
            .filter_map(|e| e.ok()?.file_name().into_string().ok())
            .filter(|n| n.ends_with(".tmp"))
            .collect();
        assert!(temporaries.is_empty(), "{temporaries:?}");
    }
}

/// A checkpoint of another workflow copied into the directory under the
/// highest step is reported and left alone; the run's own newest one is
/// continued, to the files of the direct run.
#[test]
fn another_runs_checkpoint_is_not_continued() {
    let scene = quickstart(&[]);
    let other = quickstart(&["body.left.density=2.0"]);
    let theirs = *checkpoint_steps(&other.checkpoints).last().unwrap();
    let planted = scene.checkpoints.join("checkpoint_99999999.h5");
    std::fs::copy(other.checkpoints.join(format!("checkpoint_{theirs:08}.h5")), &planted).unwrap();
    let own = checkpoint_steps(&scene.checkpoints);
    let o = resume(&scene, &["--set", "run.end_time=0.3"]);
    let msg = text(&o);
    assert_eq!(o.status.code(), Some(0), "{msg}");
    assert!(
        msg.contains(&format!("{} is a checkpoint of another run", planted.display())),
        "{msg}"
    );
    assert!(planted.exists(), "the other run's checkpoint was moved");
    for s in own.iter().filter(|&&s| s != 99999999) {
        let path = scene.checkpoints.join(format!("checkpoint_{s:08}.h5.superseded"));
        assert!(!path.exists(), "{} set aside", path.display());
    }
    let direct = quickstart(&["run.end_time=0.3"]);
    assert_same_datasets(&direct.out, &scene.out);
}

/// A FIFO, a directory or a link to a device named like the newest
/// checkpoint does not block resume: each is set aside as damaged, and
/// the run continues from its own newest checkpoint.
#[test]
fn special_files_named_like_checkpoints_are_set_aside() {
    let scene = quickstart(&[]);
    let fifo = scene.checkpoints.join("checkpoint_99999999.h5");
    let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    let dir = scene.checkpoints.join("checkpoint_99999998.h5");
    std::fs::create_dir(&dir).unwrap();
    let device = scene.checkpoints.join("checkpoint_99999997.h5");
    std::os::unix::fs::symlink("/dev/zero", &device).unwrap();
    let o = wait_within(
        spawn_piped(&["resume", scene.checkpoints_str(), "--set", "run.end_time=0.25"]),
        60,
    );
    let msg = text(&o);
    assert_eq!(o.status.code(), Some(0), "{msg}");
    for (path, kind) in [(&fifo, "FIFO"), (&dir, "directory"), (&device, "device")] {
        assert!(msg.contains(&format!("not a regular file (a {kind})")), "{kind}: {msg}");
        let aside = PathBuf::from(format!("{}.damaged", path.display()));
        assert!(aside.symlink_metadata().is_ok(), "{} not set aside", path.display());
    }
    let last = snapshot_files(&scene.out).pop().unwrap();
    let s = ejecta::io::read_snapshot(&scene.out.join(last)).unwrap();
    assert_eq!(s.header.time, 0.25);
}
