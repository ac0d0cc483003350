//! Human-readable formatting shared by the subcommands: matrices, complex numbers, verdict lines.

use luenberger::analysis::{ModeVerdict, PairReport, Property};
use luenberger::{Complex, DMatrix};
use std::fmt::Write as _;

/// A matrix as aligned rows, indented by `indent` spaces, entries in `{:>w.prec$e}`-like general format.
pub fn matrix(m: &DMatrix<f64>, indent: usize) -> String {
    let cells: Vec<Vec<String>> =
        (0..m.nrows()).map(|i| (0..m.ncols()).map(|j| number(m[(i, j)])).collect()).collect();
    let width = cells.iter().flatten().map(String::len).max().unwrap_or(1);
    let mut out = String::new();
    for row in cells {
        let _ = write!(out, "{:indent$}[", "");
        let joined: Vec<String> = row.iter().map(|c| format!("{c:>width$}")).collect();
        let _ = writeln!(out, "{}]", joined.join("  "));
    }
    out
}

/// A number with up to 12 significant digits, plain for moderate magnitudes.
pub fn number(x: f64) -> String {
    if x == 0.0 {
        return "0".to_string();
    }
    let ax = x.abs();
    if (1e-4..1e7).contains(&ax) {
        let s = format!("{x:.12}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        format!("{x:.6e}")
    }
}

/// A complex number as `a`, `a + bi` or `a - bi`.
pub fn complex(z: Complex<f64>) -> String {
    if z.im == 0.0 {
        number(z.re)
    } else if z.im > 0.0 {
        format!("{} + {}i", number(z.re), number(z.im))
    } else {
        format!("{} - {}i", number(z.re), number(-z.im))
    }
}

/// The observability/controllability section of the analysis report.
pub fn pair(r: &PairReport) -> String {
    let (word, weak_word, test) = match r.property {
        Property::Observability => ("observable", "detectable", "[λI - A; C]"),
        Property::Controllability => ("controllable", "stabilizable", "[A - λI, B]"),
    };
    let mut out = String::new();
    let verdict = if r.holds { word.to_string() } else { format!("NOT {word}") };
    let _ = writeln!(
        out,
        "  verdict: {verdict}; {}",
        if r.weakly_holds { weak_word.to_string() } else { format!("NOT {weak_word}") }
    );
    let mr = &r.matrix_rank;
    let _ = writeln!(
        out,
        "  Kalman matrix rank {} of {} (tolerance {:.3e}); smallest deciding singular value {:.6e}; condition {:.3e}",
        mr.rank, mr.required, mr.tolerance, mr.sigma_min, mr.condition
    );
    let _ = writeln!(out, "  staircase: {word} part of dimension {} of {}", r.staircase_order, r.states);
    let _ = writeln!(out, "  PBH test per mode (smallest singular value of {test}):");
    for m in &r.modes {
        let v = match m.verdict {
            ModeVerdict::Retained => word.to_string(),
            ModeVerdict::Lost => format!("NOT {word}"),
        };
        let _ = writeln!(
            out,
            "    λ = {:<28} σ_min = {:<14.6e} (tol {:.1e})  {v}, {}",
            complex(m.eigenvalue),
            m.sigma_min,
            m.tolerance,
            if m.stable { "stable" } else { "not stable" }
        );
    }
    let _ = writeln!(out, "  margin: smallest PBH singular value {:.6e}", r.min_mode_sigma);
    let _ = writeln!(out, "  status: {}", r.status);
    if !r.hidden_modes.is_empty() {
        let hidden: Vec<String> = r.hidden_modes.iter().map(|z| complex(*z)).collect();
        let _ = writeln!(out, "  hidden modes: {}", hidden.join(", "));
    }
    if !r.offending_modes.is_empty() {
        let bad: Vec<String> = r.offending_modes.iter().map(|z| complex(*z)).collect();
        let _ = writeln!(
            out,
            "  offending modes (hidden and not stable with margin {}): {}",
            r.stability_margin,
            bad.join(", ")
        );
    }
    for w in &r.warnings {
        let _ = writeln!(out, "  warning: {w}");
    }
    out
}
