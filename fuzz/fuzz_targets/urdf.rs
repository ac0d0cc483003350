//! `load_urdf(text)` on arbitrary text (seeded with the shared robots): a model or a typed
//! `RobotError`, never a panic or a hang. A model that loads is linearized at `q = 0`: the
//! result must be finite or a typed error.
#![no_main]
use libfuzzer_sys::fuzz_target;
use luenberger::DVector;
use luenberger_robot::{linearize, load_urdf, LinearizeOptions, ModelOptions, Workspace};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(model) = load_urdf(text, &ModelOptions::default()) else { return };
    let n = model.dof();
    assert!(n > 0, "a model without a modelled joint loaded");
    let mut ws = Workspace::new(&model);
    if let Ok(lin) = linearize(&model, &mut ws, &DVector::zeros(n), &LinearizeOptions::default()) {
        luenberger_fuzz::assert_finite("A", lin.system.a());
        luenberger_fuzz::assert_finite("B", lin.system.b());
    }
});
