//! The memory a run needs, estimated from the configuration before any
//! particle is made, and the memory of the machine, so that a scene that
//! cannot fit is refused by `ejecta check` instead of aborting in set-up.

use super::{summary, Config};

/// Bytes per particle besides its neighbour list: the `State` fields
/// (72 + 24 D), the `Derived` fields (124 + 8 D, `physics::plan`) and 144
/// bytes of tree, sort and step buffers, calibrated below.
fn fixed_bytes(dim: usize) -> f64 {
    340.0 + 32.0 * dim as f64
}

/// Bytes per neighbour per particle: the pair lists of the density and
/// force passes, 4-byte indices each.
const BYTES_PER_NEIGHBOUR: f64 = 8.0;

/// Estimated bytes per particle. Calibrated on `workflows/bench/shocktube_3d.ej`
/// (24 576 particles, 113 neighbours): `--stats` gave a peak of 47.7 MB, of
/// which 14.5 MB is the process before set-up, so 1 350 bytes per particle
/// against 1 340 estimated here.
pub fn bytes_per_particle(c: &Config) -> f64 {
    fixed_bytes(c.dimensions) + BYTES_PER_NEIGHBOUR * c.kernel.neighbours(c.dimensions).max(0.0)
}

/// Estimated peak memory of a run of `c` on one process, in bytes.
pub fn estimate(c: &Config) -> f64 {
    summary::particle_estimates(c).1 * bytes_per_particle(c)
}

/// The machine's memory in bytes (`MemTotal` of /proc/meminfo), if known.
pub fn machine() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Refuses a run whose estimated memory exceeds `available` bytes, with the
/// estimate, the machine's memory and the key to change.
pub fn check(c: &Config, available: u64) -> Result<(), String> {
    let need = estimate(c);
    if need <= available as f64 {
        return Ok(());
    }
    let (_, particles) = summary::particle_estimates(c);
    Err(format!(
        "the run needs about {} ({particles:.3e} particles at {:.0} bytes each), more than this machine's {} of memory",
        bytes(need),
        bytes_per_particle(c),
        bytes(available as f64)
    ))
}

/// A byte count for people: `1.5 GB`.
pub fn bytes(b: f64) -> String {
    const UNITS: [&str; 7] = ["bytes", "kB", "MB", "GB", "TB", "PB", "EB"];
    let mut x = b;
    let mut unit = 0;
    while x >= 1000.0 && unit + 1 < UNITS.len() {
        x /= 1000.0;
        unit += 1;
    }
    match unit {
        0 => format!("{x:.0} bytes"),
        _ if x >= 1000.0 => format!("{x:.3e} {}", UNITS[unit]),
        _ => format!("{x:.3} {}", UNITS[unit]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn byte_counts_read_in_decimal_units() {
        assert_eq!(bytes(512.0), "512 bytes");
        assert_eq!(bytes(1.5e9), "1.500 GB");
        assert_eq!(bytes(2e30), "2.000e12 EB");
    }

    #[test]
    fn the_machine_reports_its_memory() {
        let m = machine().expect("/proc/meminfo on Linux");
        assert!(m > 1 << 28, "{m}");
    }
}
