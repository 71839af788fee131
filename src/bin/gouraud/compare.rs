//! `gouraud compare A.png B.png`: a golden-image check for CI (`gouraud::compare`). Exit 0
//! when B is within the thresholds of A, 1 when not, 2 on bad input (an unreadable file,
//! pictures of different sizes, a malformed threshold).

use std::path::PathBuf;

use gouraud::compare::{self, Check, CheckResult, Metric, Outcome};

use super::{Failure, bad_input};

#[derive(clap::Args)]
pub struct CompareArgs {
    /// The reference (golden) picture.
    reference: PathBuf,
    /// The picture to check against it.
    test: PathBuf,
    /// flip: FLIP's mean (perceptual, 0 to 1); rmse: root mean square error, full scale (0 to
    /// 1); max: the largest channel error in 8-bit levels (0 to 255).
    #[arg(long, value_enum, default_value = "flip")]
    metric: MetricArg,
    /// The largest value of the metric that passes (default 0: identical by the metric).
    #[arg(long, value_name = "T")]
    threshold: Option<f64>,
    /// With --metric flip: FLIP's weighted percentile P (0 to 1) must be at most T, as wgpu's
    /// image tests state it (e.g. --percentile 0.99:0.35). May be repeated.
    #[arg(long, value_name = "P:T")]
    percentile: Vec<String>,
    /// Write where the pictures differ: FLIP's magma map for flip, the per-channel error map
    /// otherwise.
    #[arg(long, value_name = "OUT.png")]
    heat: Option<PathBuf>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum MetricArg {
    Flip,
    Rmse,
    Max,
}

fn parse_percentile(text: &str) -> Result<Check, Failure> {
    let number = |s: &str| s.trim().parse::<f64>().ok();
    match text.split_once(':').map(|(p, t)| (number(p), number(t))) {
        // A NaN threshold is not >= 0.
        Some((Some(percentile), Some(threshold)))
            if (0.0..=1.0).contains(&percentile) && threshold >= 0.0 =>
        {
            Ok(Check::Percentile {
                percentile,
                threshold,
            })
        }
        _ => Err(bad_input(format!(
            "--percentile '{text}': expected P:T with P in [0, 1] and T >= 0, e.g. 0.99:0.35"
        ))),
    }
}

#[derive(serde::Serialize)]
struct JsonCheck {
    kind: &'static str,
    percentile: Option<f64>,
    threshold: f64,
    value: f64,
    passed: bool,
}

#[derive(serde::Serialize)]
struct JsonOutcome<'a> {
    reference: String,
    test: String,
    width: u32,
    height: u32,
    metric: &'a str,
    value: f64,
    flip_mean: f64,
    rmse: f64,
    max_levels: f64,
    checks: Vec<JsonCheck>,
    passed: bool,
}

/// A check's kind (as the JSON names it), its percentile if any and its threshold.
fn parts(check: Check) -> (&'static str, Option<f64>, f64) {
    match check {
        Check::Mean(t) => ("mean", None, t),
        Check::Percentile {
            percentile,
            threshold,
        } => ("percentile", Some(percentile), threshold),
    }
}

/// "FLIP mean 0.012345 <= 0.05" or "max 40 > 39".
fn describe(c: &CheckResult, metric: Metric) -> String {
    let relation = if c.passed { "<=" } else { ">" };
    let (_, percentile, limit) = parts(c.check);
    let what = match (percentile, metric) {
        (Some(p), _) => format!("FLIP weighted p{} {:.6}", p * 100.0, c.value),
        (None, Metric::Flip) => format!("FLIP mean {:.6}", c.value),
        (None, Metric::Rmse) => format!("RMSE {:.6}", c.value),
        (None, Metric::Max) => format!("max {} levels", c.value),
    };
    format!("{what} {relation} {limit}")
}

pub fn run(args: CompareArgs) -> Result<(), Failure> {
    let metric = match args.metric {
        MetricArg::Flip => Metric::Flip,
        MetricArg::Rmse => Metric::Rmse,
        MetricArg::Max => Metric::Max,
    };
    let mut checks: Vec<Check> = args.threshold.map(Check::Mean).into_iter().collect();
    for p in &args.percentile {
        checks.push(parse_percentile(p)?);
    }
    let outcome: Outcome =
        compare::compare_files(&args.reference, &args.test, metric, &checks).map_err(bad_input)?;
    if let Some(heat) = &args.heat {
        gouraud::output::write_png(&outcome.heat_map, heat)?;
    }
    let names = format!(
        "{} against {}",
        args.test.display(),
        args.reference.display()
    );
    let max_levels = (outcome.stats.max_err * 255.0).round();
    if args.json {
        let json = JsonOutcome {
            reference: args.reference.display().to_string(),
            test: args.test.display().to_string(),
            width: outcome.width,
            height: outcome.height,
            metric: metric.name(),
            value: outcome.value,
            flip_mean: outcome.flip_mean,
            rmse: outcome.stats.rmse,
            max_levels,
            checks: outcome
                .checks
                .iter()
                .map(|c| {
                    let (kind, percentile, threshold) = parts(c.check);
                    JsonCheck {
                        kind,
                        percentile,
                        threshold,
                        value: c.value,
                        passed: c.passed,
                    }
                })
                .collect(),
            passed: outcome.passed,
        };
        let text = serde_json::to_string(&json).expect("numbers and strings serialise");
        println!("{text}");
    } else {
        println!(
            "{names} ({}x{}): FLIP mean {:.6}, RMSE {:.6}, max {} levels",
            outcome.width, outcome.height, outcome.flip_mean, outcome.stats.rmse, max_levels
        );
        for c in &outcome.checks {
            let verdict = if c.passed { "pass" } else { "FAIL" };
            println!("  {verdict}: {}", describe(c, metric));
        }
    }
    if outcome.passed {
        Ok(())
    } else {
        let failed = outcome.checks.iter().filter(|c| !c.passed);
        let failed = crate::joined(failed.map(|c| describe(c, metric)), "; ");
        Err(anyhow::anyhow!("{names}: not within the threshold: {failed}").into())
    }
}
