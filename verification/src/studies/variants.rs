//! Run time against error over every case with a reference (`galsph report variants`): the
//! comparison of `galsph compare` ([`crate::compare`]) for the elliptical drop, the hydrostatic
//! column and the dam break, at the quick resolutions in the default report and with more
//! variants under `--full`, summarised on one page: the cheapest variant per case and error
//! target, and every variant's observed order.

use crate::cases::CaseKind;
use crate::compare::plan::{default_variants, Line, Plan};
use crate::compare::write::{convergence_plot, sections, work_precision_plot};
use crate::compare::{load_peers, run, Comparison};
use crate::report::{fit_note, fmt_num, Gate, Level, Plot, Table};
use crate::studies::{Progress, Study};
use galsph::approx::ApproxKind;
use serde::Serialize;
use std::path::Path;

/// The cases with an exact or experimental reference.
pub const CASES: [CaseKind; 3] = [
    CaseKind::EllipticalDrop,
    CaseKind::HydrostaticColumn,
    CaseKind::DamBreak,
];

/// The work-precision plots need this many variants with every resolution completed per case
/// (#18's target), or all of them when a level runs fewer.
pub const MIN_VARIANTS: usize = 6;

/// Where the peers' points are read from (written by `benchmarks/peers/pysph/run.sh`).
pub const PEERS: &str = "reports/performance/peers.json";

#[derive(Clone, Debug, Serialize)]
pub struct Config {
    pub plans: Vec<Plan>,
}

impl Config {
    /// Quick: two variants at the quick resolutions (the tests); default: the default
    /// variants at the quick resolutions; full: more variants at `galsph compare`'s.
    pub fn for_level(level: Level) -> Self {
        let plans = CASES
            .iter()
            .map(|&case| match level {
                Level::Quick => Plan {
                    // the model's error on the default variant only
                    c0_variants: Some(1),
                    ..Plan::new(
                        case,
                        Level::Quick,
                        vec![
                            Line::default_for(ApproxKind::MlsLinear),
                            Line::default_for(ApproxKind::SymmetricSph),
                        ],
                    )
                },
                Level::Default => Plan::new(case, Level::Quick, default_variants(case, false)),
                Level::Full => Plan::new(case, Level::Default, default_variants(case, true)),
            })
            .collect();
        Self { plans }
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct Runs {
    pub comparisons: Vec<Comparison>,
}

/// Variants of `c` that completed every resolution.
pub fn complete_variants(c: &Comparison) -> usize {
    (0..c.labels.len())
        .filter(|&v| c.series(v).iter().all(|p| p.completed()))
        .count()
}

/// The one-page summary: the cheapest variant per case and target, the observed orders.
fn summary(runs: &Runs) -> String {
    let mut t = Table::new([
        "case",
        "error target",
        "cheapest variant",
        "resolution",
        "wall (s)",
    ]);
    for c in &runs.comparisons {
        for &target in &c.plan.targets {
            let cell = c.cheapest(target).map(|i| &c.points[i]);
            t.row([
                c.plan.case.name().to_string(),
                fmt_num(target),
                cell.map_or("none reaches it".into(), |p| c.labels[p.variant].clone()),
                cell.map_or("—".into(), |p| c.plan.resolution_label(p.resolution)),
                cell.map_or("—".into(), |p| fmt_num(p.wall_seconds())),
            ]);
        }
    }
    let mut md = String::from("## Cheapest variant per case and error target\n\n");
    md += &t.to_markdown();
    md += "\n## Observed order of every variant\n\nSlope of log(error) against log(dx) over \
           the completed resolutions (a variant that failed at some is fitted on the rest, \
           which the cell says).\n\n";
    let mut labels: Vec<String> = Vec::new();
    for c in &runs.comparisons {
        for l in &c.labels {
            let generic = l.replace(" · dummy", "");
            if !labels.contains(&generic) {
                labels.push(generic);
            }
        }
    }
    let mut header = vec!["variant".to_string()];
    header.extend(
        runs.comparisons
            .iter()
            .map(|c| c.plan.case.name().to_string()),
    );
    let mut t = Table::new(header);
    for label in &labels {
        let mut row = vec![label.clone()];
        for c in &runs.comparisons {
            let v = c
                .labels
                .iter()
                .position(|l| l.replace(" · dummy", "") == *label);
            row.push(v.map_or("—".into(), |v| {
                let o = c.order(v);
                format!("{}{}", fmt_num(o.order), fit_note(o.used, o.given))
            }));
        }
        t.row(row);
    }
    md += &t.to_markdown();
    md
}

pub struct Variants;

impl Study for Variants {
    const NAME: &'static str = "variants";
    const TIMED: bool = true;
    const ABOUT: &'static str =
        "run time against error: every variant on the cases with a reference";
    const TITLE: &'static str =
        "Run time against error: the variants on every case with a reference";
    const SUMMARY: &'static str = "`galsph compare` over the elliptical drop (exact solution), \
        the hydrostatic column (exact solution) and the dam break (Martin & Moyce's experiment): \
        every variant at three resolutions, each run's error against the reference and its wall \
        time, one run at a time, with the Pareto front of error against wall time, the cheapest \
        variant per error target, each variant's observed order, and the weakly compressible \
        model's share of the error from the finest resolution run again at a larger c₀. The \
        default report runs the quick resolutions; `--full` more variants at `galsph compare`'s \
        resolutions; `galsph compare CASE` any combination.";
    type Config = Config;
    type Runs = Runs;

    fn config(level: Level) -> Config {
        Config::for_level(level)
    }

    fn run_all(cfg: &Config, progress: Progress) -> Runs {
        let comparisons = cfg
            .plans
            .iter()
            .map(|plan| {
                let mut c = run(plan, progress);
                // the peers' points, when benchmarks/peers/ has written them (relative to where
                // `galsph report` runs, the repository root)
                c.peers = load_peers(Path::new(PEERS), plan).unwrap_or_default();
                c
            })
            .collect();
        Runs { comparisons }
    }

    fn gates(_cfg: &Config, runs: &Runs) -> Vec<Gate> {
        runs.comparisons
            .iter()
            .map(|c| {
                Gate::at_least(
                    format!(
                        "{}: variants completing all {} resolutions",
                        c.plan.case.name(),
                        c.plan.resolutions.len()
                    ),
                    complete_variants(c) as f64,
                    MIN_VARIANTS.min(c.labels.len()) as f64,
                )
            })
            .collect()
    }

    fn body(_cfg: &Config, runs: &Runs) -> String {
        let mut md = summary(runs);
        for c in &runs.comparisons {
            md += &format!("\n## {}\n\n", c.plan.case.name());
            md += &sections(c, "###");
        }
        md
    }

    fn plots(_cfg: &Config, runs: &Runs) -> Vec<Plot> {
        runs.comparisons
            .iter()
            .flat_map(|c| {
                let stem = c.plan.case.stem();
                [
                    work_precision_plot(c, &format!("{stem}_work_precision")),
                    convergence_plot(c, &format!("{stem}_convergence")),
                ]
            })
            .collect()
    }
}
