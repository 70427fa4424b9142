//! A comparison's tables and plots, shared by `galsph compare` (`reports/compare/<case>/`) and
//! the `variants` study.

use super::analysis::Point;
use super::Comparison;
use crate::report::{
    fit_note, fmt_num, write_atomic, LogLogPlot, Plot, Series, Table, WorkLine, WorkPrecisionPlot,
    MAX_FINEST_ERROR, MIN_ORDER,
};
use std::path::{Path, PathBuf};

fn status(c: &Comparison, p: &Point) -> String {
    match &p.trial.failure {
        Some(f) => f.clone(),
        None => {
            let finest = c.plan.finest();
            let reference_completed = || {
                c.points.iter().any(|q| {
                    q.variant == p.variant
                        && q.c0_multiple == 1.0
                        && q.resolution == finest
                        && q.completed()
                })
            };
            let mut s = if !c.plan.case.self_converging() {
                "ok".to_string()
            } else if p.resolution == finest {
                "ok (the reference)".to_string()
            } else if reference_completed() {
                "ok".to_string()
            } else {
                "ok (no error: the finest run, the reference, did not complete)".to_string()
            };
            if p.trial.penetrations > 0 {
                s += &format!(
                    ", {} fluid particle-steps behind a wall",
                    p.trial.penetrations
                );
            }
            s
        }
    }
}

/// Every run: variant, resolution, c₀, particles, steps, completed or why, error and costs.
pub fn points_table(c: &Comparison) -> String {
    let mut t = Table::new([
        "variant",
        "resolution",
        "c₀",
        "particles",
        "steps",
        "status",
        "error",
        "wall (s)",
        "particle-steps/s",
        "wall s per simulated s",
    ]);
    for p in &c.points {
        let refused = p
            .trial
            .failure
            .as_deref()
            .is_some_and(|f| f.starts_with("refused: ") || f.starts_with("not run: "));
        let cost = |x: f64| if refused { "—".into() } else { fmt_num(x) };
        t.row([
            c.labels[p.variant].clone(),
            c.plan.resolution_label(p.resolution),
            format!("{} c₀", p.c0_multiple),
            if refused {
                "—".into()
            } else {
                p.trial.particles.to_string()
            },
            p.trial.steps.to_string(),
            status(c, p),
            fmt_num(p.trial.error),
            cost(p.wall_seconds()),
            cost(p.particle_steps_per_second()),
            cost(p.wall_per_simulated_second()),
        ]);
    }
    t.to_markdown()
}

/// Each variant's observed order, its finest completed error and that run's cost; for a
/// self-converging case also the order of its successive differences, the Richardson estimate
/// of its finest run's error, and whether it converges by them.
pub fn orders_table(c: &Comparison) -> String {
    let self_converging = c.plan.case.self_converging();
    let mut head = vec![
        "variant",
        "observed order",
        "r²",
        "completed",
        "finest completed error",
        "its wall time (s)",
    ];
    if self_converging {
        head.extend([
            "order of successive differences (finest three)",
            "finest run's error (Richardson) / RMS",
            "converges",
        ]);
    }
    let mut t = Table::new(head);
    for (v, label) in c.labels.iter().enumerate() {
        let o = c.order(v);
        let series = c.series(v);
        let finest = series.iter().rev().find(|p| p.cost_and_error().is_some());
        let mut row = vec![
            label.clone(),
            format!("{}{}", fmt_num(o.order), fit_note(o.used, o.given)),
            fmt_num(o.r2),
            format!(
                "{}/{}",
                series.iter().filter(|p| p.completed()).count(),
                series.len()
            ),
            finest.map_or("—".into(), |p| {
                format!(
                    "{} ({})",
                    fmt_num(p.trial.error),
                    c.plan.resolution_label(p.resolution)
                )
            }),
            finest.map_or("—".into(), |p| fmt_num(p.wall_seconds())),
        ];
        if let Some(q) = c.self_convergence(v) {
            row.extend([
                fmt_num(q.order()),
                fmt_num(q.finest_error()),
                if q.converges() { "yes" } else { "**no**" }.to_string(),
            ]);
        }
        t.row(row);
    }
    t.to_markdown()
}

/// For each error target, the cheapest run that holds it (it and its variant's finer runs
/// are within it).
pub fn cheapest_table(c: &Comparison) -> String {
    let mut t = Table::new(["error target", "cheapest variant", "resolution", "wall (s)"]);
    for &target in &c.plan.targets {
        match c.cheapest(target) {
            Some(i) => {
                let p = &c.points[i];
                t.row([
                    fmt_num(target),
                    c.labels[p.variant].clone(),
                    c.plan.resolution_label(p.resolution),
                    fmt_num(p.wall_seconds()),
                ]);
            }
            None => t.row([
                fmt_num(target),
                "none reaches it".to_string(),
                "—".into(),
                "—".into(),
            ]),
        }
    }
    t.to_markdown()
}

/// Each variant's error at the finest resolution at every c₀ multiple, and the model's part.
pub fn model_error_table(c: &Comparison) -> String {
    let mut header = vec!["variant".to_string(), "e(c₀)".to_string()];
    for m in &c.plan.c0_multiples {
        header.push(format!("e({m} c₀)"));
    }
    header.push("model part K/c₀²".into());
    let checks: Vec<f64> = c
        .plan
        .c0_multiples
        .iter()
        .rev()
        .skip(1)
        .rev()
        .copied()
        .collect();
    for m in &checks {
        header.push(format!("e({m} c₀) predicted"));
    }
    header.push("at the floor".into());
    let mut t = Table::new(header);
    for (v, label) in c.labels.iter().enumerate() {
        let Some(m) = c.model_error(v) else { continue };
        let mut row = vec![label.clone()];
        row.extend(m.errors.iter().map(|e| fmt_num(e.1)));
        row.push(fmt_num(m.model_part));
        row.extend(m.predicted.iter().map(|e| fmt_num(e.1)));
        row.push(
            if m.model_part.is_nan() {
                "—"
            } else if m.at_floor() {
                "yes"
            } else {
                "no"
            }
            .to_string(),
        );
        t.row(row);
    }
    t.to_markdown()
}

/// Other codes' runs of the case, with galsph's nearest in error.
pub fn peers_table(c: &Comparison) -> String {
    let mut t = Table::new([
        "code",
        "run",
        "particles",
        "steps",
        "wall (s)",
        "particle-steps/s",
        "error",
        "galsph's cheapest run at that error (s)",
        "wall-time ratio galsph / peer",
    ]);
    for p in &c.peers {
        let best = c.cheapest(p.error).map(|i| &c.points[i]);
        t.row([
            p.code.clone(),
            p.label.clone(),
            p.particles.to_string(),
            p.steps.to_string(),
            fmt_num(p.wall_seconds),
            fmt_num(p.particles as f64 * p.steps as f64 / p.wall_seconds),
            fmt_num(p.error),
            best.map_or("none reaches it".into(), |b| {
                format!(
                    "{} ({}, {})",
                    fmt_num(b.wall_seconds()),
                    c.labels[b.variant],
                    c.plan.resolution_label(b.resolution)
                )
            }),
            best.map_or("—".into(), |b| fmt_num(b.wall_seconds() / p.wall_seconds)),
        ]);
    }
    t.to_markdown()
}

/// The work-precision plot of the comparison.
pub fn work_precision_plot(c: &Comparison, stem: &str) -> Plot {
    let mut lines: Vec<WorkLine> = c
        .labels
        .iter()
        .enumerate()
        .map(|(v, label)| WorkLine {
            label: label.clone(),
            points: c
                .series(v)
                .iter()
                .filter_map(|p| p.cost_and_error())
                .collect(),
            peer: false,
        })
        .collect();
    let mut codes: Vec<&str> = c.peers.iter().map(|p| p.code.as_str()).collect();
    codes.dedup();
    for code in codes {
        lines.push(WorkLine {
            label: code.to_string(),
            points: c
                .peers
                .iter()
                .filter(|p| p.code == code)
                .map(|p| (p.wall_seconds, p.error))
                .collect(),
            peer: true,
        });
    }
    let floor = c.model_floor();
    let at_floor = (0..c.labels.len())
        .filter(|&v| c.model_error(v).is_some_and(|m| m.at_floor()))
        .filter_map(|v| {
            c.series(v)
                .iter()
                .find(|p| p.resolution == c.plan.finest())
                .and_then(|p| p.cost_and_error())
        })
        .collect();
    Plot::WorkPrecision(WorkPrecisionPlot {
        stem: stem.into(),
        title: format!("{}: error against wall time", c.plan.case.name()),
        y_label: c.plan.error_measure().1.into(),
        lines,
        front: c
            .front()
            .into_iter()
            .filter_map(|i| c.points[i].cost_and_error())
            .collect(),
        floor: floor.is_finite().then_some(floor),
        at_floor,
    })
}

/// Error against dx, with each variant's fitted order.
pub fn convergence_plot(c: &Comparison, stem: &str) -> Plot {
    let series = (0..c.labels.len())
        .map(|v| {
            let pts: Vec<(f64, f64)> = c
                .series(v)
                .iter()
                .filter_map(|p| p.cost_and_error().map(|ce| (p.dx, ce.1)))
                .collect();
            let (dx, err): (Vec<f64>, Vec<f64>) = pts.iter().copied().unzip();
            let (order, intercept, _) = crate::report::fit_order(&dx, &err);
            Series {
                label: c.labels[v].clone(),
                points: pts,
                fit: order.is_finite().then_some((order, intercept)),
            }
        })
        .collect();
    Plot::LogLog(LogLogPlot {
        stem: stem.into(),
        title: format!("{}: error against resolution", c.plan.case.name()),
        x_label: "dx (m)".into(),
        y_label: c.plan.error_measure().1.into(),
        series,
    })
}

/// The sections of one case: what it measures, the cheapest variants, the orders, the model's
/// floor, the peers, and every run (`heading` is the markdown heading level of the sections).
pub fn sections(c: &Comparison, heading: &str) -> String {
    let mut md = format!(
        "Error: {}, at t = {} s; Courant number {} (the scene's default) where a line names \
         none. Every run goes through the stability map's trial (it completes \
         with no step error, no Δt collapse, no fluid particle behind a wall counted before any \
         correction, and a bounded kinetic energy), {}; wall times include building the \
         scene and are of one run each on a shared machine (expect ±20 %).\n\n",
        c.plan.error_measure().1,
        fmt_num(c.plan.end_time),
        fmt_num(galsph::scene::defaults::CFL),
        if c.collected.is_some() {
            format!("each run a task of its own on {} thread(s)", c.threads)
        } else {
            format!("one run at a time on {} thread(s)", c.threads)
        }
    );
    md += c.plan.case.error_note();
    md += "\n\n";
    md += &format!(
        "{heading} Cheapest variant per error target\n\n\
         The cheapest run whose error, and that of every finer run of its variant, is within \
         the target (a run under it by chance, with its variant's finer runs above it, does not \
         count).\n\n"
    );
    md += &cheapest_table(c);
    md += &format!("\n{heading} Observed order of every variant\n\n");
    md += &orders_table(c);
    if c.plan.case.self_converging() {
        md += &format!(
            "\nAgainst the finest run the observed order is that of the difference between \
             runs, and a quantity that drifts steadily with resolution shows one too. The \
             successive differences tell: a variant converges when their order is at least \
             {MIN_ORDER} and its finest run's Richardson error at most {MAX_FINEST_ERROR} of \
             the quantity's RMS (the studies' self-convergence gates).\n"
        );
    }
    if c.plan.c0_multiples.is_empty() {
        md += &format!(
            "\n{heading} The weakly compressible model's error\n\n\
             Not measured: {}\n",
            if c.plan.case.self_converging() {
                "the reference is the variant's own finest run at the case's c₀, which holds \
                 the same model error, so runs at other c₀ would not separate it."
            } else {
                "the comparison ran no c₀ multiples."
            }
        );
    } else {
        md += &model_section(c, heading);
    }
    if !c.peers.is_empty() {
        md += &format!(
            "\n{heading} Other codes on the same machine\n\n\
             From `reports/performance/peers.json`, written by `benchmarks/peers/pysph/run.sh` \
             (the same error measure; the peers' wall times leave out their compilation).\n\n"
        );
        md += &peers_table(c);
    }
    md += &format!("\n{heading} Every run\n\n");
    md += &points_table(c);
    md
}

/// The model-error section: the finest runs at the c₀ multiples.
fn model_section(c: &Comparison, heading: &str) -> String {
    let mut md = format!(
        "\n{heading} The weakly compressible model's error\n\n\
         At the finest resolution ({}) every variant that completed there runs again with c₀ \
         multiplied by {}. With e(c) ≈ e_d + K/c², the runs at c₀ and at the largest multiple M \
         give the model's part at c₀, K/c₀² = (e(c₀) − e(Mc₀))/(1 − 1/M²); a multiple in \
         between checks it (the predicted column). A variant is at the floor when that part is \
         at least half its error: refining further at this c₀ buys little. The errors are \
         magnitudes, so an error that changes sign between runs (a negative part, or a \
         prediction far off) is not the Ma² model's. The median positive part over the \
         variants is the dashed line of the work-precision plot ({}).\n\n",
        c.plan.resolution_label(c.plan.finest()),
        c.plan
            .c0_multiples
            .iter()
            .map(|m| m.to_string())
            .collect::<Vec<_>>()
            .join(" and "),
        fmt_num(c.model_floor())
    );
    md += &model_error_table(c);
    md
}

/// Writes `<dir>/README.md`, `metrics.json` and the plots of a `galsph compare` run.
pub fn write_comparison(dir: &Path, c: &Comparison, command: &str) -> Result<PathBuf, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let plots = [
        work_precision_plot(c, "work_precision"),
        convergence_plot(c, "convergence"),
    ];
    for p in &plots {
        p.write(dir)?;
    }
    let mut md = format!(
        "# Run time against error: {}\n\nGenerated by `{command}`. Machine-readable results: \
         [`metrics.json`](metrics.json).\n\n",
        c.plan.case.name()
    );
    if let Some(collected) = &c.collected {
        md += &collected.sentence();
        md += "\n\n";
    }
    md += &sections(c, "##");
    md += "\n## Plots\n\n";
    for p in &plots {
        md += &format!(
            "![{}]({}.png)\n\n([SVG]({}.svg))\n\n",
            p.title(),
            p.stem(),
            p.stem()
        );
    }
    let write = |name: &str, bytes: &[u8]| {
        let path = dir.join(name);
        write_atomic(&path, bytes).map_err(|e| format!("cannot write {}: {e}", path.display()))
    };
    write("README.md", md.as_bytes())?;
    let metrics = serde_json::json!({
        "command": command,
        "comparison": c,
        "orders": (0..c.labels.len()).map(|v| c.order(v)).collect::<Vec<_>>(),
        "model_errors": (0..c.labels.len()).map(|v| c.model_error(v)).collect::<Vec<_>>(),
        "front": c.front(),
        "cheapest": c.plan.targets.iter().map(|&t| (t, c.cheapest(t))).collect::<Vec<_>>(),
    });
    write(
        "metrics.json",
        serde_json::to_string_pretty(&metrics)
            .expect("metrics serialise")
            .as_bytes(),
    )?;
    Ok(dir.join("README.md"))
}
