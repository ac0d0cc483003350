//! `observer_gain(model, poles, form, options)` on structured random continuous and discrete
//! models: `Ok` means a finite gain whose error dynamics (`A − L C`, or `(I − M C) Ad` in the
//! current form) have the reported poles; otherwise a typed error.
#![no_main]
use libfuzzer_sys::fuzz_target;
use luenberger::{
    observer_gain, ContinuousStateSpace, DMatrix, DiscreteStateSpace, StateSpace, ObserverForm, PlaceOptions,
};
use luenberger_fuzz::{check_placement, dim, fro, Entry, MatrixSpec, PoleSpec};

#[derive(Debug, arbitrary::Arbitrary)]
struct Input {
    a: MatrixSpec,
    c: MatrixSpec,
    poles: PoleSpec,
    exact_count: bool,
    discrete: Option<Entry>,
    current: bool,
}

fuzz_target!(|data: &[u8]| {
    let mut u = arbitrary::Unstructured::new(data);
    let (Ok(n), Ok(p), Ok(input)) = (dim(&mut u), dim(&mut u), u.arbitrary::<Input>()) else { return };
    let a = input.a.build(n, n);
    let c = input.c.build(p.max(1).min(n.max(1)), n);
    let b = DMatrix::from_element(n, 1, 1.0);
    let model = match input.discrete {
        None => ContinuousStateSpace::new(a.clone(), b, c.clone(), None).map(StateSpace::Continuous),
        Some(ts) => DiscreteStateSpace::new(a.clone(), b, c.clone(), None, ts.value()).map(StateSpace::Discrete),
    };
    let Ok(model) = model else { return };
    let poles = input.poles.build(n, input.exact_count);
    luenberger_fuzz::trace(&format_args!(
        "A = {a:e}C = {c:e}discrete = {:?}\npoles = {poles:?}\ncurrent = {}",
        input.discrete.map(Entry::value),
        input.current
    ));
    let form = if input.current { ObserverForm::Current } else { ObserverForm::Predictor };
    if let Ok(design) = observer_gain(&model, &poles, form, &PlaceOptions::default()) {
        let l = &design.gain;
        luenberger_fuzz::assert_finite("observer gain", l);
        let (closed, scale) = match form {
            ObserverForm::Predictor => (&a - l * &c, fro(&a) + fro(l) * fro(&c)),
            ObserverForm::Current => {
                let i = DMatrix::<f64>::identity(n, n);
                ((&i - l * &c) * &a, fro(&a) * (1.0 + fro(l) * fro(&c)))
            }
        };
        check_placement(&closed, scale, &design.report);
    }
});
