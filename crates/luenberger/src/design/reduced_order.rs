//! Reduced-order observers for the robot case `C = [I 0]`, `D = 0` (the measured states — joint
//! positions — first): only the `n − p` unmeasured states are estimated, the measured ones pass
//! through.
//!
//! With `x = [x1; x2]`, `y = x1` and the partition `A = [A11 A12; A21 A22]`, `B = [B1; B2]`, the
//! measured part's dynamics `x1[k+1] − A11 x1[k] − B1 u[k] = A12 x2[k]` act as a measurement of
//! `x2`. Luenberger's reduced-order observer (1971), in Gopinath's form (1971), runs
//! `z = x̂2 − G y` with
//!
//! `z[k+1] = F z + H y[k] + J u[k]`, `F = A22 − G A12`, `H = F G + A21 − G A11`, `J = B2 − G B1`,
//!
//! and its error `e2 = x2 − x̂2` obeys `e2[k+1] = (A22 − G A12) e2[k]` (continuous time:
//! `ė2 = (A22 − G A12) e2`). Choosing `G` is an observer design for the pair `(A22, A12)`, which
//! is observable exactly when `(A, C)` is (PBH). It is done by the full-order observer design
//! ([`observer_gain`]) on that pair, so the report is the same: placed poles matched to the
//! requested ones, the eigenvector condition number, warnings.

use crate::design::observer::observer_gain;
use crate::design::pole_placement::PlaceOptions;
use crate::design::{ObserverForm, PlacementReport};
use crate::error::{Error, Result};
use crate::model::StateSpace;
use crate::model::{ContinuousStateSpace, DiscreteStateSpace};
use nalgebra::{Complex, DMatrix};
use serde::{Deserialize, Serialize};

/// A reduced-order observer gain `G` ((n − p) x p) with the full model it was designed on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReducedObserverDesign {
    /// `G`: the error dynamics of the unmeasured states are `A22 − G A12`.
    #[serde(with = "crate::serde_rows::matrix")]
    pub gain: DMatrix<f64>,
    /// The full model (`C = [I 0]`, `D = 0`), with its operating point if any.
    pub model: StateSpace,
    /// How well the poles of `A22 − G A12` were placed.
    pub report: PlacementReport,
}

/// The matrices of the Gopinath form `z[k+1] = F z + H y + J u (+ c)`, `x̂2 = z + G y`.
#[derive(Debug, Clone, PartialEq)]
pub struct GopinathForm {
    /// `F = A22 − G A12`, the error dynamics.
    pub f: DMatrix<f64>,
    /// `H = F G + A21 − G A11`.
    pub h: DMatrix<f64>,
    /// `J = B2 − G B1`.
    pub j: DMatrix<f64>,
    /// `G`.
    pub g: DMatrix<f64>,
}

impl ReducedObserverDesign {
    /// Number of measured states `p` (the rows of C).
    pub fn measured(&self) -> usize {
        self.model.c().nrows()
    }

    /// `F`, `H`, `J`, `G` of the Gopinath form (see the module docs). In continuous time the same
    /// matrices give `ż = F z + H y + J u`.
    ///
    /// # Errors
    /// [`Error::InvalidArgument`] unless the model has `C = [I 0]`, `D = 0`; [`Error::Shape`] when
    /// the gain is not (n − p) x p (the fields are public, so a hand-built design is checked).
    pub fn gopinath_form(&self) -> Result<GopinathForm> {
        let p = measured_states(&self.model)?;
        let n = self.model.a().nrows();
        crate::validate::dims(
            "reduced observer gain",
            &self.gain,
            Some(n - p),
            Some(p),
            "unmeasured x measured states",
        )?;
        let (a11, a12, a21, a22) = blocks(self.model.a(), p);
        let b = self.model.b();
        let (b1, b2) = (b.rows(0, p).into_owned(), b.rows(p, n - p).into_owned());
        let g = &self.gain;
        let f = &a22 - g * &a12;
        let h = &f * g + &a21 - g * &a11;
        let j = &b2 - g * &b1;
        Ok(GopinathForm { f, h, j, g: g.clone() })
    }
}

/// Designs a reduced-order observer: `G` with `eig(A22 − G A12) = poles` (n − p poles, continuous
/// or discrete as the model is).
///
/// Sign convention: error dynamics `A22 − G A12` (the full-order `A − L C` of the pair
/// `(A22, A12)`), with `C = [I 0]`: the first p states are measured, in the model's order — for a
/// joint-space model `[q; q̇]` with encoders, p = joints and the velocities are estimated.
///
/// When to use: position-measured robots, where the full-order observer would also filter the
/// (already exact) positions; the reduced one estimates only the velocities, with n − p poles and
/// a smaller step. Prefer the full-order observer when positions are noisy, since here they pass
/// through unfiltered.
///
/// # Errors
/// * [`Error::InvalidArgument`] unless `C = [I_p 0]` exactly (a selection of the first p states)
///   with `p < n`, and `D = 0`;
/// * [`Error::PoleCount`] unless `poles.len() = n − p`;
/// * [`Error::UnobservableMode`] when a mode of `A22` that `A12` cannot see (an unobservable
///   mode of `(A, C)`) is not among the poles; [`Error::NotObservable`] when `A12 = 0` (no
///   unmeasured state is seen at all);
/// * everything [`observer_gain`] / [`crate::design::pole_placement::place`] returns for bad poles or
///   options.
///
/// # Examples
/// ```
/// use luenberger::design::reduced_order_observer;
/// use luenberger::{Complex, DiscreteStateSpace, StateSpace, PlaceOptions};
/// use nalgebra::dmatrix;
/// // Discrete double integrator, position measured: one pole for the velocity error.
/// let sys = DiscreteStateSpace::new(dmatrix![1.0, 0.1; 0.0, 1.0], dmatrix![0.005; 0.1], dmatrix![1.0, 0.0], None, 0.1)?;
/// let d = reduced_order_observer(&StateSpace::Discrete(sys), &[Complex::new(0.5, 0.0)], &PlaceOptions::default())?;
/// // A22 − G A12 = 1 − 0.1 g = 0.5.
/// assert!((d.gain[(0, 0)] - 5.0).abs() < 1e-12);
/// assert!(d.report.max_relative_pole_error < 1e-12);
/// # Ok::<(), luenberger::Error>(())
/// ```
///
/// # References
/// D. G. Luenberger, "An introduction to observers", IEEE TAC 16(6), 1971; B. Gopinath, "On the
/// control of linear multiple input-output systems", Bell Syst. Tech. J. 50(3), 1971.
pub fn reduced_order_observer(
    model: &StateSpace,
    poles: &[Complex<f64>],
    options: &PlaceOptions,
) -> Result<ReducedObserverDesign> {
    let p = measured_states(model)?;
    let n = model.a().nrows();
    let (_, a12, _, a22) = blocks(model.a(), p);
    let b2 = model.b().rows(p, n - p).into_owned();
    if a12.iter().all(|&v| v == 0.0) {
        // No unmeasured state reaches the measured ones: (A, C) sees only the p measured states.
        // (The dual placement would see a rank-0 input matrix and report that instead.)
        return Err(Error::NotObservable { rank: p, states: n, sigma_min: 0.0, tolerance: 0.0 });
    }
    // The pair (A22, A12) as a model of the same time domain, so the design's stability warnings
    // use the right region.
    let pair = match model {
        StateSpace::Continuous(_) => StateSpace::Continuous(ContinuousStateSpace::new(a22, b2, a12, None)?),
        StateSpace::Discrete(s) => StateSpace::Discrete(DiscreteStateSpace::new(a22, b2, a12, None, s.ts())?),
    };
    let design = observer_gain(&pair, poles, ObserverForm::Predictor, options)?;
    Ok(ReducedObserverDesign { gain: design.gain, model: model.clone(), report: design.report })
}

/// Checks `C = [I_p 0]` (exactly: it is a selection, not a measured quantity), `p < n` and
/// `D = 0`; returns p.
pub fn measured_states(model: &StateSpace) -> Result<usize> {
    let (c, d) = (model.c(), model.d());
    let (p, n) = (c.nrows(), c.ncols());
    let selection = (0..p).all(|i| (0..n).all(|j| c[(i, j)] == if i == j { 1.0 } else { 0.0 }));
    if !selection || p >= n {
        return Err(Error::InvalidArgument {
            what: "C",
            value: format!("{p}x{n} matrix"),
            reason: "a reduced-order observer needs C = [I 0] with fewer outputs than states (the measured \
                     states first); reorder the states so the measured ones come first"
                .to_string(),
        });
    }
    if d.iter().any(|&v| v != 0.0) {
        return Err(Error::InvalidArgument {
            what: "D",
            value: "non-zero".to_string(),
            reason: "a reduced-order observer needs D = 0 (y = x1)".to_string(),
        });
    }
    Ok(p)
}

/// `(A11, A12, A21, A22)` with A11 p x p.
fn blocks(a: &DMatrix<f64>, p: usize) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let n = a.nrows();
    let q = n - p;
    (
        a.view((0, 0), (p, p)).into_owned(),
        a.view((0, p), (p, q)).into_owned(),
        a.view((p, 0), (q, p)).into_owned(),
        a.view((p, p), (q, q)).into_owned(),
    )
}
