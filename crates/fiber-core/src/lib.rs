//! # fiber-core
//!
//! The bead-chain fiber model of Skjetne, Ross & Klingenberg, J. Chem. Phys. 107, 2108 (1997):
//! N rigid spheres joined by ball-and-socket joints with bending and twisting stiffness, moving
//! without inertia in simple or parabolic shear flow. Each evaluation solves the 3N×3N system
//! Z ω = t for the beads' angular velocities: densely with faer's LU, or in O(N) through the
//! chain's hinge forces (`solver = "chain"`).
//!
//! Units: length σ (bead diameter), time 1/γ̇, force πσ²ηγ̇. This crate never prints.
//!
//! The crate is in layers, each a folder that uses only the layers before it (the workspace's
//! `tests/layers.rs` holds every import to this order and refuses a circle):
//!
//! 1. [`params`]: the vocabulary, every parameter and choice declared once ([`error`] and
//!    [`math`] sit beside it, below everything);
//! 2. [`physics`]: geometry, joints, excluded volume, flow, wall, resistance, the scene, the rigid
//!    chain's closed forms;
//! 3. `solve`: how an instant Z ω = t is solved (the dense LU, the chain's hinge forces);
//! 4. `model`: state → rates, the one interface integrators see ([`Model`]);
//! 5. `integrate`: the time steppers ([`Stepper`]);
//! 6. `observe`: what a run measures (crossings, periods, spins, the shape of each half rotation);
//! 7. `outcome`: what it concludes (the drift arrow, the configurational class, the near-wall verdict);
//! 8. `run`: a run checked from its description ([`Run`]), one fiber from start to [`Outcome`],
//!    and the converged check against a finer run.

#![warn(missing_docs)]

pub mod error;
pub mod math;
pub mod params;
pub mod physics;

mod solve;

mod model;

mod integrate;

mod observe;

mod outcome;

mod run;

pub use error::{Error, Result};
pub use integrate::{fixed_order_bdf, StepStats, Stepper};
pub use model::Model;
pub use observe::shape::HalfRotation;
pub use observe::stress::{StressReadings, StressValues};
pub use observe::{Crossing, Observer};
pub use outcome::class::{Class, ClassRule};
pub use outcome::drift::{Arrow, Drift, DriftRule, EnsembleDrift};
pub use outcome::lyapunov::{Benettin, Lyapunov};
pub use outcome::shape_class::{Shape, ShapeRule};
pub use outcome::statistics::{batch_means, mean_and_stderr, mser_cut, time_average, BatchMeans, TimeAverage, DRIFT_T};
pub use params::{BendShape, ExcludedVolume, Fiber, FiberSpec, Flow, Hydrodynamics, Integrator, PerJoint, RunSpec, Solver, Switch, TwistReading, Wall};
pub use physics::scene::Scene;
pub use run::converge::{refined, ConvergenceRule, Verdict};
pub use run::setup::{fastest_joint_rate, Run};
pub use run::simulate::{initial_state, period_ratio, simulate, simulate_from, unbounded_twin, Outcome, Recording, Snapshot, Snapshots, Stop};
pub use solve::dense::AngularVelocitySystem;
pub use solve::{KrylovWork, Unconverged};
