//! Linear state-space models `ẋ = A x + B u, y = C x + D u` (continuous) and
//! `x[k+1] = A x[k] + B u[k], y[k] = C x[k] + D u[k]` (discrete), validated at construction.
//!
//! Continuous and discrete models are distinct types: a discrete model always carries its positive,
//! finite sample time, and nothing accepts one where the other is meant.
//!
//! Models obtained by linearization are in *deviation coordinates* around an [`OperatingPoint`]
//! `(x0, u0, y0)`: the model's `x` means `x_raw − x0`, `u` means `u_raw − u0`, `y` means
//! `y_raw − y0`. The operating point travels with the model (and through discretization) so that
//! the runtime can subtract and add it and users feed raw encoder readings and raw torques.

use crate::error::{Error, Result};
use crate::validate;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// The point a linear model was obtained around, in raw (physical) coordinates.
///
/// `drift` is the value of the state derivative (continuous) or of `x[k+1] − x0` (discrete) at the
/// point. It is zero at an equilibrium; a linearization at a non-equilibrium point keeps it so the
/// affine term is not lost: `ẋ_dev = A x_dev + B u_dev + drift`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OperatingPoint {
    /// State at the point (`x0`).
    #[serde(with = "crate::serde_rows::vector")]
    pub x: DVector<f64>,
    /// Input at the point (`u0`).
    #[serde(with = "crate::serde_rows::vector")]
    pub u: DVector<f64>,
    /// Output at the point (`y0`).
    #[serde(with = "crate::serde_rows::vector")]
    pub y: DVector<f64>,
    /// Affine term at the point; zero at an equilibrium.
    #[serde(with = "crate::serde_rows::vector")]
    pub drift: DVector<f64>,
}

impl OperatingPoint {
    /// An equilibrium point (`drift = 0`).
    pub fn equilibrium(x: DVector<f64>, u: DVector<f64>, y: DVector<f64>) -> Self {
        let drift = DVector::zeros(x.len());
        OperatingPoint { x, u, y, drift }
    }

    /// True when the drift is exactly zero.
    pub fn is_equilibrium(&self) -> bool {
        self.drift.iter().all(|&d| d == 0.0)
    }

    fn check(&self, nx: usize, nu: usize, ny: usize) -> Result<()> {
        let items: [(&'static str, &DVector<f64>, usize); 4] = [
            ("operating point x0", &self.x, nx),
            ("operating point u0", &self.u, nu),
            ("operating point y0", &self.y, ny),
            ("operating point drift", &self.drift, nx),
        ];
        for (what, v, n) in items {
            if v.len() != n {
                return Err(Error::Shape {
                    what,
                    expected: format!("{n}x1"),
                    actual_rows: v.len(),
                    actual_cols: 1,
                });
            }
            validate::finite_vector(what, v)?;
        }
        Ok(())
    }
}

/// A model given without `D` gets a zero `D` of `outputs × inputs` entries, allowed up to
/// `max(MIN_IMPLIED_D_LIMIT, IMPLIED_D_FACTOR × (entries of A, B and C))`: a `D` that many times
/// larger than everything given is a malformed model, not a request for gigabytes of zeros.
pub const MIN_IMPLIED_D_LIMIT: usize = 1 << 24;
/// See [`MIN_IMPLIED_D_LIMIT`].
pub const IMPLIED_D_FACTOR: usize = 16;

/// Shapes and finiteness of (A, B, C, D); returns D (zeros when not given, within the limit
/// above).
fn check_abcd(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: Option<DMatrix<f64>>,
) -> Result<DMatrix<f64>> {
    let n = validate::square("A", a)?;
    validate::finite("A", a)?;
    validate::non_empty("B", b)?;
    validate::dims("B", b, Some(n), None, "rows = states of A")?;
    validate::finite("B", b)?;
    validate::non_empty("C", c)?;
    validate::dims("C", c, None, Some(n), "columns = states of A")?;
    validate::finite("C", c)?;
    let Some(d) = d else {
        // Zeros need no check; allocated zeroed (calloc), so a large D costs no pass over it.
        let (p, m) = (c.nrows(), b.ncols());
        // p × m can be far larger than anything given (C of 10⁶ × 1 and B of 1 × 10⁶ ask for a
        // 10¹² zero D): refused before allocating instead of aborting on the allocation.
        let given = a.len() + b.len() + c.len();
        let size = (p as u128) * (m as u128);
        let limit = (MIN_IMPLIED_D_LIMIT as u128).max(IMPLIED_D_FACTOR as u128 * given as u128);
        if size > limit {
            return Err(Error::TooLarge {
                what: "the zero D of a model given without D",
                size,
                limit,
                unit: "matrix entries",
            });
        }
        return Ok(DMatrix::from_vec(p, m, vec![0.0; p * m]));
    };
    validate::dims("D", &d, Some(c.nrows()), Some(b.ncols()), "rows of C x columns of B")?;
    validate::finite("D", &d)?;
    Ok(d)
}

macro_rules! common_accessors {
    () => {
        /// State matrix A (n x n).
        pub fn a(&self) -> &DMatrix<f64> {
            &self.a
        }
        /// Input matrix B (n x m).
        pub fn b(&self) -> &DMatrix<f64> {
            &self.b
        }
        /// Output matrix C (p x n).
        pub fn c(&self) -> &DMatrix<f64> {
            &self.c
        }
        /// Feed-through matrix D (p x m); zeros unless given.
        pub fn d(&self) -> &DMatrix<f64> {
            &self.d
        }
        /// Number of states n.
        pub fn states(&self) -> usize {
            self.a.nrows()
        }
        /// Number of inputs m.
        pub fn inputs(&self) -> usize {
            self.b.ncols()
        }
        /// Number of outputs p.
        pub fn outputs(&self) -> usize {
            self.c.nrows()
        }
        /// Takes the model apart without copying: `(A, B, C, D, operating point)`, for callers
        /// that hand the matrices on (the Python binding gives them to numpy as they are).
        pub fn into_parts(
            self,
        ) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, Option<OperatingPoint>) {
            (self.a, self.b, self.c, self.d, self.operating_point)
        }
        /// The operating point the model was linearized around, if any.
        pub fn operating_point(&self) -> Option<&OperatingPoint> {
            self.operating_point.as_ref()
        }
        /// Attaches an operating point (deviation coordinates), checking its lengths and values.
        ///
        /// # Errors
        /// [`Error::Shape`] or [`Error::NonFinite`] for a point that does not fit the model.
        pub fn with_operating_point(mut self, op: OperatingPoint) -> Result<Self> {
            op.check(self.states(), self.inputs(), self.outputs())?;
            self.operating_point = Some(op);
            Ok(self)
        }
    };
}

/// A continuous-time model `ẋ = A x + B u, y = C x + D u`.
///
/// Constructed only through [`ContinuousStateSpace::new`], which validates shapes and values, so
/// every value of this type is a well-formed model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawContinuous")]
pub struct ContinuousStateSpace {
    #[serde(with = "crate::serde_rows::matrix")]
    a: DMatrix<f64>,
    #[serde(with = "crate::serde_rows::matrix")]
    b: DMatrix<f64>,
    #[serde(with = "crate::serde_rows::matrix")]
    c: DMatrix<f64>,
    #[serde(with = "crate::serde_rows::matrix")]
    d: DMatrix<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    operating_point: Option<OperatingPoint>,
}

impl ContinuousStateSpace {
    /// Builds a model; `d = None` means a zero feed-through.
    ///
    /// # Errors
    /// [`Error::Shape`] (A not square, B/C/D not matching A), [`Error::Empty`], [`Error::NonFinite`].
    ///
    /// # Examples
    /// ```
    /// use luenberger::ContinuousStateSpace;
    /// use nalgebra::dmatrix;
    /// let sys = ContinuousStateSpace::new(
    ///     dmatrix![0.0, 1.0; 0.0, -1.0],
    ///     dmatrix![0.0; 5.0],
    ///     dmatrix![1.0, 0.0],
    ///     None,
    /// )?;
    /// assert_eq!((sys.states(), sys.inputs(), sys.outputs()), (2, 1, 1));
    /// # Ok::<(), luenberger::Error>(())
    /// ```
    pub fn new(a: DMatrix<f64>, b: DMatrix<f64>, c: DMatrix<f64>, d: Option<DMatrix<f64>>) -> Result<Self> {
        let d = check_abcd(&a, &b, &c, d)?;
        Ok(ContinuousStateSpace { a, b, c, d, operating_point: None })
    }

    common_accessors!();
}

/// A discrete-time model `x[k+1] = A x[k] + B u[k], y[k] = C x[k] + D u[k]` with sample time `ts`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawDiscrete")]
pub struct DiscreteStateSpace {
    #[serde(with = "crate::serde_rows::matrix")]
    a: DMatrix<f64>,
    #[serde(with = "crate::serde_rows::matrix")]
    b: DMatrix<f64>,
    #[serde(with = "crate::serde_rows::matrix")]
    c: DMatrix<f64>,
    #[serde(with = "crate::serde_rows::matrix")]
    d: DMatrix<f64>,
    ts: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    operating_point: Option<OperatingPoint>,
}

impl DiscreteStateSpace {
    /// Builds a model with sample time `ts` (seconds); `d = None` means a zero feed-through.
    ///
    /// # Errors
    /// As [`ContinuousStateSpace::new`], plus [`Error::SampleTime`] unless `ts` is positive and finite.
    pub fn new(
        a: DMatrix<f64>,
        b: DMatrix<f64>,
        c: DMatrix<f64>,
        d: Option<DMatrix<f64>>,
        ts: f64,
    ) -> Result<Self> {
        let d = check_abcd(&a, &b, &c, d)?;
        let ts = validate::sample_time(ts)?;
        Ok(DiscreteStateSpace { a, b, c, d, ts, operating_point: None })
    }

    /// Sample time in seconds (positive, finite).
    pub fn ts(&self) -> f64 {
        self.ts
    }

    common_accessors!();
}

#[derive(Deserialize)]
struct RawContinuous {
    #[serde(with = "crate::serde_rows::matrix")]
    a: DMatrix<f64>,
    #[serde(with = "crate::serde_rows::matrix")]
    b: DMatrix<f64>,
    #[serde(with = "crate::serde_rows::matrix")]
    c: DMatrix<f64>,
    #[serde(default, deserialize_with = "opt_matrix")]
    d: Option<DMatrix<f64>>,
    #[serde(default)]
    operating_point: Option<OperatingPoint>,
}

#[derive(Deserialize)]
struct RawDiscrete {
    #[serde(with = "crate::serde_rows::matrix")]
    a: DMatrix<f64>,
    #[serde(with = "crate::serde_rows::matrix")]
    b: DMatrix<f64>,
    #[serde(with = "crate::serde_rows::matrix")]
    c: DMatrix<f64>,
    #[serde(default, deserialize_with = "opt_matrix")]
    d: Option<DMatrix<f64>>,
    ts: f64,
    #[serde(default)]
    operating_point: Option<OperatingPoint>,
}

fn opt_matrix<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> core::result::Result<Option<DMatrix<f64>>, D::Error> {
    crate::serde_rows::matrix::deserialize(d).map(Some)
}

impl TryFrom<RawContinuous> for ContinuousStateSpace {
    type Error = Error;
    fn try_from(r: RawContinuous) -> Result<Self> {
        let sys = ContinuousStateSpace::new(r.a, r.b, r.c, r.d)?;
        match r.operating_point {
            Some(op) => sys.with_operating_point(op),
            None => Ok(sys),
        }
    }
}

impl TryFrom<RawDiscrete> for DiscreteStateSpace {
    type Error = Error;
    fn try_from(r: RawDiscrete) -> Result<Self> {
        let sys = DiscreteStateSpace::new(r.a, r.b, r.c, r.d, r.ts)?;
        match r.operating_point {
            Some(op) => sys.with_operating_point(op),
            None => Ok(sys),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    #[test]
    fn feedthrough_defaults_to_zero() {
        let sys = ContinuousStateSpace::new(dmatrix![1.0], dmatrix![2.0, 3.0], dmatrix![4.0], None).unwrap();
        assert_eq!(sys.d(), &DMatrix::zeros(1, 2));
    }

    #[test]
    fn json_round_trip_keeps_the_model() {
        let sys = DiscreteStateSpace::new(
            dmatrix![1.0, 0.1; 0.0, 1.0],
            dmatrix![0.0; 0.1],
            dmatrix![1.0, 0.0],
            None,
            0.1,
        )
        .unwrap();
        let text = serde_json::to_string(&sys).unwrap();
        let back: DiscreteStateSpace = serde_json::from_str(&text).unwrap();
        assert_eq!(back, sys);
    }

    #[test]
    fn deserialization_validates() {
        let text = r#"{"a": [[1.0, 2.0]], "b": [[1.0]], "c": [[1.0, 0.0]], "ts": 0.1}"#;
        let err = serde_json::from_str::<DiscreteStateSpace>(text).unwrap_err().to_string();
        assert!(err.contains("matrix A has shape 1x2"), "{err}");
    }
}
