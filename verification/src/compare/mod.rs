//! Run time against error (`galsph compare CASE`, `galsph report variants`): every variant of
//! a plan at every resolution through the stability map's trial (the one run loop, judged on
//! completion the same way: [`crate::trial`]), with the case's error against
//! its exact or experimental reference, its wall time, particle-steps per second and wall time
//! per simulated second; the finest resolution again at 2× and 4× c₀ to separate the weakly
//! compressible model's error from the discretisation's; and the points of other codes run on
//! the same machine (`benchmarks/peers/`), read from a file.
//!
//! The runs go one after the other, each on the whole thread pool, so that their wall times are
//! comparable (the studies run theirs two at a time).

pub mod analysis;
pub mod plan;
pub mod write;

use crate::cases::CaseKind;
use crate::report::{rms_difference, SelfConvergence};
use crate::runner::Progress;
use crate::trial::{run_trial, Knobs, Trial};
use analysis::{observed_order, pareto_front, ModelError, Order, Point};
use plan::Plan;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A run of another code on the same case, from `reports/performance/peers.json`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PeerPoint {
    /// "PySPH 1.0b2".
    pub code: String,
    /// The case as `galsph compare` names it.
    pub case: String,
    /// Its scheme and resolution ("WCSPH, nx = 40").
    pub label: String,
    pub particles: usize,
    pub steps: u64,
    /// Simulated time (s).
    pub end_time: f64,
    /// Wall time (s) of the run, without the code's setup (compilation).
    pub wall_seconds: f64,
    /// The same error measure as galsph's for the case (its default measure).
    pub error: f64,
    /// Every measure by name, as galsph's [`Trial::measures`].
    #[serde(default)]
    pub measures: std::collections::BTreeMap<String, f64>,
}

/// The peers' points of the plan's case in `file` (none when the file does not exist), their
/// error in the plan's measure (left out where a point lacks it).
pub fn load_peers(file: &Path, plan: &Plan) -> Result<Vec<PeerPoint>, String> {
    let text = match std::fs::read_to_string(file) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(format!("{}: {e}", file.display())),
    };
    let all: Vec<PeerPoint> =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", file.display()))?;
    let measure = plan.error_measure().0;
    Ok(all
        .into_iter()
        .filter(|p| CaseKind::named(&p.case) == Ok(plan.case))
        .filter_map(|mut p| {
            if plan.measure.is_some() {
                p.error = *p.measures.get(measure)?;
            }
            Some(p)
        })
        .collect())
}

/// A comparison's plan and every run of it.
#[derive(Clone, Debug, Serialize)]
pub struct Comparison {
    pub plan: Plan,
    /// The variants' labels, in the plan's order.
    pub labels: Vec<String>,
    pub points: Vec<Point>,
    pub peers: Vec<PeerPoint>,
    /// Worker threads of the runs.
    pub threads: usize,
    /// Where a comparison collected from task records came from (None in process).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub collected: Option<crate::report::Collected>,
}

/// Why a c₀-multiple run was not made.
const NOT_RUN: &str = "not run: the run at the case's c₀ did not complete";

/// One run of a comparison: variant `variant` of the plan at `resolution`, its c₀ times
/// `c0_multiple`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunSpec {
    pub variant: usize,
    pub resolution: f64,
    pub c0_multiple: f64,
    /// The index of the run at c₀ that a c₀ multiple needs to have completed.
    pub needs: Option<usize>,
}

/// Every run of `plan`, in its order: each variant at every resolution, then at the finest
/// resolution with each c₀ multiple (for the first `c0_variants` variants).
pub fn run_specs(plan: &Plan) -> Vec<RunSpec> {
    let finest = plan.finest();
    let mut specs = Vec::new();
    for variant in 0..plan.variants.len() {
        let mut at_finest = None;
        for &resolution in &plan.resolutions {
            if resolution == finest {
                at_finest = Some(specs.len());
            }
            specs.push(RunSpec {
                variant,
                resolution,
                c0_multiple: 1.0,
                needs: None,
            });
        }
        if plan.c0_variants.is_none_or(|n| variant < n) {
            for &c0_multiple in &plan.c0_multiples {
                specs.push(RunSpec {
                    variant,
                    resolution: finest,
                    c0_multiple,
                    needs: at_finest,
                });
            }
        }
    }
    specs
}

/// The trial knobs of `spec`.
pub fn knobs(plan: &Plan, spec: &RunSpec) -> Knobs {
    Knobs {
        c0_multiple: (spec.c0_multiple != 1.0).then_some(spec.c0_multiple),
        ..plan.variants[spec.variant].knobs()
    }
}

/// The trial of a c₀ multiple whose run at c₀ did not complete.
pub fn not_run() -> Trial {
    Trial {
        failure: Some(NOT_RUN.into()),
        error: f64::NAN,
        ..Trial::default()
    }
}

/// Runs every run of `plan` one after the other (a c₀ multiple only where its run at c₀
/// completed) and assembles the comparison.
pub fn run(plan: &Plan, progress: Progress) -> Comparison {
    let specs = run_specs(plan);
    let mut trials: Vec<Trial> = Vec::with_capacity(specs.len());
    for spec in &specs {
        let trial = match spec.needs {
            Some(k) if !trials[k].completed() => not_run(),
            _ => run_spec(plan, spec, progress),
        };
        trials.push(trial);
    }
    assemble(plan, &specs, trials, rayon::current_num_threads())
}

/// The comparison of `plan` from the trials of its runs (`specs`, in [`run_specs`]'s order):
/// a c₀ multiple whose run at c₀ did not complete is not counted (it says so), and a
/// self-converging case's errors are taken against each variant's finest run.
pub fn assemble(plan: &Plan, specs: &[RunSpec], trials: Vec<Trial>, threads: usize) -> Comparison {
    let mut points: Vec<Point> = Vec::with_capacity(specs.len());
    for (spec, trial) in specs.iter().zip(trials) {
        let needed_failed = spec.needs.is_some_and(|k| !points[k].completed());
        points.push(Point {
            variant: spec.variant,
            resolution: spec.resolution,
            dx: plan.dx(spec.resolution),
            c0_multiple: spec.c0_multiple,
            trial: if needed_failed { not_run() } else { trial },
        });
    }
    if plan.case.self_converging() {
        for v in 0..plan.variants.len() {
            let series: Vec<usize> = (0..points.len())
                .filter(|&i| points[i].variant == v && points[i].c0_multiple == 1.0)
                .collect();
            if let (Some(&a), Some(&b)) = (series.first(), series.last()) {
                against_finest(plan, &mut points[a..=b]);
            }
        }
    }
    Comparison {
        labels: plan.variants.iter().map(|v| v.label(plan.case)).collect(),
        plan: plan.clone(),
        points,
        peers: Vec::new(),
        threads,
        collected: None,
    }
}

/// One trial of `spec`, its error the plan's measure, with a progress line.
pub fn run_spec(plan: &Plan, spec: &RunSpec, progress: Progress) -> Trial {
    let variant = &plan.variants[spec.variant];
    let label = variant.label(plan.case);
    let (resolution, multiple) = (spec.resolution, spec.c0_multiple);
    let mut trial = run_trial(&plan.setting(resolution), &variant.base, &knobs(plan, spec));
    // the plan's measure is the error of the comparison (every measure stays recorded)
    let name = plan.error_measure().0;
    if let Some(m) = trial.measures.iter().find(|m| m.0 == name) {
        trial.error = m.1;
    }
    progress(&format!(
        "{label}, {}, c₀ × {multiple}: {} ({:.1} s)",
        plan.resolution_label(resolution),
        trial
            .failure
            .clone()
            .unwrap_or_else(|| if plan.case.self_converging() {
                "completed (its error against the finest run comes after that)".into()
            } else {
                format!("error {:.3e}", trial.error)
            }),
        trial.wall_seconds
    ));
    trial
}

/// A self-converging case's errors: every measure of each completed run of one variant's
/// resolution series (`series`, at c₀) as its difference to the variant's finest run, which
/// is the reference and has none; none at all where the finest did not complete.
fn against_finest(plan: &Plan, series: &mut [Point]) {
    let finest = plan.finest();
    let Some(reference) = series
        .iter()
        .find(|p| p.resolution == finest && p.completed())
        .map(|p| p.trial.series.clone())
    else {
        return;
    };
    let name = plan.error_measure().0;
    for p in series
        .iter_mut()
        .filter(|p| p.resolution != finest && p.completed())
    {
        p.trial.measures = p
            .trial
            .series
            .iter()
            .zip(&reference)
            .map(|((m, a), (_, r))| (m.clone(), rms_difference(a, r)))
            .collect();
        p.trial.error = p
            .trial
            .measures
            .iter()
            .find(|m| m.0 == name)
            .map_or(f64::NAN, |m| m.1);
    }
}

impl Comparison {
    /// The resolution series of variant `v` (c₀ multiple 1), coarse to fine.
    pub fn series(&self, v: usize) -> Vec<&Point> {
        self.points
            .iter()
            .filter(|p| p.variant == v && p.c0_multiple == 1.0)
            .collect()
    }

    /// Variant `v`'s observed order.
    pub fn order(&self, v: usize) -> Order {
        let s = self.series(v);
        let dx: Vec<f64> = s.iter().map(|p| p.dx).collect();
        let err: Vec<f64> = s
            .iter()
            .map(|p| p.cost_and_error().map_or(f64::NAN, |c| c.1))
            .collect();
        observed_order(&dx, &err)
    }

    /// A self-converging case's variant `v`: the self-convergence of its error measure over
    /// the resolution series (None for a case with an exact solution or an experiment).
    pub fn self_convergence(&self, v: usize) -> Option<SelfConvergence> {
        if !self.plan.case.self_converging() {
            return None;
        }
        let name = self.plan.error_measure().0;
        let series = self.series(v);
        let values: Vec<Option<Vec<f64>>> = series
            .iter()
            .map(|p| {
                p.completed()
                    .then(|| p.trial.series.iter().find(|m| m.0 == name))
                    .flatten()
                    .map(|m| m.1.clone())
            })
            .collect();
        // SelfConvergence's resolutions are inverse spacings: 1/dx serves whatever length
        let resolutions = series.iter().map(|p| 1.0 / p.dx).collect();
        Some(SelfConvergence::new(name, resolutions, &values, 1.0))
    }

    /// Variant `v`'s model error at the finest resolution (None without c₀ multiples).
    pub fn model_error(&self, v: usize) -> Option<ModelError> {
        let mut errors: Vec<(f64, f64)> = self
            .points
            .iter()
            .filter(|p| p.variant == v && p.resolution == self.plan.finest())
            .map(|p| {
                let e = if p.completed() {
                    p.trial.error
                } else {
                    f64::NAN
                };
                (p.c0_multiple, e)
            })
            .collect();
        errors.sort_by(|a, b| a.0.total_cmp(&b.0));
        (errors.len() >= 2 && errors[0].0 == 1.0).then(|| ModelError::from_errors(errors))
    }

    /// The points of the resolution series (c₀ multiple 1) as (cost, error) where completed.
    pub fn series_costs(&self) -> Vec<(usize, Option<(f64, f64)>)> {
        self.points
            .iter()
            .enumerate()
            .filter(|(_, p)| p.c0_multiple == 1.0)
            .map(|(i, p)| (i, p.cost_and_error()))
            .collect()
    }

    /// Indices into `points` of the Pareto front of the resolution series, by wall time.
    pub fn front(&self) -> Vec<usize> {
        let costs = self.series_costs();
        let pairs: Vec<Option<(f64, f64)>> = costs.iter().map(|c| c.1).collect();
        pareto_front(&pairs)
            .into_iter()
            .map(|k| costs[k].0)
            .collect()
    }

    /// Whether point `i` holds `target`: its error and that of every finer run of its variant
    /// are at most `target` (a failed finer run does not hold it). A run that is under the
    /// target by chance, with its variant's finer runs above it (an error that changes sign,
    /// or grows with resolution), does not reach the target. A self-converging case's finest
    /// run, the reference, has no error: it must only have completed.
    pub fn holds(&self, i: usize, target: f64) -> bool {
        let p = &self.points[i];
        let reference = self.plan.case.self_converging().then(|| self.plan.finest());
        self.series(p.variant)
            .iter()
            .filter(|q| q.dx <= p.dx)
            .all(|q| {
                if Some(q.resolution) == reference && q.resolution != p.resolution {
                    q.completed()
                } else {
                    q.cost_and_error().is_some_and(|(_, e)| e <= target)
                }
            })
    }

    /// Index into `points` of the cheapest run of the resolution series that holds `target`
    /// ([`Comparison::holds`]).
    pub fn cheapest(&self, target: f64) -> Option<usize> {
        let costs = self.series_costs();
        let pairs: Vec<Option<(f64, f64)>> = costs
            .iter()
            .map(|&(i, c)| c.filter(|_| self.holds(i, target)))
            .collect();
        analysis::cheapest(&pairs, target).map(|k| costs[k].0)
    }

    /// The median model part over the variants that show one (NaN when none does).
    pub fn model_floor(&self) -> f64 {
        let mut parts: Vec<f64> = (0..self.plan.variants.len())
            .filter_map(|v| self.model_error(v))
            .map(|m| m.model_part)
            .filter(|m| m.is_finite() && *m > 0.0)
            .collect();
        if parts.is_empty() {
            return f64::NAN;
        }
        parts.sort_by(f64::total_cmp);
        parts[parts.len() / 2]
    }
}
