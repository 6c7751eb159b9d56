//! Small fixed-size vector and quaternion algebra. The model only needs 3-vectors and unit
//! quaternions (Euler parameters); a dependency for that would be heavier than these lines.

use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};

/// A 3-vector in the laboratory (or a body) frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Vec3 {
    /// The x component.
    pub x: f64,
    /// The y component.
    pub y: f64,
    /// The z component.
    pub z: f64,
}

impl Vec3 {
    /// The zero vector.
    pub const ZERO: Vec3 = Vec3 { x: 0.0, y: 0.0, z: 0.0 };
    /// The unit vector along X (the flow).
    pub const X: Vec3 = Vec3 { x: 1.0, y: 0.0, z: 0.0 };
    /// The unit vector along Y (the gradient).
    pub const Y: Vec3 = Vec3 { x: 0.0, y: 1.0, z: 0.0 };
    /// The unit vector along Z (the vorticity).
    pub const Z: Vec3 = Vec3 { x: 0.0, y: 0.0, z: 1.0 };

    /// The vector (x, y, z).
    pub const fn new(x: f64, y: f64, z: f64) -> Self {
        Vec3 { x, y, z }
    }
    /// The dot product.
    pub fn dot(self, o: Vec3) -> f64 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    /// The cross product self × o.
    pub fn cross(self, o: Vec3) -> Vec3 {
        Vec3::new(self.y * o.z - self.z * o.y, self.z * o.x - self.x * o.z, self.x * o.y - self.y * o.x)
    }
    /// The cross-product matrix [e]× of e = self, by rows: [e]× v = e × v.
    pub fn cross_matrix(self) -> [[f64; 3]; 3] {
        [[0.0, -self.z, self.y], [self.z, 0.0, -self.x], [-self.y, self.x, 0.0]]
    }
    /// The Euclidean length.
    pub fn norm(self) -> f64 {
        self.dot(self).sqrt()
    }
    /// This vector scaled to unit length.
    pub fn normalized(self) -> Vec3 {
        (1.0 / self.norm()) * self
    }
    /// Whether every component is finite.
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.z.is_finite()
    }
    /// Componentwise product: a diagonal tensor `d` (its diagonal) applied to `self`.
    pub fn scaled(self, d: Vec3) -> Vec3 {
        Vec3::new(self.x * d.x, self.y * d.y, self.z * d.z)
    }
    /// The components as an array.
    pub fn to_array(self) -> [f64; 3] {
        [self.x, self.y, self.z]
    }
}

impl Add for Vec3 {
    type Output = Vec3;
    fn add(self, o: Vec3) -> Vec3 {
        Vec3::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}
impl Sub for Vec3 {
    type Output = Vec3;
    fn sub(self, o: Vec3) -> Vec3 {
        Vec3::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}
impl Neg for Vec3 {
    type Output = Vec3;
    fn neg(self) -> Vec3 {
        Vec3::new(-self.x, -self.y, -self.z)
    }
}
impl Mul<Vec3> for f64 {
    type Output = Vec3;
    fn mul(self, v: Vec3) -> Vec3 {
        Vec3::new(self * v.x, self * v.y, self * v.z)
    }
}
impl AddAssign for Vec3 {
    fn add_assign(&mut self, o: Vec3) {
        *self = *self + o;
    }
}
impl SubAssign for Vec3 {
    fn sub_assign(&mut self, o: Vec3) {
        *self = *self - o;
    }
}

/// A quaternion `w + v` used as Euler parameters of a rotation (unit norm).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quat {
    /// The scalar part.
    pub w: f64,
    /// The vector part.
    pub v: Vec3,
}

/// Hamilton product `a * o` = a ⊗ o (apply `o` first, then `a`).
impl Mul for Quat {
    type Output = Quat;
    fn mul(self, o: Quat) -> Quat {
        Quat { w: self.w * o.w - self.v.dot(o.v), v: self.w * o.v + o.w * self.v + self.v.cross(o.v) }
    }
}

impl Quat {
    /// No rotation.
    pub const IDENTITY: Quat = Quat { w: 1.0, v: Vec3::ZERO };

    /// Rotation by `angle` (radians, right-handed) about the unit vector `axis`.
    pub fn from_axis_angle(axis: Vec3, angle: f64) -> Quat {
        let (s, c) = (0.5 * angle).sin_cos();
        Quat { w: c, v: s * axis }
    }
    /// The quaternion's norm.
    pub fn norm(self) -> f64 {
        (self.w * self.w + self.v.dot(self.v)).sqrt()
    }
    /// This quaternion scaled to unit norm.
    pub fn normalized(self) -> Quat {
        let s = 1.0 / self.norm();
        Quat { w: s * self.w, v: s * self.v }
    }
    /// The rotated vector `R(q) x`.
    pub fn rotate(self, x: Vec3) -> Vec3 {
        // x + 2w (v × x) + 2 v × (v × x), valid for unit q.
        let t = 2.0 * self.v.cross(x);
        x + self.w * t + self.v.cross(t)
    }
    /// The inverse rotation `R(q)ᵀ x`.
    pub fn rotate_inv(self, x: Vec3) -> Vec3 {
        Quat { w: self.w, v: -self.v }.rotate(x)
    }
    /// The components (w, x, y, z).
    pub fn to_array(self) -> [f64; 4] {
        [self.w, self.v.x, self.v.y, self.v.z]
    }
    /// The quaternion of four components (w, x, y, z).
    pub fn from_slice(s: &[f64]) -> Quat {
        Quat { w: s[0], v: Vec3::new(s[1], s[2], s[3]) }
    }
}

/// The floating-point types formulas shared by the double- and single-precision products are
/// written for ([`crate::physics::summation`]).
pub trait Real: Copy + PartialOrd + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> {
    /// The constant `x` in this type.
    fn of(x: f64) -> Self;
}

impl Real for f64 {
    fn of(x: f64) -> f64 {
        x
    }
}

impl Real for f32 {
    fn of(x: f64) -> f32 {
        x as f32
    }
}

/// `work((i, chunk))` for each chunk of `size` numbers of `slice` (the last may be shorter), on the
/// spare threads of the rayon pool it runs in if `on_the_pool`, else in order on this one. Each
/// chunk is one task's, so its numbers do not depend on the thread.
pub(crate) fn each_chunk<T: Send>(on_the_pool: bool, slice: &mut [T], size: usize, work: impl Fn((usize, &mut [T])) + Sync + Send) {
    if on_the_pool {
        use rayon::prelude::*;
        slice.par_chunks_mut(size).enumerate().for_each(work);
    } else {
        slice.chunks_mut(size).enumerate().for_each(work);
    }
}

/// `fn NAME(ARGS) => BODY`: NAME runs the `#[inline(always)]` BODY compiled for AVX-512, for AVX2
/// with FMA or for neither, whichever the processor has (chosen at run time). The lanes' loops are
/// written for a fixed width, so the numbers are the same on each. Each variant is a function of its own with the
/// feature enabled: a dispatcher taking the body as a closure compiled it without the vector
/// instructions (the product 1.3× slower).
macro_rules! on_the_processor_s_vectors {
    ($(#[$doc:meta])* $vis:vis fn $name:ident($($arg:ident: $ty:ty),* $(,)?) => $body:ident) => {
        $(#[$doc])*
        $vis fn $name($($arg: $ty),*) {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx512f,fma")]
                fn avx512($($arg: $ty),*) {
                    $body($($arg),*)
                }
                #[target_feature(enable = "avx2,fma")]
                fn avx2($($arg: $ty),*) {
                    $body($($arg),*)
                }
                if std::is_x86_feature_detected!("avx512f") {
                    // SAFETY: the processor has AVX-512.
                    return unsafe { avx512($($arg),*) };
                }
                if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
                    // SAFETY: the processor has AVX2 and FMA.
                    return unsafe { avx2($($arg),*) };
                }
            }
            $body($($arg),*)
        }
    };
}
pub(crate) use on_the_processor_s_vectors;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_about_z_takes_x_to_y() {
        let q = Quat::from_axis_angle(Vec3::Z, std::f64::consts::FRAC_PI_2);
        let r = q.rotate(Vec3::X);
        assert!((r - Vec3::Y).norm() < 1e-15);
        assert!((q.rotate_inv(r) - Vec3::X).norm() < 1e-15);
    }

    #[test]
    fn product_composes_rotations() {
        let a = Quat::from_axis_angle(Vec3::new(0.6, 0.0, 0.8), 0.7);
        let b = Quat::from_axis_angle(Vec3::Y, -1.3);
        let x = Vec3::new(0.3, -0.2, 0.9);
        let composed = (a * b).rotate(x);
        let sequential = a.rotate(b.rotate(x));
        assert!((composed - sequential).norm() < 1e-15);
    }
}
