//! Spatial algebra (Featherstone 2008, ch. 2): motion and force vectors, rigid transforms and
//! spatial inertias, on nalgebra fixed-size types and generic over the scalar.
//!
//! Layout: a motion vector is `[ω; v]` (angular first, then the linear velocity of the point at
//! the frame origin); a force vector is `[n; f]` (moment about the origin, then the force). The
//! dual pairing `mᵀ f` is then the power. Both are plain [`Vector6`]s; the functions below give
//! them their meaning, which keeps the hot loops free of wrapper conversions.

use nalgebra::{Matrix3, Matrix6, RealField, Rotation3, Unit, Vector3, Vector6};

/// The angular part (first three entries) of a spatial vector.
#[inline]
pub fn angular<T: RealField + Copy>(x: &Vector6<T>) -> Vector3<T> {
    Vector3::new(x[0], x[1], x[2])
}

/// The linear part (last three entries) of a spatial vector.
#[inline]
pub fn linear<T: RealField + Copy>(x: &Vector6<T>) -> Vector3<T> {
    Vector3::new(x[3], x[4], x[5])
}

/// Stacks an angular and a linear part.
#[inline]
pub fn spatial<T: RealField + Copy>(ang: &Vector3<T>, lin: &Vector3<T>) -> Vector6<T> {
    Vector6::new(ang[0], ang[1], ang[2], lin[0], lin[1], lin[2])
}

/// The skew-symmetric matrix `[a]×` with `[a]× b = a × b`.
#[inline]
pub fn skew<T: RealField + Copy>(a: &Vector3<T>) -> Matrix3<T> {
    let z = T::zero();
    Matrix3::new(z, -a[2], a[1], a[2], z, -a[0], -a[1], a[0], z)
}

/// Motion cross product `m × x` for motion vectors `m = [ω; v]`, `x = [ω'; v']`:
/// `[ω × ω'; ω × v' + v × ω']`.
#[inline]
pub fn cross_motion<T: RealField + Copy>(m: &Vector6<T>, x: &Vector6<T>) -> Vector6<T> {
    let (w, v) = (angular(m), linear(m));
    let (w2, v2) = (angular(x), linear(x));
    spatial(&w.cross(&w2), &(w.cross(&v2) + v.cross(&w2)))
}

/// Force cross product `m ×* f` for a motion `m = [ω; v]` and a force `f = [n; f]`:
/// `[ω × n + v × f; ω × f]`.
#[inline]
pub fn cross_force<T: RealField + Copy>(m: &Vector6<T>, f: &Vector6<T>) -> Vector6<T> {
    let (w, v) = (angular(m), linear(m));
    let (n, fl) = (angular(f), linear(f));
    spatial(&(w.cross(&n) + v.cross(&fl)), &w.cross(&fl))
}

/// The matrix of `x ↦ m × x` (Featherstone's `crm`).
pub fn crm<T: RealField + Copy>(m: &Vector6<T>) -> Matrix6<T> {
    let (w, v) = (skew(&angular(m)), skew(&linear(m)));
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0).copy_from(&w);
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&v);
    out.fixed_view_mut::<3, 3>(3, 3).copy_from(&w);
    out
}

/// The matrix of `f ↦ m ×* f` (Featherstone's `crf = −crmᵀ`).
pub fn crf<T: RealField + Copy>(m: &Vector6<T>) -> Matrix6<T> {
    -crm(m).transpose()
}

/// The matrix of `m ↦ m ×* h` for a fixed force `h` (the "bar" operator of Carpentier–Mansard):
/// `m ×* h = crf_bar(h) m`.
pub fn crf_bar<T: RealField + Copy>(h: &Vector6<T>) -> Matrix6<T> {
    // m ×* h = [ω × n + v × f; ω × f] = [−[n]× ω − [f]× v; −[f]× ω].
    let (n, f) = (skew(&angular(h)), skew(&linear(h)));
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-n));
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-f));
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-f));
    out
}

/// A rigid transform: the pose of a frame `b` in a frame `a`, `p_a = R p_b + t`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform<T: RealField + Copy> {
    /// Rotation from `b` coordinates to `a` coordinates.
    pub rotation: Matrix3<T>,
    /// Origin of `b` expressed in `a`.
    pub translation: Vector3<T>,
}

impl<T: RealField + Copy> Transform<T> {
    /// The identity transform.
    pub fn identity() -> Self {
        Transform { rotation: Matrix3::identity(), translation: Vector3::zeros() }
    }

    /// A pure rotation of `angle` about the unit `axis`.
    pub fn rotation_about(axis: &Unit<Vector3<T>>, angle: T) -> Self {
        Transform {
            rotation: Rotation3::from_axis_angle(axis, angle).into_inner(),
            translation: Vector3::zeros(),
        }
    }

    /// A pure translation.
    pub fn translation(t: Vector3<T>) -> Self {
        Transform { rotation: Matrix3::identity(), translation: t }
    }

    /// URDF `<origin xyz rpy>`: rotation `Rz(yaw) Ry(pitch) Rx(roll)` (fixed axes), then translation.
    pub fn from_xyz_rpy(xyz: [T; 3], rpy: [T; 3]) -> Self {
        let r = Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]).into_inner();
        Transform { rotation: r, translation: Vector3::new(xyz[0], xyz[1], xyz[2]) }
    }

    /// Composition `self ∘ other`: the pose of `c` in `a` from `b` in `a` (self) and `c` in `b`.
    #[inline]
    pub fn compose(&self, other: &Transform<T>) -> Transform<T> {
        Transform {
            rotation: self.rotation * other.rotation,
            translation: self.rotation * other.translation + self.translation,
        }
    }

    /// The inverse transform (pose of `a` in `b`).
    pub fn inverse(&self) -> Transform<T> {
        let rt = self.rotation.transpose();
        Transform { rotation: rt, translation: -(rt * self.translation) }
    }

    /// Maps a point from `b` to `a` coordinates.
    #[inline]
    pub fn point(&self, p: &Vector3<T>) -> Vector3<T> {
        self.rotation * p + self.translation
    }

    /// Expresses in `a` a motion vector given in `b` (Featherstone's `X` applied).
    #[inline]
    pub fn act_motion(&self, m: &Vector6<T>) -> Vector6<T> {
        let w = self.rotation * angular(m);
        let v = self.rotation * linear(m) + self.translation.cross(&w);
        spatial(&w, &v)
    }

    /// Expresses in `a` a force vector given in `b` (Featherstone's `X*` applied).
    #[inline]
    pub fn act_force(&self, f: &Vector6<T>) -> Vector6<T> {
        let fl = self.rotation * linear(f);
        let n = self.rotation * angular(f) + self.translation.cross(&fl);
        spatial(&n, &fl)
    }
}

/// A rigid-body spatial inertia: mass, centre of mass and rotational inertia about the centre of
/// mass, all in the frame it is expressed in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertia<T: RealField + Copy> {
    /// Mass (kg).
    pub mass: T,
    /// Centre of mass (m).
    pub com: Vector3<T>,
    /// Rotational inertia about the centre of mass (kg m²), symmetric.
    pub inertia_com: Matrix3<T>,
}

impl<T: RealField + Copy> Inertia<T> {
    /// The zero inertia (a massless frame).
    pub fn zero() -> Self {
        Inertia { mass: T::zero(), com: Vector3::zeros(), inertia_com: Matrix3::zeros() }
    }

    /// The same body expressed in frame `a`, given its pose `x` (frame `b` in `a`).
    pub fn transformed(&self, x: &Transform<T>) -> Self {
        Inertia {
            mass: self.mass,
            com: x.point(&self.com),
            inertia_com: x.rotation * self.inertia_com * x.rotation.transpose(),
        }
    }

    /// The union of two bodies expressed in the same frame (parallel-axis theorem).
    pub fn add(&self, other: &Inertia<T>) -> Self {
        let m = self.mass + other.mass;
        if m <= T::zero() {
            return Inertia::zero();
        }
        let com = (self.com * self.mass + other.com * other.mass) / m;
        let shift = |i: &Inertia<T>| {
            let d = skew(&(i.com - com));
            i.inertia_com - d * d * i.mass
        };
        Inertia { mass: m, com, inertia_com: shift(self) + shift(other) }
    }

    /// The 6x6 matrix mapping a motion `[ω; v]` to the momentum `[h_ang; h_lin]` about the origin.
    pub fn matrix(&self) -> Matrix6<T> {
        let c = skew(&self.com);
        let mc = c * self.mass;
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&(self.inertia_com - c * mc));
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&mc);
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-mc));
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(&(Matrix3::identity() * self.mass));
        out
    }
}

/// A spatial inertia about the frame origin, in the ten parameters that make sums exact and
/// products cheap: mass `m`, first moment `h = m c` and rotational inertia about the origin
/// `I_o = I_c − m [c]×²`. As a matrix, `[[I_o, [h]×], [−[h]×, m 1]]`.
///
/// The same shape holds the time derivative `İ = v ×* I − I v×` of a moving inertia (with
/// `m = 0`), which the derivatives of RNEA sum over subtrees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InertiaParams<T: RealField + Copy> {
    /// Mass.
    pub mass: T,
    /// First moment of mass `m c`.
    pub h: Vector3<T>,
    /// Rotational inertia about the origin (symmetric).
    pub io: Matrix3<T>,
}

impl<T: RealField + Copy> InertiaParams<T> {
    /// All zeros.
    pub fn zero() -> Self {
        InertiaParams { mass: T::zero(), h: Vector3::zeros(), io: Matrix3::zeros() }
    }

    /// From mass, centre of mass and inertia about the centre of mass.
    pub fn from_inertia(i: &Inertia<T>) -> Self {
        let h = i.com * i.mass;
        let c = skew(&i.com);
        InertiaParams { mass: i.mass, h, io: i.inertia_com - c * c * i.mass }
    }

    /// `I x` for a motion `x = [ω; v]`: `[I_o ω + h × v; m v − h × ω]`.
    #[inline]
    pub fn mul(&self, x: &Vector6<T>) -> Vector6<T> {
        let (w, v) = (angular(x), linear(x));
        spatial(&(self.io * w + self.h.cross(&v)), &(v * self.mass - self.h.cross(&w)))
    }

    /// Adds another inertia (or inertia derivative) in the same frame.
    #[inline]
    pub fn add_assign(&mut self, o: &InertiaParams<T>) {
        self.mass += o.mass;
        self.h += o.h;
        self.io += o.io;
    }

    /// The time derivative `v ×* I − I v×` of this inertia moving with spatial velocity
    /// `x = [ω; v]`: `ḣ = ω × h + m v`, `İ_o = [ω]× I_o − I_o [ω]× + 2 (h·v) 1 − v hᵀ − h vᵀ`.
    #[inline]
    pub fn derivative(&self, x: &Vector6<T>) -> InertiaParams<T> {
        let (w, v) = (angular(x), linear(x));
        let sw = skew(&w);
        let two = T::one() + T::one();
        let vh = v * self.h.transpose();
        let io =
            sw * self.io - self.io * sw + Matrix3::identity() * (two * self.h.dot(&v)) - vh - vh.transpose();
        InertiaParams { mass: T::zero(), h: w.cross(&self.h) + v * self.mass, io }
    }

    /// The 6x6 matrix.
    pub fn matrix(&self) -> Matrix6<T> {
        let hx = skew(&self.h);
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.io);
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&hx);
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-hx));
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(&(Matrix3::identity() * self.mass));
        out
    }
}

/// `crf_bar(h)ᵀ x` for a force `h = [n; f]` and motion `x = [ω; v]`: `[n × ω + f × v; f × ω]`
/// (so that `xᵀ (y ×* h) = yᵀ crf_bar(h)ᵀ x`).
#[inline]
pub fn crf_bar_transpose_mul<T: RealField + Copy>(h: &Vector6<T>, x: &Vector6<T>) -> Vector6<T> {
    let (n, f) = (angular(h), linear(h));
    let (w, v) = (angular(x), linear(x));
    spatial(&(n.cross(&w) + f.cross(&v)), &f.cross(&w))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn sample_transform() -> Transform<f64> {
        Transform::from_xyz_rpy([0.1, -0.2, 0.3], [0.4, -0.5, 0.6])
    }

    #[test]
    fn cross_products_match_their_matrices() {
        let m = Vector6::new(0.1, -0.7, 0.3, 1.2, 0.4, -0.9);
        let x = Vector6::new(-0.5, 0.2, 0.8, 0.3, -1.1, 0.6);
        assert_relative_eq!(cross_motion(&m, &x), crm(&m) * x, epsilon = 1e-15);
        assert_relative_eq!(cross_force(&m, &x), crf(&m) * x, epsilon = 1e-15);
        assert_relative_eq!(cross_force(&m, &x), crf_bar(&x) * m, epsilon = 1e-15);
    }

    #[test]
    fn power_is_frame_invariant() {
        let x = sample_transform();
        let m = Vector6::new(0.1, -0.7, 0.3, 1.2, 0.4, -0.9);
        let f = Vector6::new(-0.5, 0.2, 0.8, 0.3, -1.1, 0.6);
        assert_relative_eq!(x.act_motion(&m).dot(&x.act_force(&f)), m.dot(&f), epsilon = 1e-14);
    }

    #[test]
    fn inertia_matrix_transforms_covariantly() {
        let body = Inertia {
            mass: 2.0,
            com: Vector3::new(0.1, 0.05, -0.2),
            inertia_com: Matrix3::new(0.3, 0.01, 0.02, 0.01, 0.2, 0.0, 0.02, 0.0, 0.25),
        };
        let x = sample_transform();
        let m = Vector6::new(0.1, -0.7, 0.3, 1.2, 0.4, -0.9);
        let lhs = body.transformed(&x).matrix() * x.act_motion(&m);
        let rhs = x.act_force(&(body.matrix() * m));
        assert_relative_eq!(lhs, rhs, epsilon = 1e-13);
    }

    #[test]
    fn compact_inertia_matches_the_matrix_and_its_derivative() {
        let body = Inertia {
            mass: 2.0,
            com: Vector3::new(0.1, 0.05, -0.2),
            inertia_com: Matrix3::new(0.3, 0.01, 0.02, 0.01, 0.2, 0.0, 0.02, 0.0, 0.25),
        };
        let p = InertiaParams::from_inertia(&body);
        assert_relative_eq!(p.matrix(), body.matrix(), epsilon = 1e-15);
        let x = Vector6::new(0.1, -0.7, 0.3, 1.2, 0.4, -0.9);
        let y = Vector6::new(-0.5, 0.2, 0.8, 0.3, -1.1, 0.6);
        assert_relative_eq!(p.mul(&y), body.matrix() * y, epsilon = 1e-15);
        let i6 = body.matrix();
        let expected = crf(&x) * i6 - i6 * crm(&x);
        assert_relative_eq!(p.derivative(&x).matrix(), expected, epsilon = 1e-14);
        assert_relative_eq!(crf_bar_transpose_mul(&y, &x), crf_bar(&y).transpose() * x, epsilon = 1e-15);
    }

    #[test]
    fn adding_inertias_adds_matrices() {
        let a =
            Inertia { mass: 1.5, com: Vector3::new(0.2, 0.0, 0.1), inertia_com: Matrix3::identity() * 0.1 };
        let b =
            Inertia { mass: 0.5, com: Vector3::new(-0.1, 0.3, 0.0), inertia_com: Matrix3::identity() * 0.02 };
        assert_relative_eq!(a.add(&b).matrix(), a.matrix() + b.matrix(), epsilon = 1e-14);
    }
}
