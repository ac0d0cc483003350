//! `deploy::dyn_observer` / `deploy::dyn_observer_controller` on real designs (the lesson's 2-DOF
//! model with an operating point): the run-time-sized runtime equals the fixed-size one bit for
//! bit in both forms and both scalar types, carries `R = C⁺` for re-initialisation, and refuses
//! bad designs with typed errors.

use luenberger::{
    deploy, observer_gain, state_feedback, Complex, DiscreteStateSpace, Error, ObserverForm, OperatingPoint,
    PlaceOptions, StateSpace,
};
use luenberger_runtime::{DynInputLimits, InputLimits, StepStatus};
use nalgebra::{DMatrix, DVector};
use serde_json::Value;

fn matrix(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).unwrap();
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

fn lesson_model() -> StateSpace {
    let v: Value =
        serde_json::from_str(include_str!("../../luenberger-runtime/tests/data/lesson_2dof.json")).unwrap();
    let sys = DiscreteStateSpace::new(
        matrix(&v["ad"]),
        matrix(&v["bd"]),
        matrix(&v["c"]),
        None,
        v["ts"].as_f64().unwrap(),
    )
    .unwrap();
    let op = OperatingPoint {
        x: DVector::from_vec(vec![0.3, -0.2, 0.0, 0.0]),
        u: DVector::from_vec(vec![1.5, -0.5]),
        y: DVector::from_vec(vec![0.3, -0.2]),
        drift: DVector::from_vec(vec![0.0, 0.0, 1e-4, -2e-4]),
    };
    StateSpace::Discrete(sys.with_operating_point(op).unwrap())
}

fn real(p: &[f64]) -> Vec<Complex<f64>> {
    p.iter().map(|&r| Complex::new(r, 0.0)).collect()
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn dyn_observer_equals_fixed_observer_on_designs() {
    let model = lesson_model();
    for form in [ObserverForm::Predictor, ObserverForm::Current] {
        let design =
            observer_gain(&model, &real(&[0.3, 0.35, 0.4, 0.45]), form, &PlaceOptions::default()).unwrap();
        let mut fixed = deploy::observer::<f64, 4, 2, 2>(&design).unwrap();
        let mut dynamic = deploy::dyn_observer::<f64>(&design).unwrap();
        let mut fixed32 = deploy::observer::<f32, 4, 2, 2>(&design).unwrap();
        let mut dyn32 = deploy::dyn_observer::<f32>(&design).unwrap();
        assert_eq!(dynamic.sizes(), (4, 2, 2));
        for k in 0..500 {
            let t = k as f64 * 0.01;
            let y = [0.3 + 0.1 * t.sin(), -0.2 + 0.05 * (2.0 * t).cos()];
            let u = [1.5 + 0.2 * t.cos(), -0.5];
            assert_eq!(fixed.update(&y, &u), StepStatus::Accepted);
            assert_eq!(dynamic.update(&y, &u), StepStatus::Accepted);
            assert_eq!(bits(&fixed.estimate()), bits(dynamic.estimate()), "{form:?} step {k}");
            let (y32, u32_) = (y.map(|v| v as f32), u.map(|v| v as f32));
            fixed32.update(&y32, &u32_);
            dyn32.update(&y32, &u32_);
            assert_eq!(
                fixed32.estimate().map(f32::to_bits).to_vec(),
                dyn32.estimate().iter().map(|v| v.to_bits()).collect::<Vec<_>>()
            );
        }
        // R = C⁺ for C = [I 0]: the positions come from y, the velocities are zeroed (raw units:
        // x0 added back).
        assert_eq!(fixed.reinitialize(&[0.7, 0.1]), StepStatus::Accepted);
        let x = fixed.estimate();
        assert!((x[0] - 0.7).abs() < 1e-15 && (x[1] - 0.1).abs() < 1e-15, "{x:?}");
        assert!(x[2].abs() < 1e-15 && x[3].abs() < 1e-15, "{x:?}");
        assert_eq!(dynamic.reinitialize(&[0.7, 0.1]), StepStatus::Accepted);
        assert_eq!(bits(&fixed.estimate()), bits(dynamic.estimate()));
    }
}

#[test]
fn dyn_observer_controller_equals_fixed_controller_on_designs() {
    let model = lesson_model();
    let fb = state_feedback(&model, &real(&[0.9, 0.91, 0.92, 0.93]), &PlaceOptions::default()).unwrap();
    for form in [ObserverForm::Predictor, ObserverForm::Current] {
        let obs =
            observer_gain(&model, &real(&[0.3, 0.35, 0.4, 0.45]), form, &PlaceOptions::default()).unwrap();
        let (lower, upper) = ([0.0, -1.0], [3.0, 0.0]);
        let mut fixed =
            deploy::observer_controller::<f64, 4, 2, 2>(&obs, &fb, Some(&InputLimits { lower, upper }))
                .unwrap();
        let limits = DynInputLimits { lower: &lower, upper: &upper };
        let mut dynamic = deploy::dyn_observer_controller::<f64>(&fb, &obs, Some(&limits)).unwrap();
        let mut clipped = 0;
        for k in 0..500 {
            let t = k as f64 * 0.01;
            let y = [0.3 + 0.3 * t.sin(), -0.2 + 0.2 * (3.0 * t).cos()];
            let a = fixed.step(&y);
            let b = dynamic.step(&y);
            assert_eq!(bits(&a.u), bits(b.u), "{form:?} step {k}");
            assert_eq!(&a.saturated[..], b.saturated);
            assert_eq!(a.status, b.status);
            clipped += usize::from(a.any_saturated());
        }
        assert!(clipped > 0, "the bounds are reached");
        let no_limits = deploy::dyn_observer_controller::<f32>(&fb, &obs, None).unwrap();
        assert_eq!(no_limits.observer().sizes(), (4, 2, 2));
    }
}

#[test]
fn dyn_conversions_refuse_bad_designs() {
    let model = lesson_model();
    let obs = observer_gain(
        &model,
        &real(&[0.3, 0.35, 0.4, 0.45]),
        ObserverForm::Predictor,
        &PlaceOptions::default(),
    )
    .unwrap();
    let fb = state_feedback(&model, &real(&[0.9, 0.91, 0.92, 0.93]), &PlaceOptions::default()).unwrap();
    // A gain of the wrong shape (designs are plain structs: a caller can build any).
    let mut bad = obs.clone();
    bad.gain = DMatrix::zeros(3, 2);
    assert!(matches!(deploy::dyn_observer::<f64>(&bad), Err(Error::Shape { .. })));
    let mut bad_fb = fb.clone();
    bad_fb.gain = DMatrix::zeros(2, 3);
    assert!(matches!(deploy::dyn_observer_controller::<f64>(&bad_fb, &obs, None), Err(Error::Shape { .. })));
    // Saturation bounds of the wrong length or order.
    let short = DynInputLimits { lower: &[0.0], upper: &[1.0] };
    assert!(matches!(
        deploy::dyn_observer_controller::<f64>(&fb, &obs, Some(&short)),
        Err(Error::Runtime(_))
    ));
    let crossed = DynInputLimits { lower: &[1.0, 0.0], upper: &[0.0, 1.0] };
    assert!(matches!(
        deploy::dyn_observer_controller::<f64>(&fb, &obs, Some(&crossed)),
        Err(Error::Runtime(_))
    ));
    // A model with another sample time.
    let StateSpace::Discrete(sys) = &model else { unreachable!() };
    let other =
        DiscreteStateSpace::new(sys.a().clone(), sys.b().clone(), sys.c().clone(), None, 2.0 * sys.ts())
            .unwrap();
    let mut fb_other = fb.clone();
    fb_other.model = StateSpace::Discrete(other);
    assert!(matches!(
        deploy::dyn_observer_controller::<f64>(&fb_other, &obs, None),
        Err(Error::InvalidArgument { .. })
    ));
    // A non-finite gain entry.
    let mut nan = obs.clone();
    nan.gain[(1, 1)] = f64::NAN;
    assert!(matches!(deploy::dyn_observer::<f64>(&nan), Err(Error::Runtime(_))));
}

#[test]
fn reinit_matrix_is_the_pseudo_inverse() {
    let c = DMatrix::from_row_slice(2, 3, &[1.0, 2.0, 0.0, 0.0, 1.0, 1.0]);
    let r = deploy::reinit_matrix(&c).unwrap();
    // Penrose conditions.
    assert!((&c * &r * &c - &c).amax() < 1e-14);
    assert!((&r * &c * &r - &r).amax() < 1e-14);
    assert!(((&c * &r).transpose() - &c * &r).amax() < 1e-14);
    assert!(((&r * &c).transpose() - &r * &c).amax() < 1e-14);
    // Rank-deficient: the zero row gives a zero column.
    let c0 = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 0.0]);
    let r0 = deploy::reinit_matrix(&c0).unwrap();
    assert!((r0 - DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 0.0])).amax() < 1e-15);
    let mut inf = c.clone();
    inf[(0, 0)] = f64::INFINITY;
    assert!(matches!(deploy::reinit_matrix(&inf), Err(Error::NonFinite { .. })));
}
