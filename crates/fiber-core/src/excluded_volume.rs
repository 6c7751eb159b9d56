//! Excluded volume between beads (Eq. 19): a repulsion F0·exp(−10·x/σ) along e_nm, where x is the
//! surface gap |r_n − r_m| − σ by default (see [`ExcludedVolume`]). Bonded neighbours are skipped:
//! the joint already fixes their centre distance up to bending. F0* = 0 costs nothing.

use crate::math::Vec3;
use crate::params::{ExcludedVolume, Fiber};

/// Decay rate of the repulsion, per σ.
const DECAY: f64 = 10.0;

/// Pairs with a separation x beyond this many σ are skipped: their force, below 10⁻¹⁷ F0, is
/// under the round-off of the forces that matter, and the exp would dominate assembly.
const CUTOFF: f64 = 4.0;

/// The centre distance at which the separation x is zero.
fn contact(fiber: &Fiber) -> f64 {
    match fiber.excluded_volume {
        ExcludedVolume::Gap => 1.0,
        ExcludedVolume::Centre => 0.0,
    }
}

/// Add the repulsive force on every bead to `force`.
pub fn add_forces(fiber: &Fiber, position: &[Vec3], force: &mut [Vec3]) {
    if fiber.f0 == 0.0 {
        return;
    }
    let n = position.len();
    let contact = contact(fiber);
    let reach2 = (contact + CUTOFF).powi(2);
    for i in 0..n {
        for j in i + 2..n {
            let d = position[i] - position[j];
            let r2 = d.dot(d);
            if r2 < reach2 {
                let r = r2.sqrt();
                let f = (fiber.f0 * (-DECAY * (r - contact)).exp() / r) * d;
                force[i] += f;
                force[j] -= f;
            }
        }
    }
}

/// The potential whose negative gradient is the repulsion: Σ (F0/10)·exp(−10·x).
pub fn energy(fiber: &Fiber, position: &[Vec3]) -> f64 {
    if fiber.f0 == 0.0 {
        return 0.0;
    }
    let n = position.len();
    let mut e = 0.0;
    for i in 0..n {
        for j in i + 2..n {
            let r = (position[i] - position[j]).norm();
            e += fiber.f0 / DECAY * (-DECAY * (r - contact(fiber))).exp();
        }
    }
    e
}
