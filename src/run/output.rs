//! Snapshot assembly: the engine's arrays, reordered by particle id and
//! padded to three components, handed to the I/O layer. On several ranks
//! each rank first receives the particles of its block of ids and writes
//! those rows of the shared file.

use super::engine::Engine;
use crate::config::{Config, Geometry, SNAPSHOT_FIELDS};
use crate::eos::EquationOfState;
use crate::io::{self, Field, IoError, Provenance, SnapshotHeader};
use crate::sph::particles::{Derived, State};
use crate::workflow::Workflow;
use std::path::{Path, PathBuf};

pub fn snapshot_path(dir: &Path, index: u64) -> PathBuf {
    dir.join(format!("snapshot_{index:04}.h5"))
}

/// The index of a file named `snapshot_<digits>.h5`.
pub fn snapshot_index(path: &Path) -> Option<u64> {
    super::checkpoints::numbered(path, "snapshot_")
}

fn by_id<T: Copy>(order: &[usize], v: &[T]) -> Vec<T> {
    order.iter().map(|&i| v[i]).collect()
}

/// Rows of `width` values, reordered by id.
fn rows_by_id(order: &[usize], v: &[f64], width: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(width * order.len());
    for &i in order {
        out.extend_from_slice(&v[i * width..(i + 1) * width]);
    }
    out
}

fn padded<const D: usize>(order: &[usize], v: &[[f64; D]]) -> Vec<f64> {
    let mut out = Vec::with_capacity(3 * order.len());
    for &i in order {
        for a in 0..3 {
            out.push(if a < D { v[i][a] } else { 0.0 });
        }
    }
    out
}

/// Writes the current state of `sim` as one snapshot.
pub fn write<const D: usize>(sim: &dyn Engine<D>, workflow: &Workflow, path: &Path) -> Result<(), IoError> {
    let blocks;
    let (s, d, first) = if sim.comm().is_distributed() {
        blocks = sim.id_block();
        (&blocks.0, &blocks.1, blocks.2)
    } else {
        (sim.state(), sim.derived(), 0)
    };
    let config: &Config = &workflow.config;
    let mut order = vec![0usize; s.len()];
    for (i, &id) in s.id.iter().enumerate() {
        order[id as usize - first] = i;
    }
    let columns = Columns::new(sim, config, s, d, &order);
    let wanted = |name: &str| {
        config.output.fields.is_empty()
            || config.output.fields.iter().any(|f| f == name)
            || !SNAPSHOT_FIELDS.contains(&name)
    };
    let resolved = config.to_ron();
    let prov = Provenance {
        workflow_source: &workflow.source,
        resolved_config: &resolved,
        materials: &config.materials,
    };
    io::write_shared_snapshot(path, &header(sim, config), &columns.fields(wanted), &prov, sim.comm())
}

/// A snapshot column of f64 in id order: name, SI unit, components per
/// particle and values.
type Values<'a> = (&'a str, String, usize, Vec<f64>);

/// What the unit of an extensive quantity (a mass) is per: the scene's
/// missing dimensions, which planar 1D and 2D runs take as unit lengths.
fn per_missing_dimensions<const D: usize>(config: &Config) -> &'static str {
    match (D, config.geometry) {
        (1, _) => "/m^2",
        (2, Geometry::Cartesian) => "/m",
        _ => "",
    }
}

/// A snapshot's columns, in id order.
struct Columns<'a> {
    coords: Vec<f64>,
    vels: Vec<f64>,
    scalars: Vec<Values<'a>>,
    ids: Vec<u64>,
    material: Vec<u32>,
    body: Vec<u32>,
}

impl<'a> Columns<'a> {
    /// The columns of state `s` and derived `d` of `sim`, the particles in
    /// `order`.
    fn new<const D: usize>(
        sim: &'a dyn Engine<D>,
        config: &Config,
        s: &State<D>,
        d: &Derived<D>,
        order: &[usize],
    ) -> Self {
        // The equation of state of the written density and energy, not the
        // predicted state the forces saw: a snapshot is self-consistent.
        let (pressure, sound_speed): (Vec<f64>, Vec<f64>) = order
            .iter()
            .map(|&i| sim.eos()[s.material[i] as usize].pressure_and_sound_speed(s.rho[i], s.u[i]))
            .unzip();
        let per = per_missing_dimensions::<D>(config);
        let mut scalars: Vec<Values> = vec![
            ("Masses", format!("kg{per}"), 1, by_id(order, &s.mass)),
            ("Density", "kg/m^3".into(), 1, by_id(order, &s.rho)),
            ("InternalEnergy", "J/kg".into(), 1, by_id(order, &s.u)),
            ("SmoothingLength", "m".into(), 1, by_id(order, &s.h)),
            ("Pressure", "Pa".into(), 1, pressure),
            ("SoundSpeed", "m/s".into(), 1, sound_speed),
        ];
        // The fields the modules declare for snapshots, then the scheme's.
        let declared = crate::physics::columns(&sim.settings().modules).into_iter();
        scalars.extend(declared.filter(|c| c.snapshot).map(|c| {
            let v = rows_by_id(order, s.columns.get(c.name), c.width);
            (c.dataset, c.unit.to_string(), c.width, v)
        }));
        scalars.extend(sim.scheme_fields(d).into_iter().map(|o| {
            let unit = if o.extensive {
                format!("{}{per}", o.unit)
            } else {
                o.unit.to_string()
            };
            (o.name, unit, 1, by_id(order, &o.values))
        }));
        Columns {
            coords: padded(order, &s.pos),
            vels: padded(order, &s.vel),
            scalars,
            ids: by_id(order, &s.id),
            material: by_id(order, &s.material),
            body: by_id(order, &s.body),
        }
    }

    /// The columns `wanted` names, coordinates and ids always.
    fn fields(&self, wanted: impl Fn(&str) -> bool) -> Vec<Field<'_>> {
        let mut fields = vec![
            Field::f64("Coordinates", &self.coords, 3).in_unit("m"),
            Field::u64("ParticleIDs", &self.ids),
        ];
        if wanted("Velocities") {
            fields.push(Field::f64("Velocities", &self.vels, 3).in_unit("m/s"));
        }
        for (name, unit, width, v) in &self.scalars {
            if wanted(name) {
                fields.push(Field::f64(name, v, *width).in_unit(unit));
            }
        }
        if wanted("MaterialID") {
            fields.push(Field::u32("MaterialID", &self.material));
        }
        if wanted("BodyID") {
            fields.push(Field::u32("BodyID", &self.body));
        }
        fields
    }
}

fn header<const D: usize>(sim: &dyn Engine<D>, config: &Config) -> SnapshotHeader {
    let mut box_size = [0.0; 3];
    if let (Some(lo), Some(hi)) = (&config.domain.min, &config.domain.max) {
        for a in 0..D {
            box_size[a] = hi[a] - lo[a];
        }
    }
    SnapshotHeader {
        time: sim.time(),
        step: sim.step(),
        dimension: D,
        box_size,
        scheme: sim.scheme_name().to_string(),
        num_part: sim.total() as u64,
        // Unknown (NaN) after resuming a checkpoint that did not book it.
        energy_injected: Some(sim.clamps().energy.injected).filter(|e| !e.is_nan()),
        energy_absorbed: config
            .domain
            .absorbing
            .is_some()
            .then_some(sim.clamps().energy.absorbed),
    }
}
