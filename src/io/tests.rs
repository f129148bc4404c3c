use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use super::*;
use crate::config::Material;
use crate::eos::{IdealGas, Tension, Tillotson};

fn materials() -> Vec<Material> {
    vec![
        Material {
            name: "basalt".into(),
            eos: Tillotson {
                rho0: 2700.0,
                big_a: 2.67e10,
                big_b: 2.67e10,
                a: 0.5,
                b: 1.5,
                alpha: 5.0,
                beta: 5.0,
                e0: 4.87e8,
                e_iv: 4.72e6,
                e_cv: 1.82e7,
                tension: Tension::Cut { eta_cut: 0.9 },
                cs_min: 0.0,
            }
            .into(),
            source: Some("Benz & Asphaug (1999)".into()),
            strength: None,
        },
        Material {
            name: "air".into(),
            eos: IdealGas { gamma: 1.4 }.into(),
            source: None,
            strength: None,
        },
    ]
}

/// Deterministic values with full-precision bit patterns.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Columns as the engine would hand them over; vectors are N×3 with the
/// unused axes zero.
struct Sample {
    header: SnapshotHeader,
    coords: Vec<f64>,
    vel: Vec<f64>,
    mass: Vec<f64>,
    rho: Vec<f64>,
    u: Vec<f64>,
    h: Vec<f64>,
    p: Vec<f64>,
    cs: Vec<f64>,
    ids: Vec<u64>,
    mat: Vec<u32>,
    body: Vec<u32>,
}

impl Sample {
    fn new(dim: usize, n: usize) -> Sample {
        let mut r = Lcg(dim as u64 * 7919 + n as u64);
        let mut vec3 = |scale: f64| -> Vec<f64> {
            (0..n * 3)
                .map(|k| if k % 3 < dim { scale * (r.next() - 0.5) } else { 0.0 })
                .collect()
        };
        let coords = vec3(2.0);
        let vel = vec3(1.0e3);
        let mut r = Lcg(n as u64 + 17);
        let mut scalar = |base: f64| -> Vec<f64> { (0..n).map(|_| base * (1.0 + r.next())).collect() };
        let mut box_size = [0.0; 3];
        box_size[..dim].fill(2.0);
        Sample {
            header: SnapshotHeader {
                time: 1.25e-3 + dim as f64 * 1e-17,
                step: 40 + dim as u64,
                dimension: dim,
                box_size,
                scheme: "disph".into(),
                num_part: n as u64,
                energy_injected: Some(1.25e3),
                energy_absorbed: Some(2.5e2),
            },
            coords,
            vel,
            mass: scalar(1e-3),
            rho: scalar(2700.0),
            u: scalar(1e5),
            h: scalar(0.05),
            p: scalar(1e9),
            cs: scalar(3000.0),
            ids: (0..n as u64).map(|i| i * 3 + (1 << 40)).collect(),
            mat: (0..n as u32).map(|i| i % 2).collect(),
            body: (0..n as u32).map(|i| i / 5).collect(),
        }
    }

    fn fields(&self) -> Vec<Field<'_>> {
        vec![
            Field::f64("Coordinates", &self.coords, 3),
            Field::f64("Velocities", &self.vel, 3),
            Field::f64("Masses", &self.mass, 1),
            Field::f64("Density", &self.rho, 1),
            Field::f64("InternalEnergy", &self.u, 1),
            Field::f64("SmoothingLength", &self.h, 1),
            Field::f64("Pressure", &self.p, 1),
            Field::f64("SoundSpeed", &self.cs, 1),
            Field::u64("ParticleIDs", &self.ids),
            Field::u32("MaterialID", &self.mat),
            Field::u32("BodyID", &self.body),
        ]
    }
}

const WORKFLOW: &str = "scene \"test\" {\n  dimensions 3 // Ω ≤ 1 m/s²\n}\n";
const RESOLVED: &str = "(name: \"test\", dimensions: 3)";

fn write(path: &Path, sample: &Sample, materials: &[Material]) -> Result<(), IoError> {
    let prov = Provenance {
        workflow_source: WORKFLOW,
        resolved_config: RESOLVED,
        materials,
    };
    write_snapshot(path, &sample.header, &sample.fields(), &prov)
}

fn bits_equal(a: &Column, b: &Column) -> bool {
    match (a, b) {
        (Column::F64 { data: x, width: wx }, Column::F64 { data: y, width: wy }) => {
            wx == wy && x.len() == y.len() && x.iter().zip(y.iter()).all(|(p, q)| p.to_bits() == q.to_bits())
        }
        (Column::U64(x), Column::U64(y)) => x == y,
        (Column::U32(x), Column::U32(y)) => x == y,
        _ => false,
    }
}

#[test]
fn round_trip_1d_2d_3d_is_bitwise() {
    let dir = tempfile::tempdir().unwrap();
    let mats = materials();
    for dim in 1..=3 {
        let sample = Sample::new(dim, 23);
        // The parent directory does not exist yet.
        let path = dir.path().join(format!("run{dim}/snapshot_0001.h5"));
        write(&path, &sample, &mats).unwrap();
        assert_eq!(temporaries(path.parent().unwrap()), Vec::<String>::new());

        let snap = read_snapshot(&path).unwrap();
        assert_eq!(snap.header, sample.header);
        assert_eq!(snap.header.time.to_bits(), sample.header.time.to_bits());
        assert_eq!(snap.workflow_source, WORKFLOW);
        assert_eq!(snap.resolved_config, RESOLVED);
        assert_eq!(snap.material_names, ["basalt", "air"]);
        let written = sample.fields();
        let names: Vec<&str> = snap.fields.iter().map(|f| f.name.as_str()).collect();
        let expected: Vec<&str> = written.iter().map(|f| f.name).collect();
        assert_eq!(names, expected, "fields read back in write order");
        for f in &written {
            let back = snap.field(f.name).unwrap().column.as_column();
            assert!(bits_equal(&f.column, &back), "{dim}D field {} differs", f.name);
        }
        let (coords, width) = snap.f64_field("Coordinates").unwrap();
        assert_eq!((coords.len(), width), (69, 3));
        assert_eq!(snap.u64_field("ParticleIDs").unwrap(), &sample.ids[..]);
        assert_eq!(snap.u32_field("MaterialID").unwrap(), &sample.mat[..]);
        assert!(snap.u32_field("Density").is_none());
        assert!(snap.f64_field("Nothing").is_none());
    }
}

#[test]
fn file_follows_the_gadget_layout() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("snap.h5");
    let sample = Sample::new(2, 10);
    write(&path, &sample, &materials()).unwrap();

    let file = hdf5::File::open(&path).unwrap();
    let h = file.group("Header").unwrap();
    let u64s = |name: &str| h.attr(name).unwrap().read_raw::<u64>().unwrap();
    assert_eq!(u64s("NumPart_ThisFile"), [10, 0, 0, 0, 0, 0]);
    assert_eq!(u64s("NumPart_Total"), [10, 0, 0, 0, 0, 0]);
    let high: Vec<u32> = h.attr("NumPart_Total_HighWord").unwrap().read_raw().unwrap();
    assert_eq!(high, [0; 6]);
    let mass_table: Vec<f64> = h.attr("MassTable").unwrap().read_raw().unwrap();
    assert_eq!(mass_table, [0.0; 6]);
    let scalar = |name: &str| h.attr(name).unwrap().read_scalar::<f64>().unwrap();
    assert_eq!(scalar("BoxSize"), 2.0);
    assert_eq!(scalar("HubbleParam"), 1.0);
    assert_eq!(scalar("OmegaLambda"), 0.0);
    let int = |name: &str| h.attr(name).unwrap().read_scalar::<i32>().unwrap();
    assert_eq!(int("Dimension"), 2);
    assert_eq!(int("NumFilesPerSnapshot"), 1);
    assert_eq!(int("Flag_DoublePrecision"), 1);
    assert_eq!(h5::read_attr_str(&h, "Code").unwrap(), "ejecta");
    assert_eq!(h5::read_attr_str(&h, "CodeVersion").unwrap(), env!("CARGO_PKG_VERSION"));

    let units = file.group("Units").unwrap();
    let unit = |name: &str| units.attr(name).unwrap().read_scalar::<f64>().unwrap();
    assert_eq!(unit("UnitLength_in_cm"), 100.0);
    assert_eq!(unit("UnitMass_in_g"), 1000.0);
    assert_eq!(unit("UnitVelocity_in_cm_per_s"), 100.0);
    assert_eq!(unit("UnitTime_in_s"), 1.0);
    assert_eq!(h5::read_attr_str(&units, "System").unwrap(), "SI");

    let m0 = file.group("Materials/0").unwrap();
    let param = |g: &hdf5::Group, name: &str| g.attr(name).unwrap().read_scalar::<f64>().unwrap();
    assert_eq!(h5::read_attr_str(&m0, "Name").unwrap(), "basalt");
    assert_eq!(h5::read_attr_str(&m0, "EOS").unwrap(), "tillotson");
    assert_eq!(h5::read_attr_str(&m0, "Tension").unwrap(), "cut");
    assert_eq!(param(&m0, "A"), 2.67e10);
    assert_eq!(param(&m0, "E_cv"), 1.82e7);
    assert_eq!(param(&m0, "eta_cut"), 0.9);
    assert_eq!(h5::read_attr_str(&m0, "Source").unwrap(), "Benz & Asphaug (1999)");
    let m1 = file.group("Materials/1").unwrap();
    assert_eq!(h5::read_attr_str(&m1, "EOS").unwrap(), "ideal_gas");
    assert_eq!(param(&m1, "gamma"), 1.4);
    assert!(m1.attr("Source").is_err());

    let pt = file.group("PartType0").unwrap();
    assert_eq!(pt.dataset("Coordinates").unwrap().shape(), [10, 3]);
    assert_eq!(pt.dataset("Density").unwrap().shape(), [10]);
}

/// The `DATATYPE` block of the first attribute `name` after `GROUP "group"`
/// in `h5dump -H` output.
fn h5dump_attribute_type(dump: &str, group: &str, name: &str) -> Option<String> {
    let dump = &dump[dump.find(&format!("GROUP \"{group}\""))?..];
    let start = dump.find(&format!("ATTRIBUTE \"{name}\""))?;
    let rest = &dump[start..];
    let end = rest.find("DATASPACE")?;
    Some(rest[..end].to_string())
}

#[test]
fn h5dump_shows_fixed_length_string_attributes() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("snap.h5");
    write(&path, &Sample::new(3, 4), &materials()).unwrap();
    let output = match Command::new("h5dump").arg("-H").arg(&path).output() {
        Ok(o) => o,
        Err(_) => {
            println!("note: h5dump not found (apt-get install hdf5-tools); sub-check skipped");
            return;
        }
    };
    assert!(output.status.success(), "h5dump failed: {output:?}");
    let dump = String::from_utf8_lossy(&output.stdout);
    let strings = [
        ("Header", "Scheme", 5),
        ("Header", "Code", 6),
        ("Units", "System", 2),
        ("0", "EOS", 9),
    ];
    for (group, name, len) in strings {
        let block = h5dump_attribute_type(&dump, group, name).unwrap_or_else(|| panic!("{name}:\n{dump}"));
        assert!(block.contains("H5T_STRING"), "{block}");
        assert!(block.contains(&format!("STRSIZE {len};")), "{block}");
        assert!(!block.contains("H5T_VARIABLE"), "{block}");
    }
    let source = h5dump_attribute_type(&dump, "Workflow", "Source").unwrap();
    assert!(source.contains(&format!("STRSIZE {};", WORKFLOW.len())), "{source}");
    assert!(source.contains("H5T_CSET_UTF8"), "non-ASCII text is UTF-8: {source}");
}

#[test]
fn xdmf_sidecar_references_every_dataset() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("snapshot_0007.h5");
    let sample = Sample::new(3, 12);
    write(&path, &sample, &materials()).unwrap();
    let xmf_path = dir.path().join("snapshot_0007.xmf");
    assert_eq!(xdmf_path(&path), xmf_path);
    assert_eq!(temporaries(dir.path()), Vec::<String>::new());
    let xmf = fs::read_to_string(&xmf_path).unwrap();
    assert!(xmf.contains("TopologyType=\"Polyvertex\" NumberOfElements=\"12\""));
    assert!(xmf.contains("GeometryType=\"XYZ\""));
    for f in sample.fields() {
        assert!(
            xmf.contains(&format!(">snapshot_0007.h5:/PartType0/{}<", f.name)),
            "{} missing:\n{xmf}",
            f.name
        );
    }
    assert!(xmf.contains("Name=\"Velocities\" AttributeType=\"Vector\""));
    assert!(xmf.contains("Name=\"Density\" AttributeType=\"Scalar\""));
    assert!(xmf.contains(
        "Dimensions=\"12\" NumberType=\"Int\" Precision=\"8\" Format=\"HDF\">snapshot_0007.h5:/PartType0/ParticleIDs"
    ));
    assert!(xmf.contains("NumberType=\"UInt\" Precision=\"4\""));
    // Coordinates are the geometry, not an attribute.
    assert!(!xmf.contains("Attribute Name=\"Coordinates\""));

    // Without coordinates there is no geometry, so no sidecar.
    let other = dir.path().join("nocoords.h5");
    let header = SnapshotHeader {
        num_part: 12,
        energy_injected: None,
        energy_absorbed: None,
        ..sample.header.clone()
    };
    let prov = Provenance {
        workflow_source: "",
        resolved_config: "",
        materials: &[],
    };
    write_snapshot(&other, &header, &[Field::f64("Density", &sample.rho, 1)], &prov).unwrap();
    assert!(!xdmf_path(&other).exists());
    let snap = read_snapshot(&other).unwrap();
    assert!(snap.material_names.is_empty());
    assert_eq!(snap.workflow_source, "");
}

#[test]
fn xdmf_path_replaces_hdf5_extensions_only() {
    assert_eq!(xdmf_path(Path::new("a/s_1.h5")), PathBuf::from("a/s_1.xmf"));
    assert_eq!(xdmf_path(Path::new("s.hdf5")), PathBuf::from("s.xmf"));
    assert_eq!(xdmf_path(Path::new("s.0003")), PathBuf::from("s.0003.xmf"));
}

/// Makes a directory unwritable even for root (chmod, then `chattr +i`) and
/// restores it on drop.
struct ReadOnlyDir {
    path: PathBuf,
    immutable: bool,
}

fn writable(dir: &Path) -> bool {
    let probe = dir.join(".probe");
    let ok = fs::write(&probe, b"x").is_ok();
    let _ = fs::remove_file(&probe);
    ok
}

impl ReadOnlyDir {
    /// `None` when this machine cannot make a read-only directory.
    fn new(path: &Path) -> Option<ReadOnlyDir> {
        use std::os::unix::fs::PermissionsExt;
        fs::create_dir_all(path).unwrap();
        fs::set_permissions(path, fs::Permissions::from_mode(0o555)).unwrap();
        let mut guard = ReadOnlyDir {
            path: path.to_path_buf(),
            immutable: false,
        };
        if writable(path) {
            // Root ignores permission bits; the immutable flag still holds.
            guard.immutable = Command::new("chattr")
                .arg("+i")
                .arg(path)
                .status()
                .map(|s| s.success())
                .unwrap_or(false);
        }
        if writable(path) {
            return None;
        }
        Some(guard)
    }
}

impl Drop for ReadOnlyDir {
    fn drop(&mut self) {
        use std::os::unix::fs::PermissionsExt;
        if self.immutable {
            let _ = Command::new("chattr").arg("-i").arg(&self.path).status();
        }
        let _ = fs::set_permissions(&self.path, fs::Permissions::from_mode(0o755));
    }
}

#[test]
fn write_into_read_only_directory_fails_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let ro = dir.path().join("ro");
    let path = ro.join("snapshot_0003.h5");
    let sample = Sample::new(1, 5);
    match ReadOnlyDir::new(&ro) {
        Some(_guard) => {
            let err = write(&path, &sample, &materials()).unwrap_err();
            let msg = err.to_string();
            assert_eq!(err.path(), path);
            assert!(
                msg.starts_with(&format!("cannot write snapshot {}: ", path.display())),
                "{msg}"
            );
            assert!(
                msg.contains("Permission denied") || msg.contains("Operation not permitted"),
                "{msg}"
            );
            assert!(matches!(err.kind(), IoErrorKind::Os(_)));
            assert!(std::error::Error::source(&err).is_some());
            assert!(!path.exists());
            assert_eq!(temporaries(path.parent().unwrap()), Vec::<String>::new());
        }
        None => println!("note: cannot make a read-only directory here; sub-check skipped"),
    }

    // A parent that is a regular file fails the same way, for any user.
    let blocker = dir.path().join("file");
    fs::write(&blocker, b"not a directory").unwrap();
    let path = blocker.join("snapshot_0003.h5");
    let err = write(&path, &sample, &materials()).unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.starts_with(&format!("cannot write snapshot {}: ", path.display())),
        "{msg}"
    );
    assert!(msg.contains("Not a directory") || msg.contains("File exists"), "{msg}");
}

#[test]
fn failed_write_keeps_the_earlier_snapshot() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("snapshot_0001.h5");
    let first = Sample::new(3, 8);
    write(&path, &first, &materials()).unwrap();
    let before = fs::read(&path).unwrap();

    // Invalid input is refused before anything is touched.
    let mut bad = Sample::new(3, 8);
    bad.rho.pop();
    let err = write(&path, &bad, &materials()).unwrap_err();
    assert!(
        err.to_string().contains("field Density has 7 values, expected 8"),
        "{err}"
    );

    // The temporary file cannot be created (its name, longer than the
    // target's, exceeds the file system's limit): the target stays as it was.
    let long = dir.path().join(format!("snapshot_{}.h5", "1".repeat(240)));
    fs::copy(&path, &long).unwrap();
    let err = write(&long, &Sample::new(3, 9), &materials()).unwrap_err();
    assert!(err
        .to_string()
        .starts_with(&format!("cannot write snapshot {}", long.display())));
    assert!(err.to_string().contains("File name too long"), "{err}");
    assert_eq!(fs::read(&long).unwrap(), before);
    assert_eq!(temporaries(dir.path()), Vec::<String>::new());

    // A later successful write replaces it.
    write(&path, &Sample::new(3, 9), &materials()).unwrap();
    assert_eq!(read_snapshot(&path).unwrap().header.num_part, 9);
}

#[test]
fn invalid_fields_are_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.h5");
    let s = Sample::new(2, 4);
    let prov = Provenance {
        workflow_source: "",
        resolved_config: "",
        materials: &[],
    };
    let check = |fields: &[Field], header: &SnapshotHeader, needle: &str| {
        let err = write_snapshot(&path, header, fields, &prov).unwrap_err();
        assert!(matches!(err.kind(), IoErrorKind::Invalid(_)));
        assert!(err.to_string().contains(needle), "{err}");
        assert!(!path.exists());
    };
    let twice = [Field::f64("Masses", &s.mass, 1), Field::f64("Masses", &s.mass, 1)];
    check(&twice, &s.header, "field Masses is given twice");
    check(
        &[Field::f64("Coordinates", &s.coords[..8], 2)],
        &s.header,
        "field Coordinates must be f64 with 3 components",
    );
    check(&[Field::f64("a/b", &s.mass, 1)], &s.header, "invalid field name");
    check(&[Field::f64("Masses", &s.mass, 0)], &s.header, "0 components");
    let bad_dim = SnapshotHeader {
        dimension: 4,
        ..s.header.clone()
    };
    check(&[], &bad_dim, "dimension must be 1, 2 or 3");
}

#[test]
fn large_and_unicode_provenance_round_trips() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.h5");
    // Over HDF5's 64 KiB limit for compact attributes.
    let source: String = (0..6000)
        .map(|i| format!("body b{i} {{ material \"basalt\" }} // ρ ≈ 2700 kg/m³\n"))
        .collect();
    assert!(source.len() > 200_000);
    let s = Sample::new(3, 3);
    let mut mats = materials();
    mats[1].name = "glace ü".into();
    let prov = Provenance {
        workflow_source: &source,
        resolved_config: RESOLVED,
        materials: &mats,
    };
    write_snapshot(&path, &s.header, &s.fields(), &prov).unwrap();
    let snap = read_snapshot(&path).unwrap();
    assert_eq!(snap.workflow_source, source);
    assert_eq!(snap.material_names, ["basalt", "glace ü"]);
}

#[test]
fn empty_snapshot_round_trips() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("empty.h5");
    let s = Sample::new(3, 0);
    write(&path, &s, &materials()).unwrap();
    let snap = read_snapshot(&path).unwrap();
    assert_eq!(snap.header.num_part, 0);
    assert_eq!(snap.f64_field("Coordinates").unwrap(), (&[][..], 3));
    assert_eq!(snap.u64_field("ParticleIDs").unwrap(), &[] as &[u64]);
}

#[test]
fn read_errors_name_the_path_and_cause() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.h5");
    let err = read_snapshot(&missing).unwrap_err();
    assert_eq!(
        err.to_string(),
        format!("cannot read snapshot {}: No such file or directory", missing.display())
    );
    let not_hdf5 = dir.path().join("text.h5");
    fs::write(&not_hdf5, "hello").unwrap();
    let err = read_snapshot(&not_hdf5).unwrap_err();
    assert!(matches!(err.kind(), IoErrorKind::Hdf5(_)));
    assert!(err
        .to_string()
        .starts_with(&format!("cannot read snapshot {}: ", not_hdf5.display())));
}

/// Summary values that `tests/python/check_snapshot.py` compares against.
fn expected_json(s: &Sample) -> String {
    let mass_sum: f64 = s.mass.iter().sum();
    let rho_min = s.rho.iter().copied().fold(f64::INFINITY, f64::min);
    let rho_max = s.rho.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let k = s.ids.len() / 2;
    format!(
        "{{\"num_part\": {}, \"time\": {:?}, \"step\": {}, \"dimension\": {}, \
         \"mass_sum\": {:?}, \"density_min\": {:?}, \"density_max\": {:?}, \
         \"particle_id\": {}, \"particle_coordinates\": [{:?}, {:?}, {:?}]}}",
        s.header.num_part,
        s.header.time,
        s.header.step,
        s.header.dimension,
        mass_sum,
        rho_min,
        rho_max,
        s.ids[k],
        s.coords[3 * k],
        s.coords[3 * k + 1],
        s.coords[3 * k + 2]
    )
}

#[test]
fn yt_and_h5py_open_1d_2d_3d_snapshots() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let python = root.join(".venv/bin/python");
    if !python.exists() {
        assert!(
            std::env::var_os("EJECTA_REQUIRE_PYTHON").is_none(),
            "EJECTA_REQUIRE_PYTHON is set but .venv is missing"
        );
        println!("note: no .venv (run scripts/python-env.sh); yt/h5py check skipped");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    // EJECTA_IO_TEST_OUT=DIR keeps the files for inspection.
    let out_dir = std::env::var_os("EJECTA_IO_TEST_OUT").map(PathBuf::from);
    let out_dir = out_dir.as_deref().unwrap_or(dir.path());
    for dim in 1..=3 {
        let s = Sample::new(dim, 64);
        let path = out_dir.join(format!("snapshot_{dim}d.h5"));
        write(&path, &s, &materials()).unwrap();
        let json = out_dir.join(format!("expected_{dim}d.json"));
        fs::write(&json, expected_json(&s)).unwrap();
        let out = Command::new(&python)
            .arg(root.join("tests/python/check_snapshot.py"))
            .arg(&path)
            .arg(&json)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{dim}D check failed:\n{}\n{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        // ParaView's XDMF reader, where the venv has VTK (optional).
        let has_vtk = Command::new(&python)
            .args(["-c", "import vtkmodules.vtkIOXdmf2"])
            .output()
            .is_ok_and(|o| o.status.success());
        if !has_vtk {
            if dim == 1 {
                println!("note: no vtk in .venv (pip install vtk); XDMF reader check skipped");
            }
            continue;
        }
        let out = Command::new(&python)
            .arg(root.join("tests/python/check_xdmf.py"))
            .arg(xdmf_path(&path))
            .arg(&path)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{dim}D XDMF check failed:\n{}\n{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

mod checkpoints {
    use super::materials;
    use crate::io::checkpoint::is_checkpoint;
    use crate::io::{read_checkpoint, write_checkpoint, CheckpointContent, Field, IoErrorKind, OwnedColumn, Value};

    fn write(path: &std::path::Path) {
        let pos: Vec<f64> = (0..30).map(|i| i as f64 * 0.25).collect();
        let ids: Vec<u64> = (0..10).rev().collect();
        let u: Vec<f64> = (0..10).map(|i| 1.0 + i as f64).collect();
        let tree: Vec<u32> = vec![0, 10, 0, 0];
        let header = [
            ("Time", Value::F64(0.1 + 0.2)),
            ("Step", Value::U64(42)),
            ("Scheme", Value::Str("disph".into())),
        ];
        let content = CheckpointContent {
            header: &header,
            workflow_source: "simulation \"x\" { }",
            overrides: &["run.end_time=1".to_string()],
            resolved_config: "(name: \"x\")",
            lineage: "[]",
            materials: &materials(),
            particles: &[
                Field::u64("ParticleIDs", &ids),
                Field::f64("Coordinates", &pos, 3),
                Field::f64("InternalEnergy", &u, 1),
            ],
            engine: &[Field::u32("TreeTopology", &tree)],
        };
        write_checkpoint(path, &content).unwrap();
    }

    #[test]
    fn round_trip_keeps_every_bit_and_the_header() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("checkpoint_00000042.h5");
        write(&path);
        assert!(is_checkpoint(&path));
        let c = read_checkpoint(&path).unwrap();
        assert_eq!(c.f64("Time").unwrap().to_bits(), (0.1f64 + 0.2).to_bits());
        assert_eq!(c.u64("Step"), Ok(42));
        assert_eq!(c.str("Scheme"), Ok("disph"));
        assert_eq!(c.overrides, ["run.end_time=1"]);
        assert_eq!(c.workflow_source, "simulation \"x\" { }");
        let coords = c.particle_field("Coordinates").unwrap();
        assert_eq!(
            coords.column,
            OwnedColumn::F64 {
                data: (0..30).map(|i| i as f64 * 0.25).collect(),
                width: 3
            }
        );
        assert_eq!(
            c.engine_field("TreeTopology").unwrap().column,
            OwnedColumn::U32(vec![0, 10, 0, 0])
        );
        assert!(c.f64("Step").is_err() && c.u64("Missing").is_err());
    }

    #[test]
    fn every_kind_of_damage_is_detected() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("c.h5");
        let damaged = |f: &dyn Fn(&std::path::Path), expect: &str| {
            write(&path);
            f(&path);
            let e = read_checkpoint(&path).unwrap_err();
            assert!(matches!(e.kind(), IoErrorKind::Damaged(_)), "{e}");
            assert!(e.to_string().contains(expect), "{e}");
        };
        damaged(
            &|p| {
                let f = hdf5::File::open_rw(p).unwrap();
                f.dataset("Particles/InternalEnergy")
                    .unwrap()
                    .write_raw(&[9.0f64; 10])
                    .unwrap();
            },
            "InternalEnergy fails its checksum",
        );
        damaged(
            &|p| {
                let f = hdf5::File::open_rw(p).unwrap();
                f.group("Provenance")
                    .unwrap()
                    .attr("Overrides")
                    .unwrap()
                    .write_raw(&[hdf5::types::FixedAscii::<14>::from_ascii(b"run.end_time=2").unwrap()])
                    .unwrap();
            },
            "the header fails its checksum",
        );
        damaged(
            &|p| {
                let f = hdf5::File::open_rw(p).unwrap();
                f.group("Particles").unwrap().unlink("Coordinates").unwrap();
            },
            "Particles/Coordinates is missing",
        );
        damaged(
            &|p| {
                let len = std::fs::metadata(p).unwrap().len();
                std::fs::OpenOptions::new()
                    .write(true)
                    .open(p)
                    .unwrap()
                    .set_len(len - 200)
                    .unwrap();
            },
            "",
        );
    }
}

/// Temporary files left in `dir`.
fn temporaries(dir: &Path) -> Vec<String> {
    fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(".tmp"))
        .collect()
}

#[test]
fn temporary_names_are_unique_to_the_process_and_the_write() {
    let path = Path::new("out/snapshot_0001.h5");
    let (a, b) = (atomic::tmp_path(path), atomic::tmp_path(path));
    assert_ne!(a, b);
    let prefix = format!("out/snapshot_0001.h5.{}.", std::process::id());
    for t in [&a, &b] {
        let name = t.to_str().unwrap();
        let n = name.strip_prefix(&prefix).and_then(|r| r.strip_suffix(".tmp"));
        assert!(n.is_some_and(|n| n.parse::<u64>().is_ok()), "{name}");
    }
}

/// A FIFO is refused without blocking the reader (opening one for reading
/// waits for a writer); so are directories.
#[test]
fn only_regular_files_are_opened() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("snapshot_0001.h5");
    let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o644) }, 0);
    let err = read_snapshot(&fifo).unwrap_err().to_string();
    assert!(err.ends_with("not a regular file (a FIFO)"), "{err}");
    let err = read_checkpoint(dir.path()).unwrap_err().to_string();
    assert!(err.ends_with("not a regular file (a directory)"), "{err}");
}
