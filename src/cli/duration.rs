//! Wall-clock durations on the command line: a number with a unit (`90s`,
//! `30 min`, `2h`, `1.5d`) or Slurm's `[D-]HH:MM:SS` / `MM:SS`, as
//! `squeue -o %L` prints the time a job has left.

/// Seconds in the duration `text`.
pub fn parse(text: &str) -> Result<f64, String> {
    let t = text.trim();
    let seconds = if t.contains(':') { clock(t) } else { with_unit(t) }.ok_or_else(|| {
        format!("`{text}` is not a duration; write e.g. `90s`, `30min`, `2h`, `1.5d`, `01:30:00` or `1-12:00:00`")
    })?;
    if seconds.is_finite() && seconds > 0.0 {
        Ok(seconds)
    } else {
        Err(format!("the duration `{text}` must be positive"))
    }
}

fn with_unit(t: &str) -> Option<f64> {
    let split = t.find(|c: char| c.is_ascii_alphabetic())?;
    let (number, unit) = t.split_at(split);
    let value: f64 = number.trim().parse().ok()?;
    let scale = match unit.trim() {
        "s" | "sec" => 1.0,
        "min" => 60.0,
        "h" | "hr" => 3600.0,
        "d" | "day" | "days" => 86400.0,
        _ => return None,
    };
    Some(value * scale)
}

fn clock(t: &str) -> Option<f64> {
    let (days, rest) = match t.split_once('-') {
        Some((d, r)) => (d.parse::<u64>().ok()?, r),
        None => (0, t),
    };
    let parts: Vec<u64> = rest.split(':').map(|p| p.parse().ok()).collect::<Option<_>>()?;
    let (h, m, s) = match parts[..] {
        [h, m, s] => (h, m, s),
        [m, s] => (0, m, s),
        _ => return None,
    };
    if m >= 60 || s >= 60 {
        return None;
    }
    Some((((days * 24 + h) * 60 + m) * 60 + s) as f64)
}

#[cfg(test)]
mod tests {
    use super::parse;

    #[test]
    fn units_and_clock_forms() {
        assert_eq!(parse("90s"), Ok(90.0));
        assert_eq!(parse("30 min"), Ok(1800.0));
        assert_eq!(parse("1.5h"), Ok(5400.0));
        assert_eq!(parse("2d"), Ok(172800.0));
        assert_eq!(parse("01:30:00"), Ok(5400.0));
        assert_eq!(parse("45:10"), Ok(2710.0));
        assert_eq!(parse("1-00:00:30"), Ok(86430.0));
    }

    #[test]
    fn bad_durations_are_refused() {
        for bad in ["90", "1:75:00", "ten min", "5 parsecs", "0s", "-3s", "1:2:3:4"] {
            let e = parse(bad).unwrap_err();
            assert!(e.contains(bad), "{bad}: {e}");
        }
    }
}
