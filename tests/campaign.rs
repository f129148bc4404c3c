//! `ejecta campaign`: a matrix of runs, killed with SIGKILL (the whole
//! process group, as a batch system does) and started again, skips the
//! members that finished, resumes the interrupted one from its checkpoint,
//! and ends with every member's last snapshot identical to a direct run.

mod common;

use common::{ejecta, root, text};
use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const MEMBERS: [&str; 4] = [
    "00_ssph_cubic_spline",
    "01_ssph_wendland_c4",
    "02_disph_cubic_spline",
    "03_disph_wendland_c4",
];

fn campaign_file(dir: &Path) -> std::path::PathBuf {
    let path = dir.join("c.ejc");
    let workflow = root().join("workflows/verification/sod_1d.ej");
    std::fs::write(
        &path,
        format!(
            "campaign \"c\" {{\n  workflow \"{}\"\n  set \"checkpoint.every_steps=20\"\n  set \"output.every=0.1\"\n  \
             sweep \"simulation.scheme\" {{ values [ssph, disph] }}\n  \
             sweep \"simulation.kernel\" {{ values [cubic_spline, wendland_c4] }}\n}}\n",
            workflow.display()
        ),
    )
    .unwrap();
    path
}

fn has_checkpoint(dir: &Path) -> bool {
    std::fs::read_dir(dir.join("checkpoints")).is_ok_and(|d| {
        d.flatten().any(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            name.starts_with("checkpoint_") && name.ends_with(".h5")
        })
    })
}

#[test]
fn a_killed_campaign_skips_finished_members_and_resumes_the_interrupted_one() {
    let tmp = tempfile::tempdir().unwrap();
    let file = campaign_file(tmp.path());
    let out = tmp.path().join("out");
    let exe = env!("CARGO_BIN_EXE_ejecta");
    let mut child = Command::new(exe)
        .args([
            "campaign",
            file.to_str().unwrap(),
            "--output",
            out.to_str().unwrap(),
            "--threads",
            "1",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .process_group(0)
        .spawn()
        .unwrap();
    // Kill once the first member has finished and the second has left a
    // checkpoint without finishing.
    let t0 = Instant::now();
    let (finished, interrupted) = loop {
        let first = out.join(MEMBERS[0]);
        let second = out.join(MEMBERS[1]);
        if first.join("summary.txt").exists() && has_checkpoint(&second) && !second.join("summary.txt").exists() {
            unsafe { libc::kill(-(child.id() as i32), libc::SIGKILL) };
            break (first, second);
        }
        assert!(t0.elapsed() < Duration::from_secs(120), "the campaign made no progress");
        assert!(
            child.try_wait().unwrap().is_none(),
            "the campaign ended before it could be killed"
        );
        std::thread::sleep(Duration::from_millis(5));
    };
    child.wait().unwrap();
    let before = std::fs::read(finished.join("summary.txt")).unwrap();
    let modified = std::fs::metadata(finished.join("summary.txt"))
        .unwrap()
        .modified()
        .unwrap();
    // Started again, it completes.
    let o = ejecta(&[
        "campaign",
        file.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
        "--threads",
        "2",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_eq!(std::fs::read(finished.join("summary.txt")).unwrap(), before);
    assert_eq!(
        std::fs::metadata(finished.join("summary.txt"))
            .unwrap()
            .modified()
            .unwrap(),
        modified,
        "a finished member was run again"
    );
    let summary = std::fs::read_to_string(interrupted.join("summary.txt")).unwrap();
    assert!(summary.starts_with("resumed 1\n"), "{summary}");
    // Every member's last snapshot equals a direct run of its overrides.
    for (k, m) in MEMBERS.iter().enumerate() {
        let scheme = if k < 2 { "ssph" } else { "disph" };
        let kernel = if k % 2 == 0 { "cubic_spline" } else { "wendland_c4" };
        let direct = tmp.path().join(format!("direct_{m}"));
        let o = ejecta(&[
            "run",
            root().join("workflows/verification/sod_1d.ej").to_str().unwrap(),
            // The campaign's overrides in its order: they are stored in
            // the snapshots.
            "--set",
            "checkpoint.every_steps=20",
            "--set",
            "output.every=0.1",
            "--set",
            &format!("simulation.scheme={scheme}"),
            "--set",
            &format!("simulation.kernel={kernel}"),
            "--output",
            direct.to_str().unwrap(),
            "--checkpoint-dir",
            direct.join("checkpoints").to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", text(&o));
        let last = "snapshot_0002.h5";
        assert!(
            std::fs::read(out.join(m).join(last)).unwrap() == std::fs::read(direct.join(last)).unwrap(),
            "member {m} differs from its direct run"
        );
    }
    // The table has a row per member with its cost.
    let csv = std::fs::read_to_string(out.join("campaign.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let column = |name: &str| {
        header
            .iter()
            .position(|&c| c == name)
            .unwrap_or_else(|| panic!("{name} in {csv}"))
    };
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 4, "{csv}");
    for (row, m) in rows.iter().zip(MEMBERS) {
        // Overrides are quoted and hold no comma in this campaign.
        let cells: Vec<&str> = row.split(',').collect();
        assert_eq!((cells[0], cells[1]), (m, "done"), "{row}");
        let wall: f64 = cells[column("wall_seconds")]
            .parse()
            .unwrap_or_else(|_| panic!("wall time in {row}"));
        let steps: u64 = cells[column("steps")]
            .parse()
            .unwrap_or_else(|_| panic!("steps in {row}"));
        assert!(wall > 0.0 && steps > 0, "{row}");
    }
}

#[test]
fn a_campaign_with_a_bad_member_runs_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let workflow = root().join("workflows/verification/sod_1d.ej");
    let file = tmp.path().join("bad.ejc");
    std::fs::write(
        &file,
        format!(
            "campaign \"bad\" {{\n  workflow \"{}\"\n  sweep \"simulation.scheme\" {{ values [ssph, sph] }}\n}}\n",
            workflow.display()
        ),
    )
    .unwrap();
    let out = tmp.path().join("out");
    let o = ejecta(&["campaign", file.to_str().unwrap(), "--output", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let report = text(&o);
    assert!(
        report.contains("member 01_sph") && report.contains("did you mean `ssph`?"),
        "{report}"
    );
    assert!(!out.exists(), "a member ran");
}

/// The rows of a campaign.csv as (member, status, revision, config).
fn statuses(out: &Path) -> Vec<(String, String, String, String)> {
    let csv = std::fs::read_to_string(out.join("campaign.csv")).expect("campaign.csv");
    csv.lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.splitn(5, ',').collect();
            (f[0].into(), f[1].into(), f[2].into(), f[3].into())
        })
        .collect()
}

/// A member finished by another revision, or from another configuration,
/// is not reused silently: it runs again, or with `--reuse-stale` it is
/// kept and marked stale in campaign.csv.
#[test]
fn results_of_another_revision_or_configuration_are_rerun_or_marked_stale() {
    let tmp = tempfile::tempdir().unwrap();
    let workflow = tmp.path().join("sod.ej");
    let original = std::fs::read_to_string(root().join("workflows/verification/sod_1d.ej")).unwrap();
    std::fs::write(&workflow, &original).unwrap();
    let file = tmp.path().join("c.ejc");
    std::fs::write(
        &file,
        format!(
            "campaign \"c\" {{\n  workflow \"{}\"\n  set \"output.every=0.2\"\n  sweep \"simulation.scheme\" {{ values [disph] }}\n}}\n",
            workflow.display()
        ),
    )
    .unwrap();
    let out = tmp.path().join("out");
    let campaign = |extra: &[&str]| {
        let mut args = vec!["campaign", file.to_str().unwrap(), "--output", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        let o = ejecta(&args);
        assert_eq!(o.status.code(), Some(0), "{}", text(&o));
        statuses(&out)
    };
    let first = campaign(&[]);
    let (member, revision, config) = (&first[0].0, first[0].2.clone(), first[0].3.clone());
    assert_eq!(first[0].1, "done");
    assert_eq!(revision, ejecta_revision(), "the summary records the binary's revision");
    let summary = out.join(member).join("summary.txt");
    // Pretend another revision made it.
    let forged = std::fs::read_to_string(&summary)
        .unwrap()
        .replace(&format!("revision {revision}"), "revision 0123456789ab");
    std::fs::write(&summary, &forged).unwrap();
    let kept = campaign(&["--reuse-stale"]);
    assert_eq!(kept[0].1, "stale (revision 0123456789ab)");
    assert_eq!(std::fs::read_to_string(&summary).unwrap(), forged, "kept as it was");
    let rerun = campaign(&[]);
    assert_eq!(
        (rerun[0].1.as_str(), rerun[0].2.as_str()),
        ("done", revision.as_str()),
        "ran again"
    );
    // The same overrides over a changed workflow are another configuration.
    std::fs::write(&workflow, original.replace("cfl 0.3", "cfl 0.25")).unwrap();
    let changed = campaign(&["--reuse-stale"]);
    assert_eq!(
        changed[0].1,
        format!("stale (configuration {config} from revision {revision})")
    );
    let rerun = campaign(&[]);
    assert_eq!(rerun[0].1, "done");
    assert_ne!(rerun[0].3, config, "the new configuration's result");
}

/// The revision the binary reports in a checkpoint's lineage.
fn ejecta_revision() -> String {
    let dir = tempfile::tempdir().unwrap();
    let (out, ck) = (dir.path().join("o"), dir.path().join("c"));
    let o = ejecta(&[
        "run",
        "-q",
        "workflows/quickstart.ej",
        "--set",
        "run.end_time=0.01",
        "--output",
        out.to_str().unwrap(),
        "--checkpoint-dir",
        ck.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let file = std::fs::read_dir(&ck).unwrap().flatten().next().unwrap().path();
    let o = ejecta(&["inspect", file.to_str().unwrap()]);
    let t = text(&o);
    let line = t
        .lines()
        .find(|l| l.trim_start().starts_with("GitRevision"))
        .expect("GitRevision");
    line.split_whitespace().nth(1).unwrap().to_string()
}
