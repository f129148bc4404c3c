//! Distributed runs under `mpirun` (MPICH): P ranks give the serial
//! run's snapshots bit for bit, a checkpoint written by one rank count
//! continues on another, particles that cross rank and periodic
//! boundaries are neither lost nor duplicated, and a rank killed with
//! SIGKILL ends the job promptly, after which `resume` completes it.
//! Built only with the `mpi` feature (`scripts/test.sh` runs these).
#![cfg(feature = "mpi")]

mod common;

use common::{copy_dir, flip_byte, root, snapshot_files, text};
use ejecta::io::{read_snapshot, OwnedColumn, Snapshot};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

const EXE: &str = env!("CARGO_BIN_EXE_ejecta");

/// `ejecta ARGS` on `ranks` MPI ranks, one thread each (0: no mpirun).
fn command(ranks: usize, args: &[&str]) -> Command {
    let mut c = if ranks == 0 {
        Command::new(EXE)
    } else {
        let mut c = Command::new("mpirun");
        c.args(["-n", &ranks.to_string(), EXE]);
        c
    };
    c.args(args).args(["--threads", "1"]).current_dir(root());
    c
}

fn output(ranks: usize, args: &[&str]) -> Output {
    command(ranks, args).output().expect("mpirun runs")
}

/// `run -q WORKFLOW --set ...` into `dir`/out and `dir`/checkpoints.
fn run_args(workflow: &str, sets: &[&str], dir: &Path) -> Vec<String> {
    let mut args: Vec<String> = vec!["run".into(), "-q".into(), workflow.into()];
    for (flag, sub) in [("--output", "out"), ("--checkpoint-dir", "checkpoints")] {
        args.push(flag.into());
        args.push(dir.join(sub).to_str().unwrap().into());
    }
    for s in sets {
        args.push("--set".into());
        args.push(s.to_string());
    }
    args
}

fn strs(args: &[String]) -> Vec<&str> {
    args.iter().map(String::as_str).collect()
}

/// Runs `workflow` with `sets` on `ranks` ranks into `dir`/out and
/// `dir`/checkpoints; it must succeed.
fn run(ranks: usize, workflow: &str, sets: &[&str], dir: &Path) -> PathBuf {
    let o = output(ranks, &strs(&run_args(workflow, sets, dir)));
    assert_eq!(
        o.status.code(),
        Some(0),
        "{workflow} on {ranks} ranks failed:\n{}",
        text(&o)
    );
    dir.join("out")
}

/// Every dataset and header value of `b` has the bits of `a`'s.
fn assert_same_snapshot(a: &Snapshot, b: &Snapshot, what: &str) {
    assert_eq!(a.header.time.to_bits(), b.header.time.to_bits(), "{what}: time");
    assert_eq!(a.header, b.header, "{what}: header");
    assert_eq!(a.resolved_config, b.resolved_config, "{what}: configuration");
    let names = |s: &Snapshot| s.fields.iter().map(|f| f.name.clone()).collect::<Vec<_>>();
    assert_eq!(names(a), names(b), "{what}: fields");
    for (x, y) in a.fields.iter().zip(&b.fields) {
        let same = match (&x.column, &y.column) {
            (OwnedColumn::F64 { data: p, width: w }, OwnedColumn::F64 { data: q, width: v }) => {
                w == v && p.len() == q.len() && p.iter().zip(q).all(|(s, t)| s.to_bits() == t.to_bits())
            }
            (p, q) => p == q,
        };
        assert!(same, "{what}: field {} differs", x.name);
    }
}

/// Every snapshot in `b` is `a`'s, bit for bit, and none is missing.
fn assert_same_run(a: &Path, b: &Path, what: &str) {
    let (na, nb) = (snapshot_files(a), snapshot_files(b));
    assert!(na.len() >= 2, "{what}: {na:?}");
    assert_eq!(na, nb, "{what}");
    for n in &na {
        let (x, y) = (read_snapshot(&a.join(n)).unwrap(), read_snapshot(&b.join(n)).unwrap());
        assert_same_snapshot(&x, &y, &format!("{what}, {n}"));
    }
}

/// The serial run and runs on 1 to 4 ranks.
fn ranks_match_serial(workflow: &str, sets: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let serial = run(0, workflow, sets, &dir.path().join("serial"));
    for ranks in 1..=4 {
        let out = run(ranks, workflow, sets, &dir.path().join(format!("ranks{ranks}")));
        assert_same_run(&serial, &out, &format!("{workflow} {sets:?} on {ranks} ranks"));
    }
}

const SQUARE: &str = "workflows/verification/square_2d.ej";
const SHOCKTUBE: &str = "workflows/bench/shocktube_3d.ej";

#[test]
fn square_2d_disph_is_bitwise_on_1_to_4_ranks() {
    ranks_match_serial(SQUARE, &["run.end_time=0.15", "output.every=0.05"]);
}

#[test]
fn square_2d_ssph_is_bitwise_on_1_to_4_ranks() {
    ranks_match_serial(
        SQUARE,
        &["simulation.scheme=ssph", "run.end_time=0.15", "output.every=0.05"],
    );
}

fn small_shocktube(scheme: &str) -> Vec<String> {
    vec![
        format!("simulation.scheme={scheme}"),
        "body.left.lattice.spacing=1/64".into(),
        "body.right.lattice.spacing=(1/32, 1/64, 1/64)".into(),
        "simulation.kernel.neighbours=60".into(),
        "run.end_time=0.03".into(),
        "output.every=0.015".into(),
    ]
}

#[test]
fn shocktube_3d_ssph_is_bitwise_on_1_to_4_ranks() {
    let sets = small_shocktube("ssph");
    ranks_match_serial(SHOCKTUBE, &sets.iter().map(String::as_str).collect::<Vec<_>>());
}

#[test]
fn shocktube_3d_disph_is_bitwise_on_1_to_4_ranks() {
    let sets = small_shocktube("disph");
    ranks_match_serial(SHOCKTUBE, &sets.iter().map(String::as_str).collect::<Vec<_>>());
}

/// A yielding planar impact: the deviatoric stress and the plastic strain
/// cross ranks with their particles, and its predicted value reaches the
/// halo.
#[test]
fn an_elastic_plastic_impact_is_bitwise_on_1_to_4_ranks() {
    ranks_match_serial(
        "workflows/verification/elastic_wave_al_1d.ej",
        &[
            "body.flyer.velocity=(200 m/s)",
            "body.flyer.lattice.spacing=20 um",
            "body.target.lattice.spacing=20 um",
            "run.end_time=0.3 us",
            "output.every=0.1 us",
        ],
    );
}

/// The same in 2D plane strain: the velocity gradient of each rank's
/// particles is taken over the halo's predicted velocities.
#[test]
fn an_elastic_plastic_impact_in_2d_is_bitwise_on_1_to_4_ranks() {
    ranks_match_serial(
        "workflows/verification/elastic_wave_al_2d.ej",
        &[
            "body.flyer.velocity=(200 m/s, 0 m/s)",
            "body.flyer.region.min=(-1 mm, 0 mm)",
            "body.target.region.max=(2 mm, 0.2 mm)",
            "body.flyer.lattice.spacing=40 um",
            "body.target.lattice.spacing=40 um",
            "run.end_time=0.2 us",
            "output.every=0.1 us",
        ],
    );
}

/// Yielding rings in (r, z): the hoop terms read each ring's own radius,
/// the pair sums the halo's radii and velocities, and the axis's images
/// carry S_rz with the opposite sign.
#[test]
fn a_yielding_impact_on_rings_is_bitwise_on_1_to_4_ranks() {
    ranks_match_serial(
        "workflows/verification/elastic_wave_al_rz.ej",
        &[
            "body.flyer.velocity=(0 m/s, 200 m/s)",
            "body.flyer.region.max=(1 mm, 0 mm)",
            "body.target.region.max=(2 mm, 2 mm)",
            "body.flyer.lattice.spacing=0.1 mm",
            "body.target.lattice.spacing=0.1 mm",
            "run.end_time=0.3 us",
            "output.every=0.1 us",
        ],
    );
}

/// A block yielding against a mirror plane in 2D.
#[test]
fn a_yielding_block_at_a_mirror_plane_is_bitwise_on_1_to_4_ranks() {
    ranks_match_serial(
        "tests/data/workflows/strength_mirror_half_2d.ej",
        &["run.end_time=0.5 us", "output.every=0.25 us"],
    );
}

/// Resumes the checkpoint `file` on `ranks` ranks into `out`.
fn resume(ranks: usize, file: &Path, out: &Path, ck: &Path) -> Output {
    output(
        ranks,
        &[
            "resume",
            "-q",
            file.to_str().unwrap(),
            "--output",
            out.to_str().unwrap(),
            "--checkpoint-dir",
            ck.to_str().unwrap(),
        ],
    )
}

/// The square with `scheme`, checkpointed every 10 steps (all kept), in
/// one process and on 3 ranks: their output directories.
fn checkpointed_square(dir: &Path, scheme: &str) -> (PathBuf, PathBuf) {
    let scheme = format!("simulation.scheme={scheme}");
    let sets = [
        scheme.as_str(),
        "run.end_time=0.2",
        "output.every=0.05",
        "checkpoint.every_steps=10",
        "checkpoint.keep=20",
    ];
    (
        run(0, SQUARE, &sets, &dir.join("serial")),
        run(3, SQUARE, &sets, &dir.join("three")),
    )
}

/// A copy of the output `from` as it stood at step 20: the snapshots
/// written before it.
fn output_at_step_20(from: &Path, to: &Path) {
    copy_dir(from, to);
    for later in snapshot_files(to).into_iter().skip(2) {
        std::fs::remove_file(to.join(later)).unwrap();
    }
}

#[test]
fn a_checkpoint_of_3_ranks_resumes_bitwise_on_1_2_and_4() {
    let dir = tempfile::tempdir().unwrap();
    let (serial, three) = checkpointed_square(dir.path(), "ssph");
    assert_same_run(&serial, &three, "3 ranks");
    let middle = dir.path().join("three/checkpoints/checkpoint_00000020.h5");
    assert!(middle.exists(), "no checkpoint at step 20");
    for ranks in [0, 2, 4] {
        // The snapshots written before step 20 are the resumed run's too.
        let out = dir.path().join(format!("resumed{ranks}"));
        output_at_step_20(&three, &out);
        let o = resume(ranks, &middle, &out, &dir.path().join(format!("ck{ranks}")));
        assert_eq!(o.status.code(), Some(0), "resume on {ranks} ranks:\n{}", text(&o));
        assert_same_run(&serial, &out, &format!("resumed on {} ranks", ranks.max(1)));
    }
}

#[test]
fn a_checkpoint_damaged_in_the_last_ranks_share_is_detected_on_3_ranks() {
    // Each rank reads and checks only its share of every dataset, so a
    // flipped byte near the end of one is seen by the last rank alone and
    // must still stop every rank from continuing from that file.
    let dir = tempfile::tempdir().unwrap();
    let (serial, three) = checkpointed_square(dir.path(), "disph");
    let ck = dir.path().join("three/checkpoints");
    let victim = ck.join("checkpoint_00000030.h5");
    let (offset, size) = {
        let f = hdf5::File::open(&victim).unwrap();
        let ds = f.dataset("Particles/Velocities").unwrap();
        (ds.offset().unwrap(), ds.storage_size())
    };
    flip_byte(&victim, offset + size - 20);
    for later in ["checkpoint_00000040.h5", "checkpoint_00000048.h5"] {
        std::fs::remove_file(ck.join(later)).unwrap();
    }
    let out = dir.path().join("resumed");
    output_at_step_20(&three, &out);
    let o = output(
        3,
        &["resume", "-q", ck.to_str().unwrap(), "--output", out.to_str().unwrap()],
    );
    let report = text(&o);
    assert_eq!(o.status.code(), Some(0), "{report}");
    assert!(
        report.contains("Velocities fails its checksum") && report.contains("falling back"),
        "{report}"
    );
    assert!(ck.join("checkpoint_00000030.h5.damaged").exists());
    assert_same_run(
        &serial,
        &out,
        "resumed on 3 ranks from the checkpoint before the damaged one",
    );
}

#[test]
fn particles_crossing_ranks_and_periodic_boundaries_are_kept_once() {
    // Bulk flow across a periodic box: every particle crosses the box twice
    // along x and once along y, through every rank's domain.
    let dir = tempfile::tempdir().unwrap();
    let workflow = "tests/data/workflows/cold_flow_2d.ej";
    let sets = ["run.end_time=2.0", "output.every=0.5"];
    let serial = run(0, workflow, &sets, &dir.path().join("serial"));
    let three = run(3, workflow, &sets, &dir.path().join("three"));
    for name in snapshot_files(&three) {
        let s = read_snapshot(&three.join(&name)).unwrap();
        let ids = s.u64_field("ParticleIDs").unwrap();
        assert_eq!(ids.len() as u64, s.header.num_part);
        assert!(
            ids.iter().enumerate().all(|(k, &id)| id == k as u64),
            "{name}: the ids are not each particle once"
        );
    }
    assert_same_run(&serial, &three, "bulk flow on 3 ranks");
}

/// Pids of the rank processes of the job whose command line holds `tag`.
fn rank_pids(tag: &str) -> Vec<u32> {
    let mut pids = Vec::new();
    for e in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(pid) = e.file_name().to_string_lossy().parse::<u32>() else {
            continue;
        };
        let Ok(cmd) = std::fs::read(e.path().join("cmdline")) else {
            continue;
        };
        let args: Vec<String> = cmd
            .split(|&b| b == 0)
            .map(|a| String::from_utf8_lossy(a).into_owned())
            .collect();
        if args.first().is_some_and(|a| a == EXE) && args.iter().any(|a| a.contains(tag)) {
            pids.push(pid);
        }
    }
    pids
}

fn checkpoints(dir: &Path) -> usize {
    std::fs::read_dir(dir).map_or(0, |r| {
        r.flatten()
            .filter(|e| e.file_name().to_string_lossy().ends_with(".h5"))
            .count()
    })
}

#[test]
fn killing_one_rank_ends_the_job_and_resume_completes_it() {
    let dir = tempfile::tempdir().unwrap();
    let sets = [
        "simulation.scheme=ssph",
        "body.left.lattice.spacing=1/64",
        "body.right.lattice.spacing=(1/32, 1/64, 1/64)",
        "run.end_time=0.12",
        "output.every=0.04",
        "checkpoint.every_steps=4",
    ];
    let serial = run(0, SHOCKTUBE, &sets, &dir.path().join("serial"));
    let job = dir.path().join("job");
    let (out, ck) = (job.join("out"), job.join("checkpoints"));
    let args = run_args(SHOCKTUBE, &sets, &job);
    let mut child: Child = command(3, &strs(&args))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(120);
    while checkpoints(&ck) == 0 {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the job ended before its first checkpoint"
        );
        assert!(Instant::now() < deadline, "no checkpoint within two minutes");
        std::thread::sleep(Duration::from_millis(5));
    }
    let pids = rank_pids(job.to_str().unwrap());
    assert_eq!(pids.len(), 3, "rank processes: {pids:?}");
    let killed = Instant::now();
    let status = Command::new("kill")
        .args(["-9", &pids[1].to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let ended = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        assert!(
            killed.elapsed() < Duration::from_secs(20),
            "the job hangs after a rank died"
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    assert!(!ended.success(), "the job reported success after losing a rank");
    assert!(rank_pids(job.to_str().unwrap()).is_empty(), "ranks survive the job");
    // The job stopped short of the end: resume it on 2 ranks.
    let last = |d: &Path| {
        std::fs::read_dir(d)
            .unwrap()
            .flatten()
            .filter_map(|e| {
                let n = e.file_name().into_string().ok()?;
                n.strip_prefix("checkpoint_")?.strip_suffix(".h5")?.parse::<u64>().ok()
            })
            .max()
            .unwrap_or(0)
    };
    let final_step = last(&dir.path().join("serial/checkpoints"));
    assert!(last(&ck) < final_step, "the killed job got to its end");
    let o = resume(2, &ck, &out, &ck);
    assert_eq!(o.status.code(), Some(0), "resume after the kill:\n{}", text(&o));
    assert_same_run(&serial, &out, "killed on 3 ranks, resumed on 2");
}

#[test]
fn open_boundaries_and_mirror_planes_are_bitwise_on_2_and_3_ranks() {
    // Noh in 3D on an octant behind three mirror planes, open elsewhere.
    let dir = tempfile::tempdir().unwrap();
    let workflow = "tests/data/workflows/noh_3d.ej";
    let sets = [
        "body.gas.lattice.spacing=0.025",
        "run.end_time=0.1",
        "output.every=0.05",
    ];
    let serial = run(0, workflow, &sets, &dir.path().join("serial"));
    for ranks in [2, 3] {
        let out = run(ranks, workflow, &sets, &dir.path().join(format!("ranks{ranks}")));
        assert_same_run(&serial, &out, &format!("noh 3D on {ranks} ranks"));
    }
}

/// The last line of a run's error output.
fn error_line(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr)
        .lines()
        .rfind(|l| l.starts_with("error:") || l.contains(": error: "))
        .unwrap_or_default()
        .to_string()
}

/// Runs `workflow` with `sets` in one process and on 3 ranks: both must
/// fail with exit `code` and the same error line, printed once, which must
/// contain every one of `expected`.
fn fails_alike_on_3_ranks(workflow: &str, sets: &[&str], code: i32, expected: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let args = |d: &str| run_args(workflow, sets, &dir.path().join(d));
    let serial = output(0, &strs(&args("serial")));
    assert_eq!(serial.status.code(), Some(code), "{}", text(&serial));
    let line = error_line(&serial);
    assert!(expected.iter().all(|e| line.contains(e)), "{line}");
    let three = output(3, &strs(&args("three")));
    assert_eq!(three.status.code(), Some(code), "{}", text(&three));
    assert_eq!(error_line(&three), line);
    // Reported once, by the first rank.
    let count = String::from_utf8_lossy(&three.stderr).matches("error:").count();
    assert_eq!(count, 1, "{}", text(&three));
}

#[test]
fn a_failure_on_one_rank_is_reported_as_in_one_process() {
    // The time step collapses below dt_min at a particle of the last rank
    // (the hot gas on the right): it describes the particle for the job.
    fails_alike_on_3_ranks(
        "workflows/verification/sod_1d.ej",
        &["run.dt_min=1e-3", "body.right.pressure=100"],
        3,
        &["time step collapsed", "at particle 795"],
    );
}

#[test]
fn an_initial_condition_error_on_another_rank_is_reported_as_in_one_process() {
    // Each rank builds only its share of the particles. The pressure turns
    // negative above y = 0.5: the first bad site in id order lies in the
    // second rank's share. Validation evaluates every site before anything
    // runs, so the job refuses it as the mistake in the input it is
    // (exit 1), at the override, reported once by the first rank.
    fails_alike_on_3_ranks(
        "tests/data/workflows/cold_flow_2d.ej",
        &["body.gas.pressure=\"1 - 2*y\""],
        1,
        &[
            "--set body.gas.pressure=",
            "body `gas` at [0.015625, 0.515625]",
            "pressure -3.125e-2 Pa",
        ],
    );
}

#[test]
fn an_energy_deposit_is_bitwise_on_2_and_3_ranks() {
    // The deposit's weights are summed over every rank's share of the
    // initial particles.
    let dir = tempfile::tempdir().unwrap();
    let workflow = "tests/data/workflows/sedov_2d_quarter.ej";
    let sets = ["run.end_time=0.01", "output.every=0.005"];
    let serial = run(0, workflow, &sets, &dir.path().join("serial"));
    for ranks in [2, 3] {
        let out = run(ranks, workflow, &sets, &dir.path().join(format!("ranks{ranks}")));
        assert_same_run(&serial, &out, &format!("sedov quarter on {ranks} ranks"));
    }
}

/// A checkpoint that one rank cannot write ends every rank with the same
/// error, promptly. The second rank runs in a private mount namespace in
/// which the checkpoint directory is a read-only bind mount: the shared
/// file is writable by the first rank only, as when one node loses write
/// access to a file system. The first snapshot, written before, stays good.
#[test]
fn a_checkpoint_that_one_rank_cannot_write_ends_every_rank_alike() {
    let dir = tempfile::tempdir().unwrap();
    let sets = ["run.end_time=0.15", "output.every=0.05", "checkpoint.every_steps=5"];
    let mut args = run_args(SQUARE, &sets, dir.path());
    args.extend(["--threads".to_string(), "1".to_string()]);
    let checkpoints = dir.path().join("checkpoints");
    std::fs::create_dir_all(&checkpoints).unwrap();
    let quoted: Vec<String> = args.iter().map(|a| format!("'{a}'")).collect();
    let d = checkpoints.display();
    let script = format!(
        "mount --bind {d} {d} && mount -o remount,ro,bind {d} && exec {EXE} {}",
        quoted.join(" ")
    );
    let child = Command::new("mpirun")
        .args(["-n", "1", EXE])
        .args(&args)
        .args([":", "-n", "1", "unshare", "-m", "sh", "-c", &script])
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("mpirun runs");
    let o = common::wait_within(child, 120);
    let msg = text(&o);
    assert_eq!(o.status.code(), Some(3), "{msg}");
    // The collective open fails on every rank (MPI-IO reports the remote
    // failure to the first rank), which reports it once.
    let line = error_line(&o);
    let path = checkpoints.join("checkpoint_00000005.h5");
    assert!(
        line.starts_with(&format!("error: cannot write checkpoint {}: ", path.display()))
            && line.contains("MPI_File_open failed"),
        "{msg}"
    );
    assert_eq!(String::from_utf8_lossy(&o.stderr).matches("error:").count(), 1, "{msg}");
    let names = std::fs::read_dir(&checkpoints)
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok());
    let left: Vec<String> = names.filter(|n| n.starts_with("checkpoint_")).collect();
    assert!(left.is_empty(), "{left:?}");
    assert_eq!(
        read_snapshot(&dir.path().join("out/snapshot_0000.h5"))
            .unwrap()
            .header
            .step,
        0
    );
}
