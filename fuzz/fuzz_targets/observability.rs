//! `observability` and `controllability` on structured random pairs: `Ok` means a consistent
//! report with finite numbers (the documented exceptions: `condition = inf` when `σ_min = 0`);
//! otherwise a typed error. `ctrb`/`obsv` either return finite matrices or an error.
#![no_main]
use libfuzzer_sys::fuzz_target;
use luenberger::analysis::{
    controllability, ctrb, observability, obsv, AnalysisOptions, AnalysisWarning, PairReport,
};
use luenberger::{ContinuousStateSpace, DiscreteStateSpace, StateSpace};
use luenberger_fuzz::{dim, Entry, MatrixSpec};

#[derive(Debug, arbitrary::Arbitrary)]
struct Input {
    a: MatrixSpec,
    b: MatrixSpec,
    c: MatrixSpec,
    discrete: bool,
    margin: Option<Entry>,
}

fn check(r: &PairReport, n: usize) {
    assert_eq!(r.states, n);
    assert!(r.staircase_order <= n, "{r:?}");
    // The staircase decides, except that PBH losing more modes than it hides overrules it when
    // the output is not scaled far from A (the warning says which).
    assert!(!r.holds || r.staircase_order == n, "{r:?}");
    if !r.holds && r.staircase_order == n {
        let vetoed = r.warnings.iter().any(|w| {
            matches!(w, AnalysisWarning::PbhDisagreement { output_scale: None, pbh_lost, .. } if *pbh_lost > 0)
        });
        assert!(vetoed, "{r:?}");
    }
    assert_eq!(r.hidden_modes.len(), n - r.staircase_order, "{r:?}");
    assert_eq!(r.modes.len(), n, "{r:?}");
    assert!(!r.weakly_holds || r.offending_modes.is_empty(), "{r:?}");
    assert!(r.holds <= r.weakly_holds, "observable but not detectable: {r:?}");
    let mr = &r.matrix_rank;
    assert!(mr.singular_values.iter().all(|s| s.is_finite() && *s >= 0.0), "{r:?}");
    assert!(mr.tolerance.is_finite() && mr.sigma_min.is_finite(), "{r:?}");
    assert!(!mr.condition.is_nan(), "{r:?}");
    for m in &r.modes {
        assert!(m.eigenvalue.re.is_finite() && m.eigenvalue.im.is_finite(), "{r:?}");
        assert!(m.sigma_min.is_finite() && m.tolerance.is_finite(), "{r:?}");
    }
    for z in r.hidden_modes.iter().chain(&r.offending_modes) {
        assert!(z.re.is_finite() && z.im.is_finite(), "{r:?}");
    }
    assert!(r.kalman_time_scale.is_finite() && r.kalman_time_scale > 0.0, "{r:?}");
    if let Some(d) = &r.state_scaling {
        assert!(d.len() == n && d.iter().all(|x| x.is_finite() && *x > 0.0), "{r:?}");
    }
}

fuzz_target!(|data: &[u8]| {
    let mut u = arbitrary::Unstructured::new(data);
    let (Ok(n), Ok(m), Ok(p), Ok(input)) = (dim(&mut u), dim(&mut u), dim(&mut u), u.arbitrary::<Input>())
    else {
        return;
    };
    let a = input.a.build(n, n);
    let b = input.b.build(n, m.max(1));
    let c = input.c.build(p.max(1), n);
    luenberger_fuzz::trace(&format_args!(
        "A = {a:e}B = {b:e}C = {c:e}discrete = {}, margin = {:?}",
        input.discrete,
        input.margin.map(Entry::value)
    ));
    if let Ok(k) = ctrb(&a, &b) {
        luenberger_fuzz::assert_finite("ctrb", &k);
    }
    if let Ok(o) = obsv(&a, &c) {
        luenberger_fuzz::assert_finite("obsv", &o);
    }
    let model = if input.discrete {
        DiscreteStateSpace::new(a, b, c, None, 0.01).map(StateSpace::Discrete)
    } else {
        ContinuousStateSpace::new(a, b, c, None).map(StateSpace::Continuous)
    };
    let Ok(model) = model else { return };
    let opts =
        AnalysisOptions { stability_margin: input.margin.map_or(0.0, Entry::value), ..Default::default() };
    if let Ok(r) = observability(&model, &opts) {
        check(&r, n);
    }
    if let Ok(r) = controllability(&model, &opts) {
        check(&r, n);
    }
});
