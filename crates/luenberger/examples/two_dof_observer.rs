//! The lesson's 2-DOF joint-space observer, end to end with the library's own verbs: two
//! decoupled damped double integrators (d = 1, b = 5) from the per-joint model builder, both
//! joint positions measured, 1 kHz ZOH, observer poles 0.3, 0.35, 0.4, 0.45 placed by duality
//! (predictor form), the gain deployed on the `no_std` runtime, and the lesson's 1000-step
//! convergence check run twice: by `simulate_plant` (the runtime in the loop against the
//! discrete plant) and by hand with the fixed-size runtime observer a controller would embed.
//! State order `[q1, q2, q̇1, q̇2]` (our `[q; q̇]` convention; the lesson stacks per joint).
//!
//! Run: `cargo run -p luenberger --example two_dof_observer`

use luenberger::verify::DiscreteLinearPlant;
use luenberger::{
    deploy, discretize, joint_model, observer_gain, simulate_plant, Complex, Method, ObserverForm,
    PlaceOptions, SimulationOptions, StateOrder, StateSpace,
};
use nalgebra::DVector;

fn main() -> Result<(), luenberger::Error> {
    let ts = 1e-3;
    let continuous = joint_model(&[1.0, 1.0], &[5.0, 5.0], StateOrder::Stacked)?;
    let sys = discretize(&continuous, ts, Method::Zoh)?;

    let poles: Vec<Complex<f64>> = [0.3, 0.35, 0.4, 0.45].iter().map(|&p| Complex::new(p, 0.0)).collect();
    let design = observer_gain(
        &StateSpace::Discrete(sys.clone()),
        &poles,
        ObserverForm::Predictor,
        &PlaceOptions::default(),
    )?;
    let r = &design.report;

    println!("2-DOF joint observer, Ts = {ts} s, predictor form, method {:?}", r.method);
    println!("L =");
    for i in 0..4 {
        let row: Vec<String> = (0..2).map(|j| format!("{:>14.8}", design.gain[(i, j)])).collect();
        println!("  [{}]", row.join(", "));
    }
    println!("requested -> achieved poles of Ad - L C:");
    for (p, q) in r.requested.iter().zip(&r.achieved) {
        println!("  {:>6.3} -> {:.15} {:+.1e}j", p.re, q.re, q.im);
    }
    println!("status                   {}", r.status);
    println!("max relative pole error  {:.2e}", r.max_relative_pole_error);
    println!("kappa(X)                 {:.4}", r.eigenvector_condition);
    println!("||L||_F                  {:.4}", r.gain_norm);
    for w in &r.warnings {
        println!("warning: {w}");
    }

    // The lesson's check: zero torque, 1000 steps from x = [0.1, -0.2, 0, 0], x̂ = 0.
    let x0 = DVector::from_column_slice(&[0.1, -0.2, 0.0, 0.0]);
    let mut plant = DiscreteLinearPlant::new(&sys);
    let run = simulate_plant(&mut plant, &design, None, &SimulationOptions::new(1000, x0.clone()), None)?;
    println!(
        "simulate_plant: {:?} after {} steps, estimation error {:.3e}, steps to 1e-3 of the initial error {:?}",
        run.status, run.steps_run, run.metrics.final_error, run.metrics.settling_steps
    );

    // The same loop by hand: the fixed-size runtime observer (no allocation in its step) against
    // the discrete model's own equations for the true state.
    let mut observer = deploy::observer::<f64, 4, 2, 2>(&design)?;
    let (ad, bd, c) = (sys.a(), sys.b(), sys.c());
    let u = DVector::zeros(2);
    let mut x = x0;
    for _ in 0..1000 {
        let y = c * &x;
        observer.update(&[y[0], y[1]], &[0.0, 0.0]);
        x = ad * &x + bd * &u;
    }
    let xhat = DVector::from_column_slice(&observer.estimate());
    println!("runtime observer: estimation error after 1000 steps {:.3e}", (&x - &xhat).norm());
    Ok(())
}
