//! Analytic references: the rigid bead chain and Jeffery's orbits of a prolate spheroid (Eqs. 1–5).
//!
//! A straight rigid chain of N beads without hydrodynamic interactions, bead k at distance s_k from
//! the centre along the unit axis p, rotating at ω in the linear flow Γ r = E r + Ω^∞ × r. The torque
//! about the centre of mass balances:
//!
//!   Σ_k s_k² ζt [p × Γp − ω + (p·ω) p] + N ζr (Ω^∞ − ω) = 0.
//!
//! The axial part gives the spin ω·p = Ω^∞·p; the normal part gives
//! ṗ = ω × p = Ω^∞ × p + B [E p − (p·E p) p], Jeffery's equation with Bretherton constant
//!
//!   B = ζt S₂ / (ζt S₂ + N ζr),   S₂ = Σ_k s_k² = ℓ² N (N² − 1)/12,   ℓ = σ(1 + k1 + k2).
//!
//! So the chain rotates exactly like a spheroid of aspect ratio ar_e = √((1 + B)/(1 − B)) and period
//! T γ̇ = 2π (ar_e + 1/ar_e) = 4π/√(1 − B²).

use crate::params::Fiber;
use crate::physics::resistance::{ZETA_R, ZETA_T};
use std::f64::consts::PI;

/// The rigid limit of a fiber.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidChain {
    /// Bretherton constant B.
    pub bretherton: f64,
}

impl RigidChain {
    /// The rigid form of `fiber`.
    pub fn of(fiber: &Fiber) -> Self {
        let n = fiber.n_beads as f64;
        let l = fiber.bond_length();
        let s2 = l * l * n * (n * n - 1.0) / 12.0;
        RigidChain { bretherton: ZETA_T * s2 / (ZETA_T * s2 + n * ZETA_R) }
    }
    /// Equivalent aspect ratio ar_e.
    pub fn equivalent_aspect_ratio(&self) -> f64 {
        ((1.0 + self.bretherton) / (1.0 - self.bretherton)).sqrt()
    }
    /// Period T γ̇ of one rotation.
    pub fn period(&self) -> f64 {
        jeffery_period(self.equivalent_aspect_ratio())
    }
}

/// Jeffery's period T γ̇ = 2π (ar + 1/ar) (Eq. 3).
pub fn jeffery_period(ar: f64) -> f64 {
    2.0 * PI * (ar + 1.0 / ar)
}

/// The aspect ratio whose Jeffery period is `period` (the larger root of Eq. 3).
pub fn equivalent_aspect_ratio_from_period(period: f64) -> f64 {
    let p = period / (2.0 * PI);
    0.5 * (p + (p * p - 4.0).max(0.0).sqrt())
}

/// Polar angle θ (from the vorticity axis Z) of the orbit with constant `c` at azimuth φ (from Y), Eq. 1.
pub fn jeffery_theta(c: f64, ar: f64, phi: f64) -> f64 {
    (c * ar).atan2((ar * ar * phi.cos().powi(2) + phi.sin().powi(2)).sqrt())
}

/// Spins per period of a spheroid about its axis, Eq. 5.
pub fn jeffery_spins_per_period(c: f64, ar: f64) -> f64 {
    let (c2, a2) = (c * c, ar * ar);
    let k = (c2 * (a2 - 1.0) / (c2 * a2 + 1.0)).sqrt();
    (a2 + 1.0) / (PI * ar * (c2 * a2 + 1.0).sqrt()) * elliptic_k(k)
}

/// Complete elliptic integral of the first kind K(k) = ∫₀^{π/2} dz/√(1 − k² sin² z), by the
/// arithmetic–geometric mean: K = π / (2 AGM(1, √(1 − k²))).
pub fn elliptic_k(k: f64) -> f64 {
    let (mut a, mut g) = (1.0, (1.0 - k * k).sqrt());
    while (a - g).abs() > 1e-15 * a {
        (a, g) = (0.5 * (a + g), (a * g).sqrt());
    }
    PI / (2.0 * a)
}

/// Start angle θ0 (from Z, in the XZ plane) of a fiber with orbit constant `c0`: tan θ0 = C0·ar_e.
pub fn start_angle(c0: f64, ar_e: f64) -> f64 {
    if c0.is_infinite() {
        0.5 * PI
    } else {
        (c0 * ar_e).atan()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::FiberSpec;

    #[test]
    fn elliptic_k_matches_known_values() {
        assert!((elliptic_k(0.0) - PI / 2.0).abs() < 1e-15);
        // K(1/√2) = Γ(1/4)² / (4√π) = 1.854074677301372...
        assert!((elliptic_k(0.5f64.sqrt()) - 1.854_074_677_301_372).abs() < 1e-13);
    }

    #[test]
    fn a_sphere_spins_half_a_turn_per_period_at_c_zero() {
        // ar = 1: the spheroid spins at γ̇/2 (cos θ = 1 at C = 0); T γ̇ = 4π, so one spin per period.
        assert!((jeffery_spins_per_period(0.0, 1.0) - 1.0).abs() < 1e-14);
        assert!((jeffery_period(1.0) - 4.0 * PI).abs() < 1e-14);
    }

    #[test]
    fn period_and_aspect_ratio_invert_each_other() {
        for ar in [1.5, 7.0, 12.74] {
            assert!((equivalent_aspect_ratio_from_period(jeffery_period(ar)) - ar).abs() < 1e-12);
        }
    }

    #[test]
    fn rigid_chain_of_the_table_one_fiber() {
        // N = 15, k1 = k2 = 0.1: S₂ = 1.44·15·224/12 = 403.2, B = 1209.6/1224.6.
        let f = FiberSpec::uniform(15, 0.1, 0.1, 2500.0).validate().unwrap();
        let r = RigidChain::of(&f);
        assert!((r.bretherton - 1209.6 / 1224.6).abs() < 1e-15);
        let ar_e = r.equivalent_aspect_ratio();
        assert!((r.period() - 4.0 * PI / (1.0 - r.bretherton.powi(2)).sqrt()).abs() < 1e-10);
        // Below the geometric aspect ratio 17.8, as Fig. 5 of the paper shows for bead chains.
        assert!(ar_e < f.aspect_ratio() && ar_e > 12.0, "{ar_e}");
    }
}
