//! `slurm.sbatch`: the plan's tasks as one Slurm job array, and a reader of its `#SBATCH` lines
//! that the tests lint it with.

use super::{short, Job, PlanFile, PARTICLE_STEPS_PER_CORE_SECOND};
use std::path::Path;

/// A task's time limit is this many times its estimated cost ...
const TIME_MARGIN: f64 = 3.0;
/// ... and at least this (s).
const MIN_TIME_SECONDS: f64 = 600.0;
/// The limit of a task whose cost is not known (s): a study that has no report yet.
const UNKNOWN_TIME_SECONDS: f64 = 12.0 * 3600.0;

/// How the scheduler's files run the tasks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanOptions {
    /// Worker threads (Slurm's `--cpus-per-task`) of each task.
    pub threads_per_task: usize,
    /// Tasks of the array running at once (Slurm's `%MAX`).
    pub max_parallel: usize,
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            threads_per_task: 1,
            max_parallel: 64,
        }
    }
}

/// `'EXE' --threads T task 'DIR' N`, quoted for a POSIX shell.
pub fn task_command(exe: &Path, threads: usize, dir: &Path, n: &str) -> String {
    format!(
        "{} --threads {threads} task {} {n}",
        quote(&exe.to_string_lossy()),
        quote(&dir.to_string_lossy())
    )
}

/// `text` in single quotes for a POSIX shell.
fn quote(text: &str) -> String {
    format!("'{}'", text.replace('\'', r"'\''"))
}

/// The job array of `plan` in `dir` (absolute), run by `exe`.
pub fn script(plan: &PlanFile, dir: &Path, exe: &Path, options: &PlanOptions) -> String {
    let n = plan.tasks.len();
    let name = match &plan.job {
        Job::Compare { plan, .. } => format!("galsph-compare-{}", plan.case.stem()),
        Job::Report { .. } => "galsph-report".into(),
    };
    let threads = plan.threads_per_task;
    let command = task_command(exe, threads, dir, "\"$SLURM_ARRAY_TASK_ID\"");
    format!(
        "#!/bin/bash\n\
         #SBATCH --job-name={name}\n\
         #SBATCH --array=0-{last}%{max}\n\
         #SBATCH --time={time}\n\
         #SBATCH --cpus-per-task={threads}\n\
         #SBATCH --ntasks=1\n\
         #SBATCH --output={dir}/logs/%A_%a.out\n\
         #\n\
         # {n} tasks of galsph {version}'s plan {hash}, one array index each. Submit with\n\
         #   sbatch {dir}/slurm.sbatch\n\
         # and collect with `galsph {collect} --collect {dir}` once they are done. A task whose\n\
         # record is already there is skipped, so the same command resubmits what is missing.\n\
         # The time limit is {margin}× the costliest task's estimate at {rate:.0e} particle-steps\n\
         # per core-second, shared by every index of the array.\n\
         set -euo pipefail\n\
         exec {command}\n",
        last = n.saturating_sub(1),
        max = options.max_parallel.max(1),
        time = slurm_time(time_limit(plan)),
        dir = dir.display(),
        version = plan.galsph,
        hash = short(&plan.hash),
        collect = match plan.job {
            Job::Compare { .. } => "compare",
            Job::Report { .. } => "report",
        },
        margin = TIME_MARGIN,
        rate = PARTICLE_STEPS_PER_CORE_SECOND,
    )
}

/// The array's time limit (s): the margin times the costliest task's core-seconds over its
/// threads, at least [`MIN_TIME_SECONDS`]; [`UNKNOWN_TIME_SECONDS`] when a task's cost is not
/// known.
pub fn time_limit(plan: &PlanFile) -> f64 {
    let threads = plan.threads_per_task.max(1) as f64;
    plan.tasks
        .iter()
        .map(|t| {
            t.cost
                .as_ref()
                .and_then(|c| c.core_seconds)
                .map_or(UNKNOWN_TIME_SECONDS, |s| TIME_MARGIN * s / threads)
        })
        .fold(MIN_TIME_SECONDS, f64::max)
}

/// Slurm's `[D-]HH:MM:SS`, rounded up to the minute.
pub fn slurm_time(seconds: f64) -> String {
    let minutes = (seconds / 60.0).ceil().max(1.0) as u64;
    let (d, h, m) = (minutes / 1440, minutes / 60 % 24, minutes % 60);
    if d > 0 {
        format!("{d}-{h:02}:{m:02}:00")
    } else {
        format!("{h:02}:{m:02}:00")
    }
}

/// The `#SBATCH --key=value` lines of a script before its first command, as (key, value); an
/// error for a line that is not of that form.
pub fn directives(script: &str) -> Result<Vec<(String, String)>, String> {
    let mut out = Vec::new();
    for line in script.lines().skip_while(|l| l.starts_with("#!")) {
        let Some(rest) = line.strip_prefix("#SBATCH") else {
            if line.starts_with('#') || line.trim().is_empty() {
                continue;
            }
            break;
        };
        let option = rest.trim();
        let (key, value) = option
            .strip_prefix("--")
            .and_then(|o| o.split_once('='))
            .ok_or_else(|| format!("not an `#SBATCH --key=value` line: {line}"))?;
        if key.is_empty() || value.is_empty() || key.contains(char::is_whitespace) {
            return Err(format!("not an `#SBATCH --key=value` line: {line}"));
        }
        out.push((key.to_string(), value.to_string()));
    }
    Ok(out)
}

/// `--array=FIRST-LAST%MAX` as (first, last, max).
pub fn array_range(value: &str) -> Result<(usize, usize, Option<usize>), String> {
    let bad = || format!("not an array range FIRST-LAST[%MAX]: {value}");
    let (range, max) = match value.split_once('%') {
        Some((r, m)) => (r, Some(m.parse().map_err(|_| bad())?)),
        None => (value, None),
    };
    let (a, b) = range.split_once('-').ok_or_else(bad)?;
    let (a, b): (usize, usize) = (a.parse().map_err(|_| bad())?, b.parse().map_err(|_| bad())?);
    if a > b {
        return Err(bad());
    }
    Ok((a, b, max))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_are_slurms_and_round_up() {
        assert_eq!(slurm_time(59.0), "00:01:00");
        assert_eq!(slurm_time(3601.0), "01:01:00");
        assert_eq!(slurm_time(86_400.0 + 90.0), "1-00:02:00");
    }

    #[test]
    fn directives_and_ranges_parse_and_bad_ones_are_refused() {
        let ok = "#!/bin/bash\n#SBATCH --array=0-7%2\n#SBATCH --time=00:10:00\n# note\nexec x\n\
                  #SBATCH --ignored=after-the-first-command\n";
        let d = directives(ok).unwrap();
        assert_eq!(d.len(), 2);
        assert_eq!(array_range(&d[0].1).unwrap(), (0, 7, Some(2)));
        assert!(directives("#SBATCH --time 10\n").is_err());
        assert!(directives("#SBATCH -t=10\n").is_err());
        assert!(array_range("7-0").is_err());
        assert!(array_range("0-x").is_err());
        assert_eq!(array_range("0-3").unwrap(), (0, 3, None));
    }
}
