//! How the tuned defaults are chosen (`galsph report tuning`, `docs/defaults.md`): each is
//! swept over its candidates, one at a time with the others at their shipped values, on the
//! declared tuning cases alone ([`cases`]), and picked by a rule written before the sweep
//! ran. The gates say whether the shipped value is the rule's choice; every other study's gated
//! run is then a held-out check of it.

/// The report's prose (`tuning.md`).
const PROSE: Template = Template(include_str!("tuning.md"));

pub mod cases;

use crate::cases::Stabilisation;
use crate::report::{fmt_num, Gate, Level, Plot, Table, Template};
use crate::studies::{Progress, Study};
use cases::{run, Outcome, Setup, TuningCase};
use galsph::method::{Shifting, Stabilisers, DEFAULT_SHIFTING_REGION};
use galsph::simulation::safeguards::CONDITION_LIMIT;
use rayon::prelude::*;
use serde::Serialize;

/// A tuned default.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Knob {
    /// `safeguards.condition_limit`: κ(M) above which a row falls back to Shepard functions.
    ConditionLimit,
    /// `method.bulk_viscosity` b.
    BulkViscosity,
    /// `method.shifting_region`: the depth of the shift's surface region (lattice spacings).
    ShiftingRegion,
    /// `run.cfl`: the Courant number of eq. 37.
    Cfl,
}

impl Knob {
    pub fn key(self) -> &'static str {
        match self {
            Knob::ConditionLimit => "safeguards.condition_limit",
            Knob::BulkViscosity => "method.bulk_viscosity",
            Knob::ShiftingRegion => "method.shifting_region",
            Knob::Cfl => "run.cfl",
        }
    }

    /// The value the code ships.
    pub fn shipped(self) -> f64 {
        match self {
            Knob::ConditionLimit => CONDITION_LIMIT,
            Knob::BulkViscosity => Stabilisers::recommended().bulk(),
            Knob::ShiftingRegion => DEFAULT_SHIFTING_REGION,
            Knob::Cfl => galsph::scene::defaults::CFL,
        }
    }

    /// The candidates, the shipped value among them.
    pub fn candidates(self) -> Vec<f64> {
        match self {
            Knob::ConditionLimit => vec![1e2, 1e3, 1e4, f64::INFINITY],
            Knob::BulkViscosity => vec![0.0, 0.01, 0.03, 0.1],
            Knob::ShiftingRegion => vec![1.0, 2.0],
            Knob::Cfl => vec![CFL_REFERENCE, 0.2, 0.3, 0.4, 0.5, 0.7, 1.0],
        }
    }

    /// The rule, in words (the report's; [`choose`] applies it).
    pub fn rule(self) -> &'static str {
        match self {
            Knob::ConditionLimit => {
                "the largest limit with which every tuning case runs through: a larger limit \
                 keeps more rows first-order consistent"
            }
            Knob::BulkViscosity => {
                "the least b with which every tuning case runs through and the column's kinetic \
                 energy does not grow over its second half (growth ≤ 1): the least dissipation \
                 that keeps a fluid at rest at rest"
            }
            Knob::ShiftingRegion => {
                "of the regions with which every tuning case runs through, the one with the \
                 least sum over the elliptical drop, the dam break and the rotating tank of its \
                 figure over the best region's; a tie goes to 2 (Sun et al.'s region)"
            }
            Knob::Cfl => {
                "the largest Courant number with which every tuning case runs through and keeps \
                 its figure within 10 % of its figure at CFL 0.1 (|figure| ≤ 1.1 |figure at \
                 0.1|, where the case has one): the largest step whose time discretisation \
                 error stays a tenth of the rest of the error. With `--full`, the last three \
                 columns, the column, the dam break and the drop at a finer resolution, are \
                 measured beside the rule and are not in it"
            }
        }
    }

    /// The shipped setup with this knob at `value`.
    pub fn setup(self, value: f64) -> Setup {
        let mut setup = Setup {
            stabilisation: Stabilisation::recommended(),
            condition_limit: CONDITION_LIMIT,
            cfl: galsph::scene::defaults::CFL,
        };
        match self {
            Knob::ConditionLimit => setup.condition_limit = value,
            Knob::Cfl => setup.cfl = value,
            Knob::BulkViscosity => {
                setup.stabilisation = setup.stabilisation.with(|s| {
                    s.bulk_viscosity =
                        (value > 0.0).then_some(galsph::method::BulkViscosity { b: value })
                })
            }
            Knob::ShiftingRegion => {
                setup.stabilisation = setup.stabilisation.with(|s| {
                    s.shifting = s.shifting.map(|sh| Shifting {
                        region: value,
                        ..sh
                    })
                })
            }
        }
        setup
    }
}

/// Parameters of the study.
#[derive(Clone, Debug, Serialize)]
pub struct Config {
    pub cases: Vec<TuningCase>,
    /// The cases at a second, finer resolution that the Courant number's sweep also runs, as
    /// a measurement beside its rule, not in it (`docs/findings/tuning.md`: the time step's
    /// share of the error grows under refinement).
    pub fine_cases: Vec<TuningCase>,
    pub knobs: Vec<Knob>,
}

impl Config {
    /// The cases `knob` is swept on: the tuning cases its rule judges, and for the Courant
    /// number the finer ones its table shows beside them.
    pub fn cases_of(&self, knob: Knob) -> Vec<TuningCase> {
        let mut cases = self.cases.clone();
        if knob == Knob::Cfl {
            cases.extend(&self.fine_cases);
        }
        cases
    }

    pub fn for_level(level: Level) -> Self {
        match level {
            // the cheap cases and the κ limit: seconds
            Level::Quick => Self {
                cases: vec![
                    TuningCase::WallImpact,
                    TuningCase::EllipticalDrop,
                    TuningCase::DropImpact,
                ],
                fine_cases: Vec::new(),
                knobs: vec![Knob::ConditionLimit],
            },
            Level::Default | Level::Full => Self {
                cases: TuningCase::ALL.to_vec(),
                // measured beside the rule, not in it: with --full (#43: the report in 20 minutes)
                fine_cases: if level == Level::Full {
                    TuningCase::FINE.to_vec()
                } else {
                    Vec::new()
                },
                knobs: vec![
                    Knob::ConditionLimit,
                    Knob::BulkViscosity,
                    Knob::ShiftingRegion,
                    Knob::Cfl,
                ],
            },
        }
    }
}

/// One tuning run.
#[derive(Clone, Debug, Serialize)]
pub struct TuningRun {
    /// The setup this run ran with.
    pub setup: Setup,
    pub case: TuningCase,
    pub outcome: Outcome,
    /// Wall time (s), runs two at a time: for the reader.
    pub wall_seconds: f64,
}

/// The study's runs: every distinct setup of the sweeps on every case.
#[derive(Clone, Debug, Serialize)]
pub struct Runs {
    pub runs: Vec<TuningRun>,
}

impl Runs {
    /// The outcome of `case` with `knob` at `value` (the others shipped).
    pub fn outcome(&self, knob: Knob, value: f64, case: TuningCase) -> Option<&Outcome> {
        let setup = knob.setup(value);
        self.runs
            .iter()
            .find(|r| r.case == case && r.setup == setup)
            .map(|r| &r.outcome)
    }
}

pub fn run_all(cfg: &Config, progress: Progress) -> Runs {
    // every distinct (setup, case) of the sweeps, each run once
    let mut jobs: Vec<(Setup, TuningCase)> = Vec::new();
    for &knob in &cfg.knobs {
        for v in knob.candidates() {
            for case in cfg.cases_of(knob) {
                let job = (knob.setup(v), case);
                if !jobs.contains(&job) {
                    jobs.push(job);
                }
            }
        }
    }
    let runs = jobs
        .par_iter()
        .with_max_len(1)
        .map(|(setup, case)| {
            let start = std::time::Instant::now();
            let outcome = run(*case, setup);
            progress(&format!(
                "{}, {}: {}",
                case.name(),
                label(setup),
                outcome
                    .failure
                    .clone()
                    .unwrap_or_else(|| format!("{} steps", outcome.steps))
            ));
            TuningRun {
                setup: *setup,
                case: *case,
                outcome,
                wall_seconds: start.elapsed().as_secs_f64(),
            }
        })
        .collect();
    Runs { runs }
}

/// "κ ≤ 1e3, b = 0.03, region 2, CFL 0.2".
fn label(s: &Setup) -> String {
    format!(
        "κ ≤ {}, b = {}, region {}, CFL {}",
        fmt_num(s.condition_limit),
        s.stabilisation.stabilisers.bulk(),
        s.stabilisation
            .stabilisers
            .shifting
            .map_or(f64::NAN, |sh| sh.region),
        s.cfl
    )
}

/// One candidate's outcomes on the cases: whether all ran through, and the figure of each.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    pub value: f64,
    pub all_completed: bool,
    /// (case, figure), NaN where the case did not complete or was not run.
    pub figures: Vec<(TuningCase, f64)>,
}

impl Candidate {
    fn figure(&self, case: TuningCase) -> f64 {
        self.figures
            .iter()
            .find(|f| f.0 == case)
            .map_or(f64::NAN, |f| f.1)
    }
}

/// Each candidate of `knob` over `cases`.
pub fn candidates(runs: &Runs, knob: Knob, cases: &[TuningCase]) -> Vec<Candidate> {
    knob.candidates()
        .into_iter()
        .map(|value| {
            let outcomes: Vec<(TuningCase, Option<&Outcome>)> = cases
                .iter()
                .map(|&c| (c, runs.outcome(knob, value, c)))
                .collect();
            Candidate {
                value,
                all_completed: outcomes
                    .iter()
                    .all(|(_, o)| o.is_some_and(|o| o.completed())),
                figures: outcomes
                    .iter()
                    .map(|(c, o)| (*c, o.map_or(f64::NAN, |o| o.figure)))
                    .collect(),
            }
        })
        .collect()
}

/// The Courant number whose figures the others' are held to (the smallest candidate).
pub const CFL_REFERENCE: f64 = 0.1;

/// The rule's choice among `candidates` ([`Knob::rule`]); NaN when no candidate qualifies.
pub fn choose(knob: Knob, candidates: &[Candidate]) -> f64 {
    let through = candidates.iter().filter(|c| c.all_completed);
    match knob {
        Knob::ConditionLimit => through.map(|c| c.value).fold(f64::NAN, f64::max),
        Knob::BulkViscosity => through
            .filter(|c| c.figure(TuningCase::Column) <= 1.0)
            .map(|c| c.value)
            .fold(f64::NAN, f64::min),
        Knob::ShiftingRegion => {
            let judged = [
                TuningCase::EllipticalDrop,
                TuningCase::DamBreak,
                TuningCase::RotatingTank,
            ];
            let through: Vec<&Candidate> = through.collect();
            let best = |case| {
                through
                    .iter()
                    .map(|c| c.figure(case).abs())
                    .fold(f64::INFINITY, f64::min)
            };
            let score = |c: &Candidate| {
                judged
                    .iter()
                    .map(|&case| c.figure(case).abs() / best(case))
                    .sum::<f64>()
            };
            let mut choice = f64::NAN;
            let mut least = f64::INFINITY;
            for c in &through {
                let s = score(c);
                // a tie goes to 2, the candidates' last
                if s <= least * (1.0 + 1e-12) && s.is_finite() {
                    least = s;
                    choice = c.value;
                }
            }
            choice
        }
        Knob::Cfl => {
            let Some(reference) = candidates.iter().find(|c| c.value == CFL_REFERENCE) else {
                return f64::NAN;
            };
            if !reference.all_completed {
                return f64::NAN;
            }
            through
                .filter(|c| {
                    reference
                        .figures
                        .iter()
                        .all(|&(case, r)| !r.is_finite() || c.figure(case).abs() <= 1.1 * r.abs())
                })
                .map(|c| c.value)
                .fold(f64::NAN, f64::max)
        }
    }
}

/// The gates: for each knob swept at this level, the shipped value is the rule's choice.
pub fn gates(cfg: &Config, runs: &Runs) -> Vec<Gate> {
    cfg.knobs
        .iter()
        .map(|&knob| {
            let choice = choose(knob, &candidates(runs, knob, &cfg.cases));
            Gate::at_least(
                format!(
                    "{}: the shipped {} is the tuning rule's choice ({}) on the tuning cases \
                     (1 = yes)",
                    knob.key(),
                    fmt_num(knob.shipped()),
                    fmt_num(choice)
                ),
                f64::from(u8::from(choice == knob.shipped())),
                1.0,
            )
        })
        .collect()
}

/// A table per knob: a row per candidate, a column per case.
fn knob_table(knob: Knob, cfg: &Config, runs: &Runs) -> String {
    let cases = cfg.cases_of(knob);
    let mut head = vec![knob.key().to_string()];
    head.extend(cases.iter().map(|c| c.name().to_string()));
    head.push("all run through".into());
    let mut t = Table::new(head);
    for c in candidates(runs, knob, &cases) {
        let mut row = vec![format!(
            "{}{}",
            fmt_num(c.value),
            if c.value == knob.shipped() {
                " (shipped)"
            } else {
                ""
            }
        )];
        for &case in &cases {
            row.push(match runs.outcome(knob, c.value, case) {
                Some(o) if o.completed() => {
                    format!("{} ({} fallback rows)", fmt_num(o.figure), o.fallback_rows)
                }
                Some(o) => format!(
                    "stopped: {}",
                    o.failure.as_deref().unwrap_or("?").replace('|', "/")
                ),
                None => "—".into(),
            });
        }
        row.push(if c.all_completed { "yes" } else { "no" }.into());
        t.row(row);
    }
    t.to_markdown()
}

/// The markdown sections.
pub fn body(cfg: &Config, runs: &Runs) -> String {
    let mut figures = Table::new(["tuning case", "figure"]);
    for c in cfg.cases.iter().chain(&cfg.fine_cases) {
        figures.row([c.name().to_string(), c.figure().to_string()]);
    }
    let mut s = PROSE.fill(
        "setup",
        &[
            ("figures", &figures.to_markdown()),
            ("collapse", &crate::runner::DT_COLLAPSE),
        ],
    );
    for &knob in &cfg.knobs {
        let choice = choose(knob, &candidates(runs, knob, &cfg.cases));
        s += &format!(
            "\n\n## `{}`\n\nRule: {}. Choice: **{}**; shipped: {}.\n\n",
            knob.key(),
            knob.rule(),
            fmt_num(choice),
            fmt_num(knob.shipped())
        );
        s += &knob_table(knob, cfg, runs);
    }
    s
}

/// The study (`galsph report tuning`).
pub struct Tuning;

impl Study for Tuning {
    const NAME: &'static str = "tuning";
    const ABOUT: &'static str = "the tuned defaults swept on the declared tuning cases";
    const TITLE: &'static str = "Tuning: the defaults chosen on declared tuning cases";
    const SUMMARY: &'static str = "The κ(M) limit of the Shepard fallback, the bulk viscosity \
        b, the depth of the shift's surface region and the Courant number are each swept over their candidates, \
        the others at their shipped values, on the studies' cases at resolutions no study runs \
        and on two scenes of the project's own, and chosen by a rule stated before the sweep \
        ran. A gate \
        fails where the shipped value is not the rule's choice.";
    type Config = Config;
    type Runs = Runs;

    fn config(level: Level) -> Config {
        Config::for_level(level)
    }

    fn run_all(cfg: &Config, progress: Progress) -> Runs {
        run_all(cfg, progress)
    }

    fn gates(cfg: &Config, runs: &Runs) -> Vec<Gate> {
        gates(cfg, runs)
    }

    fn body(cfg: &Config, runs: &Runs) -> String {
        body(cfg, runs)
    }

    fn plots(_: &Config, _: &Runs) -> Vec<Plot> {
        Vec::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn candidate(value: f64, all_completed: bool, figures: &[(TuningCase, f64)]) -> Candidate {
        Candidate {
            value,
            all_completed,
            figures: figures.to_vec(),
        }
    }

    #[test]
    fn the_condition_limit_is_the_largest_that_runs_through() {
        let c = [
            candidate(1e2, true, &[]),
            candidate(1e3, true, &[]),
            candidate(1e4, false, &[]),
            candidate(f64::INFINITY, false, &[]),
        ];
        assert_eq!(choose(Knob::ConditionLimit, &c), 1e3);
        assert!(choose(Knob::ConditionLimit, &[candidate(1e2, false, &[])]).is_nan());
    }

    #[test]
    fn the_bulk_viscosity_is_the_least_that_keeps_the_column_quiet() {
        let col = TuningCase::Column;
        let c = [
            candidate(0.0, true, &[(col, 1.3)]),
            candidate(0.01, false, &[(col, f64::NAN)]),
            candidate(0.03, true, &[(col, 0.9)]),
            candidate(0.1, true, &[(col, 0.8)]),
        ];
        assert_eq!(choose(Knob::BulkViscosity, &c), 0.03);
        // a NaN growth (the column did not run) does not qualify
        let c = [candidate(0.0, true, &[(col, f64::NAN)])];
        assert!(choose(Knob::BulkViscosity, &c).is_nan());
    }

    #[test]
    fn the_region_has_the_least_relative_error_and_a_tie_goes_to_two() {
        use TuningCase::*;
        let one = [
            (EllipticalDrop, 1e-3),
            (DamBreak, 0.1),
            (RotatingTank, 0.02),
        ];
        let two = [
            (EllipticalDrop, 2e-3),
            (DamBreak, 0.1),
            (RotatingTank, 0.02),
        ];
        let c = [candidate(1.0, true, &one), candidate(2.0, true, &two)];
        assert_eq!(choose(Knob::ShiftingRegion, &c), 1.0);
        let c = [candidate(1.0, true, &one), candidate(2.0, true, &one)];
        assert_eq!(choose(Knob::ShiftingRegion, &c), 2.0);
        let c = [candidate(1.0, true, &one), candidate(2.0, false, &one)];
        assert_eq!(choose(Knob::ShiftingRegion, &c), 1.0);
    }

    #[test]
    fn the_courant_number_is_the_largest_within_a_tenth_of_the_smallest_ones_figures() {
        use TuningCase::*;
        // a dam-break and a column figure, and a case without one
        let at = |cfl: f64, through: bool, dam: f64, column: f64| {
            candidate(
                cfl,
                through,
                &[(DamBreak, dam), (Column, column), (DropImpact, f64::NAN)],
            )
        };
        let c = [
            at(0.1, true, 0.10, 0.9),
            at(0.2, true, 0.105, 0.95),
            at(0.4, true, 0.109, 0.98),
            at(0.5, true, 0.111, 0.9),
            at(0.7, false, 0.1, 0.9),
            at(1.0, true, 0.1, 1.0),
        ];
        // 0.5 exceeds the dam break's 0.11, 0.7 does not run through, 1.0 the column's 0.99
        assert_eq!(choose(Knob::Cfl, &c), 0.4);
        // a smaller error than the reference's qualifies (the limit is one-sided)
        let c = [
            candidate(0.1, true, &[(DamBreak, 0.10)]),
            candidate(1.0, true, &[(DamBreak, 0.01)]),
        ];
        assert_eq!(choose(Knob::Cfl, &c), 1.0);
        // no choice without the reference run
        let c = [
            candidate(0.1, false, &[(DamBreak, f64::NAN)]),
            candidate(0.2, true, &[(DamBreak, 0.1)]),
        ];
        assert!(choose(Knob::Cfl, &c).is_nan());
    }
}
