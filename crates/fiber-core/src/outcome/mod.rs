//! What a run concludes from what it measured: the drift of its orbit (Table II's arrow), the
//! configurational class of each half rotation (Table III), and, near a wall, whether it
//! pole-vaulted.
//!
//! Layer: above [`crate::observe`] (it judges its measurements); uses [`crate::params`] and
//! [`crate::physics`] for the fiber.

pub(crate) mod class;
pub(crate) mod drift;
pub(crate) mod near_wall;
