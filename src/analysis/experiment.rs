//! Measured crater growth to hold a run against: the radius R(t) and depth
//! D(t) of an experiment's transient crater, read from a CSV file that
//! names its source (the Prater 1970 shots ship in workflows/validation/).
//!
//! The file: `#` lines give the source and notes; then the header
//! `quantity,time_UNIT,length_UNIT,phase` (time in s or us, length in m,
//! mm or cm) and one row per measured point: `radius` or `depth`, the time,
//! the value and the phase the point belongs to, `growth`, `plateau` or
//! `-` (neither). Points of separate shots may come in any order.

use std::fmt;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    Radius,
    Depth,
}

impl Quantity {
    pub const ALL: [Quantity; 2] = [Quantity::Radius, Quantity::Depth];

    pub fn name(self) -> &'static str {
        match self {
            Quantity::Radius => "radius",
            Quantity::Depth => "depth",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    Growth,
    Plateau,
    Neither,
}

impl Phase {
    pub const COMPARED: [Phase; 2] = [Phase::Growth, Phase::Plateau];

    pub fn name(self) -> &'static str {
        match self {
            Phase::Growth => "growth",
            Phase::Plateau => "plateau",
            Phase::Neither => "-",
        }
    }
}

/// One measured point, in SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    pub quantity: Quantity,
    pub time: f64,
    pub value: f64,
    pub phase: Phase,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Experiment {
    /// The `#` lines, without the `#`: the source and its notes.
    pub source: Vec<String>,
    pub points: Vec<Point>,
}

/// A line of the file that cannot be read: its number (from 1) and why.
#[derive(Clone, Debug, PartialEq)]
pub struct ParseError {
    pub line: usize,
    pub message: String,
}

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}: {}", self.line, self.message)
    }
}

/// How many of a header column's unit `NAME_UNIT` make the SI unit, among
/// `units` (a division by it rounds exactly: 10 us is 1e-5 s).
fn column_unit(column: &str, name: &str, units: &[(&str, f64)]) -> Result<f64, String> {
    let expected = || {
        let names: Vec<String> = units.iter().map(|(u, _)| format!("{name}_{u}")).collect();
        format!("column `{column}` should be one of {}", names.join(", "))
    };
    let unit = column
        .strip_prefix(name)
        .and_then(|u| u.strip_prefix('_'))
        .ok_or_else(expected)?;
    units
        .iter()
        .find(|(u, _)| *u == unit)
        .map(|(_, f)| *f)
        .ok_or_else(expected)
}

/// The time and length units the header names, per SI unit.
fn header(line: &str) -> Result<(f64, f64), String> {
    let columns: Vec<&str> = line.split(',').map(str::trim).collect();
    if columns.len() != 4 || columns[0] != "quantity" || columns[3] != "phase" {
        return Err(format!(
            "the header should be `quantity,time_UNIT,length_UNIT,phase`, not `{line}`"
        ));
    }
    let time = column_unit(columns[1], "time", &[("s", 1.0), ("us", 1e6)])?;
    let length = column_unit(columns[2], "length", &[("m", 1.0), ("mm", 1e3), ("cm", 1e2)])?;
    Ok((time, length))
}

/// A finite number ≥ 0 in column `what`.
fn number(field: &str, what: &str) -> Result<f64, String> {
    match field.parse::<f64>() {
        Ok(x) if x.is_finite() && x >= 0.0 => Ok(x),
        _ => Err(format!("the {what} `{field}` is not a finite number >= 0")),
    }
}

fn point(line: &str, (time, length): (f64, f64)) -> Result<Point, String> {
    let fields: Vec<&str> = line.split(',').map(str::trim).collect();
    let [quantity, t, value, phase] = fields[..] else {
        return Err(format!(
            "expected 4 fields (quantity,time,length,phase), found {}",
            fields.len()
        ));
    };
    let quantity = match quantity {
        "radius" => Quantity::Radius,
        "depth" => Quantity::Depth,
        q => return Err(format!("the quantity `{q}` is neither `radius` nor `depth`")),
    };
    let phase = match phase {
        "growth" => Phase::Growth,
        "plateau" => Phase::Plateau,
        "-" => Phase::Neither,
        p => return Err(format!("the phase `{p}` is none of `growth`, `plateau`, `-`")),
    };
    Ok(Point {
        quantity,
        time: number(t, "time")? / time,
        value: number(value, "length")? / length,
        phase,
    })
}

/// Reads the text of an experiment file.
pub fn parse(text: &str) -> Result<Experiment, ParseError> {
    let mut source = Vec::new();
    let mut units = None;
    let mut points = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let at = |message: String| ParseError { line: k + 1, message };
        let line = line.trim();
        if let Some(comment) = line.strip_prefix('#') {
            source.push(comment.trim().to_string());
        } else if line.is_empty() {
            continue;
        } else if let Some(u) = units {
            points.push(point(line, u).map_err(at)?);
        } else {
            units = Some(header(line).map_err(at)?);
        }
    }
    if points.is_empty() {
        return Err(ParseError {
            line: text.lines().count(),
            message: "the file holds no measured point".into(),
        });
    }
    Ok(Experiment { source, points })
}

/// A simulated curve: (time, value) at increasing times.
pub type Curve<'a> = &'a [(f64, f64)];

/// The curve's value at `t`, linear between its points; `None` outside it.
pub fn interpolate(curve: Curve, t: f64) -> Option<f64> {
    let k = curve.partition_point(|(s, _)| *s < t);
    let (t1, v1) = *curve.get(k)?;
    if t1 == t {
        return Some(v1);
    }
    let (t0, v0) = *curve.get(k.checked_sub(1)?)?;
    Some(v0 + (v1 - v0) * (t - t0) / (t1 - t0))
}

/// The experiment's points of one quantity and phase against a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Agreement {
    pub quantity: Quantity,
    pub phase: Phase,
    /// Points of that quantity and phase within the run's time span.
    pub points: usize,
    /// Of those beyond the run's last snapshot.
    pub beyond: usize,
    pub experiment_mean: f64,
    /// The run's mean at the same times.
    pub simulated_mean: f64,
}

impl Agreement {
    /// (simulated − measured) / measured of the means.
    pub fn relative_difference(&self) -> f64 {
        (self.simulated_mean - self.experiment_mean) / self.experiment_mean
    }
}

/// The points of `quantity` and `phase` against the run's `curve`.
pub fn agreement(exp: &Experiment, quantity: Quantity, phase: Phase, curve: Curve) -> Agreement {
    let (mut points, mut beyond, mut measured, mut simulated) = (0, 0, 0.0, 0.0);
    for p in exp.points.iter().filter(|p| p.quantity == quantity && p.phase == phase) {
        match interpolate(curve, p.time) {
            Some(v) => {
                points += 1;
                measured += p.value;
                simulated += v;
            }
            None => beyond += 1,
        }
    }
    let n = points as f64;
    Agreement {
        quantity,
        phase,
        points,
        beyond,
        experiment_mean: measured / n,
        simulated_mean: simulated / n,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FILE: &str = "# Shots of a test.\n# Source: a paper.\nquantity,time_us,length_cm,phase\n\
                        radius,2,1.0,growth\nradius,10,2.0,plateau\ndepth,4,0.5,growth\ndepth,30,3,plateau\n\
                        depth,1,0.1,-\n";

    #[test]
    fn an_experiment_file_reads_in_si_units_with_its_source() {
        let e = parse(FILE).unwrap();
        assert_eq!(e.source, ["Shots of a test.", "Source: a paper."]);
        assert_eq!(e.points.len(), 5);
        assert_eq!(
            e.points[1],
            Point {
                quantity: Quantity::Radius,
                time: 10e-6,
                value: 0.02,
                phase: Phase::Plateau
            }
        );
        assert_eq!(e.points[4].phase, Phase::Neither);
    }

    #[test]
    fn a_bad_line_is_named_with_its_number() {
        let bad = |text: &str, line: usize, what: &str| {
            let e = parse(text).unwrap_err();
            assert_eq!(e.line, line, "{e}");
            assert!(e.message.contains(what), "{e}");
        };
        bad(
            "quantity,time_ms,length_cm,phase\nradius,1,1,growth\n",
            1,
            "time_s, time_us",
        );
        bad("quantity,time_us,length_cm\n", 1, "the header should be");
        bad(
            "# x\nquantity,time_us,length_cm,phase\nradius,1,1,growth\nrim,1,1,growth\n",
            4,
            "`rim`",
        );
        bad("quantity,time_us,length_cm,phase\nradius,-1,1,growth\n", 2, "time `-1`");
        bad(
            "quantity,time_us,length_cm,phase\nradius,1,nan,growth\n",
            2,
            "length `nan`",
        );
        bad("quantity,time_us,length_cm,phase\nradius,1,1,late\n", 2, "`late`");
        bad("quantity,time_us,length_cm,phase\nradius,1,1\n", 2, "found 3");
        bad(
            "# only a comment\nquantity,time_us,length_cm,phase\n",
            2,
            "no measured point",
        );
    }

    #[test]
    fn the_run_is_interpolated_at_the_measured_times() {
        let curve = [(0.0, 0.0), (10e-6, 0.01), (20e-6, 0.03)];
        let at = |t: f64, v: f64| {
            let x = interpolate(&curve, t).unwrap();
            assert!((x - v).abs() <= 1e-15 * v, "{t}: {x} against {v}");
        };
        at(5e-6, 0.005);
        at(15e-6, 0.02);
        // At a snapshot's time, its value exactly.
        assert_eq!(interpolate(&curve, 10e-6), Some(0.01));
        assert_eq!(interpolate(&curve, 0.0), Some(0.0));
        assert_eq!(interpolate(&curve, 21e-6), None);
        let e = parse(FILE).unwrap();
        let a = agreement(&e, Quantity::Depth, Phase::Growth, &curve);
        assert_eq!((a.points, a.beyond), (1, 0));
        assert!((a.simulated_mean - 0.004).abs() < 1e-15);
        assert!((a.relative_difference() + 0.2).abs() < 1e-12);
        // The plateau point at 30 us is past the run's end.
        let a = agreement(&e, Quantity::Depth, Phase::Plateau, &curve);
        assert_eq!((a.points, a.beyond), (0, 1));
    }
}
