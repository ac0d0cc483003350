//! The lesson's 2-DOF joint-space observer: two decoupled damped double integrators
//! (d = 1, b = 5), both joint positions measured, 1 kHz ZOH discretization, observer poles
//! 0.3, 0.35, 0.4, 0.45 placed by duality (predictor form), then a 1000-step check that the
//! estimate converges. State order `[q1, q2, q̇1, q̇2]` (our `[q; q̇]` convention; the lesson
//! stacks per joint).
//!
//! Run: `cargo run -p luenberger --example two_dof_observer`

use luenberger::{observer_gain, Complex, DMatrix, DiscreteStateSpace, Model, ObserverForm, PlaceOptions};

fn main() -> Result<(), luenberger::Error> {
    let (d, b, ts) = (1.0, 5.0, 1e-3);
    #[rustfmt::skip]
    let ac = DMatrix::from_row_slice(4, 4, &[
        0.0, 0.0, 1.0, 0.0,
        0.0, 0.0, 0.0, 1.0,
        0.0, 0.0, -d, 0.0,
        0.0, 0.0, 0.0, -d,
    ]);
    let bc = DMatrix::from_row_slice(4, 2, &[0.0, 0.0, 0.0, 0.0, b, 0.0, 0.0, b]);
    let c = DMatrix::from_row_slice(2, 4, &[1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0]);

    // ZOH through the block exponential exp([[A, B], [0, 0]] Ts).
    let mut blk = DMatrix::zeros(6, 6);
    blk.view_mut((0, 0), (4, 4)).copy_from(&(&ac * ts));
    blk.view_mut((0, 4), (4, 2)).copy_from(&(&bc * ts));
    let e = blk.exp();
    let ad = e.view((0, 0), (4, 4)).into_owned();
    let bd = e.view((0, 4), (4, 2)).into_owned();
    let sys = DiscreteStateSpace::new(ad.clone(), bd.clone(), c.clone(), None, ts)?;

    let poles: Vec<Complex<f64>> = [0.3, 0.35, 0.4, 0.45].iter().map(|&p| Complex::new(p, 0.0)).collect();
    let design =
        observer_gain(&Model::Discrete(sys), &poles, ObserverForm::Predictor, &PlaceOptions::default())?;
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
    println!("max relative pole error  {:.2e}", r.max_relative_pole_error);
    println!("kappa(X)                 {:.4}", r.eigenvector_condition);
    println!("||L||_F                  {:.4}", r.gain_norm);
    println!("iterations               {}", r.iterations);
    println!("warnings                 {:?}", r.warnings);

    // The lesson's check: zero torque, 1000 steps from x = [0.1, -0.2, 0, 0], x̂ = 0.
    let mut x = DMatrix::from_column_slice(4, 1, &[0.1, -0.2, 0.0, 0.0]);
    let mut xh = DMatrix::zeros(4, 1);
    let u = DMatrix::zeros(2, 1);
    for _ in 0..1000 {
        let y = &c * &x;
        xh = &ad * &xh + &bd * &u + &design.gain * (y - &c * &xh);
        x = &ad * &x + &bd * &u;
    }
    println!("estimation error after 1000 steps: {:.3e}", (&x - &xh).norm());
    Ok(())
}
