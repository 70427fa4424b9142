//! The MLS consistency study: reproducing conditions and convergence of every approximation ×
//! weighting × kernel on regular and jittered clouds in the unit square (paper §2, eq. 1–10).
//!
//! Evaluation points are the particles themselves (where the solver evaluates) and the lattice
//! nodes i·dx, corners and edges of the square included, where the support is truncated as at
//! a free surface.

use crate::cases::cloud::{unit_square, unit_square_nodes, Placement};
use crate::report::{
    col, fit_note, fit_order, fit_points, fmt_num, least, table_of, worst, Column, Gate, Level,
    LogLogPlot, Plot, Series, Template,
};
use crate::studies::{Progress, Study};
use galsph::{
    with_approx, with_kernel, ApproxKind, Approximation, CellGrid, Cloud, Kernel, KernelKind,
    NeighbourList, ScaledKernel, ShapeFunctions, Vector, WeightingKind,
};
use serde::Serialize;
use std::f64::consts::PI;

/// The report's prose (`mls_consistency.md`).
const PROSE: Template = Template(include_str!("mls_consistency.md"));

/// Parameters of the study.
#[derive(Clone, Debug, Serialize)]
pub struct Config {
    /// Particles per side of the unit square (dx = 1/n), coarsest first.
    pub resolutions: Vec<usize>,
    /// Jitter amplitude in units of dx for the jittered cloud.
    pub jitter: f64,
    /// Seed of the PCG64 jitter stream (mixed with n).
    pub seed: u64,
    /// Support radius in units of dx for classic SPH, corrected SPH and linear MLS; h follows as
    /// support_dx·dx / (kernel support in units of h).
    pub support_dx: f64,
    /// Support radius in units of dx for quadratic MLS, which needs at least 6 neighbours at a
    /// corner of the cloud.
    pub support_dx_quadratic: f64,
    /// Kernel used in the approximation-comparison plots.
    pub plot_kernel: KernelKind,
}

impl Config {
    pub fn for_level(level: Level) -> Self {
        let resolutions = match level {
            Level::Quick => vec![10, 20, 40, 80],
            Level::Default => vec![10, 20, 40, 80, 160],
            Level::Full => vec![10, 20, 40, 80, 160, 320, 640],
        };
        Self {
            resolutions,
            jitter: 0.3,
            seed: 2004,
            support_dx: 3.0,
            support_dx_quadratic: 4.0,
            plot_kernel: KernelKind::CubicSpline,
        }
    }

    fn support_for(&self, approx: ApproxKind) -> f64 {
        if approx == ApproxKind::MlsQuadratic {
            self.support_dx_quadratic
        } else {
            self.support_dx
        }
    }
}

/// Errors of one variant at one resolution. Relative errors are dimensionless.
#[derive(Clone, Debug, Serialize)]
pub struct AtResolution {
    pub n: usize,
    pub dx: f64,
    /// Relative L2 error of û for u = sin 2πx · cos 2πy over all evaluation points.
    pub value_l2: f64,
    /// Relative L2 error of ∇û over all evaluation points.
    pub grad_l2: f64,
    /// The same over the points at least one support radius from the edge.
    pub value_l2_interior: f64,
    pub grad_l2_interior: f64,
    /// Worst relative error reproducing the monomials of degree ≤ max(degree, 1), values.
    pub repro_value: f64,
    /// The same for the gradients of the monomials of degree 1..=max(degree, 1), evaluated in
    /// the difference form ∇û = Σ_j ∇N_j (u_j − û(x)) that the solver uses.
    pub repro_grad: f64,
    /// The same in the plain form ∇û = Σ_j ∇N_j u_j. Equal in exact arithmetic (Σ ∇N_j = 0);
    /// its round-off grows like max|u|/h, since terms of size |u|/h cancel.
    pub repro_grad_plain: f64,
    /// Largest 2-norm condition number of the solved matrix over the evaluation points.
    pub cond_max: f64,
    /// max |Σ_j N_j − 1|.
    pub sum_n_err: f64,
    /// max |Σ_j ∇N_j|·h.
    pub sum_grad_err: f64,
    /// max over points of max(|ΣN − 1|, |Σ∇N|·h) / (ε · n_k · κ_k): round-off units.
    pub roundoff_ratio: f64,
    /// Set when the shape functions could not be formed.
    pub failure: Option<String>,
}

/// One variant over all resolutions, with the fitted orders.
#[derive(Clone, Debug, Serialize)]
pub struct VariantResult {
    pub placement: &'static str,
    pub approx: ApproxKind,
    /// `None` for the SPH variants, to which the weighting does not apply.
    pub weighting: Option<&'static str>,
    pub kernel: KernelKind,
    pub support_dx: f64,
    pub h_over_dx: f64,
    pub resolutions: Vec<AtResolution>,
    pub value_order: f64,
    pub value_r2: f64,
    pub grad_order: f64,
    pub grad_r2: f64,
    pub grad_order_interior: f64,
    /// Resolutions the value and gradient fits used (those with a finite, positive error).
    pub fit_points: [usize; 2],
}

impl VariantResult {
    pub fn label(&self) -> String {
        match self.weighting {
            Some(w) => format!("{} {w}", self.approx.name()),
            None => self.approx.name().to_string(),
        }
    }

    fn worst(&self, f: impl Fn(&AtResolution) -> f64) -> f64 {
        worst(self.resolutions.iter().map(f))
    }
}

fn field(x: &Vector<2>) -> (f64, Vector<2>) {
    let (sx, cx) = (2.0 * PI * x.x).sin_cos();
    let (sy, cy) = (2.0 * PI * x.y).sin_cos();
    (
        sx * cy,
        Vector::<2>::new(2.0 * PI * cx * cy, -2.0 * PI * sx * sy),
    )
}

/// Monomials x^a y^b with a + b ≤ degree, as (a, b).
fn monomials(degree: usize) -> Vec<(i32, i32)> {
    (0..=degree as i32)
        .flat_map(|d| (0..=d).map(move |a| (a, d - a)))
        .collect()
}

fn monomial(x: &Vector<2>, (a, b): (i32, i32)) -> (f64, Vector<2>) {
    let v = x.x.powi(a) * x.y.powi(b);
    let gx = if a > 0 {
        a as f64 * x.x.powi(a - 1) * x.y.powi(b)
    } else {
        0.0
    };
    let gy = if b > 0 {
        b as f64 * x.x.powi(a) * x.y.powi(b - 1)
    } else {
        0.0
    };
    (v, Vector::<2>::new(gx, gy))
}

/// Runs one variant at one resolution.
fn evaluate<K: Kernel, A: Approximation<2>>(
    n: usize,
    placement: Placement,
    support_dx: f64,
    repro_degree: usize,
    check_roundoff: bool,
) -> AtResolution {
    let dx = 1.0 / n as f64;
    let radius = support_dx * dx;
    let h = radius / K::SUPPORT;
    let particles = unit_square(n, placement);
    let grid = CellGrid::new(&particles, radius);
    let volumes = match placement {
        Placement::Regular => vec![dx * dx; particles.len()],
        Placement::Jittered { .. } => number_density_volumes::<K>(&grid, &particles, h, radius),
    };
    let mut eval = particles.clone();
    eval.extend(unit_square_nodes(n));
    let nbrs = NeighbourList::query(&grid, &eval, radius);
    let cloud = Cloud {
        positions: &particles,
        volumes: &volumes,
        periodic: Default::default(),
    };
    let mut out = AtResolution {
        n,
        dx,
        value_l2: f64::NAN,
        grad_l2: f64::NAN,
        value_l2_interior: f64::NAN,
        grad_l2_interior: f64::NAN,
        repro_value: f64::NAN,
        repro_grad: f64::NAN,
        repro_grad_plain: f64::NAN,
        cond_max: f64::NAN,
        sum_n_err: f64::NAN,
        sum_grad_err: f64::NAN,
        roundoff_ratio: f64::NAN,
        failure: None,
    };
    let sf = match ShapeFunctions::compute::<K, A>(h, &eval, &cloud, &nbrs) {
        Ok(sf) => sf,
        Err(e) => {
            out.failure = Some(e.to_string());
            return out;
        }
    };
    let rows = Rows {
        eval: &eval,
        particles: &particles,
        nbrs: &nbrs,
        sf: &sf,
    };
    smooth_field_errors(&rows, radius, &mut out);
    monomial_reproduction(&rows, repro_degree, &mut out);
    partition_of_unity::<K, A>(&rows, h, &cloud, check_roundoff, &mut out);
    out
}

/// Number-density volumes V_j = 1 / Σ_k W(x_j − x_k), as a fluid's M/ρ would give.
fn number_density_volumes<K: Kernel>(
    grid: &CellGrid<2>,
    particles: &[Vector<2>],
    h: f64,
    radius: f64,
) -> Vec<f64> {
    let kernel = ScaledKernel::<K, 2>::new(h);
    let own = NeighbourList::query(grid, particles, radius);
    (0..particles.len())
        .map(|j| {
            let s: f64 = own
                .row(j)
                .iter()
                .map(|&k| kernel.value(&(particles[j] - particles[k as usize])))
                .sum();
            1.0 / s
        })
        .collect()
}

/// The shape functions of one variant at one resolution, at the evaluation points.
struct Rows<'a> {
    eval: &'a [Vector<2>],
    particles: &'a [Vector<2>],
    nbrs: &'a NeighbourList,
    sf: &'a ShapeFunctions<2>,
}

impl Rows<'_> {
    /// û(x_k), ∇û(x_k) in the difference form, and ∇û(x_k) in the plain form.
    fn interpolate(&self, k: usize, f: &dyn Fn(&Vector<2>) -> f64) -> (f64, Vector<2>, Vector<2>) {
        let (nbrs, sf) = (self.nbrs, self.sf);
        let row = nbrs.offsets[k]..nbrs.offsets[k + 1];
        let values = || {
            row.clone()
                .map(|s| (s, f(&self.particles[nbrs.indices[s] as usize])))
        };
        let v: f64 = values().map(|(s, fj)| sf.n[s] * fj).sum();
        let g: Vector<2> = values().map(|(s, fj)| sf.grad[s] * (fj - v)).sum();
        let g_plain: Vector<2> = values().map(|(s, fj)| sf.grad[s] * fj).sum();
        (v, g, g_plain)
    }
}

/// The smooth field's relative L2 errors of value and gradient, everywhere and in the
/// interior (a support radius from the edges).
fn smooth_field_errors(rows: &Rows, radius: f64, out: &mut AtResolution) {
    let interior = |x: &Vector<2>| x.x.min(x.y).min(1.0 - x.x).min(1.0 - x.y) >= radius;
    let (mut e_v, mut e_g, mut n_v, mut n_g) = (0.0, 0.0, 0.0, 0.0);
    let (mut ei_v, mut ei_g, mut ni_v, mut ni_g) = (0.0, 0.0, 0.0, 0.0);
    for (k, x) in rows.eval.iter().enumerate() {
        let (u, du) = field(x);
        let (v, g, _) = rows.interpolate(k, &|y| field(y).0);
        let (dv2, dg2) = ((v - u).powi(2), (g - du).norm_squared());
        e_v += dv2;
        e_g += dg2;
        n_v += u * u;
        n_g += du.norm_squared();
        if interior(x) {
            ei_v += dv2;
            ei_g += dg2;
            ni_v += u * u;
            ni_g += du.norm_squared();
        }
    }
    out.value_l2 = (e_v / n_v).sqrt();
    out.grad_l2 = (e_g / n_g).sqrt();
    out.value_l2_interior = (ei_v / ni_v).sqrt();
    out.grad_l2_interior = (ei_g / ni_g).sqrt();
}

/// The worst relative error of reproducing every monomial up to `degree`, value and gradient
/// (difference and plain forms).
fn monomial_reproduction(rows: &Rows, degree: usize, out: &mut AtResolution) {
    let (mut repro_v, mut repro_g, mut repro_gp) = (0.0f64, 0.0f64, 0.0f64);
    for m in monomials(degree) {
        let (mut err_v, mut max_v, mut err_g, mut err_gp, mut max_g) =
            (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for (k, x) in rows.eval.iter().enumerate() {
            let (q, dq) = monomial(x, m);
            let (v, g, gp) = rows.interpolate(k, &|y| monomial(y, m).0);
            err_v = err_v.max((v - q).abs());
            max_v = max_v.max(q.abs());
            err_g = err_g.max((g - dq).norm());
            err_gp = err_gp.max((gp - dq).norm());
            max_g = max_g.max(dq.norm());
        }
        repro_v = repro_v.max(err_v / max_v);
        if m.0 + m.1 > 0 {
            repro_g = repro_g.max(err_g / max_g);
            repro_gp = repro_gp.max(err_gp / max_g);
        }
    }
    out.repro_value = repro_v;
    out.repro_grad = repro_g;
    out.repro_grad_plain = repro_gp;
}

/// The partition of unity's error, in units of the round-off a backward-stable solve leaves
/// when `check_roundoff`.
fn partition_of_unity<K: Kernel, A: Approximation<2>>(
    rows: &Rows,
    h: f64,
    cloud: &Cloud<2>,
    check_roundoff: bool,
    out: &mut AtResolution,
) {
    let (nbrs, sf) = (rows.nbrs, rows.sf);
    let kernel = ScaledKernel::<K, 2>::new(h);
    let (mut sn, mut sg, mut cmax, mut ratio) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (k, x) in rows.eval.iter().enumerate() {
        let row = nbrs.offsets[k]..nbrs.offsets[k + 1];
        let en = (sf.n[row.clone()].iter().sum::<f64>() - 1.0).abs();
        let eg = sf.grad[row.clone()].iter().sum::<Vector<2>>().norm() * h;
        sn = sn.max(en);
        sg = sg.max(eg);
        if check_roundoff {
            let cond = A::condition(&kernel, h, x, cloud, nbrs.row(k));
            cmax = cmax.max(cond);
            ratio = ratio.max(en.max(eg) / (f64::EPSILON * row.len() as f64 * cond));
        }
    }
    out.sum_n_err = sn;
    out.sum_grad_err = sg;
    if check_roundoff {
        out.cond_max = cmax;
        out.roundoff_ratio = ratio;
    }
}

fn run_variant(
    cfg: &Config,
    placement: Placement,
    approx: ApproxKind,
    weighting: Option<WeightingKind>,
    kernel: KernelKind,
) -> VariantResult {
    let support_dx = cfg.support_for(approx);
    let repro_degree = approx.degree().max(1);
    let check_roundoff = approx != ApproxKind::ClassicSph;
    let resolutions: Vec<AtResolution> = cfg
        .resolutions
        .iter()
        .map(|&n| {
            with_kernel!(kernel, K => with_approx!(approx, weighting.unwrap_or(WeightingKind::Kernel), A => {
                evaluate::<K, A>(n, placement, support_dx, repro_degree, check_roundoff)
            }))
        })
        .collect();
    let dx: Vec<f64> = resolutions.iter().map(|r| r.dx).collect();
    let v: Vec<f64> = resolutions.iter().map(|r| r.value_l2).collect();
    let g: Vec<f64> = resolutions.iter().map(|r| r.grad_l2).collect();
    let gi: Vec<f64> = resolutions.iter().map(|r| r.grad_l2_interior).collect();
    let (value_order, _, value_r2) = fit_order(&dx, &v);
    let (grad_order, _, grad_r2) = fit_order(&dx, &g);
    let fit_points = [fit_points(&v), fit_points(&g)];
    let (grad_order_interior, _, _) = fit_order(&dx, &gi);
    let any_failed = resolutions.iter().any(|r| r.failure.is_some());
    let nan_if = |x: f64| if any_failed { f64::NAN } else { x };
    VariantResult {
        placement: match placement {
            Placement::Regular => "regular",
            Placement::Jittered { .. } => "jittered",
        },
        approx,
        weighting: weighting.map(|w| w.name()),
        kernel,
        support_dx,
        h_over_dx: support_dx / kernel.support(),
        resolutions,
        value_order: nan_if(value_order),
        value_r2,
        grad_order: nan_if(grad_order),
        grad_r2,
        grad_order_interior: nan_if(grad_order_interior),
        fit_points,
    }
}

/// Every variant on both clouds.
pub fn run_all(cfg: &Config, progress: &dyn Fn(&str)) -> Vec<VariantResult> {
    let placements = [
        Placement::Regular,
        Placement::Jittered {
            jitter: cfg.jitter,
            seed: cfg.seed,
        },
    ];
    let mut out = Vec::new();
    for placement in placements {
        // symmetric_sph has classic SPH's shape functions (it differs in the equations)
        for approx in ApproxKind::ALL
            .into_iter()
            .filter(|a| !a.is_symmetric_sph())
        {
            let weightings: Vec<Option<WeightingKind>> = if approx.is_mls() {
                WeightingKind::ALL.iter().map(|&w| Some(w)).collect()
            } else {
                vec![None]
            };
            for weighting in weightings {
                for kernel in KernelKind::ALL {
                    let r = run_variant(cfg, placement, approx, weighting, kernel);
                    progress(&format!(
                        "{:>8} {:<20} {:<18}",
                        r.placement,
                        r.label(),
                        kernel.name()
                    ));
                    out.push(r);
                }
            }
        }
    }
    out
}

/// The gates of this study, from the results.
pub fn gates(results: &[VariantResult]) -> Vec<Gate> {
    fn select<'a>(
        results: &'a [VariantResult],
        placement: &'a str,
        approx: ApproxKind,
    ) -> impl Iterator<Item = &'a VariantResult> + 'a {
        results
            .iter()
            .filter(move |r| r.placement == placement && r.approx == approx)
    }
    let mut g = Vec::new();
    // reproduction to 100 ε (linear) and 1 000 ε (quadratic, whose κ(M) is about ten times
    // larger): the rows reproduce to a few ε (the round-off gate below bounds each by ε n κ),
    // and these limits still fail the plain form's gradients (about 1e-13 and 1e-12, the
    // table's "plain form"), whose round-off grows like 1/dx; the orders are the basis'
    // degree less 0.1 for the gradients
    for (approx, limit, order_limit) in [
        (ApproxKind::MlsLinear, 100.0 * f64::EPSILON, 0.9),
        (ApproxKind::MlsQuadratic, 1000.0 * f64::EPSILON, 1.8),
    ] {
        let deg = approx.degree();
        g.push(Gate::at_most(
            format!("{} (W, W_V; all kernels) reproduces degree-{deg} fields, jittered, edge points included: worst relative error of values", approx.name()),
            worst(select(results, "jittered", approx).map(|r| r.worst(|a| a.repro_value))),
            limit,
        ));
        g.push(Gate::at_most(
            format!("{} (W, W_V; all kernels) reproduces gradients of degree-{deg} fields, jittered, edge points included: worst relative error", approx.name()),
            worst(select(results, "jittered", approx).map(|r| r.worst(|a| a.repro_grad))),
            limit,
        ));
        g.push(Gate::at_least(
            format!(
                "{} (W, W_V; all kernels): least observed order of the gradient L2 error, jittered",
                approx.name()
            ),
            least(select(results, "jittered", approx).map(|r| r.grad_order)),
            order_limit,
        ));
    }
    let consistent = || {
        results
            .iter()
            .filter(|r| r.approx != ApproxKind::ClassicSph)
    };
    g.push(Gate::at_most(
        "Σ N_j = 1 and Σ ∇N_j = 0 at every MLS and corrected-SPH point (both clouds, all kernels): worst error in units of ε·n_k·κ(M_k)",
        worst(consistent().map(|r| r.worst(|a| a.roundoff_ratio))),
        16.0,
    ));
    g
}

/// The failure of a variant at any resolution.
fn failure(r: &VariantResult) -> Option<String> {
    r.resolutions.iter().find_map(|a| a.failure.clone())
}

/// `cell(r)`, or an empty cell for a variant that failed.
fn unless_failed(r: &VariantResult, cell: impl Fn(&VariantResult) -> String) -> String {
    if failure(r).is_some() {
        String::new()
    } else {
        cell(r)
    }
}

fn finest(r: &VariantResult) -> &AtResolution {
    r.resolutions.last().unwrap()
}

/// The columns of the variant tables; a failed variant shows its failure in the first error
/// column and leaves the rest empty.
fn variant_columns() -> Vec<Column<VariantResult>> {
    vec![
        col("approximation", |r| r.label()),
        col("kernel", |r| r.kernel.name().into()),
        col("h/dx", |r| fmt_num(r.h_over_dx)),
        col("‖û−u‖ finest", |r| match failure(r) {
            Some(f) => format!("failed: {f}"),
            None => fmt_num(finest(r).value_l2),
        }),
        col("order (r²)", |r| {
            unless_failed(r, |r| {
                let note = fit_note(r.fit_points[0], r.resolutions.len());
                format!("{:.2} ({:.3}){note}", r.value_order, r.value_r2)
            })
        }),
        col("‖∇û−∇u‖ finest", |r| {
            unless_failed(r, |r| fmt_num(finest(r).grad_l2))
        }),
        col("order (r²)", |r| {
            unless_failed(r, |r| {
                let note = fit_note(r.fit_points[1], r.resolutions.len());
                format!("{:.2} ({:.3}){note}", r.grad_order, r.grad_r2)
            })
        }),
        col("order interior", |r| {
            unless_failed(r, |r| format!("{:.2}", r.grad_order_interior))
        }),
        col("repro. values", |r| {
            unless_failed(r, |r| fmt_num(r.worst(|a| a.repro_value)))
        }),
        col("repro. gradients", |r| {
            unless_failed(r, |r| fmt_num(r.worst(|a| a.repro_grad)))
        }),
        col("(plain form)", |r| {
            unless_failed(r, |r| fmt_num(r.worst(|a| a.repro_grad_plain)))
        }),
        col("worst κ", |r| {
            unless_failed(r, |r| fmt_num(r.worst(|a| a.cond_max)))
        }),
        col("Σ round-off units", |r| {
            unless_failed(r, |r| fmt_num(r.worst(|a| a.roundoff_ratio)))
        }),
    ]
}

fn variant_table(results: &[VariantResult], placement: &str) -> String {
    table_of(
        &variant_columns(),
        results.iter().filter(|r| r.placement == placement),
    )
    .to_markdown()
}

fn convergence_plot(
    results: &[VariantResult],
    placement: &str,
    kernel: Option<KernelKind>,
    approx: Option<ApproxKind>,
    gradient: bool,
    stem: &str,
    title: String,
) -> LogLogPlot {
    let series = results
        .iter()
        .filter(|r| r.placement == placement)
        .filter(|r| kernel.is_none_or(|k| r.kernel == k))
        .filter(|r| approx.is_none_or(|a| r.approx == a && r.weighting == Some("W")))
        .map(|r| {
            let pts: Vec<(f64, f64)> = r
                .resolutions
                .iter()
                .map(|a| (a.dx, if gradient { a.grad_l2 } else { a.value_l2 }))
                .collect();
            let dx: Vec<f64> = pts.iter().map(|p| p.0).collect();
            let e: Vec<f64> = pts.iter().map(|p| p.1).collect();
            let (order, c, _) = fit_order(&dx, &e);
            let label = if approx.is_some() {
                r.kernel.name().to_string()
            } else {
                r.label()
            };
            Series {
                label,
                points: pts,
                fit: order.is_finite().then_some((order, c)),
            }
        })
        .collect();
    LogLogPlot {
        stem: stem.into(),
        title,
        x_label: "dx (unit square, dx = 1/n)".into(),
        y_label: if gradient {
            "relative L2 error of ∇u".into()
        } else {
            "relative L2 error of u".into()
        },
        series,
    }
}

/// The study (`galsph report mls_consistency`).
pub struct MlsConsistency;

impl Study for MlsConsistency {
    const NAME: &'static str = "mls_consistency";
    const ABOUT: &'static str =
        "reproducing conditions and convergence of every shape-function variant";
    const TITLE: &'static str =
        "MLS consistency: reproducing conditions and convergence of the shape functions";
    const SUMMARY: &'static str =
        "Every approximation (classic SPH, corrected SPH, MLS linear and quadratic) × \
                  weighting (W, eq. 8; W_V, eq. 7) × kernel, on regular and jittered particle \
                  clouds in the unit square: polynomial reproduction to round-off, partition of \
                  unity, and observed convergence orders of values and gradients of a smooth \
                  field.";
    type Config = Config;
    type Runs = Vec<VariantResult>;

    fn config(level: Level) -> Config {
        Config::for_level(level)
    }

    fn run_all(cfg: &Config, progress: Progress) -> Vec<VariantResult> {
        run_all(cfg, progress)
    }

    fn gates(_: &Config, results: &Vec<VariantResult>) -> Vec<Gate> {
        gates(results)
    }

    fn body(cfg: &Config, results: &Vec<VariantResult>) -> String {
        body(cfg, results)
    }

    fn plots(cfg: &Config, results: &Vec<VariantResult>) -> Vec<Plot> {
        plots(cfg, results)
    }
}

/// The convergence plots of every approximation with the plot kernel, and of linear MLS by
/// kernel.
fn plots(cfg: &Config, results: &[VariantResult]) -> Vec<Plot> {
    let pk = cfg.plot_kernel;
    let mut plots = Vec::new();
    for placement in ["regular", "jittered"] {
        for gradient in [false, true] {
            let what = if gradient { "gradient" } else { "value" };
            plots.push(Plot::LogLog(convergence_plot(
                results,
                placement,
                Some(pk),
                None,
                gradient,
                &format!("{placement}_{what}"),
                format!("{what} error, {placement} cloud, {}", pk.name()),
            )));
        }
    }
    plots.push(Plot::LogLog(convergence_plot(
        results,
        "jittered",
        None,
        Some(ApproxKind::MlsLinear),
        true,
        "jittered_gradient_kernels",
        "gradient error, jittered cloud, mls_linear W, by kernel".into(),
    )));

    plots
}

/// The report's sections.
fn body(cfg: &Config, results: &[VariantResult]) -> String {
    let sph_jittered: Vec<&VariantResult> = results
        .iter()
        .filter(|r| r.placement == "jittered" && r.approx == ApproxKind::ClassicSph)
        .collect();
    let sph_orders: Vec<String> = sph_jittered
        .iter()
        .map(|r| format!("{} {:.2}", r.kernel.name(), r.grad_order))
        .collect();
    let mut body = PROSE.section("measured").to_string();
    body += "\n\n";
    body += &PROSE.fill("findings", &[("sph_orders", &sph_orders.join(", "))]);
    body += "\n\n";
    body += "## Regular cloud\n\n";
    body += &variant_table(results, "regular");
    body += &format!(
        "\n## Jittered cloud (±{:.0} % of dx)\n\n",
        100.0 * cfg.jitter
    );
    body += &variant_table(results, "jittered");

    body
}
