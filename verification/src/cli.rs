//! The command line of the `galsph` binary, here in the library so that tests can check that
//! every command the README shows parses.

use crate::compare::plan::StabiliserChoice;
use clap::{Parser, Subcommand};
use galsph::approx::{ApproxKind, WeightingKind};
use galsph::kernel::KernelKind;
use galsph::mass::MassTreatment;
use galsph::walls::WallTreatment;
use std::path::PathBuf;

/// How often `galsph run` writes a checkpoint.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum CheckpointEvery {
    /// Every N steps.
    Steps(u64),
    /// Every T simulated seconds.
    Seconds(f64),
}

/// "500" (steps) or "0.01s" (simulated seconds), positive.
pub fn parse_checkpoint_every(text: &str) -> Result<CheckpointEvery, String> {
    let bad = || format!("'{text}' is neither a step count (500) nor simulated seconds (0.01s)");
    match text.strip_suffix('s') {
        Some(t) => match t.trim().parse::<f64>() {
            Ok(v) if v.is_finite() && v > 0.0 => Ok(CheckpointEvery::Seconds(v)),
            _ => Err(bad()),
        },
        None => match text.trim().parse::<u64>() {
            Ok(n) if n > 0 => Ok(CheckpointEvery::Steps(n)),
            _ => Err(bad()),
        },
    }
}

#[derive(Parser)]
#[command(
    name = "galsph",
    version,
    about = "Galerkin SPH with MLS shape functions: runs, studies and reports"
)]
pub struct Cli {
    /// Worker threads (default: all cores). Results are bitwise identical for any count.
    #[arg(long, global = true)]
    pub threads: Option<usize>,
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands (parsed once per process: the size of the largest variant costs nothing).
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand)]
pub enum Command {
    /// Run verification studies and write reports/<study>/ (README.md, plots, metrics.json)
    /// and the index reports/README.md.
    Report {
        /// Studies to run (default: all). `galsph list` names them.
        studies: Vec<String>,
        /// Add the heavier resolutions.
        #[arg(long, conflicts_with = "quick")]
        full: bool,
        /// Only the quick resolutions that `cargo test` uses.
        #[arg(long)]
        quick: bool,
        /// Output folder (default: reports). With --plan-only, the plan's folder (required).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Exit with status 1 when a gate fails (the report is written either way).
        #[arg(long)]
        strict: bool,
        #[command(flatten)]
        sweep: SweepArgs,
    },
    /// Run a scene file and write VTK frames (a ParaView .pvd time series), diagnostics.csv and
    /// summary.json into the output folder.
    Run {
        /// The scene (TOML; see scenes/ for examples). With --resume, optional: when given, it
        /// must be the scene the checkpoint was written for.
        #[arg(required_unless_present = "resume")]
        scene: Option<PathBuf>,
        /// Output folder (created if missing).
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Also write CSV frames (id, x, y, vx, vy, rho, p, mass).
        #[arg(long)]
        csv: bool,
        /// Write OUT/checkpoint.json every N steps ("500") or every T simulated seconds
        /// ("0.01s"), atomically, so that `--resume OUT` continues the run bitwise.
        #[arg(long, value_parser = parse_checkpoint_every)]
        checkpoint_every: Option<CheckpointEvery>,
        /// Continue the run whose checkpoint is in DIR, appending to its diagnostics and frames.
        #[arg(long, value_name = "DIR", conflicts_with = "out")]
        resume: Option<PathBuf>,
    },
    /// Run every combination of the given variants of a case at every resolution and write
    /// reports/compare/<case>/ (README with the tables, metrics.json, work-precision plots):
    /// the case's error against its reference, wall time, particle-steps per second, wall time
    /// per simulated second, and why a run did not complete.
    Compare {
        /// elliptical_drop, hydrostatic, dam_break, drop_impact, mould_filling (these two by
        /// self-convergence: each run against its variant's finest), taylor_green (Re = 100),
        /// channel (Poiseuille flow), rotating_drop or rotating_tank (rigid rotation, three
        /// turns), standing_wave (a sloshing mode, 50 periods). Optional with --collect,
        /// which reads it from the plan.
        #[arg(required_unless_present = "collect")]
        case: Option<String>,
        /// Approximations (classic_sph, symmetric_sph, corrected_sph, mls_linear,
        /// mls_quadratic), comma-separated. With no axis given, a default set of variants.
        #[arg(long, value_delimiter = ',', value_parser = parse_name::<ApproxKind>)]
        approx: Vec<ApproxKind>,
        /// MLS weightings (kernel = W, eq. 8; volume = W_V, eq. 7).
        #[arg(long, value_delimiter = ',', value_parser = parse_name::<WeightingKind>)]
        weighting: Vec<WeightingKind>,
        /// Kernels (cubic_spline, quintic_spline, wendland_c2, wendland_c4,
        /// truncated_gaussian).
        #[arg(long, value_delimiter = ',', value_parser = parse_name::<KernelKind>)]
        kernel: Vec<KernelKind>,
        /// Mass matrices (lumped, row_sum, consistent, mixed, or mixed:α with α in (0, 1);
        /// mixed alone is α = 0.5).
        #[arg(long, value_delimiter = ',', value_parser = MassTreatment::parse)]
        mass: Vec<MassTreatment>,
        /// Wall treatments (dummy, particle).
        #[arg(long, value_delimiter = ',', value_parser = parse_name::<WallTreatment>)]
        walls: Vec<WallTreatment>,
        /// Stabiliser configurations (recommended, paper, paper_alpha, former, no_hourglass,
        /// no_shifting, no_diffusion, bulk_viscosity: the recommended scheme with b = 0.03,
        /// narrow_surface_region: with method.shifting_region = 1, adjoint_hourglass: with
        /// method.hourglass_form = "adjoint").
        #[arg(long, value_delimiter = ',', value_parser = parse_name::<StabiliserChoice>)]
        stabiliser: Vec<StabiliserChoice>,
        /// Resolutions, comma-separated: dx in m for the drop, H/dx for the column, a/dx for
        /// the dam break, D/dx for the drop impact, w/dx for the mould, L/dx for the vortex,
        /// H/dx for the channel, R/dx for the rotating flows (default: three per case, four for the self-converging two,
        /// whose finest is the reference; --quick and --full choose others).
        #[arg(long, value_delimiter = ',')]
        resolutions: Vec<f64>,
        /// The error measure: b_moments (default) or b_extreme for the drop; l2_pressure for
        /// the column; front (default), front_shifted or height for the dam break;
        /// drop_penetration (default), crater_depth or crown_height for the drop impact;
        /// front_right (default), front_left or jet_front for the mould; decay_rate (default),
        /// l1_velocity or l2_velocity for the vortex; profile_l2 for the channel;
        /// angular_momentum (default), radius or pressure for the rotating drop;
        /// angular_momentum (default), pressure or kinetic_energy for the rotating tank.
        #[arg(long)]
        measure: Option<String>,
        /// Courant numbers, comma-separated: each is a variant axis like the others (default:
        /// the scene's). `galsph report stability` gives each variant's largest stable one.
        #[arg(long, value_delimiter = ',')]
        cfl: Vec<f64>,
        /// The quick resolutions (those of the default `galsph report variants`).
        #[arg(long, conflicts_with = "full")]
        quick: bool,
        /// The heavier resolutions and, with no axis given, more variants.
        #[arg(long)]
        full: bool,
        /// Output folder (default: reports/compare); the case's report goes in OUT/<case>/.
        /// With --plan-only, the plan's folder (required).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Other codes' runs to add to the plots (written by benchmarks/peers/pysph/run.sh;
        /// ignored when missing).
        #[arg(long, default_value = "reports/performance/peers.json")]
        peers: PathBuf,
        #[command(flatten)]
        sweep: SweepArgs,
    },
    /// Run task N of a plan written by `compare … --plan-only` or `report … --plan-only` into
    /// DIR/records/N.json (skipped when that record is there already).
    Task {
        /// The plan's folder.
        dir: PathBuf,
        /// The task's index (0 to the number of tasks − 1; Slurm's $SLURM_ARRAY_TASK_ID).
        n: usize,
    },
    /// List the studies.
    List,
}

/// How a sweep runs: in this process (the default), as a plan of tasks for a batch system
/// (`--plan-only`), or collected from such a plan's records (`--collect`).
#[derive(clap::Args, Clone, Debug, Default)]
pub struct SweepArgs {
    /// Write the plan into --out (plan.json, tasks.txt, slurm.sbatch) instead of running it;
    /// run its tasks with `galsph task DIR N`, then collect them with --collect DIR.
    #[arg(long, conflicts_with = "collect")]
    pub plan_only: bool,
    /// Assemble the report from the records of the plan in DIR (status 1 when some are
    /// missing).
    #[arg(long, value_name = "DIR")]
    pub collect: Option<PathBuf>,
    /// With --collect: leave out the tasks that have no record, and say so in the report.
    #[arg(long, requires = "collect")]
    pub allow_missing: bool,
    /// With --plan-only: worker threads of each task (Slurm's --cpus-per-task).
    #[arg(long, default_value_t = 1, requires = "plan_only")]
    pub cpus_per_task: usize,
    /// With --plan-only: tasks of the Slurm array running at once.
    #[arg(long, default_value_t = 64, requires = "plan_only")]
    pub max_parallel: usize,
}

/// A variant name as a scene file spells it ("mls_linear", "wendland_c2", ...).
pub fn parse_name<T: serde::de::DeserializeOwned>(text: &str) -> Result<T, String> {
    T::deserialize(serde::de::value::StrDeserializer::<serde::de::value::Error>::new(text.trim()))
        .map_err(|e| e.to_string())
}
