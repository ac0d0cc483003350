//! Properties behind issue 15 item 5: rank verdicts do not depend on a diagonal state scaling,
//! and observability of (A, C) is controllability of (Aᵀ, Cᵀ) (duality).

use luenberger::analysis::{controllability, observability, AnalysisOptions};
use luenberger::{ContinuousStateSpace, DMatrix};
use proptest::prelude::*;

fn pair(n: usize, entries: &[f64], hidden: bool) -> (DMatrix<f64>, DMatrix<f64>) {
    let mut a = DMatrix::from_fn(n, n, |i, j| entries[i * n + j]);
    let mut c = DMatrix::from_fn(1, n, |_, j| 1.0 + entries[n * n + j].abs());
    if hidden {
        // The last state neither reaches the output nor feeds the others: a planted unobservable mode.
        for j in 0..n - 1 {
            a[(j, n - 1)] = 0.0;
        }
        a[(n - 1, n - 1)] = -3.0;
        c[(0, n - 1)] = 0.0;
    }
    (a, c)
}

fn verdict(a: &DMatrix<f64>, c: &DMatrix<f64>) -> (bool, usize) {
    let r = report(a, c);
    (r.holds, r.staircase_order)
}

fn report(a: &DMatrix<f64>, c: &DMatrix<f64>) -> luenberger::analysis::PairReport {
    let n = a.nrows();
    let s = ContinuousStateSpace::new(a.clone(), DMatrix::from_element(n, 1, 1.0), c.clone(), None).unwrap();
    observability(&s, &AnalysisOptions::default()).unwrap()
}

/// Scalings up to `2^±SPAN` leave the verdict alone: the analysis balances the pair (TB01ID
/// style, with the one-sided states of a planted hidden mode given a scale-free size, see
/// `analysis::balance`) and the staircase decides on A and C scaled to unit size. This property
/// was `#[ignore]`d with counterexamples before that (a clearly observable 2-state pair scaled by
/// `2^-27`: the balancing moved C to 7e-9, below the absolute tolerance; a 4-state pair scaled by
/// `[2^-3, 2^8, 2^8, 2^10]`; the regression file keeps a third). Checked with 4000 cases by hand.
const SPAN: i32 = 40;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn verdicts_are_invariant_under_diagonal_state_scaling(
        n in 2usize..5,
        entries in proptest::collection::vec(0.1f64..1.0, 30),
        signs in proptest::collection::vec(any::<bool>(), 30),
        exps in proptest::collection::vec(-40i32..40, 5),
        hidden in any::<bool>(),
    ) {
        // Entries bounded away from zero: no structural zeros for the balancing to stall on.
        let entries: Vec<f64> = entries.iter().zip(&signs).map(|(&x, &s)| if s { x } else { -x }).collect();
        let (a, c) = pair(n, &entries, hidden);
        let want = verdict(&a, &c);
        // Pairs whose unscaled verdict is clear: observable with every PBH singular value above
        // 1e-3 (relative), or the planted hidden mode and an observable rest. Near-degenerate pairs
        // (rank decisions within a few orders of the tolerance) are not claimed invariant: the
        // staircase tolerance is relative to max(‖A‖, ‖C‖, 1), a known limit (docs/reliability.md).
        let r = report(&a, &c);
        let clear = if hidden { want == (false, n - 1) } else { want.0 && r.min_mode_sigma > 1e-3 };
        prop_assume!(clear);
        let span = SPAN;
        let d: Vec<f64> = (0..n).map(|i| 2f64.powi(exps[i].clamp(-span, span))).collect();
        let a_s = DMatrix::from_fn(n, n, |i, j| a[(i, j)] * d[j] / d[i]);
        let c_s = DMatrix::from_fn(1, n, |i, j| c[(i, j)] * d[j]);
        prop_assert_eq!(verdict(&a_s, &c_s), want, "d = {:?}\nA = {}\nC = {}\nscaled: {:?}", d, a, c, report(&a_s, &c_s));
        if hidden {
            prop_assert!(!want.0);
        }
    }

    #[test]
    fn observability_is_the_dual_of_controllability(
        n in 1usize..5,
        entries in proptest::collection::vec(-1.0f64..1.0, 30),
        hidden in any::<bool>(),
    ) {
        let (a, c) = pair(n.max(2), &entries, hidden);
        let n = a.nrows();
        let obs = ContinuousStateSpace::new(a.clone(), DMatrix::from_element(n, 1, 1.0), c.clone(), None).unwrap();
        let dual = ContinuousStateSpace::new(a.transpose(), c.transpose(), DMatrix::from_element(1, n, 1.0), None).unwrap();
        let o = observability(&obs, &AnalysisOptions::default()).unwrap();
        let k = controllability(&dual, &AnalysisOptions::default()).unwrap();
        prop_assert_eq!((o.holds, o.staircase_order, o.matrix_rank.rank), (k.holds, k.staircase_order, k.matrix_rank.rank));
    }
}
