//! `discretize(sys, ts, method)` on structured random models, every method: `Ok` means finite
//! `(Ad, Bd, Cd, Dd)` with the sample time asked for; otherwise a typed error.
#![no_main]
use libfuzzer_sys::fuzz_target;
use luenberger::{discretize, ContinuousStateSpace, Method};
use luenberger_fuzz::{dim, Entry, MatrixSpec};

#[derive(Debug, arbitrary::Arbitrary)]
struct Input {
    a: MatrixSpec,
    b: MatrixSpec,
    c: MatrixSpec,
    d: Option<MatrixSpec>,
    ts: Entry,
    method: u8,
    prewarp: Option<Entry>,
}

fuzz_target!(|data: &[u8]| {
    let mut u = arbitrary::Unstructured::new(data);
    let (Ok(n), Ok(m), Ok(p), Ok(input)) = (dim(&mut u), dim(&mut u), dim(&mut u), u.arbitrary::<Input>())
    else {
        return;
    };
    let (m, p) = (m.max(1), p.max(1));
    let Ok(sys) = ContinuousStateSpace::new(
        input.a.build(n, n),
        input.b.build(n, m),
        input.c.build(p, n),
        input.d.as_ref().map(|d| d.build(p, m)),
    ) else {
        return;
    };
    let method = match input.method % 5 {
        0 => Method::Zoh,
        1 => Method::Foh,
        2 => Method::Tustin { prewarp: input.prewarp.map(Entry::value) },
        3 => Method::ForwardEuler,
        _ => Method::BackwardEuler,
    };
    let ts = input.ts.value();
    luenberger_fuzz::trace(&format_args!(
        "A = {:e}B = {:e}C = {:e}D = {:e}ts = {:e}, method = {method:?}",
        sys.a(),
        sys.b(),
        sys.c(),
        sys.d(),
        input.ts.value()
    ));
    if let Ok(d) = discretize(&sys, ts, method) {
        assert_eq!(d.ts(), ts);
        for (what, mat) in [("Ad", d.a()), ("Bd", d.b()), ("Cd", d.c()), ("Dd", d.d())] {
            luenberger_fuzz::assert_finite(what, mat);
        }
    }
});
