//! The generated text is pinned by insta snapshots (`tests/snapshots/`), so any change in the
//! output of a template is a reviewed change (`cargo insta review`). One small design (a
//! discretized double integrator with a controller, a measurement range and a gate) exercises
//! every optional block of every template.

use luenberger::{
    observer_gain, state_feedback, Complex, DiscreteStateSpace, ObserverForm, PlaceOptions, StateSpace,
};
use luenberger_codegen::{build, generate, DeployOptions, Language, Names, Precision, Source, Spec};
use nalgebra::dmatrix;

fn spec(form: ObserverForm) -> Spec {
    let sys = DiscreteStateSpace::new(
        dmatrix![1.0, 0.01; 0.0, 1.0],
        dmatrix![0.00005; 0.01],
        dmatrix![1.0, 0.0],
        None,
        0.01,
    )
    .unwrap();
    let model = StateSpace::Discrete(sys);
    let o = PlaceOptions::default();
    let obs = observer_gain(&model, &[Complex::new(0.5, 0.0), Complex::new(0.6, 0.0)], form, &o).unwrap();
    let ctl = state_feedback(&model, &[Complex::new(0.9, 0.05), Complex::new(0.9, -0.05)], &o).unwrap();
    let options = DeployOptions {
        u_min: Some(vec![-2.0]),
        u_max: Some(vec![2.0]),
        y_min: Some(vec![-1.0]),
        y_max: Some(vec![1.0]),
        gate: Some(0.5),
    };
    build(Names::new("axis").unwrap(), Source::new("snapshot test", "axis"), &obs, Some(&ctl), &options)
        .unwrap()
}

#[test]
fn generated_text_is_pinned() {
    for (form, tag) in [(ObserverForm::Predictor, "predictor"), (ObserverForm::Current, "current")] {
        let s = spec(form);
        for lang in Language::ALL {
            for f in generate(&s, lang, Precision::F64).unwrap() {
                insta::assert_snapshot!(format!("{tag}__{}", f.path), f.contents);
            }
        }
    }
    for lang in [Language::C, Language::Rust] {
        for f in generate(&spec(ObserverForm::Predictor), lang, Precision::F32).unwrap() {
            insta::assert_snapshot!(format!("f32__{}", f.path), f.contents);
        }
    }
}

#[test]
fn rejected_inputs_are_typed_errors() {
    let s = spec(ObserverForm::Predictor);
    assert!(generate(&s, Language::Wolfram, Precision::F32).is_err());
    assert!("fortran".parse::<Language>().is_err());
    assert!("f16".parse::<Precision>().is_err());
    for bad in ["", "2dof", "class", "axis!", "naïve", "while", &"x".repeat(41)] {
        assert!(Names::new(bad).is_err(), "{bad:?}");
    }
}
