//! Point-cloud operators for learned completion: farthest-point sampling, k-nearest
//! neighbours of large clouds, and the k smallest entries of every row of a ranking (the
//! generator's neighbours in feature space) - the slow parts of `holefill_rs.learn`.
//!
//! The neighbour search is a balanced k-d tree stored implicitly in a permutation of the
//! points (median splits on the widest axis), queried in parallel with rayon.

use std::cmp::Ordering;

use rayon::prelude::*;

use crate::error::{Error, Result};

/// Leaves hold at most this many points; below it a linear scan is faster than splitting.
const LEAF_SIZE: usize = 16;

/// Checks that every coordinate is finite.
fn check_finite(points: &[[f64; 3]], name: &'static str) -> Result<()> {
    match points.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
        None => Ok(()),
        Some(i) => Err(Error::InvalidOption { name, reason: format!("point {i} has a non-finite coordinate") }),
    }
}

fn squared_distance(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)
}

/// Indices of `count` points chosen by farthest-point sampling, starting at point `start`:
/// each next point is the one farthest from all chosen so far (Eldar et al. 1997). The
/// order is the sampling order, so every prefix is itself a farthest-point sample.
///
/// ```
/// let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 2.0, 0.0]];
/// assert_eq!(holefill::farthest_point_sampling(&pts, 3, 0).unwrap(), vec![0, 3, 1]);
/// ```
pub fn farthest_point_sampling(points: &[[f64; 3]], count: usize, start: usize) -> Result<Vec<u32>> {
    check_finite(points, "points")?;
    if count > points.len() {
        return Err(Error::InvalidOption {
            name: "count",
            reason: format!("cannot choose {count} of {} points", points.len()),
        });
    }
    if count == 0 {
        return Ok(Vec::new());
    }
    if start >= points.len() {
        return Err(Error::InvalidOption { name: "start", reason: format!("{start} >= {} points", points.len()) });
    }
    let mut nearest = vec![f64::INFINITY; points.len()];
    let mut chosen = Vec::with_capacity(count);
    let mut current = start;
    // a parallel pass only pays for itself on large clouds
    let parallel = points.len() >= 50_000;
    for _ in 0..count {
        chosen.push(current as u32);
        let c = points[current];
        let update = |(d, p): (&mut f64, &[f64; 3])| {
            let s = squared_distance(p, &c);
            if s < *d {
                *d = s;
            }
        };
        let farthest = |a: (usize, f64), b: (usize, f64)| if b.1 > a.1 { b } else { a };
        current = if parallel {
            nearest.par_iter_mut().zip(points.par_iter()).for_each(update);
            nearest.par_iter().copied().enumerate().reduce(|| (0, f64::NEG_INFINITY), farthest).0
        } else {
            nearest.iter_mut().zip(points.iter()).for_each(update);
            nearest.iter().copied().enumerate().fold((0, f64::NEG_INFINITY), farthest).0
        };
    }
    Ok(chosen)
}

/// A k-d tree over a point slice, stored as a permutation of the indices.
struct KdTree<'a> {
    points: &'a [[f64; 3]],
    order: Vec<u32>,
    /// per node (in the implicit recursion), the split axis; leaves are ranges of `order`
    axes: Vec<u8>,
}

impl<'a> KdTree<'a> {
    fn build(points: &'a [[f64; 3]]) -> Self {
        let mut order: Vec<u32> = (0..points.len() as u32).collect();
        let mut axes = vec![0u8; points.len().max(1)];
        Self::split(points, &mut order, &mut axes, 0);
        Self { points, order, axes }
    }

    /// Sorts `order` around its median on the widest axis, recursively; the axis of the node
    /// covering `order` is stored at the median's position.
    fn split(points: &[[f64; 3]], order: &mut [u32], axes: &mut [u8], offset: usize) {
        if order.len() <= LEAF_SIZE {
            return;
        }
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for &i in order.iter() {
            for a in 0..3 {
                lo[a] = lo[a].min(points[i as usize][a]);
                hi[a] = hi[a].max(points[i as usize][a]);
            }
        }
        let axis = (0..3).max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b]))).unwrap_or(0);
        let mid = order.len() / 2;
        order.select_nth_unstable_by(mid, |&a, &b| points[a as usize][axis].total_cmp(&points[b as usize][axis]));
        axes[offset + mid] = axis as u8;
        let (left, right) = order.split_at_mut(mid);
        Self::split(points, left, axes, offset);
        Self::split(points, &mut right[1..], axes, offset + mid + 1);
    }

    /// The `k` nearest points to `q` as `(squared distance, index)`, nearest first.
    fn nearest(&self, q: &[f64; 3], k: usize) -> Vec<(f64, u32)> {
        let mut best: Vec<(f64, u32)> = Vec::with_capacity(k + 1);
        self.search(q, k, 0, self.order.len(), &mut best);
        best
    }

    fn offer(best: &mut Vec<(f64, u32)>, k: usize, d: f64, i: u32) {
        if best.len() == k && d >= best[k - 1].0 {
            return;
        }
        let at = best.partition_point(|&(e, j)| (e, j) < (d, i));
        best.insert(at, (d, i));
        best.truncate(k);
    }

    fn search(&self, q: &[f64; 3], k: usize, begin: usize, end: usize, best: &mut Vec<(f64, u32)>) {
        if end - begin <= LEAF_SIZE {
            for &i in &self.order[begin..end] {
                Self::offer(best, k, squared_distance(q, &self.points[i as usize]), i);
            }
            return;
        }
        let mid = begin + (end - begin) / 2;
        let axis = self.axes[mid] as usize;
        let m = self.order[mid];
        let diff = q[axis] - self.points[m as usize][axis];
        Self::offer(best, k, squared_distance(q, &self.points[m as usize]), m);
        let (near, far) = if diff < 0.0 { ((begin, mid), (mid + 1, end)) } else { ((mid + 1, end), (begin, mid)) };
        self.search(q, k, near.0, near.1, best);
        if best.len() < k || diff * diff < best[k - 1].0 {
            self.search(q, k, far.0, far.1, best);
        }
    }
}

/// For every query, the indices of its `k` nearest `points` (Euclidean), nearest first, as
/// one row of `k` per query. Ties are broken by the lower index. A query that is itself one
/// of the points finds itself first.
///
/// ```
/// let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [3.0, 0.0, 0.0]];
/// let rows = holefill::k_nearest(&pts, &[[2.2, 0.0, 0.0]], 2).unwrap();
/// assert_eq!(rows, vec![vec![2, 1]]);
/// ```
pub fn k_nearest(points: &[[f64; 3]], queries: &[[f64; 3]], k: usize) -> Result<Vec<Vec<u32>>> {
    check_finite(points, "points")?;
    check_finite(queries, "queries")?;
    if k == 0 || k > points.len() {
        return Err(Error::InvalidOption { name: "k", reason: format!("need 1 <= k <= {} points, got {k}", points.len()) });
    }
    let tree = KdTree::build(points);
    Ok(queries.par_iter().map(|q| tree.nearest(q, k).into_iter().map(|(_, i)| i).collect()).collect())
}

/// For every row of `values` (row-major, `columns` per row), the columns of its `k`
/// smallest entries, smallest first, as one flat list of `k` per row; ties by the lower
/// column, NaN after every number (`f32::total_cmp`). The learned completion's generator
/// picks a point's nearest neighbours in feature space from a row of their ranking this
/// way (PyTorch's `topk` on the CPU took a third of the generator's time for 8 of 128).
/// One pass over the row, keeping the best `k` in order.
///
/// ```
/// let ranking = [3.0, 1.0, 2.0, 0.5, /* row 2 */ 1.0, 1.0, 0.0, 2.0];
/// assert_eq!(holefill::k_smallest_per_row(&ranking, 4, 2).unwrap(), vec![3, 1, 2, 0]);
/// ```
pub fn k_smallest_per_row(values: &[f32], columns: usize, k: usize) -> Result<Vec<u32>> {
    if columns == 0 || values.len() % columns != 0 {
        return Err(Error::InvalidOption { name: "columns", reason: format!("{} values are not rows of {columns}", values.len()) });
    }
    if k == 0 || k > columns {
        return Err(Error::InvalidOption { name: "k", reason: format!("need 1 <= k <= {columns} columns, got {k}") });
    }
    let mut chosen = Vec::with_capacity(values.len() / columns * k);
    let mut best: Vec<(f32, u32)> = Vec::with_capacity(k + 1);
    for row in values.chunks_exact(columns) {
        best.clear();
        for (j, &v) in row.iter().enumerate() {
            if best.len() == k && v.total_cmp(&best[k - 1].0) != Ordering::Less {
                continue;
            }
            // after the entries not greater than v: an equal entry of a lower column stays first
            let at = best.partition_point(|e| e.0.total_cmp(&v) != Ordering::Greater);
            best.insert(at, (v, j as u32));
            best.truncate(k);
        }
        chosen.extend(best.iter().map(|e| e.1));
    }
    Ok(chosen)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cloud(n: usize) -> Vec<[f64; 3]> {
        // a deterministic scattered cloud (golden-ratio sequences)
        (0..n).map(|i| {
            let t = i as f64;
            [(t * 0.618_034).fract(), (t * 0.754_878).fract(), (t * 0.569_840).fract()]
        }).collect()
    }

    #[test]
    fn k_nearest_matches_brute_force() {
        let pts = cloud(2000);
        let queries = cloud(2100)[1900..].to_vec();
        let rows = k_nearest(&pts, &queries, 7).unwrap();
        for (q, row) in queries.iter().zip(&rows) {
            let mut all: Vec<(f64, u32)> = pts.iter().enumerate().map(|(i, p)| (squared_distance(q, p), i as u32)).collect();
            all.sort_by(|a, b| a.partial_cmp(b).unwrap());
            let expected: Vec<u32> = all[..7].iter().map(|e| e.1).collect();
            assert_eq!(row, &expected);
        }
    }

    #[test]
    fn k_smallest_per_row_matches_a_full_sort() {
        let columns = 37;
        // deterministic values with repeats (ties) and a NaN
        let mut values: Vec<f32> = (0..columns * 50).map(|i| ((i as f32 * 0.618_034).fract() * 20.0).floor() - 7.0).collect();
        values[5] = f32::NAN;
        for k in [1, 8, columns] {
            let chosen = k_smallest_per_row(&values, columns, k).unwrap();
            for (row, got) in values.chunks_exact(columns).zip(chosen.chunks_exact(k)) {
                let mut order: Vec<u32> = (0..columns as u32).collect();
                order.sort_by(|&a, &b| row[a as usize].total_cmp(&row[b as usize]).then(a.cmp(&b)));
                assert_eq!(got, &order[..k]);
            }
        }
        assert!(k_smallest_per_row(&values, columns, 0).is_err());
        assert!(k_smallest_per_row(&values, columns, columns + 1).is_err());
        assert!(k_smallest_per_row(&values[1..], columns, 3).is_err());
    }

    #[test]
    fn farthest_point_sampling_spreads_and_nests() {
        let pts = cloud(3000);
        let chosen = farthest_point_sampling(&pts, 64, 5).unwrap();
        assert_eq!(chosen[0], 5);
        let mut unique = chosen.clone();
        unique.sort_unstable();
        unique.dedup();
        assert_eq!(unique.len(), 64);
        // each chosen point was the farthest from the earlier ones: the gaps never grow
        let gap = |j: usize| chosen[..j].iter().map(|&c| squared_distance(&pts[chosen[j] as usize], &pts[c as usize])).fold(f64::INFINITY, f64::min);
        for j in 2..64 {
            assert!(gap(j) <= gap(j - 1) + 1e-12);
        }
    }

    #[test]
    fn bad_input_is_an_error() {
        assert!(farthest_point_sampling(&[[0.0, f64::NAN, 0.0]], 1, 0).is_err());
        assert!(farthest_point_sampling(&cloud(3), 4, 0).is_err());
        assert!(k_nearest(&cloud(3), &cloud(1), 4).is_err());
        assert!(k_nearest(&cloud(3), &[[f64::INFINITY, 0.0, 0.0]], 1).is_err());
    }
}
