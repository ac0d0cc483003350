//! The run-time-sized types run the fixed-size step bit for bit: random models of several sizes,
//! both forms, an operating point with drift and `D ≠ 0`, the one-call and the split step, the
//! observer-controller with saturation, and both scalar types. Bitwise equality is stronger than
//! the 1e-15 relative agreement asked for; it holds because both types run the same slice kernels
//! in the same order (src/step.rs).
#![cfg(feature = "alloc")]

use luenberger_runtime::{
    DynInputLimits, DynModel, DynObserver, DynObserverController, DynOperatingPoint, InputLimits,
    LinearModel, Observer, ObserverController, ObserverForm, OperatingPoint, StepStatus,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A random model (row-major), gains and operating point.
struct Data {
    nx: usize,
    nu: usize,
    ny: usize,
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    d: Vec<f64>,
    l: Vec<f64>,
    k: Vec<f64>,
    x0: Vec<f64>,
    u0: Vec<f64>,
    y0: Vec<f64>,
    drift: Vec<f64>,
}

fn uniform(rng: &mut ChaCha8Rng, n: usize, scale: f64) -> Vec<f64> {
    (0..n).map(|_| scale * rng.gen_range(-1.0..1.0)).collect()
}

fn random(rng: &mut ChaCha8Rng, nx: usize, nu: usize, ny: usize) -> Data {
    let s = 0.9 / (nx as f64).sqrt();
    Data {
        nx,
        nu,
        ny,
        a: uniform(rng, nx * nx, s),
        b: uniform(rng, nx * nu, 1.0),
        c: uniform(rng, ny * nx, 1.0),
        d: uniform(rng, ny * nu, 0.5),
        l: uniform(rng, nx * ny, 0.3 / (ny as f64).sqrt()),
        k: uniform(rng, nu * nx, 2.0),
        x0: uniform(rng, nx, 2.0),
        u0: uniform(rng, nu, 2.0),
        y0: uniform(rng, ny, 2.0),
        drift: uniform(rng, nx, 0.01),
    }
}

fn grid<const R: usize, const C: usize>(v: &[f64]) -> [[f64; C]; R] {
    core::array::from_fn(|i| core::array::from_fn(|j| v[i * C + j]))
}

fn arr<const N: usize>(v: &[f64]) -> [f64; N] {
    core::array::from_fn(|i| v[i])
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn bits32(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn dyn_observer(form: ObserverForm, d: &Data) -> DynObserver<f64> {
    let model = DynModel { nx: d.nx, nu: d.nu, ny: d.ny, a: &d.a, b: &d.b, c: &d.c, d: &d.d };
    let op = DynOperatingPoint { x: &d.x0, u: &d.u0, y: &d.y0, drift: &d.drift };
    DynObserver::try_new(form, &model, &d.l, Some(&op)).unwrap()
}

macro_rules! agree {
    ($name:ident, $nx:literal, $nu:literal, $ny:literal) => {
        #[test]
        fn $name() {
            let mut rng = ChaCha8Rng::seed_from_u64(0x5eed + $nx * 100 + $nu * 10 + $ny);
            let mut saturated = 0;
            for form in [ObserverForm::Predictor, ObserverForm::Current] {
                for _trial in 0..3 {
                    let d = random(&mut rng, $nx, $nu, $ny);
                    let model = LinearModel::<f64, $nx, $nu, $ny> {
                        a: grid(&d.a),
                        b: grid(&d.b),
                        c: grid(&d.c),
                        d: grid(&d.d),
                    };
                    let op = OperatingPoint::<f64, $nx, $nu, $ny> {
                        x: arr(&d.x0),
                        u: arr(&d.u0),
                        y: arr(&d.y0),
                        drift: arr(&d.drift),
                    };
                    let mut fixed =
                        Observer::<f64, $nx, $nu, $ny>::try_new(form, &model, &grid(&d.l), &op).unwrap();
                    let mut dynamic = dyn_observer(form, &d);
                    assert_eq!(fixed.gain().concat(), dynamic.gain());
                    let start = uniform(&mut rng, $nx, 1.0);
                    fixed.reset(&arr(&start));
                    dynamic.reset(&start).unwrap();
                    let mut f32_fixed = fixed.cast::<f32>();
                    let mut f32_dyn = dynamic.cast::<f32>();
                    for k in 0..200 {
                        let y = uniform(&mut rng, $ny, 3.0);
                        let u = uniform(&mut rng, $nu, 3.0);
                        let (sf, sd) = if k % 7 == 3 {
                            // The split step.
                            let a = (fixed.correct(&arr(&y)), dynamic.correct(&y));
                            assert_eq!(a.0, a.1, "correct status, step {k}");
                            (fixed.predict(&arr(&u)), dynamic.predict(&u))
                        } else {
                            (fixed.update(&arr(&y), &arr(&u)), dynamic.update(&y, &u))
                        };
                        assert_eq!(sf, StepStatus::Accepted);
                        assert_eq!(sf, sd, "status, step {k}");
                        assert_eq!(bits(&fixed.estimate()), bits(dynamic.estimate()), "{form:?} step {k}");
                        assert_eq!(bits(fixed.estimate_deviation()), bits(dynamic.estimate_deviation()));
                        let y32: Vec<f32> = y.iter().map(|&v| v as f32).collect();
                        let u32_: Vec<f32> = u.iter().map(|&v| v as f32).collect();
                        f32_fixed
                            .update(&core::array::from_fn(|i| y32[i]), &core::array::from_fn(|i| u32_[i]));
                        f32_dyn.update(&y32, &u32_);
                        assert_eq!(bits32(&f32_fixed.estimate()), bits32(f32_dyn.estimate()), "f32 step {k}");
                    }
                    assert_eq!(fixed.health(), dynamic.health());
                    assert_eq!(fixed.health().accepted, 200);
                    let mut out = vec![0.0; $nx];
                    dynamic.estimate_into(&mut out).unwrap();
                    assert_eq!(bits(&out), bits(&fixed.estimate()));

                    // The observer-controller, with saturation on every input.
                    // Bounds close around u0, so some steps clip and some do not.
                    let lower = d.u0.iter().map(|v| v - 0.1 - 0.1 * rng.gen::<f64>()).collect::<Vec<_>>();
                    let upper = d.u0.iter().map(|v| v + 0.1 + 0.1 * rng.gen::<f64>()).collect::<Vec<_>>();
                    let fixed_obs =
                        Observer::<f64, $nx, $nu, $ny>::try_new(form, &model, &grid(&d.l), &op).unwrap();
                    let mut fctl = ObserverController::<f64, $nx, $nu, $ny>::try_new(
                        fixed_obs,
                        &grid(&d.k),
                        &InputLimits { lower: arr(&lower), upper: arr(&upper) },
                    )
                    .unwrap();
                    let limits = DynInputLimits { lower: &lower, upper: &upper };
                    let mut dctl =
                        DynObserverController::try_new(dyn_observer(form, &d), &d.k, Some(&limits)).unwrap();
                    for k in 0..200 {
                        let y = uniform(&mut rng, $ny, 3.0);
                        let fo = fctl.step(&arr(&y));
                        let dout = dctl.step(&y);
                        assert_eq!(bits(&fo.u), bits(dout.u), "command, step {k}");
                        assert_eq!(&fo.saturated[..], dout.saturated);
                        assert_eq!(fo.status, dout.status);
                        saturated += usize::from(fo.any_saturated());
                        assert_eq!(bits(&fctl.observer().estimate()), bits(dctl.observer().estimate()));
                    }
                }
            }
            // The test exercises the saturation branch.
            assert!(saturated > 0);
        }
    };
}

agree!(sizes_1_1_1, 1, 1, 1);
agree!(sizes_2_1_1, 2, 1, 1);
agree!(sizes_3_1_2, 3, 1, 2);
agree!(sizes_4_2_2, 4, 2, 2);
agree!(sizes_5_2_3, 5, 2, 3);
agree!(sizes_6_2_3, 6, 2, 3);
agree!(sizes_7_3_4, 7, 3, 4);
agree!(sizes_14_7_7, 14, 7, 7);

#[test]
fn wrong_lengths_are_a_shape_fault_not_a_panic() {
    use luenberger_runtime::Fault;
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for form in [ObserverForm::Predictor, ObserverForm::Current] {
        let d = random(&mut rng, 3, 2, 2);
        let mut obs = dyn_observer(form, &d);
        let before = obs.estimate().to_vec();
        let shape = StepStatus::Rejected(Fault::Shape);
        assert_eq!(obs.update(&[1.0], &[0.0, 0.0]), shape);
        assert_eq!(obs.update(&[1.0, 2.0], &[0.0]), shape);
        assert_eq!(obs.correct(&[1.0, 2.0, 3.0]), shape);
        assert_eq!(obs.predict(&[]), shape);
        assert_eq!(obs.reinitialize(&[1.0]), shape);
        assert_eq!(obs.estimate(), &before[..]);
        let h = obs.health();
        assert_eq!((h.rejected, h.consecutive_rejected, h.last_fault), (3, 3, Some(Fault::Shape)));
        assert!(obs.reset(&[0.0; 2]).is_err());
        assert!(obs.estimate_into(&mut [0.0; 4]).is_err());
        let mut ctl = DynObserverController::try_new(obs, &d.k, None).unwrap();
        let out = ctl.step(&[1.0]);
        assert_eq!(out.status, shape);
        assert_eq!(out.u.len(), 2);
    }
}

#[test]
fn construction_rejects_bad_data_with_typed_errors() {
    use luenberger_runtime::RuntimeError;
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let d = random(&mut rng, 3, 1, 2);
    let good = DynModel { nx: 3, nu: 1, ny: 2, a: &d.a, b: &d.b, c: &d.c, d: &d.d };
    let short = DynModel { a: &d.a[..8], ..good };
    assert_eq!(
        DynObserver::try_new(ObserverForm::Predictor, &short, &d.l, None).unwrap_err(),
        RuntimeError::Length { what: "A", expected: 9, actual: 8 }
    );
    let mut c = d.c.clone();
    c[4] = f64::NAN;
    let nan = DynModel { c: &c, ..good };
    assert_eq!(
        DynObserver::try_new(ObserverForm::Current, &nan, &d.l, None).unwrap_err(),
        RuntimeError::NonFinite { what: "C", row: 1, col: 1 }
    );
    let empty = DynModel { nx: 0, a: &[], b: &[], c: &[], d: &d.d, ..good };
    assert!(matches!(
        DynObserver::try_new(ObserverForm::Predictor, &empty, &[], None),
        Err(RuntimeError::Dimension { .. })
    ));
    let huge = DynModel { nx: usize::MAX / 2, ..good };
    assert!(DynObserver::try_new(ObserverForm::Predictor, &huge, &d.l, None).is_err());
    let obs = DynObserver::try_new(ObserverForm::Predictor, &good, &d.l, None).unwrap();
    assert!(matches!(obs.clone().with_reinit(&[1.0; 5]), Err(RuntimeError::Length { .. })));
    let bad = DynInputLimits { lower: &[1.0], upper: &[0.0] };
    assert_eq!(
        DynObserverController::try_new(obs.clone(), &d.k, Some(&bad)).unwrap_err(),
        RuntimeError::InvalidLimits { input: 0 }
    );
    let short_limits = DynInputLimits { lower: &[], upper: &[0.0] };
    assert!(matches!(
        DynObserverController::try_new(obs, &d.k, Some(&short_limits)),
        Err(RuntimeError::Length { .. })
    ));
}
