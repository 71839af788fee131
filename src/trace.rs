//! `GOURAUD_TRACE_STAGES=1`: how long each stage of a large scene's load and setup takes, on
//! stderr (docs/performance.md, "Cost that grows with the work").

/// With GOURAUD_TRACE_STAGES=1, prints how long `stage` took since `start` (to stderr).
pub(crate) fn trace_stage(stage: &str, start: std::time::Instant) {
    if std::env::var_os("GOURAUD_TRACE_STAGES").is_some_and(|v| v == "1") {
        eprintln!(
            "stage {stage}: {:.3} s (process cpu so far {:.2} s)",
            start.elapsed().as_secs_f64(),
            process_cpu_seconds()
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
