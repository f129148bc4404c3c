//! Engine behaviour through the binary: reproducibility across thread
//! counts, loud failures, snapshot contents in every dimension.

mod common;

use common::{ejecta, f64s, run, run_stats, snapshot, snapshots, text};
use ejecta::io::OwnedColumn;

/// The 3D benchmark workflow at an eighth of its particles (3 072), for
/// tests that need a 3D run but not its size.
const SMALL_3D: [&str; 2] = [
    "body.left.lattice.spacing=1/64",
    "body.right.lattice.spacing=(1/32, 1/64, 1/64)",
];

fn assert_bitwise_equal(a: &std::path::Path, b: &std::path::Path) {
    let n = snapshots(a);
    assert!(n >= 2);
    assert_eq!(n, snapshots(b));
    for k in 0..n as u32 {
        let (sa, sb) = (snapshot(a, k), snapshot(b, k));
        assert_eq!(sa.header.time.to_bits(), sb.header.time.to_bits());
        assert_eq!(sa.fields.len(), sb.fields.len());
        for (fa, fb) in sa.fields.iter().zip(&sb.fields) {
            assert_eq!(fa.name, fb.name);
            match (&fa.column, &fb.column) {
                (OwnedColumn::F64 { data: x, .. }, OwnedColumn::F64 { data: y, .. }) => {
                    let same = x.len() == y.len() && x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits());
                    assert!(same, "snapshot {k}: {} differs", fa.name);
                }
                (x, y) => assert_eq!(x, y, "snapshot {k}: {} differs", fa.name),
            }
        }
        // Same data, same bytes: snapshots carry no timestamps.
        let file = |dir: &std::path::Path| std::fs::read(dir.join(format!("snapshot_{k:04}.h5"))).unwrap();
        assert!(file(a) == file(b), "snapshot {k}: same data, different bytes");
    }
}

#[test]
fn snapshots_are_bitwise_identical_for_any_thread_count() {
    let cases: [(&str, &[&str]); 3] = [
        (
            "workflows/verification/sedov_2d.ej",
            &["simulation.scheme=disph", "run.end_time=0.02", "output.every=0.01"],
        ),
        (
            "workflows/verification/kh_2d.ej",
            &["simulation.scheme=ssph", "run.end_time=0.1", "output.every=0.05"],
        ),
        (
            "workflows/bench/shocktube_3d.ej",
            &[
                "run.end_time=0.01",
                "output.every=0.005",
                SMALL_3D[0],
                SMALL_3D[1],
                "simulation.kernel.neighbours=60",
            ],
        ),
    ];
    for (workflow, sets) in cases {
        let (_a, one) = run(workflow, sets, &["--threads", "1"]);
        let (_b, two) = run(workflow, sets, &["--threads", "2"]);
        let (_c, three) = run(workflow, sets, &["--threads", "3"]);
        assert_bitwise_equal(&one, &two);
        assert_bitwise_equal(&one, &three);
    }
}

#[test]
fn numerical_failures_stop_the_run_with_exit_3_and_name_the_particle() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = ejecta(&[
        "run",
        "workflows/verification/sod_1d.ej",
        "--output",
        out.to_str().unwrap(),
        "--checkpoint-dir",
        dir.path().join("checkpoints").to_str().unwrap(),
        "--set",
        "run.dt_min=1",
    ]);
    let msg = text(&o);
    assert_eq!(o.status.code(), Some(3), "{msg}");
    for part in [
        "time step collapsed",
        "at particle",
        "body `",
        "material `gas`",
        "position",
        "at step 0",
        "time 0",
    ] {
        assert!(msg.contains(part), "message lacks `{part}`: {msg}");
    }
    // The initial snapshot written before the failure stays readable.
    let first = snapshot(&out, 0);
    assert_eq!(first.header.num_part, 900);
}

#[test]
fn snapshots_hold_the_gadget_fields_in_id_order() {
    for (workflow, dim, sets) in [
        (
            "workflows/verification/sod_1d.ej",
            1usize,
            vec!["run.end_time=0.01", "output.every=0.01"],
        ),
        (
            "workflows/verification/square_2d.ej",
            2,
            vec!["run.end_time=0.01", "output.every=0.01"],
        ),
        (
            "workflows/bench/shocktube_3d.ej",
            3,
            vec!["run.end_time=0.005", "output.every=0.005", SMALL_3D[0], SMALL_3D[1]],
        ),
    ] {
        let (_t, dir) = run(workflow, &sets, &[]);
        let s = snapshot(&dir, 1);
        assert_eq!(s.header.dimension, dim);
        // Each dataset names its SI unit; DISPH adds its own two.
        // Masses and volumes are per unit length or area of the missing
        // dimensions in planar 1D and 2D.
        let per = ["/m^2", "/m", ""][dim - 1];
        let (mass, volume) = (format!("kg{per}"), format!("Pa^alpha m^3{per}"));
        let disph = [("VolumeWeight", volume.as_str()), ("SmoothedPressure", "Pa")];
        let scheme = if dim < 3 { &disph[..] } else { &[] };
        for &(name, unit) in [
            ("Coordinates", "m"),
            ("Velocities", "m/s"),
            ("Masses", mass.as_str()),
            ("Density", "kg/m^3"),
            ("InternalEnergy", "J/kg"),
            ("SmoothingLength", "m"),
            ("Pressure", "Pa"),
            ("SoundSpeed", "m/s"),
            ("PeakPressure", "Pa"),
        ]
        .iter()
        .chain(scheme)
        {
            assert!(s.f64_field(name).is_some(), "{workflow}: {name}");
            assert_eq!(s.field(name).unwrap().unit, unit, "{workflow}: {name}");
        }
        assert_eq!(s.field("VolumeWeight").is_some(), dim < 3, "{workflow}");
        for id in ["ParticleIDs", "MaterialID", "BodyID"] {
            assert_eq!(s.field(id).unwrap().unit, "", "{workflow}: {id}");
        }
        let ids = s.u64_field("ParticleIDs").unwrap();
        assert!(ids.iter().enumerate().all(|(i, &id)| id == i as u64), "ids in order");
        assert_eq!(s.u32_field("MaterialID").unwrap().len(), ids.len());
        // Unused vector components are zero.
        let x = f64s(&s, "Coordinates");
        assert!(x.chunks(3).all(|c| c[dim..].iter().all(|&v| v == 0.0)));
        // The resolved configuration and workflow travel with the data.
        assert!(s.resolved_config.contains("dimensions"));
        assert!(s.workflow_source.contains("simulation"));
    }
}

/// A `Units` attribute that another tool wrote as something other than one
/// string reads as no unit; the snapshot still opens and `inspect` lists it.
#[test]
fn a_units_attribute_that_is_not_a_string_reads_as_no_unit() {
    let (_t, dir) = run(
        "workflows/verification/sod_1d.ej",
        &["run.end_time=0.005", "output.every=0.005"],
        &[],
    );
    let path = dir.join("snapshot_0001.h5");
    {
        let f = hdf5::File::open_rw(&path).unwrap();
        let ds = f.dataset("PartType0/Density").unwrap();
        ds.delete_attr("Units").unwrap();
        let a = ds.new_attr::<f64>().shape(2).create("Units").unwrap();
        a.write(&[1.0f64, 2.0]).unwrap();
    }
    let s = ejecta::io::read_snapshot(&path).unwrap();
    assert_eq!(s.field("Density").unwrap().unit, "");
    assert_eq!(s.field("Pressure").unwrap().unit, "Pa");
    let o = ejecta(&["inspect", path.to_str().unwrap()]);
    let listing = text(&o);
    assert_eq!(o.status.code(), Some(0), "{listing}");
    assert!(listing.contains("Pressure") && listing.contains("Density"), "{listing}");
}

/// h5py and yt open snapshots the engine wrote, in every dimension, and see
/// the values the run wrote (tests/python/check_snapshot.py). Needs the
/// virtual environment scripts/test.sh creates; EJECTA_REQUIRE_PYTHON=1
/// (set by scripts/test.sh) turns its absence into a failure.
#[test]
fn h5py_and_yt_read_engine_snapshots_in_1d_2d_3d() {
    let Some(python) = common::python("h5py/yt check") else {
        return;
    };
    for (workflow, sets) in [
        (
            "workflows/verification/sod_1d.ej",
            vec!["run.end_time=0.01", "output.every=0.01"],
        ),
        (
            "workflows/verification/sedov_2d.ej",
            vec!["run.end_time=0.005", "output.every=0.005"],
        ),
        (
            "workflows/bench/shocktube_3d.ej",
            vec!["run.end_time=0.005", "output.every=0.005", SMALL_3D[0], SMALL_3D[1]],
        ),
    ] {
        let (_t, dir) = run(workflow, &sets, &[]);
        let s = snapshot(&dir, 1);
        let rho = f64s(&s, "Density");
        let x = f64s(&s, "Coordinates");
        let k = s.header.num_part as usize / 3;
        let json = format!(
            "{{\"num_part\": {}, \"time\": {:e}, \"step\": {}, \"dimension\": {}, \"mass_sum\": {:e}, \"density_min\": {:e}, \"density_max\": {:e}, \"particle_id\": {k}, \"particle_coordinates\": [{:e}, {:e}, {:e}]}}",
            s.header.num_part,
            s.header.time,
            s.header.step,
            s.header.dimension,
            f64s(&s, "Masses").iter().sum::<f64>(),
            rho.iter().copied().fold(f64::INFINITY, f64::min),
            rho.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            x[3 * k],
            x[3 * k + 1],
            x[3 * k + 2]
        );
        let expected = dir.join("expected.json");
        std::fs::write(&expected, json).unwrap();
        let o = std::process::Command::new(&python)
            .arg(common::root().join("tests/python/check_snapshot.py"))
            .arg(dir.join("snapshot_0001.h5"))
            .arg(&expected)
            .output()
            .unwrap();
        assert!(o.status.success(), "{workflow}: {}", text(&o));
    }
}

#[test]
fn a_run_never_overwrites_another_runs_snapshots() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let out_s = out.to_str().unwrap();
    let checkpoints = dir.path().join("checkpoints");
    let args = [
        "run",
        "-q",
        "workflows/verification/sod_1d.ej",
        "--output",
        out_s,
        "--checkpoint-dir",
        checkpoints.to_str().unwrap(),
        "--set",
        "run.end_time=0.01",
        "--set",
        "output.every=0.01",
    ];
    let o = ejecta(&args);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let before = std::fs::read(out.join("snapshot_0001.h5")).unwrap();
    // The same run again rewrites identical files.
    let o = ejecta(&args);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(
        std::fs::read(out.join("snapshot_0001.h5")).unwrap() == before,
        "a rerun changed the bytes"
    );
    // A different run is refused, naming the directory, and touches nothing.
    let mut other = args.to_vec();
    other.extend(["--set", "simulation.scheme=ssph"]);
    let o = ejecta(&other);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains(out_s) && text(&o).contains("--force"), "{}", text(&o));
    assert!(
        std::fs::read(out.join("snapshot_0001.h5")).unwrap() == before,
        "a refused run touched the snapshots"
    );
    other.push("--force");
    let o = ejecta(&other);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
}

/// `ejecta run` of the quick start with one override into a fresh
/// directory, which must end within a minute.
fn run_within_a_minute(sets: &[&str]) -> (tempfile::TempDir, std::process::Output) {
    let dir = tempfile::tempdir().unwrap();
    let (out, checkpoints) = (dir.path().join("out"), dir.path().join("checkpoints"));
    let mut args = vec![
        "run",
        "-q",
        "workflows/quickstart.ej",
        "--output",
        out.to_str().unwrap(),
        "--checkpoint-dir",
        checkpoints.to_str().unwrap(),
    ];
    for set in sets {
        args.extend(["--set", set]);
    }
    let o = common::wait_within(common::spawn_piped(&args), 60);
    (dir, o)
}

/// A first step that is itself ~0 collapses against the absolute floor
/// (1e-12 of the end time) at once, naming the particle, step and time;
/// a snapshot cadence below that floor is refused before the run starts.
#[test]
fn runs_that_would_never_end_stop_at_once() {
    for set in ["run.cfl=1e-300", "simulation.gravity=(1e200) m/s2"] {
        let (_dir, o) = run_within_a_minute(&[set]);
        let msg = text(&o);
        assert_eq!(o.status.code(), Some(3), "{set}: {msg}");
        for part in [
            "time step collapsed",
            "at particle",
            "body `left`",
            "at step 0",
            "time 0e0 s",
        ] {
            assert!(msg.contains(part), "{set}: message lacks `{part}`: {msg}");
        }
    }
    let (dir, o) = run_within_a_minute(&["output.every=1e-300"]);
    let msg = text(&o);
    assert_eq!(o.status.code(), Some(1), "{msg}");
    assert!(
        msg.contains("output.every = 1e-300 s is shorter than the shortest step a run takes")
            && msg.contains("2e-13 s"),
        "{msg}"
    );
    assert!(!dir.path().join("out/snapshot_0000.h5").exists());
}

/// A body that holds no particle (wholly inside an earlier one) is a
/// mistake in the workflow: exit 1, naming the body, not a failure of the
/// run.
#[test]
fn a_body_with_no_particles_is_invalid_input() {
    let (_dir, o) = run_within_a_minute(&["body.right.region.min=(-0.5)", "body.right.region.max=(-0.2)"]);
    let msg = text(&o);
    assert_eq!(o.status.code(), Some(1), "{msg}");
    assert!(msg.contains("body `right`"), "{msg}");
}

/// Pressure and sound speed in a snapshot are the equation of state of the
/// written density and internal energy, in both schemes.
#[test]
fn snapshot_pressure_is_the_eos_of_the_written_state() {
    use ejecta::eos::EquationOfState;
    for scheme in ["ssph", "disph"] {
        let (_dir, out) = run(
            "workflows/verification/hugoniot_al_1d.ej",
            &[&format!("simulation.scheme={scheme}"), "run.end_time=0.4 us"],
            &[],
        );
        let s = snapshot(&out, 2);
        let config = ejecta::config::Config::from_ron(&s.resolved_config).unwrap();
        let (rho, u) = (f64s(&s, "Density"), f64s(&s, "InternalEnergy"));
        let (p, c) = (f64s(&s, "Pressure"), f64s(&s, "SoundSpeed"));
        let material = s.u32_field("MaterialID").unwrap();
        let mut worst = 0.0f64;
        for i in 0..rho.len() {
            let eos = &config.materials[material[i] as usize].eos;
            let (pe, ce) = eos.pressure_and_sound_speed(rho[i], u[i]);
            worst = worst
                .max((p[i] - pe).abs() / pe.abs().max(1.0))
                .max((c[i] - ce).abs() / ce);
        }
        println!("{scheme}: largest relative difference from the EOS {worst:e}");
        assert!(worst <= 1e-12, "{scheme}: {worst:e}");
        // The shock has passed: pressures well above zero exist.
        assert!(p.iter().cloned().fold(0.0, f64::max) > 1e10, "{scheme}");
    }
}

/// `ejecta check` declares the bytes per particle of the fields each
/// physics module owns; `--stats` measures what they hold at the end of a
/// run. The particle arrays are allocated to the particle count, so the
/// two agree exactly.
#[test]
fn modules_hold_the_bytes_ejecta_check_declares() {
    let wf = "tests/data/workflows/sod_1e6.ej";
    let check = text(&ejecta(&["check", wf]));
    let line = check
        .lines()
        .find_map(|l| l.trim_start().strip_prefix("modules"))
        .unwrap_or_else(|| panic!("no modules line in:\n{check}"));
    let declared: Vec<(String, f64)> = line
        .trim()
        .trim_end_matches(" (bytes per particle)")
        .split(", ")
        .map(|m| {
            let mut w = m.split(' ');
            let name = w.next().expect("a module name").to_string();
            let bytes = w.next().and_then(|b| b.parse().ok()).expect("its bytes");
            (name, bytes)
        })
        .collect();
    let names: Vec<&str> = declared.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["hydrodynamics", "viscosity", "peak_pressure", "energy_floor"]);
    // 1D: State 64 + 24 D, Derived 124 + 8 D and the peak pressure 8 bytes,
    // 16 of them the modules'.
    assert_eq!(declared[0].1, 212.0);
    let (_t, _dir, stats) = run_stats(wf, &[]);
    for (name, bytes) in &declared {
        let held = stats[&format!("bytes_per_particle_{name}")];
        assert_eq!(held, *bytes, "{name}: {held} bytes held per particle, {bytes} declared");
    }
}
