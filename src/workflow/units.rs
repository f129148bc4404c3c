//! Physical units: symbols with SI prefixes, products, quotients and powers
//! (`km/s`, `g/cm3`, `m/s^2`, `MJ/kg`), each reduced to an SI factor and a
//! dimension. Everything inside ejecta is SI; a bare number means SI.

use std::fmt;

/// Exponents of length, mass, time and temperature.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Dim {
    pub length: i8,
    pub mass: i8,
    pub time: i8,
    pub temperature: i8,
}

impl Dim {
    pub const fn new(length: i8, mass: i8, time: i8, temperature: i8) -> Self {
        Dim {
            length,
            mass,
            time,
            temperature,
        }
    }
    pub const NONE: Dim = Dim::new(0, 0, 0, 0);
    pub const LENGTH: Dim = Dim::new(1, 0, 0, 0);
    pub const MASS: Dim = Dim::new(0, 1, 0, 0);
    pub const TIME: Dim = Dim::new(0, 0, 1, 0);
    pub const TEMPERATURE: Dim = Dim::new(0, 0, 0, 1);
    pub const VELOCITY: Dim = Dim::new(1, 0, -1, 0);
    pub const ACCELERATION: Dim = Dim::new(1, 0, -2, 0);
    pub const DENSITY: Dim = Dim::new(-3, 1, 0, 0);
    pub const PRESSURE: Dim = Dim::new(-1, 1, -2, 0);
    pub const ENERGY: Dim = Dim::new(2, 1, -2, 0);
    pub const SPECIFIC_ENERGY: Dim = Dim::new(2, 0, -2, 0);

    fn mul(self, o: Dim, sign: i8) -> Dim {
        Dim::new(
            self.length + sign * o.length,
            self.mass + sign * o.mass,
            self.time + sign * o.time,
            self.temperature + sign * o.temperature,
        )
    }

    fn pow(self, p: i8) -> Dim {
        Dim::new(self.length * p, self.mass * p, self.time * p, self.temperature * p)
    }

    /// A name and an example for messages, e.g. "a velocity (e.g. `5 km/s`)".
    pub fn describe(self) -> String {
        match NAMED.iter().find(|(d, _, _)| *d == self) {
            Some((_, name, example)) => format!("{name} (e.g. `{example}`)"),
            None => format!("a quantity of dimension {self}"),
        }
    }

    /// The name alone, e.g. "a velocity".
    pub fn describe_short(self) -> String {
        match NAMED.iter().find(|(d, _, _)| *d == self) {
            Some((_, name, _)) => (*name).to_string(),
            None => format!("a quantity of dimension {self}"),
        }
    }
}

const NAMED: &[(Dim, &str, &str)] = &[
    (Dim::NONE, "a plain number", "1.5"),
    (Dim::LENGTH, "a length", "2 mm"),
    (Dim::MASS, "a mass", "1 kg"),
    (Dim::TIME, "a time", "10 us"),
    (Dim::TEMPERATURE, "a temperature", "300 K"),
    (Dim::VELOCITY, "a velocity", "5 km/s"),
    (Dim::ACCELERATION, "an acceleration", "9.81 m/s2"),
    (Dim::DENSITY, "a density", "2.7 g/cm3"),
    (Dim::PRESSURE, "a pressure", "75 GPa"),
    (Dim::ENERGY, "an energy", "1 J"),
    (Dim::SPECIFIC_ENERGY, "a specific energy", "5 MJ/kg"),
    (Dim::new(2, 0, 0, 0), "an area", "1 m2"),
    (Dim::new(3, 0, 0, 0), "a volume", "1 cm3"),
];

impl fmt::Display for Dim {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let parts = [
            ("m", self.length),
            ("kg", self.mass),
            ("s", self.time),
            ("K", self.temperature),
        ];
        let mut first = true;
        for (sym, e) in parts {
            if e == 0 {
                continue;
            }
            if !first {
                f.write_str(" ")?;
            }
            first = false;
            if e == 1 {
                write!(f, "{sym}")?;
            } else {
                write!(f, "{sym}^{e}")?;
            }
        }
        if first {
            f.write_str("1")?;
        }
        Ok(())
    }
}

/// A unit expression reduced to SI.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unit {
    pub factor: f64,
    pub dim: Dim,
}

impl Unit {
    pub const ONE: Unit = Unit {
        factor: 1.0,
        dim: Dim::NONE,
    };

    pub fn times(self, o: Unit) -> Unit {
        Unit {
            factor: self.factor * o.factor,
            dim: self.dim.mul(o.dim, 1),
        }
    }

    pub fn per(self, o: Unit) -> Unit {
        Unit {
            factor: self.factor / o.factor,
            dim: self.dim.mul(o.dim, -1),
        }
    }

    pub fn powi(self, p: i8) -> Unit {
        Unit {
            factor: self.factor.powi(p as i32),
            dim: self.dim.pow(p),
        }
    }
}

/// Symbols that take no prefix, or whose prefixed forms would be ambiguous.
const PLAIN: &[(&str, f64, Dim)] = &[
    ("min", 60.0, Dim::TIME),
    ("h", 3600.0, Dim::TIME),
    ("hr", 3600.0, Dim::TIME),
    ("day", 86400.0, Dim::TIME),
    ("K", 1.0, Dim::TEMPERATURE),
    ("erg", 1e-7, Dim::ENERGY),
    ("dyn", 1e-5, Dim::new(1, 1, -2, 0)),
    ("N", 1.0, Dim::new(1, 1, -2, 0)),
    ("rad", 1.0, Dim::NONE),
    ("deg", std::f64::consts::PI / 180.0, Dim::NONE),
    ("au", 1.495_978_707e11, Dim::LENGTH),
];

/// Symbols that take SI prefixes, with the factor of the unprefixed symbol.
const PREFIXABLE: &[(&str, f64, Dim)] = &[
    ("m", 1.0, Dim::LENGTH),
    ("g", 1e-3, Dim::MASS),
    ("s", 1.0, Dim::TIME),
    ("Pa", 1.0, Dim::PRESSURE),
    ("bar", 1e5, Dim::PRESSURE),
    ("J", 1.0, Dim::ENERGY),
];

const PREFIXES: &[(&str, f64)] = &[
    ("T", 1e12),
    ("G", 1e9),
    ("M", 1e6),
    ("k", 1e3),
    ("c", 1e-2),
    ("m", 1e-3),
    ("u", 1e-6),
    ("n", 1e-9),
];

fn symbol(s: &str) -> Option<Unit> {
    let unit = |factor, dim| Some(Unit { factor, dim });
    if let Some(&(_, f, d)) = PLAIN.iter().find(|(n, _, _)| *n == s) {
        return unit(f, d);
    }
    if let Some(&(_, f, d)) = PREFIXABLE.iter().find(|(n, _, _)| *n == s) {
        return unit(f, d);
    }
    for &(p, pf) in PREFIXES {
        if let Some(rest) = s.strip_prefix(p) {
            if let Some(&(_, f, d)) = PREFIXABLE.iter().find(|(n, _, _)| *n == rest) {
                return unit(pf * f, d);
            }
        }
    }
    None
}

/// A unit atom as written in one identifier: a symbol with an optional
/// trailing integer power (`cm3`, `s2`).
pub fn atom(word: &str) -> Option<Unit> {
    if let Some(u) = symbol(word) {
        return Some(u);
    }
    let digits = word.len() - word.trim_end_matches(|c: char| c.is_ascii_digit()).len();
    if digits == 0 || digits == word.len() {
        return None;
    }
    let (sym, pow) = word.split_at(word.len() - digits);
    let p: i8 = pow.parse().ok().filter(|p| (1..=9).contains(p))?;
    symbol(sym).map(|u| u.powi(p))
}

/// Symbols accepted, for hints.
pub fn known_symbols() -> String {
    let mut names: Vec<&str> = PLAIN.iter().map(|p| p.0).collect();
    names.extend(PREFIXABLE.iter().map(|p| p.0));
    format!(
        "{} (SI prefixes T G M k c m u n apply to m g s Pa bar J)",
        names.join(" ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * b.abs().max(1e-300)
    }

    #[test]
    fn compound_units_reduce_to_si() {
        let gcc = atom("g").unwrap().per(atom("cm3").unwrap());
        assert!(close(gcc.factor, 1000.0));
        assert_eq!(gcc.dim, Dim::DENSITY);
        let kms = atom("km").unwrap().per(atom("s").unwrap());
        assert!(close(kms.factor, 1000.0));
        assert_eq!(kms.dim, Dim::VELOCITY);
        let g = atom("m").unwrap().per(atom("s2").unwrap());
        assert_eq!(g.dim, Dim::ACCELERATION);
        let mjkg = atom("MJ").unwrap().per(atom("kg").unwrap());
        assert!(close(mjkg.factor, 1e6));
        assert_eq!(mjkg.dim, Dim::SPECIFIC_ENERGY);
        assert!(close(atom("GPa").unwrap().factor, 1e9));
        assert!(close(atom("us").unwrap().factor, 1e-6));
        assert!(close(atom("min").unwrap().factor, 60.0));
        assert!(close(atom("mm").unwrap().factor, 1e-3));
        assert!(close(atom("ms").unwrap().factor, 1e-3));
        assert_eq!(atom("ms").unwrap().dim, Dim::TIME);
        assert!(close(atom("Mbar").unwrap().factor, 1e11));
    }

    #[test]
    fn words_that_are_not_units_are_rejected() {
        for w in ["keep", "max", "density", "x", "s0", "m10", "3"] {
            assert!(atom(w).is_none(), "{w}");
        }
    }

    #[test]
    fn dimensions_are_named_in_messages() {
        assert_eq!(Dim::VELOCITY.describe(), "a velocity (e.g. `5 km/s`)");
        assert_eq!(Dim::new(1, 1, 0, 0).to_string(), "m kg");
        assert_eq!(Dim::ACCELERATION.to_string(), "m s^-2");
    }
}
