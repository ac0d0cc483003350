//! `const fn` constructors, one set per scalar type: stable Rust cannot do arithmetic through
//! traits in a generic `const fn`, and generated code wants its observer in a `const` item.
//!
//! All products (`Ad − L C`, `Bd − L D`, `I − M C`, `M D`, the reduced-order matrices) are formed
//! here, once, in the observer's own precision. For an `f32` observer whose products should be
//! formed in `f64`, build the `f64` one and [`cast`](crate::Observer::cast) it.

use crate::controller::{InputLimits, ObserverController};

use crate::error::RuntimeError;
use crate::fault::Health;
use crate::observer::{LinearModel, Observer, ObserverForm, OperatingPoint};
use crate::reduced::ReducedObserver;

/// Returns early with `RuntimeError::NonFinite` at the first bad entry of a matrix.
macro_rules! check_matrix {
    ($helpers:ident, $m:expr, $what:expr) => {
        if let Some((row, col)) = $helpers::bad_matrix($m) {
            return Err(RuntimeError::NonFinite { what: $what, row, col });
        }
    };
}

/// Returns early with `RuntimeError::NonFinite` at the first bad entry of a vector.
macro_rules! check_vector {
    ($helpers:ident, $v:expr, $what:expr) => {
        if let Some(row) = $helpers::bad_vector($v) {
            return Err(RuntimeError::NonFinite { what: $what, row, col: 0 });
        }
    };
}

macro_rules! constructors {
    ($t:ty, $helpers:ident) => {
        mod $helpers {
            pub(crate) const fn bad_matrix<const R: usize, const C: usize>(
                m: &[[$t; C]; R],
            ) -> Option<(usize, usize)> {
                let mut i = 0;
                while i < R {
                    let mut j = 0;
                    while j < C {
                        if !m[i][j].is_finite() {
                            return Some((i, j));
                        }
                        j += 1;
                    }
                    i += 1;
                }
                None
            }

            pub(crate) const fn bad_vector<const N: usize>(v: &[$t; N]) -> Option<usize> {
                let mut i = 0;
                while i < N {
                    if !v[i].is_finite() {
                        return Some(i);
                    }
                    i += 1;
                }
                None
            }

            /// Row-major R x C literal to column-major storage.
            pub(crate) const fn columns<const R: usize, const C: usize>(m: &[[$t; C]; R]) -> [[$t; R]; C] {
                let mut out = [[0.0; R]; C];
                let mut i = 0;
                while i < R {
                    let mut j = 0;
                    while j < C {
                        out[j][i] = m[i][j];
                        j += 1;
                    }
                    i += 1;
                }
                out
            }
        }

        impl<const NX: usize, const NU: usize, const NY: usize> Observer<$t, NX, NU, NY> {
            /// Builds an observer from a discrete model (deviation coordinates), its gain (`L` for
            /// [`ObserverForm::Predictor`], `M` for [`ObserverForm::Current`], NX x NY, row-major) and the operating
            /// point. The estimate starts at `x0` (zero deviation).
            ///
            /// Sizes are checked by the types; values are checked here. `C` and `D` are only needed
            /// to form the products and are not stored.
            ///
            /// # Errors
            /// [`RuntimeError::NonFinite`] naming the first NaN or infinite entry.
            ///
            /// # Examples
            /// A `const` observer, as generated code writes it (scalar system, `Ad = 1`, `L = 0.5`):
            /// ```
            /// use luenberger_runtime::{ObserverForm, LinearModel, Observer, OperatingPoint};
            /// const OBS: Observer<f64, 1, 1, 1> = match Observer::<f64, 1, 1, 1>::try_new(
            ///     ObserverForm::Predictor,
            ///     &LinearModel { a: [[1.0]], b: [[0.1]], c: [[1.0]], d: [[0.0]] },
            ///     &[[0.5]],
            ///     &OperatingPoint::origin(),
            /// ) {
            ///     Ok(o) => o,
            ///     Err(_) => panic!("invalid observer data"),
            /// };
            /// let mut obs = OBS;
            /// obs.update(&[2.0], &[0.0]);
            /// assert_eq!(obs.estimate(), [1.0]); // 1·0 + 0.1·0 + 0.5·(2 − 0)
            /// ```
            pub const fn try_new(
                form: ObserverForm,
                model: &LinearModel<$t, NX, NU, NY>,
                gain: &[[$t; NY]; NX],
                op: &OperatingPoint<$t, NX, NU, NY>,
            ) -> Result<Self, RuntimeError> {
                check_matrix!($helpers, &model.a, "A");
                check_matrix!($helpers, &model.b, "B");
                check_matrix!($helpers, &model.c, "C");
                check_matrix!($helpers, &model.d, "D");
                check_matrix!($helpers, gain, "observer gain");
                check_vector!($helpers, &op.x, "operating point x0");
                check_vector!($helpers, &op.u, "operating point u0");
                check_vector!($helpers, &op.y, "operating point y0");
                check_vector!($helpers, &op.drift, "operating point drift");
                let a = &model.a;
                let b = &model.b;
                let c = &model.c;
                let d = &model.d;
                // f = A − L C (predictor) or I − M C (current); g = B − L D or M D; column-major.
                let mut f = [[0.0; NX]; NX];
                let mut g = [[0.0; NX]; NU];
                let mut i = 0;
                while i < NX {
                    let mut j = 0;
                    while j < NX {
                        let mut lc = 0.0;
                        let mut k = 0;
                        while k < NY {
                            lc += gain[i][k] * c[k][j];
                            k += 1;
                        }
                        f[j][i] = match form {
                            ObserverForm::Predictor => a[i][j] - lc,
                            ObserverForm::Current => (if i == j { 1.0 } else { 0.0 }) - lc,
                        };
                        j += 1;
                    }
                    let mut j = 0;
                    while j < NU {
                        let mut ld = 0.0;
                        let mut k = 0;
                        while k < NY {
                            ld += gain[i][k] * d[k][j];
                            k += 1;
                        }
                        g[j][i] = match form {
                            ObserverForm::Predictor => b[i][j] - ld,
                            ObserverForm::Current => ld,
                        };
                        j += 1;
                    }
                    i += 1;
                }
                Ok(Observer {
                    form,
                    a: $helpers::columns(a),
                    b: $helpers::columns(b),
                    gain: $helpers::columns(gain),
                    f,
                    g,
                    c: $helpers::columns(c),
                    d: $helpers::columns(d),
                    reinit: [[0.0; NX]; NY],
                    has_reinit: false,
                    y_lo: [0.0; NY],
                    y_hi: [0.0; NY],
                    has_range: false,
                    gate: 0.0,
                    health: Health::new(),
                    x0: op.x,
                    u0: op.u,
                    y0: op.y,
                    drift: op.drift,
                    xhat: [0.0; NX],
                    u_applied: [0.0; NU],
                    y_pending: [0.0; NY],
                    pending: false,
                    posterior: false,
                })
            }
        }

        impl<const NX: usize, const NU: usize, const NY: usize> Observer<$t, NX, NU, NY> {
            /// The observer with the re-initialisation matrix `R` (NX x NY, row-major) used by
            /// [`reinitialize`](Observer::reinitialize): `x̂ − x0 = R (y − y0)`. The design crate
            /// passes `R = C⁺`; for `C = [I 0]` that is `[I; 0]` (positions set, velocities zero).
            ///
            /// # Errors
            /// [`RuntimeError::NonFinite`] for a NaN or infinite entry.
            ///
            /// # Examples
            /// ```
            /// use luenberger_runtime::*;
            /// let model = LinearModel { a: [[1.0, 0.1], [0.0, 1.0]], b: [[0.0], [0.1]], c: [[1.0, 0.0]], d: [[0.0]] };
            /// let obs = Observer::<f64, 2, 1, 1>::try_new(ObserverForm::Predictor, &model, &[[0.5], [2.0]], &OperatingPoint::origin())?;
            /// let mut obs = obs.with_reinit(&[[1.0], [0.0]])?;
            /// assert_eq!(obs.reinitialize(&[0.25]), StepStatus::Accepted);
            /// assert_eq!(obs.estimate(), [0.25, 0.0]);
            /// # Ok::<(), RuntimeError>(())
            /// ```
            pub const fn with_reinit(mut self, r: &[[$t; NY]; NX]) -> Result<Self, RuntimeError> {
                check_matrix!($helpers, r, "re-initialisation matrix R");
                self.reinit = $helpers::columns(r);
                self.has_reinit = true;
                Ok(self)
            }
        }

        impl<const NX: usize, const NU: usize, const NY: usize> ObserverController<$t, NX, NU, NY> {
            /// Combines an observer with the state-feedback gain `K` (NU x NX, row-major) of
            /// `u = u0 − K (x̂ − x0)` and saturation bounds ([`InputLimits::none`] for none).
            ///
            /// # Errors
            /// [`RuntimeError::NonFinite`] for a NaN or infinite gain entry;
            /// [`RuntimeError::InvalidLimits`] for a NaN bound or `lower > upper`.
            ///
            /// # Examples
            /// ```
            /// use luenberger_runtime::*;
            /// let obs = Observer::<f64, 1, 1, 1>::try_new(
            ///     ObserverForm::Predictor,
            ///     &LinearModel { a: [[1.0]], b: [[0.1]], c: [[1.0]], d: [[0.0]] },
            ///     &[[0.5]],
            ///     &OperatingPoint::origin(),
            /// )?;
            /// let limits = InputLimits { lower: [-1.0], upper: [1.0] };
            /// let mut ctl = ObserverController::<f64, 1, 1, 1>::try_new(obs, &[[4.0]], &limits)?;
            /// let first = ctl.step(&[0.0]); // estimate 0: no command
            /// assert_eq!(first.u, [0.0]);
            /// ctl.observer_mut().reset(&[1.0]);
            /// let out = ctl.control(); // −4·1 clipped to −1
            /// assert_eq!((out.u, out.saturated), ([-1.0], [true]));
            /// # Ok::<(), RuntimeError>(())
            /// ```
            pub const fn try_new(
                observer: Observer<$t, NX, NU, NY>,
                k: &[[$t; NX]; NU],
                limits: &InputLimits<$t, NU>,
            ) -> Result<Self, RuntimeError> {
                check_matrix!($helpers, k, "state-feedback gain K");
                let mut i = 0;
                while i < NU {
                    let lo = limits.lower[i];
                    let hi = limits.upper[i];
                    if lo.is_nan() || hi.is_nan() || lo > hi {
                        return Err(RuntimeError::InvalidLimits { input: i });
                    }
                    i += 1;
                }
                Ok(ObserverController {
                    observer,
                    k: $helpers::columns(k),
                    lower: limits.lower,
                    upper: limits.upper,
                })
            }
        }

        impl<const NX: usize, const NU: usize, const NY: usize, const NZ: usize>
            ReducedObserver<$t, NX, NU, NY, NZ>
        {
            /// Builds the reduced-order observer from the discrete model's `Ad` (NX x NX), `Bd`
            /// (NX x NU), the reduced gain `G` (NZ x NY, row-major) and the operating point; the
            /// output is `y = x1 = [I 0] x` with no feed-through. Error dynamics `A22 − G A12`.
            /// The estimate of the unmeasured states starts at their operating-point value.
            ///
            /// # Errors
            /// [`RuntimeError::Dimension`] unless `NX = NY + NZ`; [`RuntimeError::NonFinite`] for a
            /// NaN or infinite entry.
            ///
            /// # Examples
            /// Double integrator `x = [q; q̇]`, position measured, velocity estimated:
            /// ```
            /// use luenberger_runtime::{OperatingPoint, ReducedObserver};
            /// let ts = 0.01;
            /// let mut obs = ReducedObserver::<f64, 2, 1, 1, 1>::try_new(
            ///     &[[1.0, ts], [0.0, 1.0]],
            ///     &[[0.5 * ts * ts], [ts]],
            ///     &[[0.5 / ts]], // A22 − G A12 = 1 − 0.5 = 0.5
            ///     &OperatingPoint::origin(),
            /// )?;
            /// for k in 0..60 {
            ///     let q = 2.0 * ts * k as f64; // constant velocity 2
            ///     obs.update(&[q], &[0.0]);
            /// }
            /// assert!((obs.estimate()[1] - 2.0).abs() < 1e-9);
            /// # Ok::<(), luenberger_runtime::RuntimeError>(())
            /// ```
            pub const fn try_new(
                a: &[[$t; NX]; NX],
                b: &[[$t; NU]; NX],
                g: &[[$t; NY]; NZ],
                op: &OperatingPoint<$t, NX, NU, NY>,
            ) -> Result<Self, RuntimeError> {
                if NX != NY + NZ {
                    return Err(RuntimeError::Dimension {
                        what: "reduced-order observer: states NX vs measured NY + unmeasured NZ",
                        expected_rows: NY + NZ,
                        expected_cols: 1,
                        actual_rows: NX,
                        actual_cols: 1,
                    });
                }
                check_matrix!($helpers, a, "A");
                check_matrix!($helpers, b, "B");
                check_matrix!($helpers, g, "reduced observer gain G");
                check_vector!($helpers, &op.x, "operating point x0");
                check_vector!($helpers, &op.u, "operating point u0");
                check_vector!($helpers, &op.y, "operating point y0");
                check_vector!($helpers, &op.drift, "operating point drift");
                // Row-major F = A22 − G A12 first: H needs it.
                let mut fr = [[0.0; NZ]; NZ];
                let mut i = 0;
                while i < NZ {
                    let mut j = 0;
                    while j < NZ {
                        let mut s = a[NY + i][NY + j];
                        let mut k = 0;
                        while k < NY {
                            s -= g[i][k] * a[k][NY + j];
                            k += 1;
                        }
                        fr[i][j] = s;
                        j += 1;
                    }
                    i += 1;
                }
                let mut h = [[0.0; NZ]; NY];
                let mut jm = [[0.0; NZ]; NU];
                let mut c = [0.0; NZ];
                let mut i = 0;
                while i < NZ {
                    let mut j = 0;
                    while j < NY {
                        let mut s = a[NY + i][j];
                        let mut k = 0;
                        while k < NZ {
                            s += fr[i][k] * g[k][j];
                            k += 1;
                        }
                        let mut k = 0;
                        while k < NY {
                            s -= g[i][k] * a[k][j];
                            k += 1;
                        }
                        h[j][i] = s;
                        j += 1;
                    }
                    let mut j = 0;
                    while j < NU {
                        let mut s = b[NY + i][j];
                        let mut k = 0;
                        while k < NY {
                            s -= g[i][k] * b[k][j];
                            k += 1;
                        }
                        jm[j][i] = s;
                        j += 1;
                    }
                    let mut s = op.drift[NY + i];
                    let mut k = 0;
                    while k < NY {
                        s -= g[i][k] * op.drift[k];
                        k += 1;
                    }
                    c[i] = s;
                    i += 1;
                }
                Ok(ReducedObserver {
                    g: $helpers::columns(g),
                    f: $helpers::columns(&fr),
                    h,
                    j: jm,
                    c,
                    x0: op.x,
                    u0: op.u,
                    y0: op.y,
                    z: [0.0; NZ],
                    y_last: [0.0; NY],
                    x2hat: [0.0; NZ],
                })
            }
        }
    };
}

constructors!(f64, helpers_f64);
constructors!(f32, helpers_f32);
