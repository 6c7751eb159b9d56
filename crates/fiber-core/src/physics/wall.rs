//! The wall at y = −H/2 (Sec. II D): the short-range repulsion of Eq. 20 and the hydrodynamic
//! resistance of a bead near a plane wall (Eqs. 34–36). Only the closest wall acts, as in the paper.
//!
//! With a = σ/2, the gap of bead n is g_n = h_n − a (h_n its centre's distance from the wall) and
//! ε = g_n / a. The resistance tensors are diagonal in the lab frame (y is the wall normal):
//! ζt_n = ζt·diag(f∥, f⊥, f∥), ζr_n = ζr·diag(g∥, 1, g∥), with near-field (lubrication) forms below
//! a crossover and far-field (method of reflections, λ = 1/(1 + ε)) forms above it.
//!
//! The printed paper pairs the crossovers with the wrong functions and prints the ζt⊥ near field
//! with + (1/5) ln ε; as printed, all three functions jump (`../shared/model.md`). Paired as
//! below and with Cox–Brenner's − (1/5) ln ε, each is continuous to about six digits (tested).
//!
//! ε → 0: the near fields diverge. They are evaluated at max(ε, `eps_min`) (a regularisation: the
//! resistance of a bead touching the wall is that at the gap ε_min·a), while the repulsion acts on
//! the true gap, which may be negative under a strong push (a soft overlap). A bead centre on or
//! beyond the wall plane is not a state of the model: the stepper refuses it (see
//! [`crate::integrate`]).

use crate::math::Vec3;
use crate::physics::resistance::{ZETA_R, ZETA_T};
use crate::physics::scene::Scene;

/// Bead radius a, σ.
const RADIUS: f64 = 0.5;
/// Decay rate of the repulsion, per σ (as Eq. 19).
const DECAY: f64 = 10.0;
/// Its decay length, σ.
pub const DECAY_LENGTH: f64 = 1.0 / DECAY;
/// Beyond this gap − d_shift (σ) the repulsion (below 10⁻¹⁷ F0) is skipped.
const CUTOFF: f64 = 4.0;

/// Crossovers in ε between the near- and far-field forms.
pub const EPS_T_PARALLEL: f64 = 0.034382;
/// The gap ε (in bead radii) at which the translational resistance normal to the wall changes from its near-field to its far-field form.
pub const EPS_T_NORMAL: f64 = 0.941374;
/// Likewise for the rotational resistance about an axis parallel to the wall.
pub const EPS_R_PARALLEL: f64 = 0.122728;

/// Translational resistance parallel to the wall, relative to ζt.
pub fn zeta_t_parallel(eps: f64) -> f64 {
    if eps < EPS_T_PARALLEL {
        -(8.0 / 15.0) * eps.ln() + 0.9588
    } else {
        let l = 1.0 / (1.0 + eps);
        1.0 / (1.0 - (9.0 / 16.0) * l + l.powi(3) / 8.0 - (45.0 / 256.0) * l.powi(4) - l.powi(5) / 16.0)
    }
}

/// Translational resistance normal to the wall, relative to ζt.
pub fn zeta_t_normal(eps: f64) -> f64 {
    if eps < EPS_T_NORMAL {
        1.0 / eps - 0.2 * eps.ln() + 0.971264
    } else {
        let l = 1.0 / (1.0 + eps);
        1.0 / (1.0 - (9.0 / 8.0) * l + 0.5 * l.powi(3))
    }
}

/// Rotational resistance about axes parallel to the wall, relative to ζr (about the normal: 1).
pub fn zeta_r_parallel(eps: f64) -> f64 {
    if eps < EPS_R_PARALLEL {
        -0.4 * eps.ln() + 0.3817
    } else {
        1.0 + (5.0 / 16.0) / (1.0 + eps).powi(3)
    }
}

/// Gap between a bead surface and the wall, σ.
pub fn gap(scene: &Scene, position: Vec3) -> f64 {
    scene.distance_from_wall(position.y) - RADIUS
}

/// Add the repulsion of Eq. 20, F0·exp(−10(g − d_shift)) along +y, to every bead's force.
pub fn add_repulsion(scene: &Scene, f0: f64, position: &[Vec3], force: &mut [Vec3]) {
    for (p, f) in position.iter().zip(force.iter_mut()) {
        let x = gap(scene, *p) - scene.d_shift;
        if x < CUTOFF {
            f.y += f0 * (-DECAY * x).exp();
        }
    }
}

/// The potential of the repulsion, Σ (F0/10)·exp(−10(g − d_shift)).
pub fn repulsion_energy(scene: &Scene, f0: f64, position: &[Vec3]) -> f64 {
    position.iter().map(|p| f0 / DECAY * (-DECAY * (gap(scene, *p) - scene.d_shift)).exp()).sum()
}

/// The diagonal resistance tensors of each bead near the wall (their diagonals, lab frame).
pub fn resistance(scene: &Scene, position: &[Vec3], zeta_t: &mut [Vec3], zeta_r: &mut [Vec3]) {
    for ((p, t), r) in position.iter().zip(zeta_t.iter_mut()).zip(zeta_r.iter_mut()) {
        let eps = (gap(scene, *p) / RADIUS).max(scene.eps_min);
        let (tp, rp) = (zeta_t_parallel(eps), zeta_r_parallel(eps));
        *t = ZETA_T * Vec3::new(tp, zeta_t_normal(eps), tp);
        *r = ZETA_R * Vec3::new(rp, 1.0, rp);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each function is continuous at its crossover (model.md's pairing and sign), and each tends
    /// to the isolated bead far from the wall.
    #[test]
    fn resistance_functions_are_continuous_at_their_crossovers() {
        let jump = |f: fn(f64) -> f64, at: f64| (f(at * (1.0 - 1e-12)) - f(at * (1.0 + 1e-12))).abs() / f(at);
        for (name, f, at) in
            [("ζt∥", zeta_t_parallel as fn(f64) -> f64, EPS_T_PARALLEL), ("ζt⊥", zeta_t_normal, EPS_T_NORMAL), ("ζr∥", zeta_r_parallel, EPS_R_PARALLEL)]
        {
            let j = jump(f, at);
            assert!(j < 1e-5, "{name} jumps by {j:e} (relative) at ε = {at}");
            assert!((f(1e6) - 1.0).abs() < 1e-5, "{name} far from the wall: {}", f(1e6));
        }
        // With the printed pairing, ζt∥ would switch forms at 0.941374, where they differ by 0.41.
        let near_at_printed = -(8.0 / 15.0) * 0.941374f64.ln() + 0.9588;
        assert!((near_at_printed - zeta_t_parallel(0.941374)).abs() > 0.1);
    }

    #[test]
    fn lubrication_grows_as_the_gap_closes_and_repulsion_pushes_into_the_fluid() {
        assert!(zeta_t_normal(1e-3) > 900.0 && zeta_t_normal(1e-3) > zeta_t_normal(1e-2));
        assert!(zeta_t_parallel(1e-3) > zeta_t_parallel(1e-2) && zeta_r_parallel(1e-3) > zeta_r_parallel(1e-2));
        let scene = Scene { d_shift: 0.05, ..Scene::unbounded(crate::params::Flow::Simple, 50.0) };
        let mut force = [Vec3::ZERO; 2];
        add_repulsion(&scene, 1.0, &[Vec3::new(0.0, -24.5 + 0.05, 0.0), Vec3::new(0.0, 0.0, 0.0)], &mut force);
        assert!((force[0].y - 1.0).abs() < 1e-12, "F0 at gap = d_shift: {:?}", force[0]);
        assert_eq!(force[1], Vec3::ZERO, "a bead far away feels nothing");
    }
}
