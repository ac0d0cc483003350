//! Observability/controllability: hand cases (python-control statefbk_test, the lesson), published
//! staircase results (SLICOT AB01ND/AB01OD examples), and invariants on random systems (duality,
//! planted unobservable modes, orthogonality of the staircase transformation).

use luenberger::analysis::*;
use luenberger::discretize::{discretize, Method};
use luenberger::{Complex, ContinuousStateSpace, DMatrix, StateSpace, TimeDomain};
use nalgebra::dmatrix;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[test]
fn python_control_hand_cases() {
    // python-control control/tests/statefbk_test.py (reference-cases T3.1).
    let a = dmatrix![1.0, 2.0; 3.0, 4.0];
    assert_eq!(ctrb(&a, &dmatrix![5.0; 7.0]).unwrap(), dmatrix![5.0, 19.0; 7.0, 43.0]);
    assert_eq!(
        ctrb(&a, &dmatrix![5.0, 6.0; 7.0, 8.0]).unwrap(),
        dmatrix![5.0, 6.0, 19.0, 22.0; 7.0, 8.0, 43.0, 50.0]
    );
    assert_eq!(obsv(&a, &dmatrix![5.0, 7.0]).unwrap(), dmatrix![5.0, 7.0; 26.0, 38.0]);
    assert_eq!(
        obsv(&a, &dmatrix![5.0, 6.0; 7.0, 8.0]).unwrap(),
        dmatrix![5.0, 6.0; 7.0, 8.0; 23.0, 34.0; 31.0, 46.0]
    );
}

#[test]
fn duality_on_the_python_control_case_and_random_systems() {
    let a = dmatrix![1.2, -2.3; 3.4, -4.5];
    let b = dmatrix![5.8, 6.9; 8.0, 9.1];
    assert_eq!(ctrb(&a, &b).unwrap(), obsv(&a.transpose(), &b.transpose()).unwrap().transpose());
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for _ in 0..20 {
        let n = rng.gen_range(1..8);
        let m = rng.gen_range(1..4);
        let a = DMatrix::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0));
        let b = DMatrix::from_fn(n, m, |_, _| rng.gen_range(-1.0..1.0));
        let lhs = ctrb(&a, &b).unwrap();
        let rhs = obsv(&a.transpose(), &b.transpose()).unwrap().transpose();
        assert!((lhs - rhs).amax() == 0.0);
        let sys = ContinuousStateSpace::new(a.clone(), b.clone(), b.transpose(), None).unwrap();
        let rc = controllability(&sys, &AnalysisOptions::default()).unwrap();
        let dual = ContinuousStateSpace::new(a.transpose(), b.clone(), b.transpose(), None).unwrap();
        let ro = observability(&dual, &AnalysisOptions::default()).unwrap();
        assert_eq!(rc.matrix_rank.rank, ro.matrix_rank.rank);
        assert_eq!(rc.staircase_order, ro.staircase_order);
    }
}

#[test]
fn lesson_joint_models_are_observable_with_reported_margins() {
    // Lesson section 4: O = I for one joint; Problem 5: [C; CA] = I for n joints.
    let joint = ContinuousStateSpace::new(
        dmatrix![0.0, 1.0; 0.0, -1.0],
        dmatrix![0.0; 5.0],
        dmatrix![1.0, 0.0],
        None,
    )
    .unwrap();
    assert_eq!(obsv(joint.a(), joint.c()).unwrap(), DMatrix::identity(2, 2));
    let r = observability(&joint, &AnalysisOptions::default()).unwrap();
    assert!(r.holds && r.weakly_holds && r.warnings.is_empty(), "{r:?}");
    assert_eq!(r.matrix_rank.singular_values, vec![1.0, 1.0]);
    assert_eq!(r.modes.len(), 2);
    assert!(r.modes.iter().all(|m| m.verdict == ModeVerdict::Retained && m.sigma_min > 0.3));
    // The discretized model keeps the property.
    let d = discretize(&joint, 1e-3, Method::Zoh).unwrap();
    let rd = observability(&StateSpace::Discrete(d), &AnalysisOptions::default()).unwrap();
    assert!(rd.holds && rd.domain == TimeDomain::Discrete);
}

#[test]
fn velocity_only_measurement_loses_the_position_mode() {
    // Measuring q̇ only: the integrator mode (λ = 0) is unobservable and not asymptotically stable,
    // so the pair is not detectable; the offending mode is listed.
    let sys = ContinuousStateSpace::new(
        dmatrix![0.0, 1.0; 0.0, -1.0],
        dmatrix![0.0; 5.0],
        dmatrix![0.0, 1.0],
        None,
    )
    .unwrap();
    let r = observability(&sys, &AnalysisOptions::default()).unwrap();
    assert!(!r.holds && !r.weakly_holds);
    assert_eq!(r.matrix_rank.rank, 1);
    assert_eq!(r.staircase_order, 1);
    assert_eq!(r.offending_modes.len(), 1);
    assert!(r.offending_modes[0].norm() < 1e-12);
    let lost: Vec<_> = r.lost_modes().collect();
    assert_eq!(lost.len(), 1);
    assert!(lost[0].eigenvalue.norm() < 1e-12 && !lost[0].stable);
}

#[test]
fn slicot_ab01nd_staircase_example() {
    // SLICOT AB01ND example (reference-cases T6.4): controllable order 2, hidden mode -2.
    let a = dmatrix![-1.0, 0.0, 0.0; -2.0, -2.0, -2.0; -1.0, 0.0, -3.0];
    let b = dmatrix![1.0, 0.0; 0.0, 2.0; 0.0, 1.0];
    let s = staircase_controllability(&a, &b, None).unwrap();
    assert_eq!(s.order, 2);
    // Z orthogonal, Zᵀ A Z has a zero lower-left block, Zᵀ B a zero last row.
    assert!((s.z.transpose() * &s.z - DMatrix::identity(3, 3)).amax() < 1e-14);
    assert!((s.z.transpose() * &a * &s.z - &s.a).amax() < 1e-14);
    assert!(s.a.view((2, 0), (1, 2)).amax() == 0.0 && s.io.row(2).amax() == 0.0);
    assert!((s.a[(2, 2)] + 2.0).abs() < 1e-14);
    // The published Acont has eigenvalues {-3, -1} (triangular, printed to 4 decimals).
    let mut ev = luenberger::analysis::eigenvalues(&s.a.view((0, 0), (2, 2)).into_owned()).unwrap();
    ev.sort_by(|x, y| x.re.total_cmp(&y.re));
    assert!(
        (ev[0] - Complex::new(-3.0, 0.0)).norm() < 1e-13 && (ev[1] - Complex::new(-1.0, 0.0)).norm() < 1e-13
    );
    assert_eq!(uncontrollable_modes(&a, &b).unwrap().len(), 1);
    assert!(!is_controllable(&a, &b).unwrap());
    // Dual use: (Aᵀ, Bᵀ) is unobservable but detectable, hidden mode -2 (σ_min ~ 1e-16 vs 0.74).
    let sys = ContinuousStateSpace::new(a.transpose(), b.clone(), b.transpose(), None).unwrap();
    let r = observability(&sys, &AnalysisOptions::default()).unwrap();
    assert!(!r.holds && r.weakly_holds);
    assert_eq!(r.hidden_modes.len(), 1);
    assert!((r.hidden_modes[0] + 2.0).norm() < 1e-13);
    let lost: Vec<_> = r.lost_modes().collect();
    assert_eq!(lost.len(), 1);
    assert!((lost[0].eigenvalue + 2.0).norm() < 1e-12 && lost[0].sigma_min < 1e-14);
    let others = r
        .modes
        .iter()
        .filter(|m| m.verdict == ModeVerdict::Retained)
        .map(|m| m.sigma_min)
        .fold(f64::INFINITY, f64::min);
    assert!(others > 0.5);
    // With a margin of 2.5 the hidden mode at -2 no longer counts as stable enough.
    let strict = AnalysisOptions { stability_margin: 2.5, ..Default::default() };
    let r = observability(&sys, &strict).unwrap();
    assert!(!r.weakly_holds && r.offending_modes.len() == 1);
}

#[test]
fn slicot_ab01od_staircase_block_sizes() {
    // SLICOT AB01OD example (reference-cases T6.5): A read column-wise, stairs of sizes 2, 2, 1.
    let cols = [
        17., 24., 1., 8., 15., 23., 5., 7., 14., 16., 4., 6., 13., 20., 22., 10., 12., 19., 21., 3., 11.,
        18., 25., 2., 9.,
    ];
    let a = DMatrix::from_column_slice(5, 5, &cols);
    let b = dmatrix![-1.0, -4.0; 4.0, 9.0; -9.0, -16.0; 16.0, 25.0; -25.0, -36.0];
    let s = staircase_controllability(&a, &b, None).unwrap();
    assert_eq!(s.block_sizes, vec![2, 2, 1]);
    assert_eq!(s.order, 5);
    // The transformed B has a single non-zero 2x2 block at the top; published |entries| 31.1199,
    // 47.6865, 3.2480 (an orthogonal transformation is unique up to signs/rotations in the block,
    // so compare the invariant singular values of that block instead).
    let top = s.io.rows(0, 2).into_owned();
    let sv = luenberger::analysis::singular_values(&top).unwrap();
    let published = luenberger::analysis::singular_values(&dmatrix![31.1199, 47.6865; 3.2480, 0.0]).unwrap();
    assert!(
        (sv[0] - published[0]).abs() < 1e-3 && (sv[1] - published[1]).abs() < 1e-3,
        "{sv:?} vs {published:?}"
    );
    assert!(s.io.rows(2, 3).amax() == 0.0);
}

/// A pair with planted unobservable modes: `T = [[T_o, 0], [T_21, diag(planted)]]` (entries
/// uniform in ±`scale`), `C = [C_o, 0]` (±1), and the same pair after a random orthogonal
/// similarity `Q`. Returns `(T, C, Q T Qᵀ, C Qᵀ)`.
fn planted_pair(
    rng: &mut ChaCha8Rng,
    no: usize,
    p: usize,
    planted: &[f64],
    scale: f64,
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let nu = planted.len();
    let n = no + nu;
    let mut t = DMatrix::<f64>::zeros(n, n);
    for i in 0..n {
        for j in 0..n {
            if !(i < no && j >= no) {
                t[(i, j)] = rng.gen_range(-1.0..1.0) * scale;
            }
        }
    }
    let mut au = DMatrix::<f64>::zeros(nu, nu);
    for (k, &l) in planted.iter().enumerate() {
        au[(k, k)] = l;
    }
    t.view_mut((no, no), (nu, nu)).copy_from(&au);
    let mut c = DMatrix::<f64>::zeros(p, n);
    for i in 0..p {
        for j in 0..no {
            c[(i, j)] = rng.gen_range(-1.0..1.0);
        }
    }
    let q = DMatrix::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0)).qr().q();
    let (a, cq) = (&q * &t * q.transpose(), &c * q.transpose());
    (t, c, a, cq)
}

/// Few outputs and hidden modes larger than the visible part: the staircase's rank decisions
/// amplify the rounding-level coupling of the hidden part at every step (about |λ| over the
/// step's singular values) until it passes the tolerance, and the staircase calls the pair
/// observable (order 20 here). PBH finds the three planted modes at the rounding level; it bounds
/// the distance to an unobservable pair, so its verdict is used: not observable, not detectable
/// (2.5 is unstable), and the disagreement is reported.
#[test]
fn pbh_lost_modes_overrule_a_staircase_that_missed_them() {
    let (no, nu, p) = (17, 3, 2);
    let n = no + nu;
    let planted = [-3.0, -4.0, 2.5];
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let (t, c0, a, c) = planted_pair(&mut rng, no, p, &planted, 1.0 / (n as f64).sqrt());
    // Unrotated, the staircase finds the hidden part exactly.
    assert_eq!(staircase_observability(&t, &c0, None).unwrap().order, no);
    let sys =
        ContinuousStateSpace::new(a.clone(), DMatrix::from_element(n, 1, 1.0), c.clone(), None).unwrap();
    let r = observability(&sys, &AnalysisOptions::default()).unwrap();
    // The case this test is about: the staircase misses the hidden part.
    assert!(r.staircase_order > no, "{r:?}");
    for &l in &planted {
        let mode = r.modes.iter().find(|m| (m.eigenvalue - Complex::new(l, 0.0)).norm() < 1e-8).unwrap();
        assert_eq!(mode.verdict, ModeVerdict::Lost, "{mode:?}");
        assert!(mode.sigma_min < 1e-12, "{mode:?}");
    }
    assert!(!r.holds && !r.weakly_holds, "{r:?}");
    assert_eq!(r.offending_modes.len(), 1, "{:?}", r.offending_modes);
    assert!((r.offending_modes[0] - Complex::new(2.5, 0.0)).norm() < 1e-8);
    assert_eq!(r.status, AnalysisStatus::Ambiguous);
    let w = r.warnings.iter().find(|w| matches!(w, AnalysisWarning::PbhDisagreement { .. })).unwrap();
    assert!(w.to_string().contains("the PBH verdict is used"), "{w}");
    // The dual: controllability of (Aᵀ, Cᵀ) says the same.
    let dual =
        ContinuousStateSpace::new(a.transpose(), c.transpose(), DMatrix::from_element(1, n, 1.0), None)
            .unwrap();
    let r = controllability(&dual, &AnalysisOptions::default()).unwrap();
    assert!(!r.holds && !r.weakly_holds, "{r:?}");
    assert_eq!(r.offending_modes.len(), 1, "{:?}", r.offending_modes);
}

#[test]
fn planted_unobservable_modes_are_found_and_classified() {
    // Build (A, C) = similarity of [[Ao, 0], [A21, Au]], [Co, 0]: the modes of Au are unobservable.
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    for trial in 0..15 {
        let no = rng.gen_range(1..5);
        let nu = rng.gen_range(1..3);
        let n = no + nu;
        let p = rng.gen_range(1..3);
        // Plant distinct real hidden eigenvalues (stable or not), well away from the others.
        let planted: Vec<f64> =
            (0..nu).map(|k| if trial % 2 == 0 { -3.0 - k as f64 } else { 2.5 + k as f64 }).collect();
        let (_, _, a, c) = planted_pair(&mut rng, no, p, &planted, 1.0);
        let sys = ContinuousStateSpace::new(a, DMatrix::from_element(n, 1, 1.0), c, None).unwrap();
        let r = observability(&sys, &AnalysisOptions::default()).unwrap();
        assert!(
            r.staircase_order <= no,
            "trial {trial}: no {no} nu {nu} p {p} order {} blocks {:?} tol {:e}\n{}",
            r.staircase_order,
            staircase_observability(sys.a(), sys.c(), None).unwrap().block_sizes,
            staircase_observability(sys.a(), sys.c(), None).unwrap().tolerance,
            staircase_observability(sys.a(), sys.c(), None).unwrap().a
        );
        for &lam in &planted {
            let hit = r.hidden_modes.iter().any(|h| (h - Complex::new(lam, 0.0)).norm() < 1e-8);
            assert!(hit, "trial {trial}: planted {lam} not among hidden {:?}", r.hidden_modes);
            let mode =
                r.modes.iter().find(|m| (m.eigenvalue - Complex::new(lam, 0.0)).norm() < 1e-8).unwrap();
            assert_eq!(mode.verdict, ModeVerdict::Lost, "trial {trial}: {mode:?}");
        }
        assert_eq!(r.weakly_holds, trial % 2 == 0, "trial {trial}");
        assert!(!r.holds);
    }
}

#[test]
fn observability_staircase_has_the_dual_form() {
    let a = dmatrix![-1.0, 0.0, 0.0; -2.0, -2.0, -2.0; -1.0, 0.0, -3.0].transpose();
    let c = dmatrix![1.0, 0.0; 0.0, 2.0; 0.0, 1.0].transpose();
    let s = staircase_observability(&a, &c, None).unwrap();
    assert_eq!(s.order, 2);
    assert!((s.z.transpose() * &a * &s.z - &s.a).amax() < 1e-14);
    assert!((&c * &s.z - &s.io).amax() < 1e-14);
    // [[Ao, 0], [A21, Au]] and C Z = [Co, 0].
    assert!(s.a.view((0, 2), (2, 1)).amax() == 0.0);
    assert!(s.io.column(2).amax() == 0.0);
    assert!(is_observable(&a, &(&c * 1.0)).is_ok_and(|o| !o));
}

#[test]
fn rank_report_uses_and_reports_the_tolerance() {
    let m = dmatrix![1.0, 0.0; 0.0, 1e-10];
    let r = rank_report(&m, 2, None).unwrap();
    assert_eq!(r.rank, 2);
    assert!((r.tolerance - 2.0 * f64::EPSILON).abs() < 1e-30);
    assert_eq!(r.sigma_min, 1e-10);
    let loose = rank_report(&m, 2, Some(1e-8)).unwrap();
    assert_eq!((loose.rank, loose.full_rank, loose.tolerance), (1, false, 1e-8));
}
