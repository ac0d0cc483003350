//! The Python `Observer`: the no_std runtime's `Observer<f64, NX, NU, NY>` itself for the sizes
//! robots use, and the runtime's run-time-sized `DynObserver<f64>` for every other size (it
//! allocates once at construction and runs the same step over slices, bit for bit the same
//! arithmetic), so Python runs the deployed loop's arithmetic at any size.

use luenberger::DMatrix;
use luenberger_runtime::{
    DynModel, DynOperatingPoint, LinearModel, Observer, ObserverForm, OperatingPoint, RuntimeError,
};

/// Object-safe face of `Observer<f64, NX, NU, NY>` over slices (lengths checked by the caller).
pub trait StepObserver: Send + Sync {
    fn update(&mut self, y: &[f64], u: &[f64]);
    fn predict(&mut self, u: &[f64]);
    fn correct(&mut self, y: &[f64]);
    fn estimate(&self) -> Vec<f64>;
    fn reset(&mut self, xhat0: &[f64]);
}

fn arr<const N: usize>(v: &[f64]) -> [f64; N] {
    let mut out = [0.0; N];
    out.copy_from_slice(v);
    out
}

fn grid<const R: usize, const C: usize>(m: &DMatrix<f64>) -> [[f64; C]; R] {
    let mut out = [[0.0; C]; R];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = m[(i, j)];
        }
    }
    out
}

impl<const NX: usize, const NU: usize, const NY: usize> StepObserver for Observer<f64, NX, NU, NY> {
    fn update(&mut self, y: &[f64], u: &[f64]) {
        Observer::update(self, &arr(y), &arr(u));
    }
    fn predict(&mut self, u: &[f64]) {
        Observer::predict(self, &arr(u));
    }
    fn correct(&mut self, y: &[f64]) {
        Observer::correct(self, &arr(y));
    }
    fn estimate(&self) -> Vec<f64> {
        Observer::estimate(self).to_vec()
    }
    fn reset(&mut self, xhat0: &[f64]) {
        Observer::reset(self, &arr(xhat0));
    }
}

impl StepObserver for luenberger_runtime::DynObserver<f64> {
    fn update(&mut self, y: &[f64], u: &[f64]) {
        luenberger_runtime::DynObserver::update(self, y, u);
    }
    fn predict(&mut self, u: &[f64]) {
        luenberger_runtime::DynObserver::predict(self, u);
    }
    fn correct(&mut self, y: &[f64]) {
        luenberger_runtime::DynObserver::correct(self, y);
    }
    fn estimate(&self) -> Vec<f64> {
        luenberger_runtime::DynObserver::estimate(self).to_vec()
    }
    fn reset(&mut self, xhat0: &[f64]) {
        // Lengths are checked by the caller and values by the Python layer; a refusal leaves the
        // estimate unchanged, as the fixed-size reset of finite data never refuses.
        let _ = luenberger_runtime::DynObserver::reset(self, xhat0);
    }
}

/// Row-major copy of a matrix, the run-time-sized runtime's storage order.
fn row_major(m: &DMatrix<f64>) -> Vec<f64> {
    m.transpose().as_slice().to_vec()
}

/// The run-time-sized runtime observer, for sizes without a compiled kernel.
pub fn build_dyn(p: &Parts<'_>) -> Result<Box<dyn StepObserver>, RuntimeError> {
    let (a, b, c, d, l) = (row_major(p.a), row_major(p.b), row_major(p.c), row_major(p.d), row_major(p.gain));
    let model = DynModel { nx: p.a.nrows(), nu: p.b.ncols(), ny: p.c.nrows(), a: &a, b: &b, c: &c, d: &d };
    let drift = vec![0.0; p.a.nrows()];
    let op = DynOperatingPoint { x: p.x0, u: p.u0, y: p.y0, drift: &drift };
    Ok(Box::new(luenberger_runtime::DynObserver::<f64>::try_new(p.form, &model, &l, Some(&op))?))
}

/// Everything needed to build an observer, already validated by the design crate's types.
pub struct Parts<'a> {
    pub form: ObserverForm,
    pub a: &'a DMatrix<f64>,
    pub b: &'a DMatrix<f64>,
    pub c: &'a DMatrix<f64>,
    pub d: &'a DMatrix<f64>,
    pub gain: &'a DMatrix<f64>,
    pub x0: &'a [f64],
    pub u0: &'a [f64],
    pub y0: &'a [f64],
}

fn build<const NX: usize, const NU: usize, const NY: usize>(
    p: &Parts<'_>,
) -> Result<Box<dyn StepObserver>, RuntimeError> {
    let model = LinearModel::<f64, NX, NU, NY> { a: grid(p.a), b: grid(p.b), c: grid(p.c), d: grid(p.d) };
    let op = OperatingPoint::<f64, NX, NU, NY> { x: arr(p.x0), u: arr(p.u0), y: arr(p.y0), drift: [0.0; NX] };
    let l: [[f64; NY]; NX] = grid(p.gain);
    Ok(Box::new(Observer::<f64, NX, NU, NY>::try_new(p.form, &model, &l, &op)?))
}

macro_rules! sizes {
    ($p:expr, $n:expr, $m:expr, $q:expr; $(($nx:literal, $nu:literal, $ny:literal)),* $(,)?) => {
        match ($n, $m, $q) {
            $(($nx, $nu, $ny) => Some(build::<$nx, $nu, $ny>($p)),)*
            _ => None,
        }
    };
}

/// Builds the runtime observer for the model's sizes: the compiled fixed-size kernel where one
/// exists (n <= 4 states with up to 4 inputs and 4 outputs, and robot sizes 2k/k/k for k = 1..7),
/// the run-time-sized one otherwise.
pub fn make(p: &Parts<'_>) -> Result<Box<dyn StepObserver>, RuntimeError> {
    compiled(p).unwrap_or_else(|| build_dyn(p))
}

/// The compiled fixed-size observer, or `None` when the size is not compiled in.
pub fn compiled(p: &Parts<'_>) -> Option<Result<Box<dyn StepObserver>, RuntimeError>> {
    let (n, m, q) = (p.a.nrows(), p.b.ncols(), p.c.nrows());
    sizes!(p, n, m, q;
        (1, 1, 1), (1, 1, 2), (1, 1, 3), (1, 1, 4), (1, 2, 1), (1, 2, 2), (1, 2, 3), (1, 2, 4),
        (1, 3, 1), (1, 3, 2), (1, 3, 3), (1, 3, 4), (1, 4, 1), (1, 4, 2), (1, 4, 3), (1, 4, 4),
        (2, 1, 1), (2, 1, 2), (2, 1, 3), (2, 1, 4), (2, 2, 1), (2, 2, 2), (2, 2, 3), (2, 2, 4),
        (2, 3, 1), (2, 3, 2), (2, 3, 3), (2, 3, 4), (2, 4, 1), (2, 4, 2), (2, 4, 3), (2, 4, 4),
        (3, 1, 1), (3, 1, 2), (3, 1, 3), (3, 1, 4), (3, 2, 1), (3, 2, 2), (3, 2, 3), (3, 2, 4),
        (3, 3, 1), (3, 3, 2), (3, 3, 3), (3, 3, 4), (3, 4, 1), (3, 4, 2), (3, 4, 3), (3, 4, 4),
        (4, 1, 1), (4, 1, 2), (4, 1, 3), (4, 1, 4), (4, 2, 1), (4, 2, 2), (4, 2, 3), (4, 2, 4),
        (4, 3, 1), (4, 3, 2), (4, 3, 3), (4, 3, 4), (4, 4, 1), (4, 4, 2), (4, 4, 3), (4, 4, 4),
        (6, 3, 3), (8, 4, 4), (10, 5, 5), (12, 6, 6), (14, 7, 7),
    )
}
