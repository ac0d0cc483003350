//! The CLI's design-file parser (`crates/luenberger-cli/src/design_file.rs`, compiled into
//! `luenberger_fuzz::design_file`) on arbitrary text, as TOML or JSON
//! (first byte), seeded with the examples' design files: a `DesignFile` or a `FileError`, never a
//! panic or a hang. A file that parses is turned into its model and discrete model (except
//! `kind = "urdf"`, which reads another file): finite matrices or a `FileError`.
#![no_main]
use libfuzzer_sys::fuzz_target;
use luenberger_fuzz::design_file::{parse, ModelSpec};
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Some((&first, rest)) = data.split_first() else { return };
    let Ok(text) = std::str::from_utf8(rest) else { return };
    let path = Path::new(if first & 1 == 1 { "fuzz.json" } else { "fuzz.toml" });
    let file = match parse(path, text) {
        Ok(f) => f,
        Err(e) => {
            // The message is printed by the CLI: building it must not panic either.
            let _ = e.to_string();
            return;
        }
    };
    if matches!(file.model, ModelSpec::Urdf(_)) {
        return;
    }
    match file.model() {
        Ok(m) => {
            for (what, x) in [("A", m.a()), ("B", m.b()), ("C", m.c()), ("D", m.d())] {
                luenberger_fuzz::assert_finite(what, x);
            }
        }
        Err(e) => {
            let _ = e.to_string();
            return;
        }
    }
    if let Ok(Some(d)) = file.discrete_model(None) {
        for (what, x) in [("Ad", d.a()), ("Bd", d.b()), ("Cd", d.c()), ("Dd", d.d())] {
            luenberger_fuzz::assert_finite(what, x);
        }
    }
});
