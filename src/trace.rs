//! `GOURAUD_TRACE_STAGES=1`: how long each stage of a large scene's load and setup takes, on
//! stderr (docs/performance.md, "Cost that grows with the work").

/// With GOURAUD_TRACE_STAGES=1, prints how long `stage` took since `start` (to stderr).
pub(crate) fn trace_stage(stage: &str, start: std::time::Instant) {
    if std::env::var_os("GOURAUD_TRACE_STAGES").is_some_and(|v| v == "1") {
        eprintln!("stage {stage}: {:.3} s", start.elapsed().as_secs_f64());
    }
}
