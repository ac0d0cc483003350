//! Reduced-order observer for the robot case `C = [I 0]` (positions measured, `D = 0`).

use crate::kernels::{mv_add, sub_into};
use crate::observer::{cast_cols, cast_vec};
use crate::scalar::Scalar;

/// A reduced-order (Luenberger / Gopinath) observer for `y = x1` with `x = [x1; x2]`, `x1` the
/// `NY` measured states and `x2` the `NZ = NX − NY` unmeasured ones.
///
/// With the partition `Ad = [A11 A12; A21 A22]`, `Bd = [B1; B2]`, drift `[w1; w2]` and the reduced
/// gain `G` (NZ x NY), the observer state is `z = x̂2 − G y` (deviation coordinates) and
///
/// `z[k+1] = F z + H ỹ[k] + J ũ[k] + c`, `x̂2[k] = z[k] + G ỹ[k]`,
///
/// with `F = A22 − G A12` (the error dynamics), `H = F G + A21 − G A11`, `J = B2 − G B1`,
/// `c = w2 − G w1`, all formed once at construction. The measured states pass through:
/// `x̂1[k] = y[k]`.
///
/// Step: [`correct`](Self::correct)`(y[k])` makes `x̂[k]` available, [`predict`](Self::predict)`(u[k])`
/// advances `z`; [`update`](Self::update)`(y, u)` does both. [`estimate`](Self::estimate) is
/// `x̂[k]` of the latest measurement.
#[derive(Debug, Clone, PartialEq)]
pub struct ReducedObserver<T, const NX: usize, const NU: usize, const NY: usize, const NZ: usize> {
    /// G, column-major.
    pub(crate) g: [[T; NZ]; NY],
    /// F = A22 − G A12, column-major.
    pub(crate) f: [[T; NZ]; NZ],
    /// H = F G + A21 − G A11, column-major.
    pub(crate) h: [[T; NZ]; NY],
    /// J = B2 − G B1, column-major.
    pub(crate) j: [[T; NZ]; NU],
    /// c = w2 − G w1.
    pub(crate) c: [T; NZ],
    pub(crate) x0: [T; NX],
    pub(crate) u0: [T; NU],
    pub(crate) y0: [T; NY],
    pub(crate) z: [T; NZ],
    /// Latest measurement, deviation.
    pub(crate) y_last: [T; NY],
    /// x̂2 of the latest measurement, deviation.
    pub(crate) x2hat: [T; NZ],
}

impl<T: Scalar, const NX: usize, const NU: usize, const NY: usize, const NZ: usize>
    ReducedObserver<T, NX, NU, NY, NZ>
{
    /// Takes the raw measurement `y[k]` (the measured states) and forms `x̂2[k] = z + G ỹ`.
    #[inline]
    pub fn correct(&mut self, y: &[T; NY]) {
        sub_into(&mut self.y_last, y, &self.y0);
        let mut x2 = self.z;
        mv_add(&mut x2, self.g.as_flattened(), &self.y_last);
        self.x2hat = x2;
    }

    /// Advances `z` with the raw input `u[k]` and the latest measurement.
    #[inline]
    pub fn predict(&mut self, u: &[T; NU]) {
        let mut ud = [T::ZERO; NU];
        sub_into(&mut ud, u, &self.u0);
        let mut acc = self.c;
        mv_add(&mut acc, self.f.as_flattened(), &self.z);
        mv_add(&mut acc, self.h.as_flattened(), &self.y_last);
        mv_add(&mut acc, self.j.as_flattened(), &ud);
        self.z = acc;
    }

    /// `correct(y); predict(u)`.
    #[inline]
    pub fn update(&mut self, y: &[T; NY], u: &[T; NU]) {
        self.correct(y);
        self.predict(u);
    }

    /// `x̂[k] = [y[k]; x̂2[k]]` in raw coordinates, for the latest measurement.
    #[inline]
    pub fn estimate(&self) -> [T; NX] {
        let mut out = self.x0;
        for i in 0..NY {
            out[i] = out[i] + self.y_last[i];
        }
        for i in 0..NZ {
            out[NY + i] = out[NY + i] + self.x2hat[i];
        }
        out
    }

    /// The unmeasured part `x̂2` in raw coordinates.
    pub fn unmeasured_estimate(&self) -> [T; NZ] {
        // NX = NY + NZ is checked at construction, so the index is in range.
        core::array::from_fn(|i| self.x0[NY + i] + self.x2hat[i])
    }

    /// Restarts from the raw full estimate `xhat0` (its measured part is taken as the latest
    /// measurement).
    pub fn reset(&mut self, xhat0: &[T; NX]) {
        for i in 0..NY {
            self.y_last[i] = xhat0[i] - self.x0[i];
        }
        for i in 0..NZ {
            self.x2hat[i] = xhat0[NY + i] - self.x0[NY + i];
        }
        let mut z = self.x2hat;
        for j in 0..NY {
            for i in 0..NZ {
                z[i] = z[i] - self.g[j][i] * self.y_last[j];
            }
        }
        self.z = z;
    }

    /// The same observer in another scalar type, every stored matrix rounded once (products
    /// formed in the source type).
    pub fn cast<U: Scalar>(&self) -> ReducedObserver<U, NX, NU, NY, NZ> {
        ReducedObserver {
            g: cast_cols(&self.g),
            f: cast_cols(&self.f),
            h: cast_cols(&self.h),
            j: cast_cols(&self.j),
            c: cast_vec(&self.c),
            x0: cast_vec(&self.x0),
            u0: cast_vec(&self.u0),
            y0: cast_vec(&self.y0),
            z: cast_vec(&self.z),
            y_last: cast_vec(&self.y_last),
            x2hat: cast_vec(&self.x2hat),
        }
    }
}
