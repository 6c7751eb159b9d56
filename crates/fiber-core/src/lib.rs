//! # fiber-core
//!
//! The bead-chain fiber model of Skjetne, Ross & Klingenberg, J. Chem. Phys. 107, 2108 (1997):
//! N rigid spheres joined by ball-and-socket joints with bending and twisting stiffness, moving
//! without inertia in simple or parabolic shear flow. Each evaluation solves the 3N×3N system
//! Z ω = t for the beads' angular velocities: densely with faer's LU ([`system`]), or in O(N)
//! through the chain's hinge forces ([`chain`]).
//!
//! Units: length σ (bead diameter), time 1/γ̇, force πσ²ηγ̇. This crate never prints.
//!
//! Modules follow one evaluation of the equations of motion:
//! [`geometry`] (state → bead axes and positions), [`joints`] (elastic torques),
//! [`excluded_volume`], [`flow`], [`resistance`], [`system`] (Z, t and the LU), [`chain`] (the same
//! instant in O(N)), [`model`]
//! (state → rates), [`integrate`] (steppers), [`observe`] (crossings, periods, spins),
//! [`run`] (one fiber from its start to its outcome); [`rigid`] holds the analytic references,
//! [`drift`] the Table II drift rule, [`configurational`] the classes of each half rotation and [`converge`] the check of an outcome against a finer run.

pub mod chain;
pub mod configurational;
pub mod converge;
pub mod drift;
pub mod error;
pub mod excluded_volume;
pub mod flow;
pub mod geometry;
pub mod integrate;
pub mod joints;
pub mod math;
pub mod model;
pub mod near_wall;
pub mod observe;
pub mod params;
pub mod resistance;
pub mod rigid;
pub mod run;
pub mod scene;
pub mod setup;
pub mod system;
pub mod wall;

pub use configurational::{Class, ClassRule, HalfRotation};
pub use converge::{ConvergenceRule, Verdict};
pub use drift::{Arrow, Drift, DriftRule};
pub use error::{Error, Result};
pub use integrate::StepStats;
pub use params::{ExcludedVolume, Fiber, FiberSpec, Flow, Integrator, PerJoint, RunSpec, Solver, TwistReading, Wall};
pub use run::{simulate, simulate_from, unbounded_twin, Outcome, Recording, Snapshot, Snapshots, Stop};
pub use scene::Scene;
pub use setup::Run;
