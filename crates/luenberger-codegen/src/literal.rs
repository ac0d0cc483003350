//! Number literals at round-trip precision, spelled as each target reads them.

use crate::Language;

/// Shortest text that reads back as the same `f64` (Rust's `{:?}`: always a `.` or an exponent).
fn shortest(x: f64) -> String {
    format!("{x:?}")
}

/// `x` as a literal of `lang` in double precision (`single = false`) or single precision (the
/// value rounded to `f32` and spelled as its shortest round-trip text).
pub fn literal(x: f64, lang: Language, single: bool) -> String {
    if x.is_nan() {
        return match lang {
            Language::C => "NAN".into(),
            Language::Cpp => {
                format!("std::numeric_limits<{}>::quiet_NaN()", if single { "float" } else { "double" })
            }
            Language::Java => if single { "Float.NaN" } else { "Double.NaN" }.into(),
            Language::Python => "np.nan".into(),
            Language::Matlab => "NaN".into(),
            Language::Wolfram => "Indeterminate".into(),
            Language::Rust => if single { "f32::NAN" } else { "f64::NAN" }.into(),
        };
    }
    if x.is_infinite() {
        let sign = if x < 0.0 { "-" } else { "" };
        let body = match lang {
            Language::C => "INFINITY".to_string(),
            Language::Cpp => {
                format!("std::numeric_limits<{}>::infinity()", if single { "float" } else { "double" })
            }
            Language::Java => {
                if single { "Float.POSITIVE_INFINITY" } else { "Double.POSITIVE_INFINITY" }.into()
            }
            Language::Python => "np.inf".into(),
            Language::Matlab => "Inf".into(),
            Language::Wolfram => "Infinity".into(),
            Language::Rust => if single { "f32::INFINITY" } else { "f64::INFINITY" }.into(),
        };
        return format!("{sign}{body}");
    }
    let text = if single { format!("{:?}", x as f32) } else { shortest(x) };
    match lang {
        Language::C | Language::Cpp | Language::Java if single => format!("{text}f"),
        Language::Wolfram => wolfram(&text),
        _ => text,
    }
}

/// `1.5e-7` → ``1.5`*^-7``: the backtick keeps every literal a machine real (a literal with 17
/// digits would otherwise be an arbitrary-precision number in Mathematica).
fn wolfram(text: &str) -> String {
    match text.split_once('e') {
        Some((m, e)) => {
            let m = if m.contains('.') { m.to_string() } else { format!("{m}.") };
            format!("{m}`*^{e}")
        }
        None => format!("{text}`"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn literals_read_back_exactly() {
        for &x in &[0.1, 1.0 / 3.0, -2.5e-7, 1e300, 123456789.0123, 5e-324, -0.0] {
            let t = literal(x, Language::Python, false);
            assert_eq!(t.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{t}");
            if x.abs() > f32::MAX as f64 {
                continue;
            }
            let s = literal(x, Language::C, true);
            let back: f32 = s.trim_end_matches('f').parse().unwrap();
            assert_eq!(back.to_bits(), (x as f32).to_bits(), "{s}");
        }
        assert_eq!(literal(-2.5e-7, Language::Wolfram, false), "-2.5`*^-7");
        assert_eq!(literal(1e20, Language::Wolfram, false), "1.`*^20");
        assert_eq!(literal(0.25, Language::Wolfram, false), "0.25`");
        assert_eq!(literal(f64::NEG_INFINITY, Language::C, false), "-INFINITY");
    }
}
