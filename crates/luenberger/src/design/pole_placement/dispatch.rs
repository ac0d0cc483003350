//! [`place`]: validation, the input basis, the method dispatch and the uncontrollable-mode check.

use super::poles::{canonical_poles, max_multiplicity};
use super::report::build_report;
use super::{ackermann, robust, schur, PlaceOptions, PlacementWarning};
use crate::design::{PlacementMethod, PlacementReport};
use crate::error::{Error, Result};
use crate::{linalg, validate};
use nalgebra::{Complex, DMatrix};

/// An orthonormal view of B: `B = U_r Σ_r V_rᵀ` (rank r) and a full orthonormal basis `W` whose
/// first r columns span range(B).
pub(crate) struct InputBasis {
    /// Numerical rank of B.
    pub rank: usize,
    /// `U_r` (n x r).
    pub u_r: DMatrix<f64>,
    /// `V_r Σ_r⁻¹` (m x r): `K = V_r Σ_r⁻¹ U_rᵀ (A − A_cl)` is the minimum-norm gain.
    pub v_sinv: DMatrix<f64>,
    /// Full orthonormal basis (n x n); columns `r..n` span the orthogonal complement of range(B).
    pub w: DMatrix<f64>,
}

impl InputBasis {
    pub(crate) fn new(b: &DMatrix<f64>, rank_tolerance: Option<f64>) -> Result<Self> {
        let n = b.nrows();
        let m = b.ncols();
        let (u, s, vt) = thin_svd(b)?;
        let (u, vt) = (&u, &vt);
        let smax = s.iter().copied().fold(0.0, f64::max);
        let tol = rank_tolerance.unwrap_or_else(|| linalg::default_rank_tolerance(n, m, smax));
        let keep: Vec<usize> = (0..s.len()).filter(|&i| s[i] > tol && s[i] > 0.0).collect();
        let rank = keep.len();
        let u_r = DMatrix::from_fn(n, rank, |i, j| u[(i, keep[j])]);
        let v_sinv = DMatrix::from_fn(m, rank, |i, j| vt[(keep[j], i)] / s[keep[j]]);
        let w = if rank == 0 {
            DMatrix::identity(n, n)
        } else {
            let qr = u_r.clone().qr();
            let mut qt = DMatrix::identity(n, n);
            qr.q_tr_mul(&mut qt);
            qt.transpose()
        };
        Ok(InputBasis { rank, u_r, v_sinv, w })
    }

    /// Minimum-norm `K` with `B K = U_r U_rᵀ (A − A_cl)`, i.e. `A − B K = A_cl` whenever
    /// `A − A_cl` lies in range(B).
    pub(crate) fn gain_for(&self, a: &DMatrix<f64>, a_cl: &DMatrix<f64>) -> DMatrix<f64> {
        &self.v_sinv * (self.u_r.transpose() * (a - a_cl))
    }
}

/// Thin SVD `M = U diag(s) Vᵀ` with descending `s`, returned as `(U, s, Vᵀ)`. Wide matrices are
/// decomposed through their transpose (nalgebra's vectors for wide inputs are not reliable).
pub(crate) fn thin_svd(mat: &DMatrix<f64>) -> Result<(DMatrix<f64>, Vec<f64>, DMatrix<f64>)> {
    let (r, c) = mat.shape();
    let bound = linalg::schur_iteration_bound(r.max(c));
    let fail = Error::NoConvergence { algorithm: "singular value decomposition", iterations: bound };
    let wide = c > r;
    let work = if wide { mat.transpose() } else { mat.clone() };
    let svd = linalg::svd("singular value decomposition", work, true, true)?;
    let (u, vt) = match (svd.u, svd.v_t) {
        (Some(u), Some(vt)) => (u, vt),
        _ => return Err(fail),
    };
    let s: Vec<f64> = svd.singular_values.iter().copied().collect();
    let mut order: Vec<usize> = (0..s.len()).collect();
    order.sort_by(|&i, &j| s[j].total_cmp(&s[i]));
    let (u, vt) = if wide { (vt.transpose(), u.transpose()) } else { (u, vt) };
    let u = DMatrix::from_fn(u.nrows(), order.len(), |i, k| u[(i, order[k])]);
    let vt = DMatrix::from_fn(order.len(), vt.ncols(), |k, j| vt[(order[k], j)]);
    let s = order.iter().map(|&k| s[k]).collect();
    Ok((u, s, vt))
}

/// What a method hands back to [`place`] before the common report is built.
pub(crate) struct MethodOutcome {
    pub gain: DMatrix<f64>,
    /// κ₂(X) when the method knows its eigenvector matrix (Robust); otherwise measured.
    pub eigenvector_condition: Option<f64>,
    pub iterations: usize,
    pub warnings: Vec<PlacementWarning>,
    /// Eigenvalues of A left in place (partial placement, or requested uncontrollable modes).
    pub kept: Vec<Complex<f64>>,
}

/// Places the eigenvalues of `A − B K` at `poles` and reports how well it went.
///
/// Convention: `u = −K x`, closed loop `A − B K`; `K` is `m x n`.
///
/// When to use: state-feedback design directly, or observer design through
/// [`crate::design::observer::observer_gain`] (duality). The default [`PlaceOptions`] (method `Auto`)
/// suits almost every problem: Robust minimizes the eigenvector condition number, Schur takes over
/// when a pole is repeated more than rank(B) times. Use `partial` with the Schur method to move
/// only the eigenvalues beyond a threshold.
///
/// The achieved poles are the eigenvalues of `A − B K` (bounded QR iteration), matched pairwise to
/// the requested ones by a minimum-cost assignment. `κ₂(X)` is computed from the eigenvector matrix
/// the Robust method constructs (unit columns); for the other methods from eigenvectors obtained by
/// back-substitution in the complex Schur form of `A − B K` (unit columns). MIMO gains are not
/// unique: compare poles, not entries.
///
/// # Errors
/// * [`Error::Shape`], [`Error::Empty`], [`Error::NonFinite`] for malformed `A` or `B`;
/// * [`Error::PoleCount`] unless `poles.len()` is n (or, with partial placement, the number of
///   eigenvalues outside the threshold);
/// * [`Error::NonFinitePole`], [`Error::UnpairedComplexPole`];
/// * [`Error::PoleMultiplicity`] when Robust is forced and a pole repeats more than rank(B) times;
/// * [`Error::UncontrollableMode`] when a mode B cannot move is not among the requested poles;
/// * [`Error::InvalidArgument`] for bad options, Ackermann with several inputs, or partial
///   placement with a method other than Schur;
/// * [`Error::NoConvergence`] if an inner eigenvalue/SVD iteration hits its bound;
///   [`Error::Singular`] if no invertible eigenvector matrix is found.
///
/// # Examples
/// ```
/// use luenberger::design::{place, PlaceOptions};
/// use luenberger::Complex;
/// use nalgebra::dmatrix;
/// // Double integrator, poles at -1 +- 1j.
/// let a = dmatrix![0.0, 1.0; 0.0, 0.0];
/// let b = dmatrix![0.0; 1.0];
/// let poles = [Complex::new(-1.0, 1.0), Complex::new(-1.0, -1.0)];
/// let (k, report) = place(&a, &b, &poles, &PlaceOptions::default())?;
/// assert!((k[(0, 0)] - 2.0).abs() < 1e-12 && (k[(0, 1)] - 2.0).abs() < 1e-12);
/// assert!(report.max_relative_pole_error < 1e-12);
/// # Ok::<(), luenberger::Error>(())
/// ```
///
/// # References
/// Kautsky, Nichols & Van Dooren (1985); Tits & Yang (1996); Varga (1981) — see the module docs.
pub fn place(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    poles: &[Complex<f64>],
    options: &PlaceOptions,
) -> Result<(DMatrix<f64>, PlacementReport)> {
    let n = validate::square("A", a)?;
    validate::finite("A", a)?;
    validate::non_empty("B", b)?;
    validate::dims("B", b, Some(n), None, "rows = states of A")?;
    validate::finite("B", b)?;
    options.check()?;
    validate::finite_poles(poles)?;
    let partial = options.partial;
    if partial.is_some() && !matches!(options.method, PlacementMethod::Schur) {
        return Err(Error::InvalidArgument {
            what: "partial",
            value: format!("{:?}", options.method),
            reason: "partial placement needs method Schur".to_string(),
        });
    }
    let expected = match partial {
        Some(p) => linalg::eigenvalues(a)?.into_iter().filter(|&l| !p.keeps(l)).count(),
        None => n,
    };
    if poles.len() != expected {
        return Err(Error::PoleCount { expected, actual: poles.len() });
    }
    let items = canonical_poles(poles)?;
    let basis = InputBasis::new(b, options.rank_tolerance)?;
    let (pole, mult) = max_multiplicity(&items, options.multiplicity_tolerance);
    let method = match options.method {
        PlacementMethod::Auto => {
            if mult > basis.rank.max(1) {
                PlacementMethod::Schur
            } else {
                PlacementMethod::Robust
            }
        }
        m => m,
    };
    if method == PlacementMethod::Robust && mult > basis.rank {
        return Err(Error::PoleMultiplicity {
            pole,
            multiplicity: mult,
            inputs: basis.rank,
            method: "the Robust method",
        });
    }
    let outcome = match method {
        PlacementMethod::Robust | PlacementMethod::Auto => robust::place_robust(a, &basis, &items, options),
        PlacementMethod::Schur => schur::place_schur(a, b, &items, options),
        PlacementMethod::Ackermann => ackermann::place_ackermann(a, b, &items),
        PlacementMethod::Riccati => {
            return Err(Error::InvalidArgument {
                what: "method",
                value: "riccati".to_string(),
                reason: "a Riccati gain is not a pole placement: use design::lqr or design::kalman"
                    .to_string(),
            })
        }
    };
    let outcome = match outcome {
        Ok(o) => o,
        Err(e @ (Error::Singular { .. } | Error::NoConvergence { .. })) => {
            check_uncontrollable(a, b, poles, options)?;
            return Err(e);
        }
        // A "mode" the pair does not have: the poles are beyond what rounding lets the method
        // place (issue 15 item 12, poles [−1e160, −1] on a double integrator).
        Err(Error::UncontrollableMode { .. }) if crate::analysis::uncontrollable_modes(a, b)?.is_empty() => {
            return Err(Error::PoleRange {
                largest: poles.iter().map(|p| p.norm()).fold(0.0, f64::max),
                model_scale: linalg::frobenius(a.iter()) + linalg::frobenius(b.iter()),
            });
        }
        Err(e) => return Err(e),
    };
    let report = build_report(a, b, basis.rank, poles, method, outcome.clone_meta(), &outcome.gain, options)?;
    if report.max_relative_pole_error > 1e-6 {
        // A missed pole is most often an uncontrollable mode; name it if so.
        check_uncontrollable(a, b, poles, options)?;
    }
    Ok((outcome.gain, report))
}

/// Fails with [`Error::UncontrollableMode`] at the first eigenvalue of A that the input cannot
/// move and that is not among the requested poles.
pub(crate) fn check_uncontrollable(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    poles: &[Complex<f64>],
    options: &PlaceOptions,
) -> Result<()> {
    let scale = linalg::frobenius(a.iter().chain(b.iter())).max(f64::MIN_POSITIVE);
    let at = a.transpose();
    let bt = b.transpose();
    let mut used = vec![false; poles.len()];
    // One Hessenberg reduction serves every mode (issue 16): O(n³) in all, not an SVD per mode.
    let form = linalg::pbh::PbhForm::new(&at, &bt)?;
    let eigenvalues = form.eigenvalues()?;
    let sigmas = form.sigma_mins(&eigenvalues);
    for (lambda, sigma) in eigenvalues.into_iter().zip(sigmas) {
        if sigma > options.controllability_tolerance * scale {
            continue;
        }
        let tol = options.multiplicity_tolerance.max(options.pole_tolerance) * lambda.norm().max(1.0);
        let hit = (0..poles.len()).find(|&i| !used[i] && (poles[i] - lambda).norm() <= tol.max(1e3 * sigma));
        match hit {
            Some(i) => used[i] = true,
            None => return Err(Error::UncontrollableMode { mode: lambda, sigma_min: sigma }),
        }
    }
    Ok(())
}
