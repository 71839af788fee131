//! The process's memory and CPU time, for the stage traces (`GOURAUD_TRACE_STAGES`,
//! `GOURAUD_TRACE_MEMORY`) and `gouraud bench`'s peak memory.
//!
//! Linux reads them from /proc/self (status: VmRSS, VmHWM; stat: utime, stime; smaps: the
//! mappings) and prints glibc's arenas. Other systems are not measured: the readers return
//! None and the figures say `NOT_MEASURED` (bench --json: null), never a made-up 0.

/// What a figure that cannot be read on this system says instead.
pub const NOT_MEASURED: &str = "not measured on this OS";

/// The resident set now, in KiB.
pub fn resident_kib() -> Option<u64> {
    status_kib(&proc_self("status")?, "VmRSS:")
}

/// The peak of the resident set so far, in KiB.
pub fn peak_resident_kib() -> Option<u64> {
    status_kib(&proc_self("status")?, "VmHWM:")
}

/// User + system CPU time of the whole process so far (every thread), in seconds.
pub fn cpu_seconds() -> Option<f64> {
    // The kernel reports in USER_HZ, 100 on every Linux architecture gouraud runs on.
    stat_cpu_seconds(&proc_self("stat")?, 100.0)
}

/// The `count` mappings with the most resident memory: (KiB, the mapping's line).
pub fn largest_mappings(count: usize) -> Option<Vec<(u64, String)>> {
    Some(smaps_largest(&proc_self("smaps")?, count))
}

/// Minor page faults of the whole process so far (every thread): each is a page the kernel
/// mapped in on first touch, so a steady frame that counts thousands is freeing its memory
/// to the system and faulting it back.
pub fn minor_faults() -> Option<u64> {
    stat_minor_faults(&proc_self("stat")?)
}

/// How much free memory at the top of glibc's heaps stays mapped instead of being handed back
/// to the system at each `free` (`M_TRIM_THRESHOLD`): more than one frame's driver memory.
pub const HEAP_TRIM_THRESHOLD: usize = 256 << 20;

/// Fixes the C allocator's trim threshold for the process's life (glibc; nothing elsewhere),
/// so that a frame's cost does not depend on what the process freed before it. Left alone,
/// glibc moves its mmap and trim thresholds after each large block freed, and after some
/// loads (an OBJ's per-corner normals, measured in docs/performance.md) it hands the heap
/// top back to the system at the end of every frame and faults lavapipe's per-frame memory
/// back in at the next, 8,000 pages a 1080p frame. Memory freed mid-run is still returned
/// where gouraud asks for it (`malloc_trim` after the meshes are staged). Call it first in
/// `main`, before any large allocation.
pub fn fix_allocator_thresholds() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only sets a parameter of glibc's allocator; it is called before any
    // other thread exists, and a refused value (it returns 0) leaves the default in place.
    unsafe {
        libc::mallopt(libc::M_TRIM_THRESHOLD, HEAP_TRIM_THRESHOLD as libc::c_int);
    }
}

/// Prints the C allocator's arenas to stderr (glibc's malloc_stats); nothing where the C
/// library is not glibc.
pub fn print_allocator_stats() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: glibc's malloc_stats only reads the allocator's state and prints it to stderr.
    unsafe {
        libc::malloc_stats();
    }
}

/// `kib` in MiB with `decimals` places, or `NOT_MEASURED`.
pub fn mib_or_not_measured(kib: Option<u64>, decimals: usize) -> String {
    match kib {
        Some(kib) => format!("{:.decimals$} MiB", kib as f64 / 1024.0),
        None => NOT_MEASURED.to_string(),
    }
}

/// The text of /proc/self/`file`.
#[cfg(target_os = "linux")]
fn proc_self(file: &str) -> Option<String> {
    std::fs::read_to_string(format!("/proc/self/{file}")).ok()
}

/// No /proc: nothing is measured.
#[cfg(not(target_os = "linux"))]
fn proc_self(_file: &str) -> Option<String> {
    None
}

/// The value of `field` in a /proc/<pid>/status text ("VmRSS:\t 40960 kB"), in KiB.
fn status_kib(status: &str, field: &str) -> Option<u64> {
    kib(status.lines().find_map(|l| l.strip_prefix(field))?)
}

/// A value in kB as /proc writes it ("\t 40960 kB"), in KiB.
fn kib(value: &str) -> Option<u64> {
    value.trim().strip_suffix("kB")?.trim().parse().ok()
}

/// Field `n` (from 0) after the command name of a /proc/<pid>/stat line: the name is in
/// parentheses and may hold spaces.
fn stat_field(stat: &str, n: usize) -> Option<&str> {
    stat.rsplit_once(')')?.1.split_whitespace().nth(n)
}

/// utime + stime in seconds, from a /proc/<pid>/stat line at `ticks_per_second`.
fn stat_cpu_seconds(stat: &str, ticks_per_second: f64) -> Option<f64> {
    // utime and stime are fields 14 and 15 of the line: 12 and 13 after the name.
    let ticks = |n| stat_field(stat, n)?.parse::<f64>().ok();
    Some((ticks(11)? + ticks(12)?) / ticks_per_second)
}

/// minflt, from a /proc/<pid>/stat line.
fn stat_minor_faults(stat: &str) -> Option<u64> {
    // minflt is field 10 of the line: 7 after the name.
    stat_field(stat, 7)?.parse().ok()
}

/// The mappings of a /proc/<pid>/smaps text with their resident KiB, largest first.
fn smaps_largest(smaps: &str, count: usize) -> Vec<(u64, String)> {
    let mut mapping = "";
    let mut rows = Vec::new();
    for line in smaps.lines() {
        let first = line.split_whitespace().next().unwrap_or("");
        if first.contains('-') && !first.ends_with(':') {
            mapping = line;
        } else if let Some(rss) = line.strip_prefix("Rss:") {
            rows.push((kib(rss).unwrap_or(0), mapping.to_string()));
        }
    }
    rows.sort_by_key(|r| std::cmp::Reverse(r.0));
    rows.truncate(count);
    rows
}

#[cfg(test)]
mod tests {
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
    fn cpu_time_and_mappings_are_read_from_their_texts() {
        // The name may hold spaces and parentheses; utime 250 and stime 50 ticks.
        let stat = "4242 (a (b) c) R 1 2 3 4 5 6 7 8 9 10 250 50 0 0 20 0";
        assert_eq!(stat_cpu_seconds(stat, 100.0), Some(3.0));
        assert_eq!(stat_cpu_seconds("4242 (x) R 1", 100.0), None);
        assert_eq!(stat_minor_faults(stat), Some(7));
        assert_eq!(stat_minor_faults("4242 (x) R 1 2"), None);
        let smaps = "00400000-00500000 r-xp 00000000 08:01 1 /bin/a\nRss:  8 kB\n\
                     7f00-7f10 rw-p 00000000 00:00 0\nRss:  64 kB\nSize: 3 kB\n";
        let rows = smaps_largest(smaps, 1);
        assert_eq!(rows, [(64, "7f00-7f10 rw-p 00000000 00:00 0".to_string())]);
    }

    #[test]
    fn this_process_is_measured_on_linux_and_said_not_to_be_elsewhere() {
        let (resident, peak) = (resident_kib(), peak_resident_kib());
        if cfg!(target_os = "linux") {
            // This test binary holds at least a MiB, and the peak is at least what is there.
            let (resident, peak) = (resident.unwrap(), peak.unwrap());
            assert!(resident >= 1024, "{resident} KiB resident");
            assert!(peak >= resident, "peak {peak} < resident {resident} KiB");
            assert!(cpu_seconds().unwrap() >= 0.0);
            // Touching fresh pages counts: the count only grows.
            let before = minor_faults().unwrap();
            let touched = std::hint::black_box(vec![1u8; 64 << 20]);
            let after = minor_faults().unwrap();
            assert!(
                after >= before + 1000,
                "{before} -> {after} for 16,384 fresh pages"
            );
            drop(touched);
            assert!(!largest_mappings(4).unwrap().is_empty());
        } else {
            assert_eq!((resident, peak), (None, None));
            assert_eq!(mib_or_not_measured(peak, 1), "not measured on this OS");
        }
        assert_eq!(mib_or_not_measured(Some(1536), 1), "1.5 MiB");
        assert_eq!(mib_or_not_measured(None, 0), NOT_MEASURED);
    }
}
