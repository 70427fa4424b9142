//! Kernel properties in 2D and 3D: ∫W = 1, compact support, W(0) = σ_D/h^D, ∇W against central
//! finite differences. Each test runs for all five kernels.

use super::*;
use crate::math::Vector;
use std::f64::consts::PI;

/// Radial moment S_D σ_D ∫₀^SUPPORT f(q) q^{D−1} dq by composite 8-point Gauss–Legendre on unit
/// sub-intervals split 64 times; every kernel is polynomial (or entire) on each piece, so the
/// quadrature error is at round-off level.
fn radial_integral<K: Kernel>(dim: usize) -> f64 {
    const X: [f64; 4] = [
        0.183_434_642_495_649_8,
        0.525_532_409_916_329,
        0.796_666_477_413_626_7,
        0.960_289_856_497_536_3,
    ];
    const W: [f64; 4] = [
        0.362_683_783_378_362,
        0.313_706_645_877_887_3,
        0.222_381_034_453_374_5,
        0.101_228_536_290_376_3,
    ];
    let pieces = (K::SUPPORT as usize) * 64;
    let width = K::SUPPORT / pieces as f64;
    let mut sum = 0.0;
    for p in 0..pieces {
        let mid = (p as f64 + 0.5) * width;
        for (x, w) in X.iter().zip(W) {
            for s in [-1.0, 1.0] {
                let q = mid + s * x * 0.5 * width;
                sum += w * 0.5 * width * K::profile(q).0 * q.powi(dim as i32 - 1);
            }
        }
    }
    let surface = if dim == 2 {
        2.0 * std::f64::consts::PI
    } else {
        4.0 * std::f64::consts::PI
    };
    surface * K::sigma(dim) * sum
}

/// Midpoint rule on a Cartesian grid of spacing `h / cells_per_h` over the support box, through
/// the same `ScaledKernel::value` the solver uses.
fn cartesian_integral<K: Kernel, const D: usize>(h: f64, cells_per_h: usize) -> f64 {
    let kernel = ScaledKernel::<K, D>::new(h);
    let n = (2.0 * K::SUPPORT * cells_per_h as f64).ceil() as usize;
    let d = h / cells_per_h as f64;
    let lo = -(n as f64) * 0.5 * d;
    let mut sum = 0.0;
    let total = n.pow(D as u32);
    for idx in 0..total {
        let mut r = Vector::<D>::zeros();
        let mut rest = idx;
        for a in 0..D {
            r[a] = lo + ((rest % n) as f64 + 0.5) * d;
            rest /= n;
        }
        sum += kernel.value(&r);
    }
    sum * d.powi(D as i32)
}

fn check_kernel<K: Kernel>() {
    for dim in [2, 3] {
        let integral = radial_integral::<K>(dim);
        assert!(
            (integral - 1.0).abs() < 64.0 * f64::EPSILON * K::SUPPORT * 64.0,
            "{}: radial ∫W = {integral} in {dim}D",
            K::NAME
        );
    }
    // Midpoint rule on a grid of Δ = h/16. Its leading error, (Δ²/24) ∫∇²W dV = (Δ²/24) ∮∇W·n dS,
    // vanishes because W′ = 0 at the edge of the support, so what is left comes from where W is
    // not smooth: O((Δ/h)⁴) from the jumps of W‴ inside the support (the splines' knots), and,
    // for the truncated Gaussian, the jump f(edge) = e⁻⁹ of W at the edge, which the midpoint
    // rule misses by at most half a cell across the support's surface:
    // f(edge) σ_D |S^{D−1}| q_max^{D−1} (Δ/h)/2. Measured: ≤ 3e-8 for the smooth kernels,
    // 8.8e-7 for the Gaussian, against bounds of 1.5e-5 and 2.3e-5 (2D).
    let cells = 1.0f64 / 16.0;
    let edge = K::profile(K::SUPPORT * (1.0 - 1e-12)).0;
    let bound = |dim: i32| {
        let sphere = if dim == 2 { 2.0 * PI } else { 4.0 * PI };
        cells.powi(4)
            + edge * K::sigma(dim as usize) * sphere * K::SUPPORT.powi(dim - 1) * cells / 2.0
    };
    let i2 = cartesian_integral::<K, 2>(0.7, 16);
    assert!((i2 - 1.0).abs() < bound(2), "{}: 2D ∫W = {i2}", K::NAME);
    let i3 = cartesian_integral::<K, 3>(0.7, 16);
    assert!((i3 - 1.0).abs() < bound(3), "{}: 3D ∫W = {i3}", K::NAME);

    let h = 0.37;
    let k2 = ScaledKernel::<K, 2>::new(h);
    let k3 = ScaledKernel::<K, 3>::new(h);
    // W(0) = σ_D f(0) / h^D, the kernel's maximum
    let f0 = K::profile(0.0).0;
    let w0 = k2.value(&Vector::<2>::zeros());
    assert!((w0 - K::sigma(2) * f0 / (h * h)).abs() <= 4.0 * f64::EPSILON * w0);
    let w0 = k3.value(&Vector::<3>::zeros());
    assert!((w0 - K::sigma(3) * f0 / (h * h * h)).abs() <= 4.0 * f64::EPSILON * w0);
    assert!(k2.value(&Vector::<2>::new(0.1 * h, 0.0)) < k2.value(&Vector::<2>::zeros()));
    // compact support: exactly zero at and beyond SUPPORT·h, positive just inside.
    let radius = K::SUPPORT * h;
    for scale in [1.0, 1.0 + 1e-12, 1.5, 10.0] {
        let r = Vector::<2>::new(radius * scale * 0.6, radius * scale * 0.8);
        assert_eq!(k2.value(&r), 0.0);
        assert_eq!(k2.value_gradient(&r).1, Vector::<2>::zeros());
    }
    let inside = Vector::<3>::new(0.0, 0.0, radius * (1.0 - 1e-3));
    assert!(
        k3.value(&inside) > 0.0,
        "{}: W must be positive inside",
        K::NAME
    );
    assert_eq!(k2.radius(), radius);

    // ∇W against central differences at points spread over the support (off the axes).
    let delta = 1e-5 * h;
    let gmax = (0..200)
        .map(|i| {
            let r = Vector::<3>::new(i as f64 * radius / 200.0, 0.0, 0.0);
            k3.value_gradient(&r).1.norm()
        })
        .fold(0.0, f64::max);
    for i in 1..40 {
        let q = i as f64 * K::SUPPORT / 40.0;
        let dir = Vector::<3>::new(0.48, -0.6, 0.64).normalize();
        let r = dir * (q * h);
        let (_, g) = k3.value_gradient(&r);
        for a in 0..3 {
            let mut rp = r;
            let mut rm = r;
            rp[a] += delta;
            rm[a] -= delta;
            let fd = (k3.value(&rp) - k3.value(&rm)) / (2.0 * delta);
            // truncation O(δ²|W'''|) + round-off O(ε|W|/δ): both below 1e-7 of max|∇W|.
            assert!(
                (fd - g[a]).abs() < 1e-7 * gmax,
                "{}: ∂W/∂x{a} at q = {q}: analytic {} vs FD {fd}",
                K::NAME,
                g[a]
            );
        }
    }
}

#[test]
fn cubic_spline_properties() {
    check_kernel::<CubicSpline>();
}

#[test]
fn quintic_spline_properties() {
    check_kernel::<QuinticSpline>();
}

#[test]
fn wendland_c2_properties() {
    check_kernel::<WendlandC2>();
}

#[test]
fn wendland_c4_properties() {
    check_kernel::<WendlandC4>();
}

#[test]
fn truncated_gaussian_properties() {
    check_kernel::<TruncatedGaussian>();
}

#[test]
fn kernel_kind_names_and_supports_match_types() {
    for kind in KernelKind::ALL {
        let (name, support) = crate::with_kernel!(kind, K => (K::NAME, K::SUPPORT));
        assert_eq!(kind.name(), name);
        assert_eq!(kind.support(), support);
    }
}

/// The packed kernel evaluation equals the scalar one bitwise, lane by lane, inside the
/// support, outside it, at its edge and at zero distance.
fn check_packed_matches_scalar<K: Kernel>() {
    let k = ScaledKernel::<K, 2>::new(0.7);
    let radius = K::SUPPORT * 0.7;
    let r2: Vec<f64> = (0..=40)
        .map(|i| (f64::from(i) / 32.0 * radius).powi(2))
        .chain([0.0, radius * radius, 1e-300])
        .collect();
    for c in r2.chunks(4).filter(|c| c.len() == 4) {
        let (w, s) = k.value_radial4(wide::f64x4::new([c[0], c[1], c[2], c[3]]));
        for (l, &r2) in c.iter().enumerate() {
            let (w1, s1) = k.value_radial(r2);
            assert_eq!(w.to_array()[l].to_bits(), w1.to_bits(), "W at r² = {r2}");
            assert_eq!(s.to_array()[l].to_bits(), s1.to_bits(), "s at r² = {r2}");
        }
    }
}

/// A row evaluated packed, with a length that leaves a partial chunk, equals the scalar kernel
/// bitwise entry by entry.
fn check_row_matches_scalar<K: Kernel>() {
    let k = ScaledKernel::<K, 2>::new(0.7);
    let radius = K::SUPPORT * 0.7;
    let r2: Vec<f64> = (0..=42)
        .map(|i| (f64::from(i) / 33.0 * radius).powi(2))
        .collect();
    assert_eq!(r2.len() % 4, 3);
    k.radial_row(r2.iter().copied(), |w, s| {
        assert_eq!((w.len(), s.len()), (r2.len(), r2.len()));
        for (i, &d2) in r2.iter().enumerate() {
            let (w1, s1) = k.value_radial(d2);
            assert_eq!(w[i].to_bits(), w1.to_bits(), "W at r² = {d2}");
            assert_eq!(s[i].to_bits(), s1.to_bits(), "s at r² = {d2}");
        }
    });
}

#[test]
fn kernel_rows_equal_scalar_kernels_bitwise() {
    check_row_matches_scalar::<CubicSpline>();
    check_row_matches_scalar::<QuinticSpline>();
    check_row_matches_scalar::<WendlandC2>();
    check_row_matches_scalar::<WendlandC4>();
    check_row_matches_scalar::<TruncatedGaussian>();
}

#[test]
fn packed_kernels_equal_scalar_kernels_bitwise() {
    check_packed_matches_scalar::<CubicSpline>();
    check_packed_matches_scalar::<QuinticSpline>();
    check_packed_matches_scalar::<WendlandC2>();
    check_packed_matches_scalar::<WendlandC4>();
    check_packed_matches_scalar::<TruncatedGaussian>();
}
