//! The stage trace (`GOURAUD_TRACE_STAGES=1`, `Settings::trace_stages`): how long each stage
//! of a large scene's load and setup takes, with the process's CPU time, resident set and peak
//! after it, on stderr (docs/performance.md, "Cost that grows with the work"); and the reading
//! of /proc/self/status's memory fields.

use std::sync::atomic::{AtomicBool, Ordering};

/// Whether `trace_stage` prints: one switch for the process, as a logger's level is.
static STAGES: AtomicBool = AtomicBool::new(false);

/// Turns the stage trace on or off for the whole process (the binaries, from their
/// `Settings`).
pub fn trace_stages(on: bool) {
    STAGES.store(on, Ordering::Relaxed);
}

/// With the stage trace on, prints how long `stage` took since `start`, and the process's
/// CPU time, resident set and peak so far (to stderr).
pub(crate) fn trace_stage(stage: &str, start: std::time::Instant) {
    if STAGES.load(Ordering::Relaxed) {
        eprintln!(
            "stage {stage}: {:.3} s (process cpu so far {:.2} s, resident {} MiB, peak {} MiB)",
            start.elapsed().as_secs_f64(),
            process_cpu_seconds(),
            status_mib("VmRSS:"),
            status_mib("VmHWM:")
        );
    }
}

/// User + system CPU time of the whole process so far (every thread), from /proc/self/stat:
/// 0 where it cannot be read.
fn process_cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    // Fields after the command name (which is in parentheses and may hold spaces).
    let Some(rest) = stat.rsplit_once(')').map(|(_, r)| r) else {
        return 0.0;
    };
    let fields: Vec<&str> = rest.split_whitespace().collect();
    // utime and stime are fields 14 and 15 of the line: 12 and 13 after the name.
    let ticks: f64 = [11, 12]
        .iter()
        .filter_map(|&i| fields.get(i)?.parse::<f64>().ok())
        .sum();
    ticks / 100.0
}

/// The median of `values` (the mean of the middle two for an even count; NaN for none): what
/// every timing figure of the benchmarks reports.
pub fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    match n {
        0 => f64::NAN,
        _ if n % 2 == 1 => v[n / 2],
        _ => (v[n / 2 - 1] + v[n / 2]) / 2.0,
    }
}

/// A memory field of /proc/self/status in MiB, rounded down: 0 where it cannot be read.
fn status_mib(field: &str) -> u64 {
    process_status_kib(field).map_or(0, |kib| kib / 1024)
}

/// A field of this process's /proc/self/status given in kB ("VmRSS:", its resident set;
/// "VmHWM:", the peak of it), in KiB; None where /proc is not there or has no such field.
pub fn process_status_kib(field: &str) -> Option<u64> {
    status_kib(&std::fs::read_to_string("/proc/self/status").ok()?, field)
}

/// The value of `field` in a /proc/<pid>/status text, in KiB.
fn status_kib(status: &str, field: &str) -> Option<u64> {
    let line = status.lines().find(|l| l.starts_with(field))?;
    line[field.len()..]
        .trim()
        .strip_suffix("kB")?
        .trim()
        .parse()
        .ok()
}

#[cfg(test)]
mod tests {
    #[test]
    fn median_of_odd_and_even_counts() {
        assert_eq!(super::median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(super::median(&[4.0, 1.0, 3.0, 2.0]), 2.5);
        assert!(super::median(&[]).is_nan());
    }

    use super::*;

    #[test]
    fn memory_fields_are_read_from_a_status_text() {
        let status = "Name:\tgouraud\nVmHWM:\t  937172 kB\nVmRSS:\t  40960 kB\n";
        assert_eq!(status_kib(status, "VmHWM:"), Some(937_172));
        assert_eq!(status_kib(status, "VmRSS:"), Some(40_960));
        assert_eq!(status_kib(status, "VmSwap:"), None);
        assert_eq!(status_kib("VmRSS:\tlots\n", "VmRSS:"), None);
    }

    #[test]
    fn this_process_has_a_resident_size_within_its_peak() {
        // Linux only, as the trace itself: this test binary holds at least a MiB.
        let (resident, peak) = (status_mib("VmRSS:"), status_mib("VmHWM:"));
        assert!(resident >= 1, "{resident} MiB resident");
        assert!(peak >= resident, "peak {peak} < resident {resident} MiB");
    }
}
