//! Deterministic row-parallel loops over compressed-row data.
//!
//! Every pass of the solver is a loop over rows (particles or evaluation points) that writes only
//! its own row. The helpers here split the row range recursively with `rayon::join` and hand each
//! task disjoint mutable slices, so no locks or atomics are needed and the result does not depend
//! on the number of threads.

/// Rows per sequential leaf task.
pub const ROW_BLOCK: usize = 128;

/// `v.resize(n, value)` without `Vec`'s amortised doubling: the per-pair arrays grow by a few
/// per cent when a rebuild finds more pairs, and doubling their capacity then would hold up to
/// twice the memory they need for the rest of the run. A growth reallocates once, exactly.
pub fn resize_exact<T: Clone>(v: &mut Vec<T>, n: usize, value: T) {
    if n > v.capacity() {
        v.reserve_exact(n - v.len());
    }
    v.resize(n, value);
}

/// Σ_{i < n} f(i), summed in fixed blocks of [`ROW_BLOCK`] and then in block order, so that it
/// has the same bits for any thread count.
pub fn fixed_sum<const K: usize>(n: usize, f: impl Fn(usize) -> [f64; K] + Sync) -> [f64; K] {
    use rayon::prelude::*;
    let blocks: Vec<[f64; K]> = (0..n.div_ceil(ROW_BLOCK))
        .into_par_iter()
        .map(|b| {
            let mut sum = [0.0; K];
            for i in b * ROW_BLOCK..((b + 1) * ROW_BLOCK).min(n) {
                for (s, v) in sum.iter_mut().zip(f(i)) {
                    *s += v;
                }
            }
            sum
        })
        .collect();
    blocks.iter().fold([0.0; K], |mut acc, b| {
        for (a, v) in acc.iter_mut().zip(b) {
            *a += v;
        }
        acc
    })
}

/// Calls `f(k, a_k, b_k)` for every row k over two arrays that share the row layout
/// (`b` may instead be empty, for callers that need one array). Returns the error of the lowest
/// failing row, whatever the thread count.
pub fn try_fill_rows2<A: Send, B: Send, E: Send, F>(
    offsets: &[usize],
    a: &mut [A],
    b: &mut [B],
    rows: usize,
    f: &F,
) -> Result<(), E>
where
    F: Fn(usize, &mut [A], &mut [B]) -> Result<(), E> + Sync,
{
    split(offsets, a, b, 0, rows, f)
}

fn split<A: Send, B: Send, E: Send, F>(
    offsets: &[usize],
    a: &mut [A],
    b: &mut [B],
    first: usize,
    last: usize,
    f: &F,
) -> Result<(), E>
where
    F: Fn(usize, &mut [A], &mut [B]) -> Result<(), E> + Sync,
{
    let base = offsets[first];
    if last - first <= ROW_BLOCK {
        let mut result = Ok(());
        for k in first..last {
            let (lo, hi) = (offsets[k] - base, offsets[k + 1] - base);
            let bk = if b.is_empty() {
                &mut [][..]
            } else {
                &mut b[lo..hi]
            };
            if let Err(e) = f(k, &mut a[lo..hi], bk) {
                if result.is_ok() {
                    result = Err(e);
                }
            }
        }
        return result;
    }
    let mid = first + (last - first) / 2;
    let cut = offsets[mid] - base;
    let (a_lo, a_hi) = a.split_at_mut(cut);
    let (b_lo, b_hi) = if b.is_empty() {
        (&mut [][..], &mut [][..])
    } else {
        b.split_at_mut(cut)
    };
    let (lo, hi) = rayon::join(
        || split(offsets, a_lo, b_lo, first, mid, f),
        || split(offsets, a_hi, b_hi, mid, last, f),
    );
    lo.and(hi)
}

/// The lowest index i < `n` with `pred(i)`, whatever the thread count: each block of
/// [`ROW_BLOCK`] indices is scanned sequentially and the lowest hit over the blocks wins (far
/// cheaper than an item-by-item parallel search for the checks every step makes).
pub fn first_where<P>(n: usize, pred: P) -> Option<usize>
where
    P: Fn(usize) -> bool + Sync,
{
    use rayon::prelude::*;
    (0..n.div_ceil(ROW_BLOCK))
        .into_par_iter()
        .filter_map(|b| (b * ROW_BLOCK..((b + 1) * ROW_BLOCK).min(n)).find(|&i| pred(i)))
        .min()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_where_finds_the_lowest_hit() {
        let n = 10 * ROW_BLOCK + 7;
        assert_eq!(first_where(n, |_| false), None);
        assert_eq!(first_where(n, |i| i % 700 == 699), Some(699));
        assert_eq!(first_where(n, |i| i == n - 1), Some(n - 1));
        assert_eq!(first_where(0, |_| true), None);
    }
}
