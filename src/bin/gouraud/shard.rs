//! Which share of a job this process does: `--shard I/N` (items I, I+N, I+2N, ...), or
//! `--shard auto`, where a scheduler's job array says it.
//!
//! `auto` reads, in this order:
//! - Slurm (`sbatch --array`): `SLURM_ARRAY_TASK_ID`, `SLURM_ARRAY_TASK_MIN` and
//!   `SLURM_ARRAY_TASK_COUNT` give index ID − MIN of COUNT, so `--array=0-7` and `--array=1-8`
//!   both mean eight shards. The array must be a plain range: Slurm 22.05 sets
//!   `SLURM_ARRAY_TASK_STEP` (2 for `--array=0-15:2`) and `SLURM_ARRAY_TASK_MAX`, and a step
//!   or a list (`--array=1,3,9`: MAX − MIN + 1 ≠ COUNT) would leave shards unrendered.
//! - Kubernetes Indexed Jobs: `JOB_COMPLETION_INDEX`, with the count from `--shard-count N`
//!   (the Job's `completions`; Kubernetes does not put it in the environment).
//!
//! With `--shard-count N` the task's own index (the Slurm array index, or the completion
//! index) *is* the shard index, 0 ≤ index < N, whatever else the array holds: that is how
//! failed shards are re-run (`sbatch --array=3,7 ...` with the same N).
//!
//! Everything reads the environment through a lookup function, so that tests can give it
//! variables without touching the process environment.

/// A shard: (index, count), 0 <= index < count.
pub type Shard = (usize, usize);

/// The variables `--shard auto` looks for, for error messages.
const LOOKED_FOR: &str = "SLURM_ARRAY_TASK_ID (a Slurm job array task) nor \
                          JOB_COMPLETION_INDEX (a Kubernetes Indexed Job)";

/// `I/N` with 0 <= I < N.
pub fn parse_shard(text: &str) -> Result<Shard, String> {
    let number = |s: &str| s.trim().parse::<usize>().ok();
    match text.split_once('/').map(|(i, n)| (number(i), number(n))) {
        Some((Some(i), Some(n))) if i < n => Ok((i, n)),
        _ => Err(format!(
            "--shard '{text}': expected I/N with 0 <= I < N, e.g. --shard 0/4"
        )),
    }
}

/// `--shard SPEC [--shard-count N]` from the process environment: SPEC is `I/N` or `auto`.
pub fn resolve(spec: &str, shard_count: Option<usize>) -> Result<Shard, String> {
    resolve_with(spec, shard_count, |name| std::env::var(name).ok())
}

/// `resolve`, with the environment read through `lookup`.
pub fn resolve_with(
    spec: &str,
    shard_count: Option<usize>,
    lookup: impl Fn(&str) -> Option<String>,
) -> Result<Shard, String> {
    if spec.trim() != "auto" {
        if let Some(n) = shard_count {
            return Err(format!(
                "--shard-count {n} goes with --shard auto; --shard '{spec}' names its own count"
            ));
        }
        return parse_shard(spec);
    }
    if shard_count == Some(0) {
        return Err("--shard-count 0: needs at least 1 shard".to_string());
    }
    let number = |name: &str| -> Result<Option<usize>, String> {
        match lookup(name) {
            None => Ok(None),
            Some(text) => text
                .trim()
                .parse()
                .map(Some)
                .map_err(|_| format!("--shard auto: {name}='{text}' is not a whole number")),
        }
    };
    if let Some(id) = number("SLURM_ARRAY_TASK_ID")? {
        return slurm(id, shard_count, &number);
    }
    if let Some(index) = number("JOB_COMPLETION_INDEX")? {
        let Some(n) = shard_count else {
            return Err(
                "--shard auto: JOB_COMPLETION_INDEX is set (a Kubernetes Indexed Job) but the \
                 shard count is not: give --shard-count N, the Job's completions"
                    .to_string(),
            );
        };
        if index >= n {
            return Err(format!(
                "--shard auto: JOB_COMPLETION_INDEX={index} is not a shard of --shard-count {n} \
                 (0 to {})",
                n - 1
            ));
        }
        return Ok((index, n));
    }
    Err(format!(
        "--shard auto: neither {LOOKED_FOR} is set; run it as an array task or give --shard I/N"
    ))
}

/// `--shard auto` in task `id` of a Slurm job array; `number` reads a variable.
fn slurm(
    id: usize,
    shard_count: Option<usize>,
    number: &dyn Fn(&str) -> Result<Option<usize>, String>,
) -> Result<Shard, String> {
    let required = |name: &str| -> Result<usize, String> {
        number(name)?.ok_or_else(|| {
            format!(
                "--shard auto: SLURM_ARRAY_TASK_ID is set but {name} is not (give --shard-count \
                 N to use the array index as the shard index)"
            )
        })
    };
    if let Some(step) = number("SLURM_ARRAY_TASK_STEP")?
        && step != 1
    {
        return Err(format!(
            "--shard auto: the Slurm array has a step of {step} (SLURM_ARRAY_TASK_STEP), so \
             its tasks would leave shards unrendered; submit a plain range such as \
             --array=0-{}",
            match shard_count {
                Some(n) => n,
                None => number("SLURM_ARRAY_TASK_COUNT")?.unwrap_or(1).max(1),
            } - 1
        ));
    }
    let max = number("SLURM_ARRAY_TASK_MAX")?;
    match shard_count {
        Some(n) => {
            let top = max.unwrap_or(id).max(id);
            if top >= n {
                return Err(format!(
                    "--shard auto --shard-count {n}: array index {top} (SLURM_ARRAY_TASK_{}) \
                     is not a shard of {n}; with --shard-count the array index is the shard \
                     index, 0 to {}: submit --array=0-{} or a subset of it",
                    if top == id { "ID" } else { "MAX" },
                    n - 1,
                    n - 1
                ));
            }
            Ok((id, n))
        }
        None => {
            let min = required("SLURM_ARRAY_TASK_MIN")?;
            let count = required("SLURM_ARRAY_TASK_COUNT")?;
            if count == 0 {
                return Err("--shard auto: SLURM_ARRAY_TASK_COUNT=0".to_string());
            }
            if let Some(max) = max
                && max.checked_sub(min).map(|span| span + 1) != Some(count)
            {
                return Err(format!(
                    "--shard auto: the Slurm array is not a plain range (indices {min} to \
                     {max} but {count} tasks), so its tasks would leave shards unrendered; \
                     submit --array={min}-{}, or give --shard-count N to use each array \
                     index as the shard index (re-running chosen shards)",
                    min + count - 1
                ));
            }
            if id < min || id - min >= count {
                return Err(format!(
                    "--shard auto: SLURM_ARRAY_TASK_ID={id} is not within the array \
                     (SLURM_ARRAY_TASK_MIN={min}, SLURM_ARRAY_TASK_COUNT={count})"
                ));
            }
            Ok((id - min, count))
        }
    }
}

/// Refuses a shard count larger than the items shared out (`what`: "frames", "runs"), since
/// some shards would then have nothing to do: more likely a mistake than a plan.
pub fn check_fits(shard: Shard, items: usize, what: &str) -> Result<Shard, String> {
    let (i, n) = shard;
    if n > items {
        return Err(format!(
            "--shard {i}/{n}: {n} shards for {items} {what} would leave shards with nothing to \
             do; use at most {items}"
        ));
    }
    Ok(shard)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with(vars: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
        let vars: Vec<(String, String)> = vars
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        move |name| vars.iter().find(|(k, _)| k == name).map(|(_, v)| v.clone())
    }

    /// What Slurm 22.05.8 sets for `--array=SPEC` (measured: docs/cluster.md).
    fn slurm(
        id: &str,
        min: &str,
        max: &str,
        count: &str,
        step: &str,
    ) -> Vec<(&'static str, String)> {
        vec![
            ("SLURM_ARRAY_TASK_ID", id.to_string()),
            ("SLURM_ARRAY_TASK_MIN", min.to_string()),
            ("SLURM_ARRAY_TASK_MAX", max.to_string()),
            ("SLURM_ARRAY_TASK_COUNT", count.to_string()),
            ("SLURM_ARRAY_TASK_STEP", step.to_string()),
        ]
    }

    fn auto(vars: &[(&'static str, String)], count: Option<usize>) -> Result<Shard, String> {
        let pairs: Vec<(&str, &str)> = vars.iter().map(|(k, v)| (*k, v.as_str())).collect();
        resolve_with("auto", count, with(&pairs))
    }

    #[test]
    fn explicit_shards() {
        assert_eq!(parse_shard("1/2"), Ok((1, 2)));
        assert_eq!(parse_shard(" 0 / 1 "), Ok((0, 1)));
        for bad in ["2/2", "0/0", "1", "a/b", "-1/2", "1/2/3", ""] {
            assert!(parse_shard(bad).is_err(), "{bad}");
        }
        // I/N ignores the environment.
        assert_eq!(
            resolve_with("3/4", None, with(&[("SLURM_ARRAY_TASK_ID", "0")])),
            Ok((3, 4))
        );
        let e = resolve_with("3/4", Some(4), with(&[])).unwrap_err();
        assert!(e.contains("--shard-count 4 goes with --shard auto"), "{e}");
    }

    #[test]
    fn slurm_zero_and_one_based_arrays_are_the_same_shards() {
        // --array=0-7 and --array=1-8.
        for k in 0..8 {
            let zero = slurm(&k.to_string(), "0", "7", "8", "1");
            let one = slurm(&(k + 1).to_string(), "1", "8", "8", "1");
            assert_eq!(auto(&zero, None), Ok((k, 8)));
            assert_eq!(auto(&one, None), Ok((k, 8)));
        }
        // Without the optional MAX and STEP (older Slurm).
        let v = vec![
            ("SLURM_ARRAY_TASK_ID", "5".to_string()),
            ("SLURM_ARRAY_TASK_MIN", "4".to_string()),
            ("SLURM_ARRAY_TASK_COUNT", "3".to_string()),
        ];
        assert_eq!(auto(&v, None), Ok((1, 3)));
    }

    #[test]
    fn a_slurm_array_with_a_step_is_refused() {
        // --array=0-15:2, as Slurm 22.05 sets it: 8 tasks, indices 0, 2, ..., 14.
        for (count, range) in [(None, "--array=0-7"), (Some(16), "--array=0-15")] {
            let e = auto(&slurm("4", "0", "14", "8", "2"), count).unwrap_err();
            assert!(e.contains("step of 2"), "{e}");
            assert!(e.contains("SLURM_ARRAY_TASK_STEP"), "{e}");
            assert!(e.contains(range), "{e}");
        }
    }

    #[test]
    fn a_slurm_list_is_refused_without_a_count_and_taken_as_shards_with_one() {
        // --array=3,7: Slurm sets STEP=1, MIN=3, MAX=7, COUNT=2.
        let e = auto(&slurm("7", "3", "7", "2", "1"), None).unwrap_err();
        assert!(e.contains("not a plain range"), "{e}");
        assert!(e.contains("--shard-count"), "{e}");
        // The re-run of shards 3 and 7 of 8.
        assert_eq!(auto(&slurm("3", "3", "7", "2", "1"), Some(8)), Ok((3, 8)));
        assert_eq!(auto(&slurm("7", "3", "7", "2", "1"), Some(8)), Ok((7, 8)));
    }

    #[test]
    fn a_slurm_index_beyond_the_shard_count_is_refused() {
        // --array=1-8 with --shard-count 8: index 8 is not a shard; every task says so
        // (MAX is checked), not only the last.
        for id in ["1", "8"] {
            let e = auto(&slurm(id, "1", "8", "8", "1"), Some(8)).unwrap_err();
            assert!(e.contains("array index 8"), "{e}");
            assert!(e.contains("--array=0-7"), "{e}");
        }
        let e = auto(&slurm("4", "0", "7", "8", "1"), Some(4)).unwrap_err();
        assert!(e.contains("SLURM_ARRAY_TASK_MAX"), "{e}");
        // Without MAX, the ID itself is checked.
        let v = vec![("SLURM_ARRAY_TASK_ID", "9".to_string())];
        let e = auto(&v, Some(4)).unwrap_err();
        assert!(e.contains("SLURM_ARRAY_TASK_ID"), "{e}");
        assert_eq!(
            auto(&[("SLURM_ARRAY_TASK_ID", "3".to_string())], Some(4)),
            Ok((3, 4))
        );
    }

    #[test]
    fn missing_or_bad_slurm_variables_are_named() {
        let v = vec![("SLURM_ARRAY_TASK_ID", "2".to_string())];
        let e = auto(&v, None).unwrap_err();
        assert!(e.contains("SLURM_ARRAY_TASK_MIN is not"), "{e}");
        let e = auto(&slurm("x", "0", "3", "4", "1"), None).unwrap_err();
        assert!(e.contains("SLURM_ARRAY_TASK_ID='x'"), "{e}");
        let e = auto(&slurm("2", "0", "3", "-4", "1"), None).unwrap_err();
        assert!(e.contains("SLURM_ARRAY_TASK_COUNT='-4'"), "{e}");
        // An ID outside MIN..MIN+COUNT (inconsistent variables).
        let e = auto(&slurm("9", "0", "3", "4", "1"), None).unwrap_err();
        assert!(e.contains("not within the array"), "{e}");
        let e = auto(&slurm("0", "1", "4", "4", "1"), None).unwrap_err();
        assert!(e.contains("not within the array"), "{e}");
        let e = auto(&slurm("0", "0", "0", "0", "1"), None).unwrap_err();
        assert!(e.contains("SLURM_ARRAY_TASK_COUNT=0"), "{e}");
    }

    #[test]
    fn kubernetes_indexed_jobs() {
        let v = vec![("JOB_COMPLETION_INDEX", "2".to_string())];
        assert_eq!(auto(&v, Some(3)), Ok((2, 3)));
        let e = auto(&v, None).unwrap_err();
        assert!(e.contains("--shard-count"), "{e}");
        let e = auto(&v, Some(2)).unwrap_err();
        assert!(e.contains("JOB_COMPLETION_INDEX=2"), "{e}");
        // Slurm wins where both are set.
        let mut both = slurm("1", "0", "3", "4", "1");
        both.push(("JOB_COMPLETION_INDEX", "3".to_string()));
        assert_eq!(auto(&both, None), Ok((1, 4)));
    }

    #[test]
    fn no_scheduler_names_what_was_looked_for() {
        for count in [None, Some(4)] {
            let e = auto(&[], count).unwrap_err();
            assert!(e.contains("SLURM_ARRAY_TASK_ID"), "{e}");
            assert!(e.contains("JOB_COMPLETION_INDEX"), "{e}");
            assert!(e.contains("--shard I/N"), "{e}");
        }
        let e = auto(&[], Some(0)).unwrap_err();
        assert!(e.contains("--shard-count 0"), "{e}");
    }

    #[test]
    fn more_shards_than_items_is_refused() {
        assert_eq!(check_fits((3, 12), 12, "frames"), Ok((3, 12)));
        let e = check_fits((0, 16), 12, "frames").unwrap_err();
        assert!(e.contains("16 shards for 12 frames"), "{e}");
    }
}
