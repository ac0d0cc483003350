//! Property test of the runtime fault policy (docs/reliability.md, "Runtime fault policy") on the
//! fixed-size and the run-time-sized observer, both forms, with and without a measurement range
//! and an innovation gate: random sequences of steps whose measurements are normal, NaN, ±inf,
//! 1e308, out of range or far from the prediction, and whose inputs are normal or non-finite.
//! After every call: the estimate is finite, both types agree bit for bit, the status is the one
//! the policy prescribes for the input class, a rejected measurement keeps the prediction, and the
//! health counters equal a count kept by the test.
#![cfg(feature = "alloc")]

use luenberger_runtime::{
    DynModel, DynObserver, Fault, Health, LinearModel, Observer, ObserverForm, OperatingPoint, StepStatus,
};
use proptest::prelude::*;

const TS: f64 = 1e-2;
const RANGE: f64 = 10.0;
const GATE: f64 = 2.0;

fn model() -> LinearModel<f64, 4, 2, 2> {
    LinearModel {
        a: [[1.0, 0.0, TS, 0.0], [0.0, 1.0, 0.0, TS], [0.0, 0.0, 0.99, 0.0], [0.0, 0.0, 0.0, 0.99]],
        b: [[0.0, 0.0], [0.0, 0.0], [TS, 0.0], [0.0, TS]],
        c: [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]],
        d: [[0.0; 2]; 2],
    }
}

const L: [[f64; 2]; 4] = [[0.5, 0.0], [0.0, 0.5], [2.0, 0.0], [0.0, 2.0]];
const R: [[f64; 2]; 4] = [[1.0, 0.0], [0.0, 1.0], [0.0, 0.0], [0.0, 0.0]];

fn flat<const C: usize>(m: &[[f64; C]]) -> Vec<f64> {
    m.iter().flatten().copied().collect()
}

fn build(form: ObserverForm, range: bool, gate: bool) -> (Observer<f64, 4, 2, 2>, DynObserver<f64>) {
    let m = model();
    let mut fixed = Observer::<f64, 4, 2, 2>::try_new(form, &m, &L, &OperatingPoint::origin())
        .unwrap()
        .with_reinit(&R)
        .unwrap();
    let (a, b, c, d) = (flat(&m.a), flat(&m.b), flat(&m.c), flat(&m.d));
    let dm = DynModel { nx: 4, nu: 2, ny: 2, a: &a, b: &b, c: &c, d: &d };
    let mut dynamic =
        DynObserver::try_new(form, &dm, &flat(&L), None).unwrap().with_reinit(&flat(&R)).unwrap();
    if range {
        fixed.set_measurement_range(&[-RANGE; 2], &[RANGE; 2]).unwrap();
        dynamic.set_measurement_range(&[-RANGE; 2], &[RANGE; 2]).unwrap();
    }
    if gate {
        fixed.set_innovation_gate(GATE).unwrap();
        dynamic.set_innovation_gate(GATE).unwrap();
    }
    (fixed, dynamic)
}

/// The measurement classes.
fn measurement(kind: u8, base: [f64; 2], predicted: [f64; 2]) -> [f64; 2] {
    match kind {
        0 => [f64::NAN, base[1]],
        1 => [base[0], f64::INFINITY],
        2 => [f64::NEG_INFINITY, f64::NAN],
        3 => [1e308, base[1]],
        4 => [base[0], 2.0 * RANGE],
        // Far from the prediction but inside the range.
        5 => [predicted[0] + 3.0 * GATE, base[1]],
        _ => base,
    }
}

/// Inputs: normal, or with a non-finite entry.
fn input(kind: u8, base: [f64; 2]) -> [f64; 2] {
    match kind {
        0 => [f64::NAN, base[1]],
        1 => [base[0], f64::INFINITY],
        _ => base,
    }
}

/// What the policy prescribes for the measurement `y` against the prediction `x` (predictor form,
/// `update` or the split step, `C = [I 0]`, `D = 0`): `None` when it depends on the data (an
/// accepted 1e308 may overflow the estimate: `Diverged`).
fn expected(y: [f64; 2], x: [f64; 4], u_bad: bool, range: bool, gate: bool) -> Option<StepStatus> {
    use StepStatus::{Accepted, Rejected};
    if u_bad {
        return Some(Rejected(Fault::NonFiniteInput));
    }
    if !finite(&y) {
        return Some(Rejected(Fault::NonFiniteMeasurement));
    }
    if range && y.iter().any(|v| v.abs() > RANGE) {
        return Some(Rejected(Fault::OutOfRange));
    }
    if gate && (0..2).any(|i| (y[i] - x[i]).abs() > GATE) {
        return Some(Rejected(Fault::InnovationGate));
    }
    if y.iter().any(|v| v.abs() > 1e300) {
        return None;
    }
    Some(Accepted)
}

fn finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// The test's own count of the health counters.
#[derive(Default)]
struct Count {
    health: Health,
}

impl Count {
    fn measured(&mut self, st: StepStatus) {
        match st {
            StepStatus::Accepted => {
                self.health.accepted += 1;
                self.health.consecutive_rejected = 0;
            }
            StepStatus::Rejected(f) => {
                self.health.rejected += 1;
                self.health.consecutive_rejected += 1;
                self.health.last_fault = Some(f);
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 192, ..ProptestConfig::default() })]

    #[test]
    fn fault_policy_holds(
        current in any::<bool>(),
        range in any::<bool>(),
        gate in any::<bool>(),
        steps in prop::collection::vec((0u8..12, 0u8..8, 0u8..10, -1.0f64..1.0, -1.0f64..1.0), 1..80),
    ) {
        let form = if current { ObserverForm::Current } else { ObserverForm::Predictor };
        let (mut fixed, mut dynamic) = build(form, range, gate);
        let mut count = Count::default();
        for (k, &(ykind, ukind, op, a, b)) in steps.iter().enumerate() {
            let x = fixed.estimate();
            let base = [x[0] + 0.01 * a, x[1] + 0.01 * b];
            let y = measurement(ykind, base, [x[0], x[1]]);
            let u = input(ukind, [a, b]);
            let u_bad = !finite(&u);
            let before = fixed.clone();
            let (sf, sd) = match op {
                0 => {
                    let s = (fixed.reinitialize(&y), dynamic.reinitialize(&y));
                    if finite(&y) {
                        prop_assert_eq!(s.0, StepStatus::Accepted);
                        prop_assert_eq!(&fixed.estimate()[..], &[y[0], y[1], 0.0, 0.0][..]);
                        count.health.consecutive_rejected = 0;
                    } else {
                        prop_assert_eq!(s.0, StepStatus::Rejected(Fault::NonFiniteMeasurement));
                        prop_assert_eq!(fixed.estimate(), before.estimate());
                        count.health.last_fault = Some(Fault::NonFiniteMeasurement);
                    }
                    s
                }
                1 | 2 => {
                    // The split step: correct, then predict.
                    let c = (fixed.correct(&y), dynamic.correct(&y));
                    prop_assert_eq!(c.0, c.1);
                    let p = (fixed.predict(&u), dynamic.predict(&u));
                    prop_assert_eq!(p.0, p.1);
                    match form {
                        ObserverForm::Predictor => {
                            // Decided in correct (finite, range) or in predict (input, gate).
                            let st = if c.0.is_accepted() { p.0 } else { c.0 };
                            count.measured(st);
                            if !c.0.is_accepted() {
                                if let StepStatus::Rejected(f) = p.0 {
                                    count.health.last_fault = Some(f);
                                }
                            }
                            if !u_bad {
                                if let Some(want) = expected(y, x, false, range, gate) {
                                    prop_assert_eq!(st, want, "step {} class {}", k, ykind);
                                }
                            }
                        }
                        ObserverForm::Current => {
                            count.measured(c.0);
                            if let StepStatus::Rejected(f) = p.0 {
                                count.health.last_fault = Some(f);
                            }
                            if u_bad {
                                prop_assert_eq!(p.0, StepStatus::Rejected(Fault::NonFiniteInput));
                            }
                        }
                    }
                    (p.0, p.1)
                }
                _ => {
                    let s = (fixed.update(&y, &u), dynamic.update(&y, &u));
                    count.measured(s.0);
                    if form == ObserverForm::Predictor {
                        if let Some(want) = expected(y, x, u_bad, range, gate) {
                            prop_assert_eq!(s.0, want, "step {} class {}", k, ykind);
                        }
                    } else if u_bad {
                        prop_assert_eq!(s.0, StepStatus::Rejected(Fault::NonFiniteInput));
                    } else if ykind <= 2 {
                        prop_assert_eq!(s.0, StepStatus::Rejected(Fault::NonFiniteMeasurement));
                    }
                    // A rejected measurement keeps the prediction (predictor form); a non-finite
                    // input leaves the estimate unchanged.
                    if u_bad {
                        prop_assert_eq!(fixed.estimate(), before.estimate());
                    } else if form == ObserverForm::Predictor && !s.0.is_accepted() && s.0 != StepStatus::Rejected(Fault::Diverged) {
                        let mut open_loop = before.clone();
                        open_loop.predict(&u);
                        prop_assert_eq!(fixed.estimate(), open_loop.estimate());
                    }
                    s
                }
            };
            prop_assert_eq!(sf, sd);
            prop_assert!(finite(&fixed.estimate()), "step {}: {:?}", k, fixed.estimate());
            prop_assert_eq!(bits(&fixed.estimate()), bits(dynamic.estimate()));
            prop_assert_eq!(fixed.health(), dynamic.health());
            prop_assert_eq!(fixed.health(), count.health, "step {}", k);
        }
        fixed.clear_health();
        prop_assert_eq!(fixed.health(), Health::new());
    }
}

/// A diverging model (`Ad = 1e200 I`): the step that would overflow keeps the previous estimate
/// and reports `Diverged`, in both forms and both types.
#[test]
fn divergence_keeps_the_previous_estimate() {
    for form in [ObserverForm::Predictor, ObserverForm::Current] {
        let m = LinearModel::<f64, 1, 1, 1> { a: [[1e200]], b: [[0.0]], c: [[1.0]], d: [[0.0]] };
        let mut fixed =
            Observer::<f64, 1, 1, 1>::try_new(form, &m, &[[0.0]], &OperatingPoint::origin()).unwrap();
        let dm = DynModel { nx: 1, nu: 1, ny: 1, a: &[1e200], b: &[0.0], c: &[1.0], d: &[0.0] };
        let mut dynamic = DynObserver::<f64>::try_new(form, &dm, &[0.0], None).unwrap();
        fixed.reset(&[1.0]);
        dynamic.reset(&[1.0]).unwrap();
        let mut statuses = Vec::new();
        for _ in 0..4 {
            let a = fixed.update(&[0.0], &[0.0]);
            assert_eq!(a, dynamic.update(&[0.0], &[0.0]));
            assert!(fixed.estimate()[0].is_finite());
            assert_eq!(fixed.estimate()[0].to_bits(), dynamic.estimate()[0].to_bits());
            statuses.push(a);
        }
        assert!(statuses.contains(&StepStatus::Rejected(Fault::Diverged)), "{form:?}: {statuses:?}");
        let h = fixed.health();
        assert_eq!(h.last_fault, Some(Fault::Diverged));
        assert_eq!(h.accepted + h.rejected, 4);
    }
}

#[test]
fn configuration_is_validated() {
    use luenberger_runtime::RuntimeError;
    let (mut fixed, mut dynamic) = build(ObserverForm::Predictor, false, false);
    assert_eq!(fixed.set_innovation_gate(-1.0), Err(RuntimeError::InvalidGate));
    assert_eq!(dynamic.set_innovation_gate(f64::NAN), Err(RuntimeError::InvalidGate));
    assert_eq!(
        fixed.set_measurement_range(&[0.0, 1.0], &[1.0, 0.0]),
        Err(RuntimeError::InvalidRange { output: 1 })
    );
    assert_eq!(
        dynamic.set_measurement_range(&[f64::NAN, 0.0], &[1.0, 1.0]),
        Err(RuntimeError::InvalidRange { output: 0 })
    );
    assert!(matches!(dynamic.set_measurement_range(&[0.0], &[1.0]), Err(RuntimeError::Length { .. })));
    assert_eq!(fixed.measurement_range(), None);
    assert_eq!(fixed.innovation_gate(), 0.0);
    // Without a re-initialisation matrix the call is refused.
    let mut bare =
        Observer::<f64, 4, 2, 2>::try_new(ObserverForm::Predictor, &model(), &L, &OperatingPoint::origin())
            .unwrap();
    assert_eq!(bare.reinitialize(&[0.0, 0.0]), StepStatus::Rejected(Fault::NoReinitMatrix));
    assert!(bare.with_reinit(&[[f64::NAN, 0.0]; 4]).is_err());
}
