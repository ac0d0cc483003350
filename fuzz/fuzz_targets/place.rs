//! `place(A, B, poles, options)` on structured random matrices: `Ok` means a finite gain whose
//! closed loop `A − B K` has the reported poles; otherwise a typed error. Never a panic or a hang.
#![no_main]
use libfuzzer_sys::fuzz_target;
use luenberger::{place, PlaceOptions, PlacementMethod};
use luenberger_fuzz::{check_placement, dim, fro, MatrixSpec, PoleSpec};

#[derive(Debug, arbitrary::Arbitrary)]
struct Input {
    a: MatrixSpec,
    b: MatrixSpec,
    poles: PoleSpec,
    exact_count: bool,
    method: u8,
}

fuzz_target!(|data: &[u8]| {
    let mut u = arbitrary::Unstructured::new(data);
    let (Ok(n), Ok(m), Ok(input)) = (dim(&mut u), dim(&mut u), u.arbitrary::<Input>()) else { return };
    let a = input.a.build(n, n);
    let b = input.b.build(n, m.max(1).min(n.max(1)));
    let poles = input.poles.build(n, input.exact_count);
    let method =
        [PlacementMethod::Auto, PlacementMethod::Robust, PlacementMethod::Schur, PlacementMethod::Ackermann]
            [usize::from(input.method) % 4];
    let options = PlaceOptions { method, ..PlaceOptions::default() };
    luenberger_fuzz::trace(&format_args!("A = {a:e}B = {b:e}poles = {poles:?}\nmethod = {method:?}"));
    if let Ok((k, report)) = place(&a, &b, &poles, &options) {
        luenberger_fuzz::assert_finite("gain K", &k);
        let scale = fro(&a) + fro(&b) * fro(&k);
        check_placement(&(&a - &b * &k), scale, &report);
    }
});
