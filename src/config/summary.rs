//! The human-readable plan printed by `ejecta check`.

use super::{
    estimate, memory, Boundary, CheckpointCadence, Config, Geometry, OutputCadence, Region, Scheme, Smoothing,
    SsphDensity, Thermal,
};
use std::fmt::Write;

/// `x` rounded to 12 significant digits, so that values converted from the
/// workflow's units print as written: 0.0002, not 0.00019999999999999998.
pub(super) fn num(x: f64) -> f64 {
    crate::eos::printable(x)
}

fn vec_str(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| format!("{}", num(*x))).collect();
    format!("({})", parts.join(", "))
}

fn duration(s: f64) -> String {
    if s >= 3600.0 && (s / 3600.0).fract() == 0.0 {
        format!("{} h", num(s / 3600.0))
    } else if s >= 60.0 && (s / 60.0).fract() == 0.0 {
        format!("{} min", num(s / 60.0))
    } else {
        format!("{} s", num(s))
    }
}

/// More snapshots than this draws a warning from `ejecta check`.
pub const MAX_SNAPSHOTS: f64 = 10_000.0;

/// Snapshots the output cadence writes, the initial one included, given
/// the estimated number of steps for a cadence in steps.
pub fn snapshot_count(c: &Config, steps: Option<f64>) -> Option<f64> {
    match c.output.cadence {
        OutputCadence::Time(dt) => Some((c.run.end_time / dt).floor() + 1.0),
        OutputCadence::Steps(n) => steps.map(|s| (s / n as f64).floor() + 1.0),
    }
}

/// Bytes of one snapshot, roughly: 8 per value of every field written.
fn snapshot_bytes(c: &Config, particles: f64) -> f64 {
    let fields = if c.output.fields.is_empty() {
        super::SNAPSHOT_FIELDS.len()
    } else {
        c.output.fields.len()
    };
    // Coordinates and velocities have D values each.
    particles * 8.0 * (fields + 2 * (c.dimensions - 1)) as f64
}

/// A count that may be astronomically large, as `~12` or `~1.000e300`.
fn count(n: f64) -> String {
    if n < 1e9 {
        format!("~{n:.0}")
    } else {
        format!("~{n:.3e}")
    }
}

/// What `ejecta check` warns of without refusing: cadences that would write
/// more snapshots or checkpoints than a run has steps, or than anyone reads.
pub fn warnings(c: &Config) -> Vec<String> {
    let steps = estimate::steps(c);
    let (_, particles) = particle_estimates(c);
    let mut out = Vec::new();
    if let Some(n) = snapshot_count(c, steps) {
        let too_many = n > MAX_SNAPSHOTS || steps.is_some_and(|s| n > s + 1.0);
        if too_many {
            out.push(format!(
                "the output cadence writes {} snapshots ({} in all), {}; raise `output.every`",
                count(n),
                memory::bytes(n * snapshot_bytes(c, particles)),
                match steps {
                    Some(s) if n > s + 1.0 => format!("more than the {} steps the run takes", count(s)),
                    _ => format!("more than {MAX_SNAPSHOTS}"),
                }
            ));
        }
    }
    if let (CheckpointCadence::Steps(k), Some(s)) = (c.checkpoint.cadence, steps) {
        let n = (s / k as f64).floor();
        if n > MAX_SNAPSHOTS {
            out.push(format!(
                "the checkpoint cadence writes {} checkpoints of about {} each; raise `checkpoint.every_steps`",
                count(n),
                memory::bytes(particles * memory::bytes_per_particle(c) / 4.0)
            ));
        }
    }
    out
}

/// Estimated particles per body, and their total.
pub fn particle_estimates(c: &Config) -> (Vec<f64>, f64) {
    let per: Vec<f64> = (0..c.bodies.len())
        .map(|b| estimate::body_particles(c, b).round())
        .collect();
    let total = per.iter().sum();
    (per, total)
}

pub fn summary(c: &Config) -> String {
    let mut s = String::new();
    let d = c.dimensions;
    let _ = writeln!(s, "workflow `{}` is valid", c.name);
    let _ = writeln!(s, "  dimensions  {d}");
    if c.geometry == Geometry::Axisymmetric {
        let _ = writeln!(
            s,
            "  geometry    axisymmetric (r, z): x is the radius, y the axis; particles are rings"
        );
    }
    let scheme = match &c.scheme {
        Scheme::Ssph {
            density: SsphDensity::Summation,
        } => "ssph (standard SPH, grad-h, summed density)".to_string(),
        Scheme::Ssph {
            density: SsphDensity::Continuity,
        } => "ssph (standard SPH, grad-h, density from continuity)".to_string(),
        Scheme::Disph { alpha, p_min } => format!(
            "disph (Y = p^{alpha} dV){}",
            p_min.map_or(String::new(), |p| format!(", p_min {} Pa", num(p)))
        ),
    };
    let _ = writeln!(s, "  scheme      {scheme}");
    let h = match c.kernel.smoothing {
        Smoothing::Eta(e) => format!("eta {e}"),
        Smoothing::Neighbours(n) => format!("neighbours {n}"),
    };
    let _ = writeln!(
        s,
        "  kernel      {} ({h}: eta {:.4}, ~{:.0} neighbours)",
        c.kernel.kind.name(),
        c.kernel.eta(d),
        c.kernel.neighbours(d)
    );
    let v = &c.viscosity;
    let _ = writeln!(
        s,
        "  viscosity   alpha {} beta {}, Balsara {}",
        v.alpha,
        v.beta,
        if v.balsara { "on" } else { "off" }
    );
    let bounds: Vec<&str> = c.domain.boundary.iter().map(|b| b.name()).collect();
    let extent = match (&c.domain.min, &c.domain.max) {
        (Some(lo), Some(hi)) => format!("{} to {}", vec_str(lo), vec_str(hi)),
        (Some(lo), None) => format!("from {}", vec_str(lo)),
        (None, Some(hi)) => format!("up to {}", vec_str(hi)),
        (None, None) => "unbounded".to_string(),
    };
    let _ = writeln!(s, "  domain      {extent}, boundaries [{}]", bounds.join(", "));
    if let Some(a) = &c.domain.absorbing {
        let _ = writeln!(s, "  absorbing   {} m inside {}", a.width, faces_str(c, &a.faces));
    }
    let mut physics = vec!["hydrodynamics"];
    if c.materials.iter().any(|m| m.strength.is_some()) {
        physics.push("elastic-plastic strength");
    }
    if c.gravity.is_some() {
        physics.push("uniform gravity");
    }
    if c.domain.boundary.contains(&Boundary::Periodic) {
        physics.push("periodic images");
    }
    if c.domain.boundary.contains(&Boundary::Mirror) {
        physics.push("mirror images");
    }
    if c.domain.absorbing.is_some() {
        physics.push("absorbing layers");
    }
    let _ = writeln!(s, "  physics     {}", physics.join(", "));
    let modules: Vec<String> = crate::physics::plan(c)
        .iter()
        .map(|(name, bytes)| format!("{name} {bytes} B"))
        .collect();
    let _ = writeln!(s, "  modules     {} (bytes per particle)", modules.join(", "));
    if let Some(g) = &c.gravity {
        let _ = writeln!(s, "  gravity     {} m/s2", vec_str(g));
    }
    for m in &c.materials {
        let _ = writeln!(s, "  material    {}: {}", m.name, m.eos.describe());
        if let Some(st) = &m.strength {
            let more: String = st
                .yield_model
                .parameters()
                .iter()
                .map(|(name, value, unit)| format!(", {name} {:e} {unit}", num(*value)).trim_end().to_string())
                .collect();
            let _ = writeln!(
                s,
                "              strength: G {:e} Pa, {} yield stress {:e} Pa{more}",
                num(st.shear_modulus),
                st.yield_model.name(),
                num(st.yield_model.stress())
            );
        }
        if let Some(src) = &m.source {
            let _ = writeln!(s, "              source: {src}");
        }
    }
    let (per, total) = particle_estimates(c);
    for (b, n) in c.bodies.iter().zip(&per) {
        let region = match &b.region {
            Region::Sphere { radius, .. } => format!("sphere r = {} m", num(*radius)),
            r => r.kind_name().to_string(),
        };
        let thermal = match &b.thermal {
            Thermal::Pressure(p) => format!("p {p} Pa"),
            Thermal::InternalEnergy(u) => format!("u {u} J/kg"),
        };
        let vel: Vec<String> = b.velocity.iter().map(|v| v.to_string()).collect();
        let _ = writeln!(
            s,
            "  body        {}: {}, {region}, rho {} kg/m3, {thermal}, v ({}) m/s, ~{n} particles",
            b.name,
            c.materials[b.material].name,
            b.density,
            vel.join(", ")
        );
    }
    let _ = writeln!(s, "  particles   ~{total} in total");
    for d in &c.deposits {
        let _ = writeln!(
            s,
            "  deposit     {}: energy {} at {} within {} m",
            d.name,
            num(d.energy),
            vec_str(&d.center),
            num(d.radius)
        );
    }
    let r = &c.run;
    let mut run = format!("end_time {} s, cfl {}", num(r.end_time), r.cfl);
    if let Some(m) = r.max_steps {
        let _ = write!(run, ", max_steps {m}");
    }
    if let Some(m) = r.dt_min {
        let _ = write!(run, ", dt_min {} s", num(m));
    }
    let _ = writeln!(s, "  run         {run}");
    let steps = estimate::steps(c);
    if let Some(n) = steps {
        let _ = writeln!(s, "  steps       {} (from the first time step)", count(n));
    }
    let _ = writeln!(
        s,
        "  memory      ~{} ({:.0} bytes per particle){}",
        memory::bytes(memory::estimate(c)),
        memory::bytes_per_particle(c),
        memory::machine().map_or(String::new(), |m| format!(
            ", of {} on this machine",
            memory::bytes(m as f64)
        ))
    );
    let snapshots = snapshot_count(c, steps).map_or(String::new(), |n| format!(" ({} snapshots)", count(n)));
    let out = match c.output.cadence {
        OutputCadence::Time(dt) if !(1e-6..1e9).contains(&dt) => format!("every {dt:e} s{snapshots}"),
        OutputCadence::Time(dt) => format!("every {} s{snapshots}", num(dt)),
        OutputCadence::Steps(n) => format!("every {n} steps{snapshots}"),
    };
    let fields = if c.output.fields.is_empty() {
        "all fields".to_string()
    } else {
        c.output.fields.join(", ")
    };
    let _ = writeln!(s, "  output      {out}, {fields} -> {}/", c.output_dir());
    let ck = match c.checkpoint.cadence {
        CheckpointCadence::WallClock(t) => format!("every {} of wall-clock", duration(t)),
        CheckpointCadence::Steps(n) => format!("every {n} steps"),
    };
    let _ = writeln!(
        s,
        "  checkpoint  {ck}, keep {} -> {}/",
        c.checkpoint.keep,
        c.checkpoint_dir()
    );
    for w in warnings(c) {
        let _ = writeln!(s, "warning: {w}");
    }
    s
}

/// "r_max at 0.03 m, z_min at -0.03 m": the faces as the workflow names them.
fn faces_str(c: &Config, faces: &[crate::config::Face]) -> String {
    let axes: &[&str] = match c.geometry {
        Geometry::Axisymmetric => &["r", "z"],
        Geometry::Cartesian => &["x", "y", "z"],
    };
    let named: Vec<String> = faces
        .iter()
        .map(|f| {
            format!(
                "{}_{} at {} m",
                axes[f.axis],
                if f.upper { "max" } else { "min" },
                num(f.at)
            )
        })
        .collect();
    named.join(", ")
}

#[cfg(test)]
mod tests {
    use super::num;

    #[test]
    fn converted_values_print_as_written() {
        assert_eq!(format!("{}", num(200.0 * 1e-6)), "0.0002");
        assert_eq!(format!("{}", num(0.1 + 0.2)), "0.3");
        assert_eq!(format!("{}", num(1.0 / 3.0)), "0.333333333333");
        assert_eq!(format!("{}", num(-2.5e-12)), "-0.0000000000025");
    }
}
