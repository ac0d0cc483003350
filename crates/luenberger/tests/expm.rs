//! Matrix exponential: hand-checkable closed forms, invariants, and golden data (mpmath 50-digit
//! references and scipy's answers, `tests/data/expm_cases.json`, from `tools/gen_discretize_fixtures.py`).

mod common;

use common::{fixture, mat, rel1};
use luenberger::discretize::{expm, expm_with_info};
use nalgebra::{dmatrix, DMatrix};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[test]
fn exponential_of_zero_is_identity() {
    let (e, info) = expm_with_info(&DMatrix::zeros(3, 3)).unwrap();
    assert_eq!(e, DMatrix::identity(3, 3));
    assert_eq!(info.squarings, 0);
}

#[test]
fn scalar_and_diagonal_match_exp() {
    let e = expm(&dmatrix![-0.3]).unwrap();
    assert!((e[(0, 0)] - (-0.3f64).exp()).abs() < 1e-16);
    let e = expm(&dmatrix![1.0, 0.0; 0.0, -2.0]).unwrap();
    assert!((e[(0, 0)] - 1f64.exp()).abs() < 4e-16 * 1f64.exp());
    assert!((e[(1, 1)] - (-2f64).exp()).abs() < 4e-16);
    assert_eq!(e[(0, 1)], 0.0);
}

#[test]
fn rotation_generator_gives_cos_and_sin() {
    let t = 0.7;
    let e = expm(&dmatrix![0.0, t; -t, 0.0]).unwrap();
    let r = dmatrix![t.cos(), t.sin(); -t.sin(), t.cos()];
    assert!((e - r).amax() < 2e-16);
}

#[test]
fn nilpotent_series_terminates() {
    // N³ = 0 for this strictly upper triangular N: e^N = I + N + N²/2.
    let n = dmatrix![0.0, 2.0, 3.0; 0.0, 0.0, 4.0; 0.0, 0.0, 0.0];
    let exact = DMatrix::identity(3, 3) + &n + &n * &n * 0.5;
    assert!((expm(&n).unwrap() - exact).amax() < 1e-14);
}

#[test]
fn every_pade_branch_is_exercised_and_accurate() {
    // Scaled versions of one matrix walk through the degree choices 3, 5, 7, 9, 13 and squarings.
    let base = dmatrix![0.1, 1.0, 0.0; -0.5, -0.2, 0.3; 0.0, 0.4, -0.1];
    let mut degrees = std::collections::BTreeSet::new();
    for &scale in &[1e-3, 0.1, 0.5, 1.5, 3.0, 20.0, 300.0] {
        let a = &base * scale;
        let (e, info) = expm_with_info(&a).unwrap();
        degrees.insert(info.pade_degree);
        // e^A e^{-A} = I is a cheap accuracy check that does not use a reference.
        let back = expm(&(-&a)).unwrap();
        let cond = e.norm() * back.norm();
        let resid = (&e * &back - DMatrix::identity(3, 3)).amax();
        assert!(resid < 1e-14 * cond, "scale {scale}: residual {resid:e}, cond {cond:e}");
    }
    assert_eq!(degrees.into_iter().collect::<Vec<_>>(), vec![3, 5, 7, 9, 13]);
}

#[test]
fn commuting_exponentials_multiply() {
    // e^{A s} e^{A t} = e^{A (s+t)} on random matrices.
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for n in [2usize, 5, 9] {
        let a = DMatrix::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0));
        let lhs = expm(&(&a * 0.3)).unwrap() * expm(&(&a * 0.9)).unwrap();
        let rhs = expm(&(&a * 1.2)).unwrap();
        assert!(rel1(&lhs, &rhs) < 1e-13, "n = {n}");
    }
}

#[test]
fn golden_cases_at_least_as_accurate_as_scipy() {
    let data = fixture("expm_cases.json");
    let cases = data["cases"].as_array().unwrap();
    assert!(cases.len() >= 15);
    let mut report = String::new();
    for case in cases {
        let name = case["name"].as_str().unwrap();
        let a = mat(&case["a"]);
        let reference = mat(&case["expm_reference"]);
        let scipy_err = case["scipy_rel_error_1norm"].as_f64().unwrap();
        let ours = rel1(&expm(&a).unwrap(), &reference);
        let nalgebra = rel1(&a.exp(), &reference);
        let cond = case["expm_cond_frobenius"].as_f64().unwrap();
        report.push_str(&format!(
            "{name:28} cond {cond:.1e} ours {ours:.2e} scipy {scipy_err:.2e} nalgebra {nalgebra:.2e}\n"
        ));
        // "Scipy's level": within a small factor of scipy's error, or within what the conditioning
        // of exp at A allows (no algorithm does better than cond * eps; below 1, roundoff of the
        // result itself sets the floor).
        let allowed = (10.0 * scipy_err).max(a.nrows() as f64 * cond.max(1.0) * f64::EPSILON);
        assert!(ours <= allowed, "{name}: our error {ours:e} > {allowed:e}\n{report}");
    }
    println!("{report}");
}

#[test]
fn published_mb05nd_values_to_printed_digits() {
    // SLICOT MB05ND example result, printed to 4 decimals (reference-cases T6.6).
    let a = DMatrix::from_row_slice(
        5,
        5,
        &[5., 4., 3., 2., 1., 1., 6., 0., 4., 3., 2., 0., 7., 6., 5., 1., 3., 1., 8., 7., 2., 5., 7., 1., 9.],
    );
    let printed = DMatrix::from_row_slice(
        5,
        5,
        &[
            1.8391, 0.9476, 0.7920, 0.8216, 0.7811, 0.3359, 2.2262, 0.4013, 1.0078, 1.0957, 0.6335, 0.6776,
            2.6933, 1.6155, 1.8502, 0.4804, 1.1561, 0.9110, 2.7461, 2.0854, 0.7105, 1.4244, 1.8835, 1.0966,
            3.4134,
        ],
    );
    let e = expm(&(a * 0.1)).unwrap();
    assert!((e - printed).amax() <= 0.5e-4 + 1e-12);
}

#[test]
fn overflow_is_an_error_not_inf() {
    let err = expm(&dmatrix![800.0, 0.0; 0.0, 1.0]).unwrap_err();
    assert!(matches!(err, luenberger::Error::Overflow { .. }), "{err}");
}
