//! Plots of a simulation and of a tuning sweep with plotters, each written as SVG and PNG. Text is laid out and (in
//! PNGs) rasterized in pure Rust with an embedded DejaVu Sans (no system font library). Files are
//! written atomically: drawn to a temporary file in the same directory, then renamed.

use luenberger::design::{TunePoint, TuneReport};
use luenberger::{Complex, SimulationReport, SweepReport};
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::{Path, PathBuf};
use std::sync::Once;

type PlotResult = Result<(), Box<dyn std::error::Error>>;

/// The smallest error norm drawn on a log axis (zeros are drawn here).
pub const LOG_FLOOR: f64 = 1e-18;

const FONT: &str = "sans-serif";

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The font is embedded; registering it cannot fail for valid TTF data.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
    });
}

/// Draws with `$draw` into `dir/$name.svg` and `dir/$name.png`, each through a temporary file.
macro_rules! render {
    ($dir:expr, $name:expr, $size:expr, $draw:ident ( $($arg:expr),* )) => {{
        register_font();
        let dir: &Path = $dir;
        let mut written = Vec::new();
        let svg_final = dir.join(format!("{}.svg", $name));
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, $size).into_drawing_area();
            $draw(&root, $($arg),*)?;
            root.present()?;
        }
        crate::commands::simulate::write_atomic(&svg_final, svg.as_bytes())?;
        written.push(svg_final);
        let png_final = dir.join(format!("{}.png", $name));
        let png_tmp = dir.join(format!(".{}.tmp-{}.png", $name, std::process::id()));
        let drawn: PlotResult = (|| {
            let root = BitMapBackend::new(&png_tmp, $size).into_drawing_area();
            $draw(&root, $($arg),*)?;
            root.present()?;
            Ok(())
        })();
        if let Err(e) = drawn {
            let _ = std::fs::remove_file(&png_tmp);
            return Err(e);
        }
        std::fs::rename(&png_tmp, &png_final)?;
        written.push(png_final);
        Ok::<Vec<PathBuf>, Box<dyn std::error::Error>>(written)
    }};
}

/// `error.svg/png`: the estimation-error norm over time on a log axis.
///
/// # Errors
/// Drawing or file errors.
pub fn error_norm(dir: &Path, r: &SimulationReport) -> Result<Vec<PathBuf>, Box<dyn std::error::Error>> {
    render!(dir, "error", (900, 500), draw_error(r))
}

fn draw_error<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    r: &SimulationReport,
) -> PlotResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let e: Vec<f64> = r.error_norms.iter().map(|v| v.max(LOG_FLOOR)).collect();
    let hi = e.iter().copied().fold(LOG_FLOOR, f64::max) * 2.0;
    let lo = e.iter().copied().fold(f64::INFINITY, f64::min).max(LOG_FLOOR) / 2.0;
    let t_end = (e.len().max(2) - 1) as f64 * r.ts;
    let mut chart = ChartBuilder::on(root)
        .caption("estimation error ‖e‖₂, e = x − estimate", (FONT, 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..t_end, (lo..hi).log_scale())?;
    chart.configure_mesh().x_desc("time (s)").y_desc("error norm").label_style((FONT, 14)).draw()?;
    chart.draw_series(LineSeries::new(
        e.iter().enumerate().map(|(k, &v)| (k as f64 * r.ts, v)),
        BLUE.stroke_width(2),
    ))?;
    Ok(())
}

/// `velocity.svg/png`: per joint, the true velocity, the observer's estimate, the finite
/// difference of the encoder and its low-pass-filtered version.
///
/// # Errors
/// Drawing or file errors.
pub fn velocities(
    dir: &Path,
    r: &SimulationReport,
    names: &[String],
) -> Result<Vec<PathBuf>, Box<dyn std::error::Error>> {
    let pairs = r.metrics.velocity_rms.len();
    if pairs == 0 {
        return Ok(Vec::new());
    }
    let cols = pairs.min(2);
    let rows = pairs.div_ceil(cols);
    let size = (1000u32, (260 * rows as u32).max(300));
    render!(dir, "velocity", size, draw_velocities(r, names, rows, cols))
}

fn draw_velocities<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    r: &SimulationReport,
    names: &[String],
    rows: usize,
    cols: usize,
) -> PlotResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let areas = root.split_evenly((rows, cols));
    let t = |k: usize| k as f64 * r.ts;
    for (i, v) in r.metrics.velocity_rms.iter().enumerate() {
        let truth = r.states.column(v.state);
        let est = r.estimates.column(v.state);
        let fd = r.fd_velocity.column(i);
        let lp = r.filtered_velocity.column(i);
        let span = |s: &[f64]| {
            s.iter().copied().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)))
        };
        // The range follows the truth and the estimate; the raw difference may be clipped.
        let (a, b) = span(&truth);
        let (c, d) = span(&est);
        let (lo, hi) = (a.min(c), b.max(d));
        let pad = ((hi - lo) * 0.1).max(1e-6);
        let t_end = t(truth.len().max(2) - 1);
        let name = names.get(v.output).cloned().unwrap_or_else(|| format!("output {}", v.output));
        let mut chart = ChartBuilder::on(&areas[i])
            .caption(format!("{name}: velocity"), (FONT, 16))
            .margin(8)
            .x_label_area_size(28)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..t_end, (lo - pad)..(hi + pad))?;
        chart.configure_mesh().label_style((FONT, 12)).draw()?;
        let series = |s: &[f64]| s.iter().enumerate().map(|(k, &x)| (t(k), x)).collect::<Vec<_>>();
        chart
            .draw_series(LineSeries::new(series(&fd), RGBColor(200, 200, 200).stroke_width(1)))?
            .label("finite difference")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 16, y)], RGBColor(200, 200, 200)));
        chart
            .draw_series(LineSeries::new(series(&lp), GREEN.stroke_width(1)))?
            .label("low-pass FD")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 16, y)], GREEN));
        chart
            .draw_series(LineSeries::new(series(&truth), BLACK.stroke_width(2)))?
            .label("true")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 16, y)], BLACK));
        chart
            .draw_series(LineSeries::new(series(&est), RED.stroke_width(1)))?
            .label("observer")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 16, y)], RED));
        if i == 0 {
            chart
                .configure_series_labels()
                .label_font((FONT, 11))
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()?;
        }
    }
    Ok(())
}

/// `poles.svg/png`: the z-plane with the unit circle, open-loop poles (eig Ad), controller poles
/// (eig(Ad − Bd K)) and observer poles (eig of the error dynamics).
///
/// # Errors
/// Drawing or file errors.
pub fn pole_map(
    dir: &Path,
    open_loop: &[Complex<f64>],
    controller: &[Complex<f64>],
    observer: &[Complex<f64>],
) -> Result<Vec<PathBuf>, Box<dyn std::error::Error>> {
    render!(dir, "poles", (600, 600), draw_poles(open_loop, controller, observer))
}

fn draw_poles<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    open_loop: &[Complex<f64>],
    controller: &[Complex<f64>],
    observer: &[Complex<f64>],
) -> PlotResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    // The view: every pole and z = 1 with a margin (at a fast sample rate all poles crowd near
    // z = 1, where the whole unit circle would hide them); the unit circle where it is in view.
    let all: Vec<Complex<f64>> =
        open_loop.iter().chain(controller).chain(observer).copied().chain([Complex::new(1.0, 0.0)]).collect();
    let (mut x0, mut x1, mut y0, mut y1) =
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for z in &all {
        x0 = x0.min(z.re);
        x1 = x1.max(z.re);
        y0 = y0.min(z.im);
        y1 = y1.max(z.im);
    }
    let half = ((x1 - x0).max(y1 - y0) * 0.6).max(0.02);
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    let (xr, yr) = ((cx - half)..(cx + half), (cy - half)..(cy + half));
    let mut chart = ChartBuilder::on(root)
        .caption("pole map (z-plane)", (FONT, 20))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(60)
        .build_cartesian_2d(xr.clone(), yr.clone())?;
    chart.configure_mesh().x_desc("Re z").y_desc("Im z").label_style((FONT, 13)).draw()?;
    let circle: Vec<(f64, f64)> = (0..=20_000)
        .map(|d| {
            // From −π to π, so the arc through z = 1 (where fast-sampled poles are) is one piece.
            let a = d as f64 * std::f64::consts::TAU / 20_000.0 - std::f64::consts::PI;
            (a.cos(), a.sin())
        })
        .filter(|(x, y)| xr.contains(x) && yr.contains(y))
        .collect();
    chart.draw_series(LineSeries::new(circle, BLACK.stroke_width(1)))?;
    chart
        .draw_series(open_loop.iter().map(|z| Cross::new((z.re, z.im), 6, BLACK.stroke_width(2))))?
        .label("open loop")
        .legend(|(x, y)| Cross::new((x + 8, y), 5, BLACK));
    chart
        .draw_series(controller.iter().map(|z| Circle::new((z.re, z.im), 5, BLUE.stroke_width(2))))?
        .label("controller")
        .legend(|(x, y)| Circle::new((x + 8, y), 4, BLUE));
    chart
        .draw_series(observer.iter().map(|z| TriangleMarker::new((z.re, z.im), 6, RED.filled())))?
        .label("observer")
        .legend(|(x, y)| TriangleMarker::new((x + 8, y), 5, RED.filled()));
    chart
        .configure_series_labels()
        .label_font((FONT, 12))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

/// `sweep.svg/png`: steady-state estimation error of each sweep run against the scale factor
/// that varies (the first of mass, damping, payload with more than one value), the worst marked.
///
/// # Errors
/// Drawing or file errors.
pub fn sweep(dir: &Path, s: &SweepReport) -> Result<Vec<PathBuf>, Box<dyn std::error::Error>> {
    render!(dir, "sweep", (800, 500), draw_sweep(s))
}

/// The factor a sweep varies: its name and each run's value.
pub fn sweep_axis(s: &SweepReport) -> (&'static str, Vec<f64>) {
    let get =
        |f: fn(&luenberger::Mismatch) -> f64| s.runs.iter().map(|r| f(&r.mismatch)).collect::<Vec<f64>>();
    for (name, v) in [
        ("mass scale", get(|m| m.mass)),
        ("damping scale", get(|m| m.damping)),
        ("payload scale", get(|m| m.payload)),
    ] {
        if v.iter().any(|x| *x != v[0]) {
            return (name, v);
        }
    }
    ("mass scale", get(|m| m.mass))
}

fn draw_sweep<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    s: &SweepReport,
) -> PlotResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let (name, xs) = sweep_axis(s);
    let ys: Vec<f64> = s.runs.iter().map(|r| r.metrics.steady_state_error.max(LOG_FLOOR)).collect();
    let (x0, x1) = xs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
    let pad = ((x1 - x0) * 0.1).max(0.05);
    let hi = ys.iter().copied().fold(LOG_FLOOR, f64::max) * 3.0;
    let lo = ys.iter().copied().fold(f64::INFINITY, f64::min) / 3.0;
    let mut chart = ChartBuilder::on(root)
        .caption("mismatch sweep: steady-state estimation error", (FONT, 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d((x0 - pad)..(x1 + pad), (lo..hi).log_scale())?;
    chart.configure_mesh().x_desc(name).y_desc("RMS ‖e‖, last 10 %").label_style((FONT, 13)).draw()?;
    chart.draw_series(xs.iter().zip(&ys).map(|(&x, &y)| Circle::new((x, y), 5, BLUE.filled())))?;
    if let (Some(&x), Some(&y)) = (xs.get(s.worst), ys.get(s.worst)) {
        chart.draw_series(std::iter::once(Circle::new((x, y), 9, RED.stroke_width(2))))?;
    }
    Ok(())
}

/// `tune.svg/png`: the speed/noise trade-off of a tuning sweep. Each pole-placed point is one
/// speed factor `N` (steps to converge by the tolerance on x, velocity RMS due to noise on y,
/// both on log axes, labelled `N = …`); the Kalman gain's point is a red star and the
/// recommended factor is ringed. Points that do not converge within the step limit, or have no
/// velocity states, are left out (the table lists them).
///
/// # Errors
/// Drawing or file errors.
pub fn tune(dir: &Path, r: &TuneReport) -> Result<Vec<PathBuf>, Box<dyn std::error::Error>> {
    render!(dir, "tune", (800, 550), draw_tune(r))
}

/// `(steps, velocity RMS)` of a tuning point, when both exist and can go on log axes.
fn tune_xy(p: &TunePoint) -> Option<(f64, f64)> {
    let x = p.steps_to_converge? as f64;
    let y = p.velocity_rms?;
    (y.is_finite() && y > 0.0).then_some((x.max(1.0), y))
}

fn draw_tune<DB: DrawingBackend>(root: &DrawingArea<DB, plotters::coord::Shift>, r: &TuneReport) -> PlotResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let placed: Vec<(f64, (f64, f64))> =
        r.points.iter().filter_map(|p| Some((p.factor?, tune_xy(p)?))).collect();
    let kalman = tune_xy(&r.kalman);
    let all: Vec<(f64, f64)> = placed.iter().map(|(_, xy)| *xy).chain(kalman).collect();
    if all.is_empty() {
        return Err("no point of the sweep converges with a velocity RMS to draw".into());
    }
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, 0.0_f64, f64::INFINITY, 0.0_f64);
    for &(x, y) in &all {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    let mut chart = ChartBuilder::on(root)
        .caption("observer speed against noise (luenberger tune)", (FONT, 20))
        .margin(14)
        .x_label_area_size(42)
        .y_label_area_size(80)
        .build_cartesian_2d((x0 / 1.5..x1 * 1.5).log_scale(), (y0 / 1.5..y1 * 1.5).log_scale())?;
    chart
        .configure_mesh()
        .x_desc("steps to converge (log)")
        .y_desc("velocity RMS from noise (log)")
        .x_labels(6)
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_label_formatter(&|y| format!("{y:.2}"))
        .label_style((FONT, 13))
        .draw()?;
    chart
        .draw_series(LineSeries::new(placed.iter().map(|(_, xy)| *xy), BLUE.stroke_width(1)))?
        .label("pole-placed, observer poles = controller poles at N× speed")
        .legend(|(x, y)| Circle::new((x + 8, y), 4, BLUE.filled()));
    chart.draw_series(placed.iter().map(|&(_, xy)| Circle::new(xy, 4, BLUE.filled())))?;
    chart.draw_series(placed.iter().map(|&(n, xy)| {
        EmptyElement::at(xy) + Text::new(format!("N = {n}"), (7, -14), (FONT, 12).into_font())
    }))?;
    if let Some(n) = r.recommended {
        if let Some(&(_, xy)) = placed.iter().find(|(f, _)| *f == n) {
            chart
                .draw_series(std::iter::once(Circle::new(xy, 9, GREEN.stroke_width(2))))?
                .label(format!("recommended: N = {n}"))
                .legend(|(x, y)| Circle::new((x + 8, y), 6, GREEN.stroke_width(2)));
        }
    }
    if let Some(xy) = kalman {
        chart
            .draw_series(std::iter::once(Cross::new(xy, 8, RED.stroke_width(3))))?
            .label("Kalman gain")
            .legend(|(x, y)| Cross::new((x + 8, y), 5, RED.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .label_font((FONT, 12))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;
    Ok(())
}
