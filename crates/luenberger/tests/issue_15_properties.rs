//! Properties behind issue 15: rank verdicts do not depend on a diagonal state scaling (item 5),
//! observability of (A, C) is controllability of (Aᵀ, Cᵀ) (duality), `c2d` keeps its algebraic
//! invariants on random models, and the separation check holds on random controller + observer
//! designs (item 4). The runtime's fault policy is a property in
//! `crates/luenberger-runtime/tests/fault_policy.rs`.

use luenberger::analysis::{controllability, observability, AnalysisOptions};
use luenberger::{
    discretize, faster_poles, observer_gain, separation, state_feedback, Complex, ContinuousStateSpace,
    DMatrix, DiscreteStateSpace, Method, ObserverForm, PlaceOptions, StateSpace, TimeDomain,
};
use proptest::prelude::*;

/// Largest entry-wise difference of two matrices relative to `max(1, ‖a‖_max)`.
fn rel_diff(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    let scale = a.amax().max(b.amax()).max(1.0);
    (a - b).amax() / scale
}

fn random_system(n: usize, m: usize, p: usize, e: &[f64]) -> ContinuousStateSpace {
    let mut k = 0;
    let mut next = || {
        k += 1;
        e[(k - 1) % e.len()]
    };
    let a = DMatrix::from_fn(n, n, |_, _| next());
    let b = DMatrix::from_fn(n, m, |_, _| next());
    let c = DMatrix::from_fn(p, n, |_, _| next());
    let d = DMatrix::from_fn(p, m, |_, _| next());
    ContinuousStateSpace::new(a, b, c, Some(d)).unwrap()
}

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

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// c2d invariants on random models, every method: the sample time is the one asked for, C
    /// and D are kept where the method keeps them; ZOH composes (`Ad(2T) = Ad(T)²`, `Bd(2T) = (Ad(T) + I) Bd(T)`) and commutes
    /// with a change of state coordinates (`x = S z`, `S` diagonal); forward Euler is `I + A T`;
    /// Tustin satisfies `(I − A T/2) Ad = I + A T/2`; backward Euler `(I − A T) Ad = I`.
    #[test]
    fn c2d_invariants(
        n in 1usize..5,
        m in 1usize..3,
        p in 1usize..3,
        entries in proptest::collection::vec(-2.0f64..2.0, 40),
        exps in proptest::collection::vec(-6i32..6, 4),
        log_ts in -4.0f64..-0.5,
    ) {
        let sys = random_system(n, m, p, &entries);
        let ts = 10f64.powf(log_ts);
        let i = DMatrix::<f64>::identity(n, n);
        for method in [Method::Zoh, Method::Foh, Method::Tustin { prewarp: None }, Method::ForwardEuler, Method::BackwardEuler] {
            let d = discretize(&sys, ts, method).unwrap();
            prop_assert_eq!(d.ts(), ts);
            // ZOH and forward Euler keep C and D; FOH folds part of the input path into D;
            // Tustin and backward Euler change both (scipy's conventions).
            if matches!(method, Method::Zoh | Method::Foh | Method::ForwardEuler) {
                prop_assert_eq!(d.c(), sys.c());
            }
            if matches!(method, Method::Zoh | Method::ForwardEuler) {
                prop_assert_eq!(d.d(), sys.d());
            }
            let a = sys.a();
            let tol = 1e-10;
            match method {
                Method::ForwardEuler => prop_assert!(rel_diff(d.a(), &(&i + a * ts)) < tol),
                Method::BackwardEuler => prop_assert!(rel_diff(&((&i - a * ts) * d.a()), &i) < tol),
                Method::Tustin { .. } => prop_assert!(rel_diff(&((&i - a * (ts / 2.0)) * d.a()), &(&i + a * (ts / 2.0))) < tol),
                _ => {}
            }
        }
        let z1 = discretize(&sys, ts, Method::Zoh).unwrap();
        let z2 = discretize(&sys, 2.0 * ts, Method::Zoh).unwrap();
        prop_assert!(rel_diff(z2.a(), &(z1.a() * z1.a())) < 1e-10, "Ad(2T) = {}, Ad(T)² = {}", z2.a(), z1.a() * z1.a());
        prop_assert!(rel_diff(z2.b(), &((z1.a() + &i) * z1.b())) < 1e-10);
        let s: Vec<f64> = (0..n).map(|k| 2f64.powi(exps[k % exps.len()])).collect();
        let scaled = ContinuousStateSpace::new(
            DMatrix::from_fn(n, n, |r, c| sys.a()[(r, c)] * s[c] / s[r]),
            DMatrix::from_fn(n, m, |r, c| sys.b()[(r, c)] / s[r]),
            DMatrix::from_fn(p, n, |r, c| sys.c()[(r, c)] * s[c]),
            Some(sys.d().clone()),
        ).unwrap();
        let zs = discretize(&scaled, ts, Method::Zoh).unwrap();
        let back_a = DMatrix::from_fn(n, n, |r, c| zs.a()[(r, c)] * s[r] / s[c]);
        let back_b = DMatrix::from_fn(n, m, |r, c| zs.b()[(r, c)] * s[r]);
        prop_assert!(rel_diff(&back_a, z1.a()) < 1e-10, "{} vs {}", back_a, z1.a());
        prop_assert!(rel_diff(&back_b, z1.b()) < 1e-10, "{} vs {}", back_b, z1.b());
    }

    /// Separation on random designs: random controllable and observable models (continuous, or
    /// discretized), controller poles drawn in the stable region, observer poles three times
    /// faster; whenever both designs succeed the structure residual is at round-off and the
    /// verdict holds, in both observer forms of a discrete design.
    #[test]
    fn separation_holds_on_random_designs(
        n in 2usize..6,
        m in 1usize..3,
        p in 1usize..3,
        entries in proptest::collection::vec(-1.5f64..1.5, 60),
        re in proptest::collection::vec(0.3f64..3.0, 6),
        im in 0.1f64..2.0,
        discrete in any::<bool>(),
    ) {
        let (m, p) = (m.min(n), p.min(n));
        let sys = random_system(n, m, p, &entries);
        let mut poles: Vec<Complex<f64>> = vec![Complex::new(-re[0], im), Complex::new(-re[0], -im)];
        poles.extend((poles.len()..n).map(|k| Complex::new(-re[k], 0.0)));
        poles.truncate(n);
        if n % 2 == 1 && n < 2 {
            poles = vec![Complex::new(-re[0], 0.0)];
        }
        let (model, domain) = if discrete {
            let ts = 0.05;
            let d: DiscreteStateSpace = discretize(&sys, ts, Method::Zoh).unwrap();
            poles = poles.iter().map(|s| (s * ts).exp()).collect();
            (StateSpace::Discrete(d), TimeDomain::Discrete)
        } else {
            (StateSpace::Continuous(sys), TimeDomain::Continuous)
        };
        let obs_poles = faster_poles(&poles, 3.0, domain).unwrap();
        let o = PlaceOptions::default();
        let Ok(k) = state_feedback(&model, &poles, &o) else { return Ok(()) };
        let forms: &[ObserverForm] = if discrete { &[ObserverForm::Predictor, ObserverForm::Current] } else { &[ObserverForm::Predictor] };
        for &form in forms {
            let Ok(l) = observer_gain(&model, &obs_poles, form, &o) else { continue };
            let r = separation(&k, &l, 1e-9).unwrap();
            prop_assert!(r.structure_residual < 1e-12, "{form:?}: structure {:e}", r.structure_residual);
            prop_assert!(r.holds, "{form:?}: mismatch {:e}, allowed {:?}, κ {:?}", r.max_relative_mismatch, r.allowed, r.condition);
        }
    }
}
