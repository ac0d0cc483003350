//! Pairwise matching of achieved to requested poles: a minimum-cost assignment (Hungarian
//! method, O(n³)) on the squared relative distances, so complex pairs and clusters are matched
//! the way a reader would match them, not by a fragile sort.

use nalgebra::Complex;

/// `order[i]` is the index into `achieved` matched to `requested[i]`. Requires
/// `achieved.len() >= requested.len()`; extra achieved values stay unmatched.
pub(crate) fn match_poles(requested: &[Complex<f64>], achieved: &[Complex<f64>]) -> Vec<usize> {
    let rows = requested.len();
    let cols = achieved.len();
    if rows == 0 || cols < rows {
        return (0..rows.min(cols)).collect();
    }
    // The cost matrix once (row-major): the Hungarian loop reads each entry O(n) times.
    let table: Vec<f64> = requested
        .iter()
        .flat_map(|r| {
            let s = r.norm().max(1.0);
            achieved.iter().map(move |a| (r - a).norm_sqr() / (s * s))
        })
        .collect();
    let cost = |i: usize, j: usize| table[i * cols + j];
    // Jonker–Volgenant style potentials; 1-based sentinel column 0.
    let inf = f64::INFINITY;
    let mut u = vec![0.0; rows + 1];
    let mut v = vec![0.0; cols + 1];
    let mut p = vec![0usize; cols + 1];
    let mut way = vec![0usize; cols + 1];
    for i in 1..=rows {
        p[0] = i;
        let mut j0 = 0usize;
        let mut minv = vec![inf; cols + 1];
        let mut used = vec![false; cols + 1];
        loop {
            used[j0] = true;
            let i0 = p[j0];
            let mut delta = inf;
            let mut j1 = 0usize;
            for j in 1..=cols {
                if !used[j] {
                    let cur = cost(i0 - 1, j - 1) - u[i0] - v[j];
                    if cur < minv[j] {
                        minv[j] = cur;
                        way[j] = j0;
                    }
                    if minv[j] < delta {
                        delta = minv[j];
                        j1 = j;
                    }
                }
            }
            if j1 == 0 {
                // Only reachable with non-finite costs; fall back to the identity order.
                return (0..rows).collect();
            }
            for j in 0..=cols {
                if used[j] {
                    u[p[j]] += delta;
                    v[j] -= delta;
                } else {
                    minv[j] -= delta;
                }
            }
            j0 = j1;
            if p[j0] == 0 {
                break;
            }
        }
        loop {
            let j1 = way[j0];
            p[j0] = p[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut order = vec![0usize; rows];
    for j in 1..=cols {
        if p[j] != 0 {
            order[p[j] - 1] = j - 1;
        }
    }
    order
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_pairs_and_reals_regardless_of_order() {
        let req = [Complex::new(-1.0, 1.0), Complex::new(-1.0, -1.0), Complex::new(-5.0, 0.0)];
        let ach = [Complex::new(-5.0001, 0.0), Complex::new(-1.0, -1.0001), Complex::new(-1.0, 0.9999)];
        assert_eq!(match_poles(&req, &ach), vec![2, 1, 0]);
    }

    #[test]
    fn optimal_not_greedy() {
        // Greedy would match 0 -> 0 (cost 0.01) and leave 1 -> 1 (cost 4); optimal swaps.
        let req = [Complex::new(0.0, 0.0), Complex::new(0.9, 0.0)];
        let ach = [Complex::new(0.1, 0.0), Complex::new(-0.5, 0.0)];
        assert_eq!(match_poles(&req, &ach), vec![1, 0]);
    }
}
