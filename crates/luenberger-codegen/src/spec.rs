//! Everything a template needs, computed once in `f64` on the design side: the model, the gains,
//! the products the runtime precomputes, the operating point, the fault configuration, the header
//! facts and the self-test sequence with its expected values.

use crate::error::CodegenError;
use crate::names::Names;
use crate::reference::{Reference, Status};
use luenberger::{DMatrix, ObserverDesign, ObserverForm, StateFeedbackDesign, StateSpace};
use luenberger_runtime::Scalar;
use serde::Serialize;

/// Largest state dimension generated. Fixed-size Eigen and C arrays of this size keep the step's
/// matrices (a few `NX × NX` blocks) well inside a real-time thread's stack and the Java/Octave
/// sources below their method-size limits.
pub const MAX_STATES: usize = 64;

/// Singular values below `PINV_RELATIVE_CUTOFF · σ_max · max(rows, cols)` are treated as zero when
/// forming the re-initialisation matrix `R = C⁺`.
pub const PINV_RELATIVE_CUTOFF: f64 = 1e-12;

/// Finite steps of the self-test sequence (kept short: Mathics3 runs every target's self-test).
pub const SELFTEST_STEPS: usize = 12;

/// Where the design came from, for the header comment.
#[derive(Debug, Clone, Serialize)]
pub struct Source {
    /// The design file (or `built-in` for the demo).
    pub description: String,
    /// SHA-256 of the design file's text, hexadecimal.
    pub sha256: String,
}

impl Source {
    /// A source description with the SHA-256 of `text`.
    pub fn new(description: impl Into<String>, text: &str) -> Self {
        use sha2::{Digest, Sha256};
        let digest = Sha256::digest(text.as_bytes());
        let sha256 = digest.iter().map(|b| format!("{b:02x}")).collect();
        Source { description: description.into(), sha256 }
    }
}

/// Saturation bounds and the optional measurement checks of the fault policy, in raw units.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct DeployOptions {
    /// Lower input bounds of the controller (`None`: unbounded).
    pub u_min: Option<Vec<f64>>,
    /// Upper input bounds of the controller.
    pub u_max: Option<Vec<f64>>,
    /// Lower measurement bounds; given together with `y_max`.
    pub y_min: Option<Vec<f64>>,
    /// Upper measurement bounds.
    pub y_max: Option<Vec<f64>>,
    /// Innovation gate `g > 0`: a measurement with an innovation entry `|e_i| > g` is rejected.
    pub gate: Option<f64>,
}

/// The measurement checks as the generated code holds them.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Faults {
    /// Lower measurement bounds, when a range is configured.
    pub y_min: Option<Vec<f64>>,
    /// Upper measurement bounds, when a range is configured.
    pub y_max: Option<Vec<f64>>,
    /// Innovation gate.
    pub gate: Option<f64>,
}

/// The observer-based controller `u = u0 − K (x̂ − x0)`, saturated.
#[derive(Debug, Clone, Serialize)]
pub struct ControllerSpec {
    /// K (NU × NX), row-major.
    pub k: Vec<Vec<f64>>,
    /// Lower bounds (`-inf` when absent).
    pub lower: Vec<f64>,
    /// Upper bounds (`+inf` when absent).
    pub upper: Vec<f64>,
    /// True when some bound is finite.
    pub saturates: bool,
    /// Requested closed-loop poles `A − B K`, as text.
    pub requested_poles: Vec<String>,
    /// Achieved closed-loop poles, as text.
    pub achieved_poles: Vec<String>,
}

/// The facts recorded in every generated file's header.
#[derive(Debug, Clone, Serialize)]
pub struct Header {
    /// Model source.
    pub source: Source,
    /// Sample time in seconds.
    pub ts: f64,
    /// Requested observer poles, as text.
    pub requested_poles: Vec<String>,
    /// Achieved observer poles, as text.
    pub achieved_poles: Vec<String>,
    /// `luenberger-codegen` version.
    pub tool_version: String,
}

/// One self-test sequence and its expected results, in one scalar type (values stored as `f64`).
#[derive(Debug, Clone, Serialize)]
pub struct SelfTest {
    /// The raw estimate given to `reset` first.
    pub reset: Vec<f64>,
    /// Raw measurements, one per step; the last one holds a NaN.
    pub ys: Vec<Vec<f64>>,
    /// Raw inputs, one per observer step.
    pub us: Vec<Vec<f64>>,
    /// Expected observer statuses (codes).
    pub status: Vec<u8>,
    /// Expected raw estimates after each observer step.
    pub x: Vec<Vec<f64>>,
    /// The measurement given to `reinitialize` after the sequence, and the expected estimate.
    pub reinit_y: Vec<f64>,
    /// Estimate expected after `reinitialize(reinit_y)`.
    pub reinit_x: Vec<f64>,
    /// Controller: expected statuses of `step(y)` over `ys`.
    pub ctl_status: Vec<u8>,
    /// Controller: expected commands.
    pub ctl_u: Vec<Vec<f64>>,
    /// Controller: expected saturation flags.
    pub ctl_sat: Vec<Vec<bool>>,
    /// Controller: expected raw estimates after each step.
    pub ctl_x: Vec<Vec<f64>>,
    /// Relative tolerance the self-test checks with (norm-wise, per vector).
    pub tolerance: f64,
}

/// Norm-wise relative tolerance of the `f64` self-tests (the CI check's 1e-12).
pub const SELFTEST_TOLERANCE_F64: f64 = 1e-12;
/// Norm-wise relative tolerance of the `f32` self-tests.
pub const SELFTEST_TOLERANCE_F32: f64 = 1e-5;

/// The whole deployment, in `f64`.
#[derive(Debug, Clone, Serialize)]
pub struct Spec {
    /// Identifiers.
    pub names: Names,
    /// States.
    pub nx: usize,
    /// Inputs.
    pub nu: usize,
    /// Outputs.
    pub ny: usize,
    /// Observer form.
    pub form: ObserverForm,
    /// Ad (row-major).
    pub a: Vec<Vec<f64>>,
    /// Bd.
    pub b: Vec<Vec<f64>>,
    /// C.
    pub c: Vec<Vec<f64>>,
    /// D.
    pub d: Vec<Vec<f64>>,
    /// Observer gain L (predictor) or M (current), NX × NY.
    pub gain: Vec<Vec<f64>>,
    /// Predictor `Ad − L C`, current `I − M C`, formed in `f64` exactly as the runtime does.
    pub f: Vec<Vec<f64>>,
    /// Predictor `Bd − L D`, current `M D`.
    pub g: Vec<Vec<f64>>,
    /// Re-initialisation matrix `R = C⁺` (NX × NY).
    pub r: Vec<Vec<f64>>,
    /// Operating point state.
    pub x0: Vec<f64>,
    /// Operating point input.
    pub u0: Vec<f64>,
    /// Operating point output.
    pub y0: Vec<f64>,
    /// Affine term at the operating point.
    pub drift: Vec<f64>,
    /// Controller, when designed.
    pub controller: Option<ControllerSpec>,
    /// Measurement checks.
    pub faults: Faults,
    /// Header facts.
    pub header: Header,
    /// Self-test in `f64`.
    pub selftest_f64: SelfTest,
    /// Self-test in `f32`.
    pub selftest_f32: SelfTest,
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows()).map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect()).collect()
}

fn pole_text(p: &luenberger::Complex<f64>) -> String {
    if p.im == 0.0 {
        format!("{:.6}", p.re)
    } else {
        format!("{:.6}{:+.6}j", p.re, p.im)
    }
}

fn check_len(what: &'static str, v: &Option<Vec<f64>>, n: usize) -> Result<(), CodegenError> {
    if let Some(v) = v {
        if v.len() != n {
            return Err(CodegenError::InvalidOption {
                what,
                reason: format!("has {} entries, the model has {n}", v.len()),
            });
        }
    }
    Ok(())
}

/// `R = C⁺` through nalgebra's SVD, after checking that `C` is finite (its SVD can loop on inf).
fn pseudo_inverse(c: &DMatrix<f64>) -> Result<DMatrix<f64>, CodegenError> {
    if c.iter().any(|x| !x.is_finite()) {
        return Err(CodegenError::Unsupported { what: "C", reason: "has a NaN or infinite entry".into() });
    }
    let svd = c.clone().svd(true, true);
    let smax = svd.singular_values.iter().copied().fold(0.0, f64::max);
    let cutoff = PINV_RELATIVE_CUTOFF * smax * c.nrows().max(c.ncols()) as f64;
    svd.pseudo_inverse(cutoff).map_err(|e| CodegenError::Unsupported { what: "C", reason: e.to_string() })
}

/// Builds the deployment of an observer design (and an optional state-feedback design on the same
/// discrete model) under the identifiers `names`.
///
/// # Errors
/// [`CodegenError::Unsupported`] for a continuous-time model, a size of zero or above
/// [`MAX_STATES`], models that differ between the two designs; [`CodegenError::InvalidOption`]
/// for bounds of the wrong length, a NaN bound, `lower > upper`, a range given on one side only
/// or a gate that is not positive and finite.
pub fn build(
    names: Names,
    source: Source,
    observer: &ObserverDesign,
    controller: Option<&StateFeedbackDesign>,
    options: &DeployOptions,
) -> Result<Spec, CodegenError> {
    let StateSpace::Discrete(sys) = &observer.model else {
        return Err(CodegenError::Unsupported {
            what: "observer model",
            reason: "generated code runs discrete-time models; add a [discretize] section".into(),
        });
    };
    let (nx, nu, ny) = (sys.states(), sys.inputs(), sys.outputs());
    for (what, n) in [("states", nx), ("inputs", nu), ("outputs", ny)] {
        if n == 0 {
            return Err(CodegenError::Unsupported {
                what,
                reason: "a size of zero cannot be written as a C array or an Eigen fixed-size type".into(),
            });
        }
        if n > MAX_STATES {
            return Err(CodegenError::Unsupported {
                what,
                reason: format!("{n} is above the generated code's limit of {MAX_STATES}"),
            });
        }
    }
    let gain = &observer.gain;
    if gain.nrows() != nx || gain.ncols() != ny || gain.iter().any(|x| !x.is_finite()) {
        return Err(CodegenError::Unsupported {
            what: "observer gain",
            reason: format!("must be a finite {nx}x{ny} matrix, got {}x{}", gain.nrows(), gain.ncols()),
        });
    }
    let form = observer.form;
    let (a, b, c, d) = (sys.a(), sys.b(), sys.c(), sys.d());
    // The runtime's construction order: lc = Σ_k gain[i][k] c[k][j] from 0, then a − lc / δ − lc.
    let mut f = vec![vec![0.0; nx]; nx];
    let mut g = vec![vec![0.0; nu]; nx];
    for i in 0..nx {
        for j in 0..nx {
            let mut lc = 0.0;
            for k in 0..ny {
                lc += gain[(i, k)] * c[(k, j)];
            }
            f[i][j] = match form {
                ObserverForm::Predictor => a[(i, j)] - lc,
                ObserverForm::Current => (if i == j { 1.0 } else { 0.0 }) - lc,
            };
        }
        for j in 0..nu {
            let mut ld = 0.0;
            for k in 0..ny {
                ld += gain[(i, k)] * d[(k, j)];
            }
            g[i][j] = match form {
                ObserverForm::Predictor => b[(i, j)] - ld,
                ObserverForm::Current => ld,
            };
        }
    }
    let r = pseudo_inverse(c)?;
    let (x0, u0, y0, drift) = match sys.operating_point() {
        Some(op) => (
            op.x.iter().copied().collect(),
            op.u.iter().copied().collect(),
            op.y.iter().copied().collect(),
            { op.drift.iter().copied().collect() },
        ),
        None => (vec![0.0; nx], vec![0.0; nu], vec![0.0; ny], vec![0.0; nx]),
    };

    check_len("u_min", &options.u_min, nu)?;
    check_len("u_max", &options.u_max, nu)?;
    check_len("y_min", &options.y_min, ny)?;
    check_len("y_max", &options.y_max, ny)?;
    let controller = match controller {
        None => {
            if options.u_min.is_some() || options.u_max.is_some() {
                return Err(CodegenError::InvalidOption {
                    what: "u_min/u_max",
                    reason: "input bounds need a [controller] section".into(),
                });
            }
            None
        }
        Some(fb) => {
            let same = matches!(&fb.model, StateSpace::Discrete(s) if s.states() == nx && s.inputs() == nu
                && (s.ts() - sys.ts()).abs() <= 1e-12 * sys.ts());
            if !same
                || fb.gain.nrows() != nu
                || fb.gain.ncols() != nx
                || fb.gain.iter().any(|x| !x.is_finite())
            {
                return Err(CodegenError::Unsupported {
                    what: "controller",
                    reason: "the state-feedback design must be a finite NU x NX gain on the observer's discrete model"
                        .into(),
                });
            }
            let lower = options.u_min.clone().unwrap_or_else(|| vec![f64::NEG_INFINITY; nu]);
            let upper = options.u_max.clone().unwrap_or_else(|| vec![f64::INFINITY; nu]);
            for i in 0..nu {
                if lower[i].is_nan() || upper[i].is_nan() || lower[i] > upper[i] {
                    return Err(CodegenError::InvalidOption {
                        what: "u_min/u_max",
                        reason: format!(
                            "input {i}: need u_min <= u_max, no NaN (got {} and {})",
                            lower[i], upper[i]
                        ),
                    });
                }
            }
            let saturates = lower.iter().chain(&upper).any(|x| x.is_finite());
            Some(ControllerSpec {
                k: rows(&fb.gain),
                lower,
                upper,
                saturates,
                requested_poles: fb.report.requested.iter().map(pole_text).collect(),
                achieved_poles: fb.report.achieved.iter().map(pole_text).collect(),
            })
        }
    };
    let faults = match (&options.y_min, &options.y_max) {
        (None, None) => Faults { y_min: None, y_max: None, gate: None },
        (Some(lo), Some(hi)) => {
            for i in 0..ny {
                if lo[i].is_nan() || hi[i].is_nan() || lo[i] > hi[i] {
                    return Err(CodegenError::InvalidOption {
                        what: "y_min/y_max",
                        reason: format!(
                            "output {i}: need y_min <= y_max, no NaN (got {} and {})",
                            lo[i], hi[i]
                        ),
                    });
                }
            }
            Faults { y_min: Some(lo.clone()), y_max: Some(hi.clone()), gate: None }
        }
        _ => {
            return Err(CodegenError::InvalidOption {
                what: "y_min/y_max",
                reason: "a measurement range needs both y_min and y_max".into(),
            })
        }
    };
    let faults = match options.gate {
        None => faults,
        Some(gv) if gv.is_finite() && gv > 0.0 => Faults { gate: Some(gv), ..faults },
        Some(gv) => {
            return Err(CodegenError::InvalidOption {
                what: "gate",
                reason: format!("must be positive and finite, got {gv}"),
            })
        }
    };

    let header = Header {
        source,
        ts: sys.ts(),
        requested_poles: observer.report.requested.iter().map(pole_text).collect(),
        achieved_poles: observer.report.achieved.iter().map(pole_text).collect(),
        tool_version: env!("CARGO_PKG_VERSION").to_string(),
    };
    let empty = SelfTest {
        reset: vec![],
        ys: vec![],
        us: vec![],
        status: vec![],
        x: vec![],
        reinit_y: vec![],
        reinit_x: vec![],
        ctl_status: vec![],
        ctl_u: vec![],
        ctl_sat: vec![],
        ctl_x: vec![],
        tolerance: 0.0,
    };
    let mut spec = Spec {
        names,
        nx,
        nu,
        ny,
        form,
        a: rows(a),
        b: rows(b),
        c: rows(c),
        d: rows(d),
        gain: rows(gain),
        f,
        g,
        r: rows(&r),
        x0,
        u0,
        y0,
        drift,
        controller,
        faults,
        header,
        selftest_f64: empty.clone(),
        selftest_f32: empty,
    };
    spec.selftest_f64 = selftest::<f64>(&spec, SELFTEST_TOLERANCE_F64);
    spec.selftest_f32 = selftest::<f32>(&spec, SELFTEST_TOLERANCE_F32);
    Ok(spec)
}

/// The fixed input sequence: small sinusoids around the operating point (scaled by the
/// operating point's magnitude so raw readings look like raw readings), then one NaN measurement.
pub fn sequence(spec: &Spec) -> (Vec<f64>, Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let reset = (0..spec.nx).map(|i| spec.x0[i] + 0.01 * (i as f64 + 1.0) / spec.nx as f64).collect();
    let mut ys: Vec<Vec<f64>> = (0..SELFTEST_STEPS)
        .map(|k| (0..spec.ny).map(|i| spec.y0[i] + 0.02 * (0.7 * k as f64 + 1.3 * i as f64).sin()).collect())
        .collect();
    let mut nan = ys[SELFTEST_STEPS - 1].clone();
    nan[0] = f64::NAN;
    ys.push(nan);
    let us = (0..=SELFTEST_STEPS)
        .map(|k| {
            (0..spec.nu)
                .map(|i| {
                    spec.u0[i] + 0.5 * (1.0 + spec.u0[i].abs()) * (0.4 * k as f64 + 0.9 * i as f64).cos()
                })
                .collect()
        })
        .collect();
    (reset, ys, us)
}

fn to_f64<T: Scalar>(v: &[T]) -> Vec<f64> {
    v.iter().map(|x| x.to_f64()).collect()
}

fn cast<T: Scalar>(v: &[f64]) -> Vec<T> {
    v.iter().map(|&x| T::from_f64(x)).collect()
}

/// Runs the mirror on the fixed sequence. Inputs are rounded to `T` first, and stored rounded, so
/// the generated code reads exactly the values the mirror used.
fn selftest<T: Scalar>(spec: &Spec, tolerance: f64) -> SelfTest {
    let (reset, ys, us) = sequence(spec);
    let reset: Vec<T> = cast(&reset);
    let ys: Vec<Vec<T>> = ys.iter().map(|y| cast(y)).collect();
    let us: Vec<Vec<T>> = us.iter().map(|u| cast(u)).collect();
    let mut obs = Reference::<T>::new(spec);
    obs.reset(&reset);
    let mut status = vec![];
    let mut x = vec![];
    for (y, u) in ys.iter().zip(&us) {
        status.push(obs.update(y, u).code());
        x.push(to_f64(&obs.estimate()));
    }
    let reinit_y = ys[0].clone();
    let s = obs.reinitialize(&reinit_y);
    debug_assert_eq!(s, Status::Accepted);
    let reinit_x = to_f64(&obs.estimate());
    let (mut ctl_status, mut ctl_u, mut ctl_sat, mut ctl_x) = (vec![], vec![], vec![], vec![]);
    if spec.controller.is_some() {
        let mut ctl = Reference::<T>::new(spec);
        ctl.reset(&reset);
        for y in &ys {
            let (s, u, sat) = ctl.step(y);
            ctl_status.push(s.code());
            ctl_u.push(to_f64(&u));
            ctl_sat.push(sat);
            ctl_x.push(to_f64(&ctl.estimate()));
        }
    }
    SelfTest {
        reset: to_f64(&reset),
        ys: ys.iter().map(|y| to_f64(y)).collect(),
        us: us.iter().map(|u| to_f64(u)).collect(),
        status,
        x,
        reinit_y: to_f64(&reinit_y),
        reinit_x,
        ctl_status,
        ctl_u,
        ctl_sat,
        ctl_x,
        tolerance,
    }
}
