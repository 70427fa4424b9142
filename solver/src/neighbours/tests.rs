//! The cell-linked list against brute force on uniform, jittered and clustered clouds, in 2D and
//! 3D, and on the degenerate empty and single-particle sets.

use super::*;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

fn brute_force<const D: usize>(
    points: &[Vector<D>],
    particles: &[Vector<D>],
    r: f64,
) -> Vec<Vec<u32>> {
    points
        .iter()
        .map(|x| {
            (0..particles.len() as u32)
                .filter(|&j| (x - particles[j as usize]).norm_squared() < r * r)
                .collect()
        })
        .collect()
}

fn assert_matches<const D: usize>(points: &[Vector<D>], particles: &[Vector<D>], r: f64) {
    let grid = CellGrid::new(particles, r);
    let list = NeighbourList::query(&grid, points, r);
    let expected = brute_force(points, particles, r);
    assert_eq!(list.len(), points.len());
    for (k, want) in expected.iter().enumerate() {
        let mut got = list.row(k).to_vec();
        got.sort_unstable();
        assert_eq!(&got, want, "row {k}");
    }
}

fn lattice<const D: usize>(n: usize, dx: f64) -> Vec<Vector<D>> {
    (0..n.pow(D as u32))
        .map(|idx| {
            let mut rest = idx;
            Vector::<D>::from_fn(|_, _| {
                let c = rest % n;
                rest /= n;
                (c as f64 + 0.5) * dx
            })
        })
        .collect()
}

#[test]
fn uniform_lattice_matches_brute_force() {
    assert_matches(&lattice::<2>(30, 0.1), &lattice::<2>(30, 0.1), 0.26);
    assert_matches(&lattice::<3>(10, 0.1), &lattice::<3>(10, 0.1), 0.21);
}

#[test]
fn jittered_lattice_matches_brute_force() {
    let mut rng = Pcg64::seed_from_u64(7);
    let mut pts = lattice::<2>(40, 0.05);
    for p in &mut pts {
        p.apply(|c| *c += rng.gen_range(-0.3..0.3) * 0.05);
    }
    assert_matches(&pts, &pts, 0.15);
    // query points that are not particles, some outside the cloud
    let queries: Vec<Vector<2>> = (0..500)
        .map(|_| Vector::<2>::new(rng.gen_range(-0.3..2.3), rng.gen_range(-0.3..2.3)))
        .collect();
    assert_matches(&queries, &pts, 0.15);
}

#[test]
fn clustered_cloud_matches_brute_force() {
    // two dense clusters far apart: the grid must coarsen its cells rather than allocate
    // (distance / radius)^D of them, and stay exact.
    let mut rng = Pcg64::seed_from_u64(11);
    let mut pts: Vec<Vector<3>> = Vec::new();
    for centre in [0.0, 1.0e4] {
        for _ in 0..400 {
            pts.push(Vector::<3>::new(
                centre + rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
            ));
        }
    }
    assert_matches(&pts, &pts, 0.3);
}

#[test]
fn empty_and_single_particle_sets() {
    let empty: Vec<Vector<2>> = Vec::new();
    let list = NeighbourList::of_particles(&empty, 1.0);
    assert!(list.is_empty());
    assert_eq!(list.pairs(), 0);
    // queries against an empty cloud find nothing
    let grid = CellGrid::new(&empty, 1.0);
    let list = NeighbourList::query(&grid, &[Vector::<2>::zeros()], 1.0);
    assert_eq!(list.row(0), &[] as &[u32]);

    let one = vec![Vector::<2>::new(3.0, -2.0)];
    let list = NeighbourList::of_particles(&one, 0.5);
    assert_eq!(list.row(0), &[0]);
}

#[test]
fn neighbour_rows_do_not_depend_on_thread_count() {
    let mut rng = Pcg64::seed_from_u64(3);
    let pts: Vec<Vector<2>> = (0..20_000)
        .map(|_| Vector::<2>::new(rng.gen_range(0.0..1.0), rng.gen_range(0.0..1.0)))
        .collect();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let three = rayon::ThreadPoolBuilder::new()
        .num_threads(3)
        .build()
        .unwrap();
    let a = one.install(|| NeighbourList::of_particles(&pts, 0.02));
    let b = two.install(|| NeighbourList::of_particles(&pts, 0.02));
    let c = three.install(|| NeighbourList::of_particles(&pts, 0.02));
    assert_eq!(a, b);
    assert_eq!(a, c);
}

/// The grid's parallel counting sort is the stable sort by cell: every cell's particles are
/// contiguous, in index order, with their positions beside them, for any number of blocks.
#[test]
fn the_grid_is_the_stable_sort_by_cell() {
    let mut rng = Pcg64::seed_from_u64(11);
    // a clustered cloud: most cells empty, a few crowded, so the blocks' cuts are uneven
    let cloud = |rng: &mut Pcg64, n: usize| -> Vec<Vector<2>> {
        (0..n)
            .map(|k| {
                let centre = if k % 3 == 0 { 0.1 } else { 0.8 };
                Vector::<2>::new(
                    centre + rng.gen_range(-0.05..0.05),
                    rng.gen_range(0.0..1.0) * if k % 2 == 0 { 1.0 } else { 0.2 },
                )
            })
            .collect()
    };
    let second = cloud(&mut rng, 17_001);
    let r = 0.013;
    for threads in [1, 2, 3, 5] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let grid = pool.install(|| CellGrid::new(&second, r));
        let mut order: Vec<u32> = (0..second.len() as u32).collect();
        order.sort_by_key(|&i| (grid.cell_of(&second[i as usize]), i));
        assert_eq!(grid.sorted_indices(), &order[..], "{threads} threads");
        for (s, &i) in order.iter().enumerate() {
            assert_eq!(grid.sorted_pos[s], second[i as usize]);
            let c = grid.cell_of(&second[i as usize]);
            assert!((grid.starts[c]..grid.starts[c + 1]).contains(&s));
        }
    }
}

/// The branch-free collection of a query finds what the visitor finds, in the same order.
#[test]
fn collecting_a_query_matches_visiting_it() {
    let mut rng = Pcg64::seed_from_u64(13);
    let pts: Vec<Vector<2>> = (0..5_000)
        .map(|_| Vector::<2>::new(rng.gen_range(0.0..1.0), rng.gen_range(0.0..1.0)))
        .collect();
    let grid = CellGrid::new(&pts, 0.04);
    let mut out = vec![7u32];
    for x in pts.iter().step_by(7) {
        let mut visited = vec![7u32];
        grid.for_each_within(x, 0.03, |j, _| visited.push(j));
        out.truncate(1);
        grid.collect_within(x, 0.03, &mut out);
        assert_eq!(out, visited);
    }
}

#[test]
fn transposed_index_points_each_pair_at_its_mirror() {
    let mut rng = Pcg64::seed_from_u64(5);
    let mut pts = lattice::<2>(30, 0.05);
    for p in &mut pts {
        p.apply(|c| *c += rng.gen_range(-0.3..0.3) * 0.05);
    }
    let grid = CellGrid::new(&pts, 0.14);
    let list = NeighbourList::query(&grid, &pts, 0.14);
    let (mut rank, mut tr) = (Vec::new(), Vec::new());
    list.transpose_into(&grid, &mut rank, &mut tr);
    for i in 0..list.len() {
        for (t, &k) in list.row(i).iter().enumerate() {
            let slot = tr[list.offsets[i] + t] as usize;
            // the slot lies in row k and holds i; transposing twice is the identity
            assert!((list.offsets[k as usize]..list.offsets[k as usize + 1]).contains(&slot));
            assert_eq!(list.indices[slot] as usize, i);
            assert_eq!(tr[slot] as usize, list.offsets[i] + t);
        }
    }
}

/// Rows on a periodic grid against brute force over the nearest images, for periods of one,
/// two, three and many cells, on either axis or both; the rows are symmetric and transpose.
#[test]
fn periodic_rows_match_the_nearest_images_and_transpose() {
    let mut rng = Pcg64::seed_from_u64(11);
    let r = 0.26;
    for (lx, ly, px, py) in [
        (3.0, 2.0, true, false),
        (3.0, 2.0, false, true),
        (3.0, 2.0, true, true),
        (0.6, 0.53, true, true), // two cells and one cell (a period under two radii)
        (0.8, 1.5, true, false),
    ] {
        let per = Periodicity::new([px.then_some((-0.5, lx - 0.5)), py.then_some((0.0, ly))]);
        let pts: Vec<Vector<2>> = (0..400)
            .map(|_| {
                per.wrap(Vector::<2>::new(
                    rng.gen_range(-0.5..lx - 0.5),
                    rng.gen_range(0.0..ly),
                ))
            })
            .collect();
        let grid = CellGrid::periodic(&pts, r, per);
        let list = NeighbourList::query(&grid, &pts, r);
        for (k, x) in pts.iter().enumerate() {
            let want: Vec<u32> = (0..pts.len() as u32)
                .filter(|&j| per.separation(pts[j as usize], *x).norm_squared() < r * r)
                .collect();
            let mut got = list.row(k).to_vec();
            // each neighbour once, in the grid's cell order
            let rank: Vec<usize> = got
                .iter()
                .map(|&j| grid.sorted_indices().iter().position(|&s| s == j).unwrap())
                .collect();
            assert!(rank.windows(2).all(|w| w[0] < w[1]), "row {k} out of order");
            got.sort_unstable();
            if 2.0 * r <= lx.min(ly) {
                assert_eq!(got, want, "row {k} of {lx}×{ly}");
            }
        }
        if 2.0 * r <= lx.min(ly) {
            let (mut rank, mut tr) = (Vec::new(), Vec::new());
            list.transpose_into(&grid, &mut rank, &mut tr);
            for i in 0..list.len() {
                let row = list.offsets[i]..list.offsets[i + 1];
                for (&k, &slot) in list.indices[row.clone()].iter().zip(&tr[row]) {
                    assert_eq!(list.indices[slot as usize] as usize, i);
                    assert!(list.row(k as usize).contains(&(i as u32)));
                }
            }
        }
    }
}
