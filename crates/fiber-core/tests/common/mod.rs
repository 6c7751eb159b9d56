//! Helpers shared by the physics tests: seeded random bent configurations.
#![allow(dead_code)] // each test binary uses its own subset

use fiber_core::math::{Quat, Vec3};
use fiber_core::physics::geometry::state_len;
use fiber_core::Model;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

pub fn random_unit(rng: &mut ChaCha8Rng) -> Vec3 {
    loop {
        let v = Vec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
        let n = v.norm();
        if n > 0.1 && n < 1.0 {
            return (1.0 / n) * v;
        }
    }
}

/// A random rotation by an angle in [0, max_angle] about a random axis.
pub fn random_rotation(rng: &mut ChaCha8Rng, max_angle: f64) -> Quat {
    let axis = random_unit(rng);
    Quat::from_axis_angle(axis, rng.random_range(0.0..max_angle))
}

/// A bent and twisted state: random base orientation, each joint turned by up to `max_angle`,
/// centre of mass at a random point within a few σ of the origin.
pub fn random_bent_state(rng: &mut ChaCha8Rng, n: usize, max_angle: f64) -> Vec<f64> {
    let mut y = vec![0.0; state_len(n)];
    y[0..4].copy_from_slice(&random_rotation(rng, std::f64::consts::PI).to_array());
    for b in 1..n {
        y[4 * b..4 * b + 4].copy_from_slice(&random_rotation(rng, max_angle).to_array());
    }
    for c in 0..3 {
        y[4 * n + c] = rng.random_range(-3.0..3.0);
    }
    y
}

/// Absolute orientations of every bead of a state.
pub fn absolute_orientations(y: &[f64], n: usize) -> Vec<Quat> {
    let mut abs = Quat::IDENTITY;
    (0..n)
        .map(|b| {
            abs = abs * Quat::from_slice(&y[4 * b..4 * b + 4]);
            abs
        })
        .collect()
}

/// The state whose beads have the absolute orientations `abs` (centre of mass copied from `y`).
pub fn state_from_absolute(abs: &[Quat], y: &[f64]) -> Vec<f64> {
    let n = abs.len();
    let mut out = y.to_vec();
    out[0..4].copy_from_slice(&abs[0].to_array());
    for b in 1..n {
        let inv = Quat { w: abs[b - 1].w, v: -abs[b - 1].v };
        out[4 * b..4 * b + 4].copy_from_slice(&(inv * abs[b]).to_array());
    }
    out
}

/// Orientation error in radians between two states of `n` beads: the largest over beads of the
/// rotation between them (2|δq| for a small one; ±q are the same rotation).
pub fn orientation_distance(a: &[f64], b: &[f64], n: usize) -> f64 {
    a[..4 * n]
        .chunks_exact(4)
        .zip(b[..4 * n].chunks_exact(4))
        .map(|(p, q)| {
            let d = p.iter().zip(q).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt();
            let s = p.iter().zip(q).map(|(x, y)| (x + y).powi(2)).sum::<f64>().sqrt();
            2.0 * d.min(s)
        })
        .fold(0.0, f64::max)
}

/// Place the wall `gap` below the lowest bead's surface of state `y`: the channel height that
/// puts the wall (at y = −H/2) there.
pub fn near_the_wall(model: &mut Model, y: &[f64], gap: f64) {
    model.assemble(y);
    let lowest = model.config().position.iter().map(|p| p.y).fold(f64::INFINITY, f64::min);
    model.set_height(2.0 * (gap + 0.5 - lowest));
}
