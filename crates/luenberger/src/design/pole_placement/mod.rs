//! Pole placement: a gain `K` with `eig(A − B K)` equal to requested poles, and a report of how
//! well that worked.
//!
//! Sign convention: state feedback `u = −K x`, closed loop `A − B K`. Observer gains follow by
//! duality (see [`crate::design::observer`]).
//!
//! The methods ([`PlacementMethod`]):
//! * **Robust** ([`robust`]): eigenstructure assignment in the Kautsky–Nichols–Van Dooren /
//!   Tits–Yang family. The eigenvector of each pole is chosen inside its admissible subspace so that
//!   `|det X|` of the unit-column eigenvector matrix grows monotonically, which drives the condition
//!   number `κ₂(X)` down. Real poles and complex-conjugate pairs; each pole at most rank(B) times.
//! * **Schur** ([`schur`]): Varga's method on the ordered real Schur form. Places poles of any
//!   multiplicity and can leave eigenvalues beyond a stability threshold untouched.
//! * **Ackermann** ([`ackermann`]): single input, numerically poor; a test oracle.
//! * **Auto**: Robust unless a pole is requested more often than rank(B) (then Schur). Single
//!   input with distinct poles uses the Robust code path, which for `m = 1` is the direct
//!   (non-iterative) eigenvector construction, never Ackermann.
//!
//! # References
//! * J. Kautsky, N. K. Nichols, P. Van Dooren, "Robust pole assignment in linear state feedback",
//!   Int. J. Control 41(5), 1985.
//! * A. L. Tits, Y. Yang, "Globally convergent algorithms for robust pole assignment by state
//!   feedback", IEEE TAC 41(10), 1996.
//! * A. Varga, "A Schur method for pole assignment", IEEE TAC 26(2), 1981.

// Guards are written `!(x > t)` on purpose: a NaN must take the rejecting branch.

// Guards are written `!(x > t)` on purpose: a NaN must take the rejecting branch.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod ackermann;
mod dispatch;
mod options;
mod poles;
mod report;
pub mod robust;
pub mod schur;
mod status;

pub use self::dispatch::place;
pub use self::options::*;
pub use self::status::*;

pub(crate) use self::dispatch::{thin_svd, InputBasis, MethodOutcome};
pub(crate) use self::poles::*;
pub(crate) use crate::linalg::assignment::match_poles;
pub(crate) use crate::linalg::eigenvectors::eigenvector_condition;
pub(crate) use crate::model::TimeDomain;

#[cfg(test)]
mod tests {
    use super::report::pole_error;
    use super::*;
    use crate::design::PlacementMethod;
    use crate::error::Error;
    use crate::linalg::{self, assignment};
    use nalgebra::{Complex, DMatrix};

    #[test]
    fn conjugate_pairs_are_grouped_and_orphans_rejected() {
        let p = [Complex::new(-1.0, 2.0), Complex::new(-3.0, 0.0), Complex::new(-1.0, -2.0)];
        let items = canonical_poles(&p).unwrap();
        assert_eq!(items, vec![PoleItem::Real(-3.0), PoleItem::Pair(Complex::new(-1.0, 2.0))]);
        let bad = [Complex::new(-1.0, 2.0), Complex::new(-1.0, -2.5)];
        assert!(matches!(canonical_poles(&bad), Err(Error::UnpairedComplexPole { .. })));
    }

    #[test]
    fn method_names_parse() {
        assert_eq!("Robust".parse::<PlacementMethod>().unwrap(), PlacementMethod::Robust);
        assert_eq!("varga".parse::<PlacementMethod>().unwrap(), PlacementMethod::Schur);
        assert!(matches!("knv9".parse::<PlacementMethod>(), Err(Error::UnknownMethod { .. })));
    }

    #[test]
    fn cluster_error_is_the_polynomial_error() {
        let c = |re: f64, im: f64| Complex::new(re, im);
        // A Jordan-block-like split ±1e-8 around -2: eigenvalues off by 1e-8, polynomial by 1e-16.
        let req = [c(-2.0, 0.0), c(-2.0, 0.0), c(-5.0, 0.0)];
        let ach = [c(-2.0 + 1e-8, 0.0), c(-2.0 - 1e-8, 0.0), c(-5.0, 0.0)];
        assert!(pole_error(&req, &ach, 1e-8) < 1e-15);
        // A split as a complex pair is the same cluster polynomial up to the sign of d².
        let ach = [c(-2.0, 1e-8), c(-2.0, -1e-8), c(-5.0, 0.0)];
        assert!(pole_error(&req, &ach, 1e-8) < 1e-15);
        // A wrong cluster, (z + 2)(z + 2.1) against (z + 2)²: c₂ = 4.2 vs 4 → 0.2 / 2² (c₁: 0.1 / (2·2)).
        let ach = [c(-2.0, 0.0), c(-2.1, 0.0), c(-5.0, 0.0)];
        assert!((pole_error(&req, &ach, 1e-8) - 0.05).abs() < 1e-12);
        // A single pole keeps the plain relative error.
        let ach = [c(-2.0, 0.0), c(-2.0, 0.0), c(-5.5, 0.0)];
        assert!((pole_error(&req, &ach, 1e-8) - 0.1).abs() < 1e-12);
    }

    /// Every padded column length of the robust ascent (the unrolled kernels for 1..=4 chunks and
    /// the run-time-length path beyond n = 16), real and complex poles, two or more inputs (a
    /// single input leaves no freedom and runs no sweep): the poles of the returned `A − BK`,
    /// computed here by nalgebra's Schur form (not the report's own eigenvalue routine), match the
    /// requested ones to within what κ(X) allows.
    #[test]
    fn robust_placement_at_every_padded_length() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2026);
        let opts = PlaceOptions { method: PlacementMethod::Robust, ..PlaceOptions::default() };
        for n in 3..=21 {
            for m in [2, 3, n / 2].into_iter().filter(|&m| m >= 2 && m < n) {
                let a = DMatrix::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0));
                let b = DMatrix::from_fn(n, m, |_, _| rng.gen_range(-1.0..1.0));
                let mut poles: Vec<Complex<f64>> =
                    (0..n).map(|k| Complex::new(-1.0 - 0.25 * k as f64, 0.0)).collect();
                if n >= 4 && m >= 2 {
                    poles[0] = Complex::new(-0.5, 1.5);
                    poles[1] = Complex::new(-0.5, -1.5);
                }
                let (k, rep) = place(&a, &b, &poles, &opts).expect("places");
                let ev = linalg::eigenvalues(&(&a - &b * &k)).unwrap();
                let order = assignment::match_poles(&poles, &ev);
                let err =
                    (0..n).map(|i| (ev[order[i]] - poles[i]).norm() / poles[i].norm()).fold(0.0, f64::max);
                let kappa = rep.eigenvector_condition;
                // 1e-8 relative where κ(X) ≤ 1e4 (the bound for well-conditioned
                // problems), growing with κ(X) beyond (eigenvalue sensitivity is ≈ κ · eps‖A‖).
                let bound = 1e-12 * kappa.max(1e4);
                assert!(err < bound, "n = {n}, m = {m}: pole error {err:e}, kappa {kappa:e}");
                assert!(kappa.is_finite() && kappa >= 1.0, "n = {n}, m = {m}: kappa {kappa}");
            }
        }
    }

    #[test]
    fn input_basis_of_rank_deficient_b() {
        let b = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 4.0, 4.0]);
        let basis = InputBasis::new(&b, None).unwrap();
        assert_eq!(basis.rank, 1);
        let w = &basis.w;
        assert!((w.transpose() * w - DMatrix::identity(2, 2)).norm() < 1e-14);
    }
}
