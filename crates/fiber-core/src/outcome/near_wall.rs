//! What a run near the wall did (Sec. III B): how far the rigid orbit reaches toward the wall, and
//! the pole-vault rule.
//!
//! A straight rigid chain on a Jeffery orbit of constant C has its axis furthest from the flow-
//! vorticity plane at φ = 0, where tan θ = C (Eq. 1): the axis's y component peaks at
//! C/√(1 + C²). Its end beads' surfaces then reach
//!
//!   l = ½ (N − 1) ℓ · C/√(1 + C²) + a
//!
//! from the centre of mass toward the wall (ℓ = σ(1 + k1 + k2), a = σ/2): a centre of mass closer
//! than l to the wall means an orbit that would penetrate it; l is also where a pole-vaulted fiber
//! ends up (about half a fiber length for C = ∞, the paper's observation).

use crate::params::Fiber;

/// Bead radius a, σ.
const RADIUS: f64 = 0.5;

/// The distance l from the wall at which the rigid orbit of constant `c` just touches it.
pub fn orbit_reach(fiber: &Fiber, c: f64) -> f64 {
    let tilt = if c.is_infinite() { 1.0 } else { c / (1.0 + c * c).sqrt() };
    0.5 * (fiber.n_beads - 1) as f64 * fiber.bond_length() * tilt + RADIUS
}

/// The pole-vault rule: the orbit started into the wall (d_cm0 < l) and by the end of the run the
/// centre of mass has moved at least half of the way from d_cm0 to l, away from the wall.
pub fn pole_vaulted(d_cm0: f64, d_cm_final: f64, reach: f64) -> bool {
    d_cm0 < reach && d_cm_final - d_cm0 >= 0.5 * (reach - d_cm0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::FiberSpec;

    #[test]
    fn the_sec_3b_fiber_reaches_half_its_length() {
        // N = 15, k1 = 0, k2 = 0.1: ℓ = 1.1, the end-bead surfaces are 7.7 + 0.5 from the centre.
        let fiber = FiberSpec::uniform(15, 0.0, 0.1, 2500.0).validate().unwrap();
        assert!((orbit_reach(&fiber, f64::INFINITY) - 8.2).abs() < 1e-12);
        assert!((orbit_reach(&fiber, 1.0) - (7.7 / 2f64.sqrt() + 0.5)).abs() < 1e-12);
        assert!((orbit_reach(&fiber, 0.0) - 0.5).abs() < 1e-12, "an orbit along Z stays in its plane");
        assert!(pole_vaulted(4.0, 7.9, 8.2) && !pole_vaulted(4.0, 5.0, 8.2) && !pole_vaulted(9.0, 12.0, 8.2));
    }
}
