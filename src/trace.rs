//! The stage trace (`GOURAUD_TRACE_STAGES=1`, `Settings::trace_stages`): how long each stage
//! of a large scene's load and setup takes, with the process's CPU time, resident set and peak
//! after it, on stderr (docs/performance.md, "Cost that grows with the work"). The figures
//! come from `platform::memory` (Linux; other systems print that they are not measured).

use std::sync::atomic::{AtomicBool, Ordering};

use crate::platform::memory;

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
        eprintln!("{}", stage_line(stage, start.elapsed().as_secs_f64()));
    }
}

/// Does `work` and traces it as `stage` (`trace_stage` from just before it).
pub(crate) fn timed<T>(stage: &str, work: impl FnOnce() -> T) -> T {
    let start = std::time::Instant::now();
    let done = work();
    trace_stage(stage, start);
    done
}

fn stage_line(stage: &str, seconds: f64) -> String {
    let cpu =
        memory::cpu_seconds().map_or(memory::NOT_MEASURED.to_string(), |s| format!("{s:.2} s"));
    format!(
        "stage {stage}: {seconds:.3} s (process cpu so far {cpu}, resident {}, peak {})",
        memory::mib_or_not_measured(memory::resident_kib(), 0),
        memory::mib_or_not_measured(memory::peak_resident_kib(), 0),
    )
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

#[cfg(test)]
mod tests {
    #[test]
    fn median_of_odd_and_even_counts() {
        assert_eq!(super::median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(super::median(&[4.0, 1.0, 3.0, 2.0]), 2.5);
        assert!(super::median(&[]).is_nan());
    }

    #[test]
    fn a_stage_line_has_its_figures_or_says_they_are_not_measured() {
        let line = super::stage_line("sphere", 0.25);
        assert!(
            line.starts_with("stage sphere: 0.250 s (process cpu so far "),
            "{line}"
        );
        if cfg!(target_os = "linux") {
            assert!(
                line.contains(" MiB, peak ") && line.ends_with(" MiB)"),
                "{line}"
            );
        } else {
            assert!(line.ends_with("peak not measured on this OS)"), "{line}");
        }
    }
}
