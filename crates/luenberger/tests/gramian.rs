//! Lyapunov/Stein solvers and Gramians: python-control's published Gramians (statefbk_test.py,
//! reference-cases T3.2), residuals on random stable systems, and the unstable-system error.

use luenberger::analysis::*;
use luenberger::discretize::{discretize, Method};
use luenberger::{ContinuousStateSpace, DMatrix, Error};
use nalgebra::dmatrix;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn close(x: &DMatrix<f64>, r: &DMatrix<f64>, tol: f64) {
    assert!((x - r).amax() <= tol * r.amax(), "\n{x}\nvs\n{r}");
}

#[test]
fn python_control_gramians() {
    // control/tests/statefbk_test.py: A = [[1,-2],[3,-4]], discrete = c2d(sys, 0.2) (ZOH).
    let a = dmatrix![1.0, -2.0; 3.0, -4.0];
    let mimo = ContinuousStateSpace::new(
        a.clone(),
        dmatrix![5.0, 6.0; 7.0, 8.0],
        dmatrix![4.0, 5.0; 6.0, 7.0],
        None,
    )
    .unwrap();
    close(&controllability_gramian(&mimo).unwrap(), &dmatrix![18.5, 24.5; 24.5, 32.5], 1e-13);
    close(&observability_gramian(&mimo).unwrap(), &dmatrix![257.5, -94.5; -94.5, 56.5], 1e-13);
    let d = discretize(&mimo, 0.2, Method::Zoh).unwrap();
    // Published to 6 decimals.
    close(&controllability_gramian(&d).unwrap(), &dmatrix![3.666767, 4.853625; 4.853625, 6.435233], 2e-7);
    close(
        &observability_gramian(&d).unwrap(),
        &dmatrix![1305.369179, -440.046414; -440.046414, 333.034844],
        1e-9,
    );
    let siso = ContinuousStateSpace::new(a, dmatrix![5.0; 7.0], dmatrix![6.0, 8.0], None).unwrap();
    close(&controllability_gramian(&siso).unwrap(), &dmatrix![7.166667, 9.833333; 9.833333, 13.5], 1e-7);
    close(&observability_gramian(&siso).unwrap(), &dmatrix![198.0, -72.0; -72.0, 44.0], 1e-13);
    let d = discretize(&siso, 0.2, Method::Zoh).unwrap();
    close(&controllability_gramian(&d).unwrap(), &dmatrix![1.418978, 1.946180; 1.946180, 2.670758], 4e-7);
    close(
        &observability_gramian(&d).unwrap(),
        &dmatrix![1001.835511, -335.337663; -335.337663, 263.355793],
        1e-9,
    );
}

#[test]
fn residuals_are_small_on_random_stable_systems() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for trial in 0..20 {
        let n = rng.gen_range(1..12);
        let mut a = DMatrix::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0));
        // Shift to make it stable (continuous) with some complex pairs left.
        let ev = luenberger::analysis::eigenvalues(&a).unwrap();
        let shift = ev.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max) + 0.5;
        for i in 0..n {
            a[(i, i)] -= shift;
        }
        let g = DMatrix::from_fn(n, 2, |_, _| rng.gen_range(-1.0..1.0));
        let q = &g * g.transpose();
        let x = lyapunov(&a, &q).unwrap();
        let res = &a * &x + &x * a.transpose() + &q;
        let scale = a.norm() * x.norm() + q.norm();
        assert!(res.amax() < 1e-13 * scale, "trial {trial}: continuous residual {:e}", res.amax());
        // Discrete: scale A into the unit disk.
        let rho = luenberger::analysis::eigenvalues(&a).unwrap().iter().map(|l| l.norm()).fold(0.0, f64::max);
        let ad = &a * (0.95 / rho);
        let x = stein(&ad, &q).unwrap();
        let res = &ad * &x * ad.transpose() - &x + &q;
        let scale = x.norm() + q.norm();
        assert!(res.amax() < 1e-12 * scale, "trial {trial}: discrete residual {:e}", res.amax());
    }
}

#[test]
fn unstable_systems_are_rejected_with_the_offending_eigenvalue() {
    let err = lyapunov(&dmatrix![1.0, 0.0; 0.0, -1.0], &DMatrix::identity(2, 2)).unwrap_err();
    assert!(
        matches!(err, Error::Unstable { eigenvalue, .. } if (eigenvalue.re - 1.0).abs() < 1e-14),
        "{err}"
    );
    // python-control: tf([1], [1, -1], 0.5) is an unstable discrete system (pole at 1).
    let err = stein(&dmatrix![1.0], &dmatrix![1.0]).unwrap_err();
    assert!(matches!(err, Error::Unstable { .. }), "{err}");
}
