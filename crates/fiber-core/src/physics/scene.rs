//! The scene: the effects a run computes, and nothing else. Each effect lives in one module and is
//! visited only when the scene names it; the README's "Scenes" table lists each with its keys, its
//! module and what it costs when off. A new effect is a module here, a variant or key in
//! [`crate::params`], its field below (filled in [`crate::Run::scene`]), and a row of that table.

use crate::params::{default_choice, default_number, Flow, Hydrodynamics, Wall};

/// What acts on the fiber besides its joints (bead–bead excluded volume is the fiber's, `f0`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scene {
    /// The imposed flow.
    pub flow: Flow,
    /// Channel height H/σ: the wall (the flow profiles' reference, and the one that acts) is at y = −H/2.
    pub height: f64,
    /// What the wall does.
    pub wall: Wall,
    /// Shift of the wall repulsion, σ (Eq. 20).
    pub d_shift: f64,
    /// The wall resistance is evaluated at max(ε, eps_min).
    pub eps_min: f64,
    /// Whether, and how, the fluid couples the beads.
    pub hydrodynamics: Hydrodynamics,
}

impl Scene {
    /// A flow with no wall acting: the wall's keys at their declared defaults.
    pub fn unbounded(flow: Flow, height: f64) -> Self {
        Scene {
            flow,
            height,
            wall: default_choice("wall", Wall::from_name),
            d_shift: default_number("d_shift"),
            eps_min: default_number("eps_min"),
            hydrodynamics: default_choice("hydrodynamics", Hydrodynamics::from_name),
        }
    }

    /// Distance of height `y` from the wall, s = y + H/2.
    pub fn distance_from_wall(&self, y: f64) -> f64 {
        y + 0.5 * self.height
    }
}
