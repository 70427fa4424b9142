//! Reproducing conditions of every approximation on jittered clouds in 2D and 3D, including
//! points near the edge of the cloud where the support is truncated; singular rows.
//! Tolerances are in units of ε scaled by the condition number of the solved matrix and the
//! number of neighbours: a backward-stable solve of M γ = e₀ leaves residuals of that order.

use super::*;
use crate::kernel::{CubicSpline, Kernel, QuinticSpline, WendlandC2};
use crate::neighbours::NeighbourList;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

struct Setup<const D: usize> {
    positions: Vec<Vector<D>>,
    volumes: Vec<f64>,
    h: f64,
}

/// A jittered lattice of n^D particles filling [0, 1]^D, ±30 % of dx.
fn jittered<const D: usize>(n: usize, h_over_dx: f64, seed: u64) -> Setup<D> {
    let dx = 1.0 / n as f64;
    let mut rng = Pcg64::seed_from_u64(seed);
    let positions = (0..n.pow(D as u32))
        .map(|idx| {
            let mut rest = idx;
            Vector::<D>::from_fn(|_, _| {
                let c = rest % n;
                rest /= n;
                (c as f64 + 0.5 + rng.gen_range(-0.3..0.3)) * dx
            })
        })
        .collect();
    Setup {
        positions,
        volumes: vec![dx.powi(D as i32); n.pow(D as u32)],
        h: h_over_dx * dx,
    }
}

/// Checks Σ N_j q(x_j) = q(x) and Σ ∇N_j q(x_j) = ∇q(x) for q = 1 and the linear monomials
/// (values only for constants when `values_degree` is 0), at every particle.
fn check_linear_reproduction<K: Kernel, A: Approximation<D>, const D: usize>(
    setup: &Setup<D>,
    values_degree: usize,
) {
    let radius = K::SUPPORT * setup.h;
    let nbrs = NeighbourList::of_particles(&setup.positions, radius);
    let cloud = Cloud {
        positions: &setup.positions,
        volumes: &setup.volumes,
        periodic: Default::default(),
    };
    let sf = ShapeFunctions::compute::<K, A>(setup.h, &setup.positions, &cloud, &nbrs).unwrap();
    let kernel = ScaledKernel::<K, D>::new(setup.h);
    for k in 0..nbrs.len() {
        let x = setup.positions[k];
        let row = nbrs.offsets[k]..nbrs.offsets[k + 1];
        let cond = A::condition(&kernel, setup.h, &x, &cloud, nbrs.row(k));
        let tol = 16.0 * f64::EPSILON * cond * row.len() as f64;
        let mut sum_n = 0.0;
        let mut sum_g = Vector::<D>::zeros();
        let mut first = Vector::<D>::zeros();
        let mut jac = crate::math::Tensor::<D>::zeros();
        for s in row {
            let xj = setup.positions[nbrs.indices[s] as usize];
            sum_n += sf.n[s];
            sum_g += sf.grad[s];
            first += (xj - x) * sf.n[s];
            jac += xj * sf.grad[s].transpose();
        }
        assert!(
            (sum_n - 1.0).abs() < tol,
            "{}: Σ N = {sum_n} at {k}",
            A::NAME
        );
        assert!(
            sum_g.norm() * setup.h < tol,
            "{}: Σ ∇N = {sum_g} at {k}",
            A::NAME
        );
        let id = crate::math::Tensor::<D>::identity();
        assert!(
            (jac - id).norm() * 1.0 < tol / setup.h,
            "{}: Σ x⊗∇N at {k}",
            A::NAME
        );
        if values_degree >= 1 {
            assert!(
                first.norm() < tol * setup.h,
                "{}: Σ N (x_j − x) at {k}",
                A::NAME
            );
        }
    }
}

#[test]
fn mls_linear_reproduces_linear_fields_in_2d_and_3d() {
    let s2 = jittered::<2>(24, 1.5, 1);
    check_linear_reproduction::<CubicSpline, Mls<Linear, KernelWeight>, 2>(&s2, 1);
    check_linear_reproduction::<WendlandC2, Mls<Linear, VolumeWeight>, 2>(&s2, 1);
    let s3 = jittered::<3>(8, 1.5, 2);
    check_linear_reproduction::<CubicSpline, Mls<Linear, KernelWeight>, 3>(&s3, 1);
    check_linear_reproduction::<QuinticSpline, Mls<Linear, VolumeWeight>, 3>(&s3, 1);
}

#[test]
fn mls_quadratic_reproduces_linear_fields_in_2d_and_3d() {
    let s2 = jittered::<2>(20, 2.0, 3);
    check_linear_reproduction::<CubicSpline, Mls<Quadratic, KernelWeight>, 2>(&s2, 1);
    let s3 = jittered::<3>(7, 2.0, 4);
    check_linear_reproduction::<WendlandC2, Mls<Quadratic, VolumeWeight>, 3>(&s3, 1);
}

#[test]
fn corrected_sph_has_partition_of_unity_and_exact_linear_gradients() {
    let s2 = jittered::<2>(24, 1.3, 5);
    check_linear_reproduction::<CubicSpline, CorrectedSph, 2>(&s2, 0);
    let s3 = jittered::<3>(8, 1.3, 6);
    check_linear_reproduction::<WendlandC2, CorrectedSph, 3>(&s3, 0);
}

#[test]
fn quadratic_mls_reproduces_quadratic_monomials_in_3d() {
    let s = jittered::<3>(7, 2.0, 8);
    type A = Mls<Quadratic, VolumeWeight>;
    let radius = CubicSpline::SUPPORT * s.h;
    let nbrs = NeighbourList::of_particles(&s.positions, radius);
    let cloud = Cloud {
        positions: &s.positions,
        volumes: &s.volumes,
        periodic: Default::default(),
    };
    let sf = ShapeFunctions::compute::<CubicSpline, A>(s.h, &s.positions, &cloud, &nbrs).unwrap();
    let kernel = ScaledKernel::<CubicSpline, 3>::new(s.h);
    for k in 0..nbrs.len() {
        let x = s.positions[k];
        let cond = A::condition(&kernel, s.h, &x, &cloud, nbrs.row(k));
        let tol = 16.0 * f64::EPSILON * cond * nbrs.row(k).len() as f64;
        for (a, b) in [(0, 0), (0, 1), (1, 2), (2, 2)] {
            let mut val = 0.0;
            let mut grad = Vector::<3>::zeros();
            for s_ in nbrs.offsets[k]..nbrs.offsets[k + 1] {
                let xj = s.positions[nbrs.indices[s_] as usize];
                val += sf.n[s_] * xj[a] * xj[b];
                grad += sf.grad[s_] * (xj[a] * xj[b]);
            }
            let mut exact_grad = Vector::<3>::zeros();
            exact_grad[a] += x[b];
            exact_grad[b] += x[a];
            assert!((val - x[a] * x[b]).abs() < tol, "x{a}x{b} at {k}");
            assert!((grad - exact_grad).norm() < tol / s.h, "∇ x{a}x{b} at {k}");
        }
    }
}

#[test]
fn lone_particle_gives_singular_error_not_nan() {
    let positions = vec![Vector::<2>::new(0.0, 0.0), Vector::<2>::new(10.0, 0.0)];
    let volumes = vec![1.0; 2];
    let cloud = Cloud {
        positions: &positions,
        volumes: &volumes,
        periodic: Default::default(),
    };
    let nbrs = NeighbourList::of_particles(&positions, 2.0);
    let err = ShapeFunctions::compute::<CubicSpline, Mls<Linear, KernelWeight>>(
        1.0, &positions, &cloud, &nbrs,
    )
    .unwrap_err();
    assert_eq!(
        err,
        ShapeError::Singular {
            point: 0,
            neighbours: 1
        }
    );
    let err = ShapeFunctions::compute::<CubicSpline, CorrectedSph>(1.0, &positions, &cloud, &nbrs)
        .unwrap_err();
    assert_eq!(
        err,
        ShapeError::Singular {
            point: 0,
            neighbours: 1
        }
    );
    assert!(err.to_string().contains("increase h/dx"));
}

#[test]
fn collinear_neighbours_give_singular_error() {
    // five particles on a line: M for a 2D linear basis has rank 2.
    let positions: Vec<Vector<2>> = (0..5)
        .map(|i| Vector::<2>::new(i as f64 * 0.5, 0.0))
        .collect();
    let volumes = vec![0.25; 5];
    let cloud = Cloud {
        positions: &positions,
        volumes: &volumes,
        periodic: Default::default(),
    };
    let nbrs = NeighbourList::of_particles(&positions, 2.0);
    let err = ShapeFunctions::compute::<CubicSpline, Mls<Linear, VolumeWeight>>(
        1.0, &positions, &cloud, &nbrs,
    )
    .unwrap_err();
    assert!(matches!(err, ShapeError::Singular { point: 0, .. }));
}

#[test]
fn shape_functions_do_not_depend_on_thread_count() {
    let s = jittered::<2>(60, 1.5, 9);
    let nbrs = NeighbourList::of_particles(&s.positions, 2.0 * s.h);
    let cloud = Cloud {
        positions: &s.positions,
        volumes: &s.volumes,
        periodic: Default::default(),
    };
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            ShapeFunctions::compute::<CubicSpline, Mls<Linear, KernelWeight>>(
                s.h,
                &s.positions,
                &cloud,
                &nbrs,
            )
            .unwrap()
        })
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.n, b.n);
    assert_eq!(a.grad, b.grad);
}

/// The throughput-minded 2D linear row ([`super::mls_linear_2d`]) against the generic MLS row
/// it replaces: the same formulas, summed in another order, so equal to round-off (scaled by
/// κ(M) and the row length like the reproducing conditions), for short rows and long ones
/// (h = 2 dx), rows at the edge of the cloud, and both weightings.
fn check_fast_linear_row<K: Kernel, Wt: super::Weighting>(h_over_dx: f64) {
    let s = jittered::<2>(24, h_over_dx, 5);
    // the solver's rows include the neighbour-list skin: candidates beyond the support
    let nbrs = NeighbourList::of_particles(&s.positions, 1.15 * K::SUPPORT * s.h);
    let cloud = Cloud {
        positions: &s.positions,
        volumes: &s.volumes,
        periodic: Default::default(),
    };
    let kernel = ScaledKernel::<K, 2>::new(s.h);
    for k in 0..nbrs.len() {
        let row = nbrs.row(k);
        let x = s.positions[k];
        let (mut n0, mut g0) = (vec![0.0; row.len()], vec![Vector::<2>::zeros(); row.len()]);
        let (mut n1, mut g1) = (n0.clone(), g0.clone());
        super::mls::mls_row::<K, Linear, Wt, 2, 3>(
            &kernel, s.h, &x, &cloud, row, &mut n0, &mut g0, k,
        )
        .unwrap();
        super::mls_linear_2d::linear_row_2d::<K, Wt>(
            &kernel, s.h, &x, &cloud, row, &mut n1, &mut g1, k,
        )
        .unwrap();
        let cond = Mls::<Linear, Wt>::condition(&kernel, s.h, &x, &cloud, row);
        let tol = 16.0 * f64::EPSILON * cond * row.len() as f64;
        for j in 0..row.len() {
            assert!(
                (n0[j] - n1[j]).abs() <= tol,
                "N at row {k}: {} vs {}",
                n0[j],
                n1[j]
            );
            assert!(
                (g0[j] - g1[j]).norm() * s.h <= tol,
                "∇N at row {k}: {} vs {}",
                g0[j],
                g1[j]
            );
        }
    }
}

#[test]
fn fast_linear_row_matches_the_generic_mls_row() {
    for h_over_dx in [1.3, 2.0] {
        check_fast_linear_row::<CubicSpline, VolumeWeight>(h_over_dx);
        check_fast_linear_row::<CubicSpline, KernelWeight>(h_over_dx);
        check_fast_linear_row::<QuinticSpline, VolumeWeight>(h_over_dx);
        check_fast_linear_row::<WendlandC2, KernelWeight>(h_over_dx);
        check_fast_linear_row::<crate::kernel::TruncatedGaussian, VolumeWeight>(h_over_dx);
    }
}

#[test]
fn packed_classic_rows_equal_the_kernel_estimate_bitwise() {
    // rows of every length mod 4 (the packed loop's remainder), skin candidates included
    let s = jittered::<2>(20, 1.3, 3);
    let nbrs = NeighbourList::of_particles(&s.positions, 1.15 * 2.0 * s.h);
    let cloud = Cloud {
        positions: &s.positions,
        volumes: &s.volumes,
        periodic: Default::default(),
    };
    let sf = ShapeFunctions::compute::<CubicSpline, ClassicSph>(s.h, &s.positions, &cloud, &nbrs)
        .unwrap();
    let kernel = ScaledKernel::<CubicSpline, 2>::new(s.h);
    let mut lengths = std::collections::HashSet::new();
    for k in 0..nbrs.len() {
        lengths.insert(nbrs.row(k).len() % 4);
        for (slot, &j) in (nbrs.offsets[k]..).zip(nbrs.row(k)) {
            let (w, dw) = kernel.value_gradient(&(s.positions[k] - s.positions[j as usize]));
            let v = s.volumes[j as usize];
            assert_eq!(sf.n[slot].to_bits(), (v * w).to_bits());
            assert_eq!(sf.grad[slot], dw * v);
        }
    }
    assert_eq!(lengths.len(), 4, "rows of every remainder were checked");
}
