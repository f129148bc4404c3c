//! The provenance line of a generated results table: the code revision
//! (`-dirty` when built from uncommitted code), the date, the machine and
//! the command. `scripts/check_results.sh` reads it back to tell whether a
//! table still describes the code.

/// `Provenance: revision R, YYYY-MM-DDTHH:MM:SSZ, N cores (CPU), command: `...``,
/// the format of `scripts/lib/provenance.sh`.
pub fn line(command: &str) -> String {
    format!(
        "Provenance: revision {}, {}, {} cores ({}), command: `{command}`",
        crate::run::checkpoints::GIT_REVISION,
        now_utc(),
        std::thread::available_parallelism().map_or(1, |n| n.get()),
        cpu_model()
    )
}

/// This process's command line, as a shell would take it back.
pub fn this_command() -> String {
    let mut words = std::env::args();
    let program = words.next().map_or("ejecta".to_string(), |p| {
        let name = std::path::Path::new(&p)
            .file_name()
            .map(|n| n.to_string_lossy().into_owned());
        name.unwrap_or(p)
    });
    std::iter::once(program)
        .chain(words.map(|w| quoted(&w)))
        .collect::<Vec<_>>()
        .join(" ")
}

fn quoted(word: &str) -> String {
    let plain = !word.is_empty()
        && word
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+".contains(c));
    if plain {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', "'\\''"))
    }
}

fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|info| {
            info.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".to_string())
}

/// The time (UTC, ISO 8601) from the system clock; the date by the
/// civil-from-days algorithm of H. Hinnant (proleptic Gregorian calendar).
fn now_utc() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let (y, m, d) = civil_from_days((secs / 86_400) as i64);
    let t = secs % 86_400;
    format!("{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z", t / 3600, t / 60 % 60, t % 60)
}

fn civil_from_days(days: i64) -> (i64, u32, u32) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (yoe + era * 400 + i64::from(m <= 2), m, d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates_follow_the_calendar() {
        assert_eq!(civil_from_days(0), (1970, 1, 1));
        assert_eq!(civil_from_days(11_016), (2000, 2, 29));
        assert_eq!(civil_from_days(20_803), (2026, 12, 16));
        assert_eq!(civil_from_days(-1), (1969, 12, 31));
    }

    #[test]
    fn words_are_quoted_only_when_a_shell_needs_it() {
        assert_eq!(quoted("--quick"), "--quick");
        assert_eq!(quoted("body.a.density=2"), "body.a.density=2");
        assert_eq!(quoted("a b"), "'a b'");
        assert_eq!(quoted("it's"), "'it'\\''s'");
    }
}
