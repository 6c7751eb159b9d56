//! Excluded volume between beads (Eq. 19): a repulsion F0·exp(−10·x/σ) along e_nm, where x is the
//! surface gap |r_n − r_m| − σ by default (see [`ExcludedVolume`]). Bonded neighbours are skipped:
//! the joint already fixes their centre distance up to bending. F0* = 0 costs nothing.

use crate::math::Vec3;
use crate::params::{ExcludedVolume, Fiber};

/// Decay rate of the repulsion, per σ.
const DECAY: f64 = 10.0;

/// Pairs with a separation x beyond this many σ are skipped: their force, below e⁻³⁵ F0 ≈ 6·10⁻¹⁶ F0,
/// is under the round-off of the forces that matter (the flow's drive ζt U is O(1)–O(10)), and the
/// exp would dominate the evaluation. (4σ until the chain solver made it matter: that kept every
/// bead four along a straight chain, at x = 3.8σ, for forces of 3·10⁻¹⁷ F0.)
const CUTOFF: f64 = 3.5;

/// The centre distance at which the separation x is zero.
fn contact(fiber: &Fiber) -> f64 {
    match fiber.excluded_volume {
        ExcludedVolume::Gap => 1.0,
        ExcludedVolume::Centre => 0.0,
    }
}

/// Add the repulsive force on every bead to `force`.
///
/// Neighbours along the chain are at most ℓ = 1 + k1 + k2 apart, so from a bead j at distance
/// r > reach from bead i, no bead before j + ⌊(r − reach)/ℓ⌋ + 1 can be within reach: the scan
/// along the chain skips them. Exact, and O(N log N) for an extended fiber (O(N²) for a tight coil,
/// where the pairs themselves are that many).
pub fn add_forces(fiber: &Fiber, position: &[Vec3], force: &mut [Vec3]) {
    if fiber.f0 == 0.0 {
        return;
    }
    let n = position.len();
    let contact = contact(fiber);
    let reach = contact + CUTOFF;
    let (reach2, per_bond) = (reach * reach, 1.0 / fiber.bond_length());
    // The pair within reach, or how far along the chain the next candidate lies.
    let visit = |i: usize, j: usize, force: &mut [Vec3]| -> usize {
        let d = position[i] - position[j];
        let r2 = d.dot(d);
        if r2 < reach2 {
            let r = r2.sqrt();
            let f = (fiber.f0 * (-DECAY * (r - contact)).exp() / r) * d;
            force[i] += f;
            force[j] -= f;
            1
        } else {
            1 + ((r2.sqrt() - reach) * per_bond) as usize
        }
    };
    // Several scans at a time (beads i, i + stride, ...), so that one's square root and skip
    // overlap the others': each alone is a chain of dependent steps.
    const LANES: usize = 4;
    let stride = n.div_ceil(LANES);
    for i in 0..stride {
        let beads: [usize; LANES] = std::array::from_fn(|l| i + l * stride);
        let mut next = beads.map(|b| b + 2);
        loop {
            let mut active = false;
            for (b, j) in beads.iter().zip(&mut next) {
                if *j < n {
                    *j += visit(*b, *j, force);
                    active = true;
                }
            }
            if !active {
                break;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Quat;
    use crate::params::FiberSpec;
    use crate::physics::geometry::{ChainTopology, Configuration};

    /// The skipping scan finds every pair within reach: the same forces as visiting all pairs, on
    /// straight, bent and tightly coiled chains.
    #[test]
    fn skipping_along_the_chain_misses_no_pair() {
        for (n, bend) in [(3, 0.0), (40, 0.0), (40, 0.3), (60, 1.2), (120, 2.5)] {
            let fiber = FiberSpec::uniform(n, 0.1, 0.1, 10.0).validate().unwrap();
            let mut y = crate::physics::geometry::straight_state(n, Vec3::X, Vec3::ZERO);
            for b in 1..n {
                let axis = Vec3::new((b as f64).sin(), (1.7 * b as f64).cos(), 0.5).normalized();
                y[4 * b..4 * b + 4].copy_from_slice(&Quat::from_axis_angle(axis, bend).to_array());
            }
            let mut config = Configuration::new(n);
            config.update(&ChainTopology::new(&fiber), &y);
            let mut fast = vec![Vec3::ZERO; n];
            add_forces(&fiber, &config.position, &mut fast);
            let mut all = vec![Vec3::ZERO; n];
            let reach = contact(&fiber) + CUTOFF;
            for i in 0..n {
                for j in i + 2..n {
                    let d = config.position[i] - config.position[j];
                    if d.norm() < reach {
                        let f = (fiber.f0 * (-DECAY * (d.norm() - contact(&fiber))).exp() / d.norm()) * d;
                        all[i] += f;
                        all[j] -= f;
                    }
                }
            }
            let pairs_in_reach = all.iter().filter(|f| f.norm() > 0.0).count();
            assert!(pairs_in_reach > 0, "N = {n}, bend {bend}: the case must have forces");
            for (k, (a, b)) in fast.iter().zip(&all).enumerate() {
                assert!((*a - *b).norm() <= 1e-14 * (1.0 + b.norm()), "N = {n}, bend {bend}, bead {k}: {a:?} against {b:?}");
            }
        }
    }
}
