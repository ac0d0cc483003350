//! The nonlinear rigid-body arm as a simulation plant ([`luenberger::Plant`]): forward dynamics
//! (our ABA) integrated with classical Runge–Kutta (RK4) at a number of sub-steps per control
//! period, joint torques held over the period (ZOH), joint viscous damping and Coulomb friction
//! as the URDF gives them, and the plant's parameters optionally scaled against the observer's
//! model ([`luenberger::Mismatch`]).
//!
//! The dynamics are `M(q) q̈ + C(q, q̇) q̇ + g(q) = τ − D q̇ − F sign(q̇)`, state `[q; q̇]`,
//! output the measured joint positions.

use crate::dynamics::aba::{aba, aba_in_place};
use crate::model::Model;
use crate::workspace::Workspace;
use luenberger::{Error, Mismatch, Plant, Result};
use nalgebra::DVector;

/// The arm as a plant (see the module docs).
///
/// When to use: to run a design made on the linearized arm against the arm itself, with
/// [`luenberger::simulate_plant`] or [`luenberger::mismatch_sweep`].
///
/// # Examples
/// ```
/// use luenberger::{Mismatch, Plant};
/// use luenberger_robot::{load_urdf, ModelOptions, RobotPlant};
/// let urdf = r#"<robot name="pendulum">
///   <link name="base"/>
///   <link name="arm"><inertial><origin xyz="0 0 -0.5"/><mass value="1"/>
///     <inertia ixx="0.01" iyy="0.01" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
///   <joint name="hinge" type="continuous"><parent link="base"/><child link="arm"/>
///     <axis xyz="0 1 0"/></joint>
/// </robot>"#;
/// let model = load_urdf(urdf, &ModelOptions::default()).unwrap();
/// let mut plant = RobotPlant::new(&model, None, 0.001, 1, &Mismatch::exact())?;
/// plant.reset(&[0.1, 0.0])?;
/// plant.advance(&[0.0])?;
/// // Swinging back towards the bottom: q̈ ≈ −(g l / J) sin q < 0.
/// assert!(plant.state()[1] < 0.0);
/// # Ok::<(), luenberger::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct RobotPlant {
    model: Model,
    ws: Workspace,
    ts: f64,
    substeps: usize,
    measured: Vec<usize>,
    damping: Vec<f64>,
    friction: Vec<f64>,
    /// No mimic followers and tree joint `k` is coordinate `k` (multiplier 1, offset 0): the
    /// ABA's tree-joint vectors are the state's slices.
    direct: bool,
    x: Vec<f64>,
    k: [Vec<f64>; 4],
    stage: Vec<f64>,
    tau: Vec<f64>,
}

impl RobotPlant {
    /// The plant of `model` (its parameters scaled by `mismatch`), sampled every `ts` seconds,
    /// integrated with `substeps` RK4 steps per period; `measured` names the measured joints
    /// (default all, in state order). It starts at `q = 0`, `q̇ = 0`.
    ///
    /// # Errors
    /// [`Error::SampleTime`] for a bad `ts`; [`Error::InvalidArgument`] for zero sub-steps, a
    /// mismatch factor ≤ 0 or not finite, or a measured joint that is not modelled.
    pub fn new(
        model: &Model,
        measured: Option<&[String]>,
        ts: f64,
        substeps: usize,
        mismatch: &Mismatch,
    ) -> Result<Self> {
        if !(ts.is_finite() && ts > 0.0) {
            return Err(Error::SampleTime(ts));
        }
        if substeps == 0 {
            return Err(Error::InvalidArgument {
                what: "substeps",
                value: "0".into(),
                reason: "at least one RK4 sub-step per period is needed".into(),
            });
        }
        mismatch.validate()?;
        let n = model.dof();
        let measured = match measured {
            None => (0..n).collect(),
            Some(names) => names
                .iter()
                .map(|name| {
                    model.coordinate_index(name).ok_or_else(|| Error::InvalidArgument {
                        what: "measured joint",
                        value: name.clone(),
                        reason: format!("must be a modelled joint: {}", model.coordinate_names().join(", ")),
                    })
                })
                .collect::<Result<Vec<usize>>>()?,
        };
        let model = scaled(model, mismatch);
        let damping = model.damping();
        let mut friction = vec![0.0; n];
        for j in &model.joints {
            if let Some(f) = friction.get_mut(j.coordinate) {
                *f += j.multiplier.abs() * j.properties.friction;
            }
        }
        let damping: Vec<f64> = damping.iter().map(|d| d * mismatch.damping).collect();
        let friction: Vec<f64> = friction.iter().map(|f| f * mismatch.damping).collect();
        let ws = Workspace::new(&model);
        let direct = !model.has_followers
            && model.joints.len() == n
            && model
                .joints
                .iter()
                .enumerate()
                .all(|(k, j)| j.coordinate == k && j.multiplier == 1.0 && j.offset == 0.0);
        Ok(RobotPlant {
            direct,
            model,
            ws,
            ts,
            substeps,
            measured,
            damping,
            friction,
            x: vec![0.0; 2 * n],
            k: [vec![0.0; 2 * n], vec![0.0; 2 * n], vec![0.0; 2 * n], vec![0.0; 2 * n]],
            stage: vec![0.0; 2 * n],
            tau: vec![0.0; n],
        })
    }

    /// The plant's own (scaled) model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// `ẋ = f(x, τ)` into `self.k[which]`.
    fn derivative(&mut self, x: &[f64], tau: &[f64], which: usize) -> Result<()> {
        let n = self.model.dof();
        let (q, v) = x.split_at(n);
        for (((t, &u), &vi), (&d, &f)) in
            self.tau.iter_mut().zip(tau).zip(v).zip(self.damping.iter().zip(&self.friction))
        {
            let fr = if vi > 0.0 {
                f
            } else if vi < 0.0 {
                -f
            } else {
                0.0
            };
            *t = u - d * vi - fr;
        }
        let out = &mut self.k[which];
        let (dq, dv) = out.split_at_mut(n);
        dq.copy_from_slice(v);
        if self.direct {
            self.ws.qt.copy_from_slice(q);
            self.ws.vt.copy_from_slice(v);
            self.ws.taut.copy_from_slice(&self.tau);
            aba_in_place(&self.model, &mut self.ws).map_err(|e| Error::Plant(e.to_string()))?;
            dv.copy_from_slice(&self.ws.at);
            return Ok(());
        }
        if self.model.has_followers {
            let qdd = aba(
                &self.model,
                &mut self.ws,
                &DVector::from_column_slice(q),
                &DVector::from_column_slice(v),
                &DVector::from_column_slice(&self.tau),
            )
            .map_err(|e| Error::Plant(e.to_string()))?;
            dv.copy_from_slice(qdd.as_slice());
            return Ok(());
        }
        for (k, j) in self.model.joints.iter().enumerate() {
            self.ws.qt[k] = j.multiplier * q[j.coordinate] + j.offset;
            self.ws.vt[k] = j.multiplier * v[j.coordinate];
            self.ws.taut[k] = self.tau[j.coordinate];
        }
        aba_in_place(&self.model, &mut self.ws).map_err(|e| Error::Plant(e.to_string()))?;
        for (k, j) in self.model.joints.iter().enumerate() {
            dv[j.coordinate] = self.ws.at[k];
        }
        Ok(())
    }
}

/// The model with masses and inertias scaled by `mass`, and the leaf bodies (the tip, where a
/// payload sits) further by `payload`.
fn scaled(model: &Model, mismatch: &Mismatch) -> Model {
    let mut m = model.clone();
    let nt = m.joints.len();
    let mut has_child = vec![false; nt];
    for j in &m.joints {
        if let Some(p) = j.parent {
            has_child[p] = true;
        }
    }
    for (k, j) in m.joints.iter_mut().enumerate() {
        let s = if has_child[k] { mismatch.mass } else { mismatch.mass * mismatch.payload };
        j.inertia.mass *= s;
        j.inertia.inertia_com *= s;
    }
    m.local = crate::model::local_joints(&m.joints);
    m
}

impl Plant for RobotPlant {
    fn states(&self) -> usize {
        2 * self.model.dof()
    }
    fn inputs(&self) -> usize {
        self.model.dof()
    }
    fn outputs(&self) -> usize {
        self.measured.len()
    }
    fn ts(&self) -> f64 {
        self.ts
    }
    fn reset(&mut self, x0: &[f64]) -> Result<()> {
        let n = self.states();
        if x0.len() != n {
            return Err(Error::Shape {
                what: "x0",
                expected: format!("{n}x1 ([q; q̇])"),
                actual_rows: x0.len(),
                actual_cols: 1,
            });
        }
        if let Some((i, &v)) = x0.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(Error::NonFinite { what: "x0", row: i, col: 0, value: v });
        }
        self.x.copy_from_slice(x0);
        Ok(())
    }
    fn state(&self) -> &[f64] {
        &self.x
    }
    fn output(&self, _u: &[f64], y: &mut [f64]) {
        for (o, &i) in y.iter_mut().zip(&self.measured) {
            *o = self.x[i];
        }
    }
    fn advance(&mut self, u: &[f64]) -> Result<()> {
        let h = self.ts / self.substeps as f64;
        // `stage = x + c · k` over equal-length slices.
        fn stage_of(stage: &mut [f64], x: &[f64], c: f64, k: &[f64]) {
            for ((s, &xi), &ki) in stage.iter_mut().zip(x).zip(k) {
                *s = xi + c * ki;
            }
        }
        for _ in 0..self.substeps {
            let x = std::mem::take(&mut self.x);
            let mut stage = std::mem::take(&mut self.stage);
            self.derivative(&x, u, 0)?;
            stage_of(&mut stage, &x, 0.5 * h, &self.k[0]);
            self.derivative(&stage, u, 1)?;
            stage_of(&mut stage, &x, 0.5 * h, &self.k[1]);
            self.derivative(&stage, u, 2)?;
            stage_of(&mut stage, &x, h, &self.k[2]);
            self.derivative(&stage, u, 3)?;
            self.stage = stage;
            self.x = x;
            let [k0, k1, k2, k3] = &self.k;
            for ((xi, (&a, &b)), (&c, &d)) in self.x.iter_mut().zip(k0.iter().zip(k1)).zip(k2.iter().zip(k3))
            {
                *xi += h / 6.0 * (a + 2.0 * b + 2.0 * c + d);
            }
            if self.x.iter().any(|v| !v.is_finite()) {
                // Left to the caller's divergence check, which reports the step and the norm.
                break;
            }
        }
        Ok(())
    }
    fn velocity_pairs(&self) -> Vec<(usize, usize)> {
        let n = self.model.dof();
        self.measured.iter().enumerate().map(|(r, &i)| (r, n + i)).collect()
    }
}
