//! Parameters of a fiber and of a run, in the paper's units (length σ = bead diameter, time 1/γ̇,
//! force πσ²ηγ̇). The field names are the project's vocabulary: the same names are the keys of
//! `fibersweep one` and of sweep files. A `*Spec` is what a user writes; `validate` turns it into
//! the checked form everything downstream trusts.

use crate::error::{invalid, Result};
use crate::flow::Flow;
use crate::integrate::Integrator;
use serde::{Deserialize, Serialize};

/// A per-joint quantity: one value for every joint, or a list with one entry per joint (N−1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PerJoint {
    Uniform(f64),
    List(Vec<f64>),
}

impl PerJoint {
    fn expand(&self, key: &'static str, joints: usize) -> Result<Vec<f64>> {
        match self {
            PerJoint::Uniform(v) => Ok(vec![*v; joints]),
            PerJoint::List(l) if l.len() == joints => Ok(l.clone()),
            PerJoint::List(l) => Err(invalid(key, format!("a list of {}", l.len()), format!("one value or a list of {joints} (one per joint)"))),
        }
    }
}

/// How the excluded-volume force of Eq. 19, F0·exp(−10·x), measures the separation x.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ExcludedVolume {
    /// x = |r_n − r_m| − σ, the surface gap: a real repulsion at contact (F0 at touching beads).
    #[default]
    Gap,
    /// x = |r_n − r_m| as the OCR prints it: about 5·10⁻⁵ F0 at contact, so it excludes nothing.
    Centre,
}

/// The fiber as a user describes it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FiberSpec {
    /// Number of beads N (≥ 2).
    pub n_beads: usize,
    /// Ball length beyond the sphere surface, in σ (k1 ≥ 0).
    pub k1: f64,
    /// Socket length beyond the sphere surface, in σ (k2 ≥ 0).
    pub k2: f64,
    /// Bending stiffness k(B)* per joint (≥ 0); k(B) = EI/(2a) for small deflections.
    pub k_bend: PerJoint,
    /// Twisting stiffness k(T)* per joint (≥ 0). Default: 2/3 of `k_bend`, as in the paper.
    #[serde(default)]
    pub k_twist: Option<PerJoint>,
    /// Equilibrium bend angle θ_eq per joint, radians in [0, π) (permanent deformation). Default 0.
    #[serde(default)]
    pub theta_eq: Option<PerJoint>,
    /// Equilibrium twist angle φ_eq per joint, radians in (−π, π]. Default 0.
    #[serde(default)]
    pub phi_eq: Option<PerJoint>,
    /// Excluded-volume strength F0* (≥ 0; 0 switches the force off). Default 1, as in the paper.
    #[serde(default = "default_f0")]
    pub f0: f64,
    /// Separation measure of the excluded-volume force. Bonded neighbours never repel each other
    /// (the joint holds them); all other pairs do. Default `gap`.
    #[serde(default)]
    pub excluded_volume: ExcludedVolume,
}

fn default_f0() -> f64 {
    1.0
}

impl FiberSpec {
    /// A fiber with uniform stiffness, k(T)* = 2/3 k(B)*, no permanent deformation, F0* = 1.
    pub fn uniform(n_beads: usize, k1: f64, k2: f64, k_bend: f64) -> Self {
        FiberSpec {
            n_beads,
            k1,
            k2,
            k_bend: PerJoint::Uniform(k_bend),
            k_twist: None,
            theta_eq: None,
            phi_eq: None,
            f0: default_f0(),
            excluded_volume: ExcludedVolume::Gap,
        }
    }

    pub fn validate(&self) -> Result<Fiber> {
        let n = self.n_beads;
        if n < 2 {
            return Err(invalid("n_beads", n, "an integer ≥ 2"));
        }
        for (key, v) in [("k1", self.k1), ("k2", self.k2), ("f0", self.f0)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(invalid(key, v, "a finite number ≥ 0"));
            }
        }
        let joints = n - 1;
        let k_bend = self.k_bend.expand("k_bend", joints)?;
        let k_twist = match &self.k_twist {
            Some(k) => k.expand("k_twist", joints)?,
            None => k_bend.iter().map(|k| k * 2.0 / 3.0).collect(),
        };
        let theta_eq = self.theta_eq.as_ref().map_or(Ok(vec![0.0; joints]), |t| t.expand("theta_eq", joints))?;
        let phi_eq = self.phi_eq.as_ref().map_or(Ok(vec![0.0; joints]), |t| t.expand("phi_eq", joints))?;
        check_all("k_bend", &k_bend, |k| k.is_finite() && k >= 0.0, "finite numbers ≥ 0")?;
        check_all("k_twist", &k_twist, |k| k.is_finite() && k >= 0.0, "finite numbers ≥ 0")?;
        check_all("theta_eq", &theta_eq, |t| (0.0..std::f64::consts::PI).contains(&t), "angles in [0, π) radians")?;
        check_all("phi_eq", &phi_eq, |p| p > -std::f64::consts::PI && p <= std::f64::consts::PI, "angles in (−π, π] radians")?;
        Ok(Fiber { n_beads: n, k1: self.k1, k2: self.k2, k_bend, k_twist, theta_eq, phi_eq, f0: self.f0, excluded_volume: self.excluded_volume })
    }
}

fn check_all(key: &'static str, values: &[f64], ok: impl Fn(f64) -> bool, expected: &str) -> Result<()> {
    match values.iter().find(|v| !ok(**v)) {
        Some(v) => Err(invalid(key, v, expected)),
        None => Ok(()),
    }
}

/// A validated fiber: per-joint arrays have N−1 entries (joint `a` joins bead `a` to bead `a+1`, 0-based).
#[derive(Clone, Debug, PartialEq)]
pub struct Fiber {
    pub n_beads: usize,
    pub k1: f64,
    pub k2: f64,
    pub k_bend: Vec<f64>,
    pub k_twist: Vec<f64>,
    pub theta_eq: Vec<f64>,
    pub phi_eq: Vec<f64>,
    pub f0: f64,
    pub excluded_volume: ExcludedVolume,
}

impl Fiber {
    /// Distance between neighbouring bead centres, σ(1 + k1 + k2).
    pub fn bond_length(&self) -> f64 {
        1.0 + self.k1 + self.k2
    }
    /// ar = 1 + (N−1)(1 + k1 + k2).
    pub fn aspect_ratio(&self) -> f64 {
        1.0 + (self.n_beads - 1) as f64 * self.bond_length()
    }
    /// The largest bending stiffness: what limits explicit step sizes.
    pub fn max_k_bend(&self) -> f64 {
        self.k_bend.iter().cloned().fold(0.0, f64::max)
    }
}

/// One run of one fiber, as a user describes it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    #[serde(flatten)]
    pub fiber: FiberSpec,
    /// Imposed flow. Default `simple`.
    #[serde(default)]
    pub flow: Flow,
    /// Channel height H/σ: the wall is at y = −H/2, the fiber starts at y = 0. Default 25 (Sec. III C).
    #[serde(default = "default_height")]
    pub height: f64,
    /// Orbit constant C0 ≥ 0 of the straight start in the XZ plane (`inf`: along the flow).
    pub c0: f64,
    /// Run length in rotations (two XZ-plane crossings each). Default 10.
    #[serde(default = "default_periods")]
    pub periods: f64,
    /// Time step in 1/γ̇ (the first step of an adaptive run). Default: for fixed explicit steps
    /// 1/ρ, with ρ ≈ 3.9·k(B)* the decay rate of the fastest elastic mode, i.e. half explicit
    /// Euler's stability limit 2/ρ, at most 0.01; for `ros2` and adaptive runs 0.01.
    #[serde(default)]
    pub dt: Option<f64>,
    /// Time integrator. Default explicit Euler (the paper's).
    #[serde(default)]
    pub integrator: Integrator,
    /// Tolerance of the local error (radians of bead orientation; see
    /// [`crate::integrate::error_norm`]). Set: the step adapts (`bs32`, `ros2`); `dt` is then
    /// the first step. Default: none (fixed steps), except 1e-6 for `bs32`.
    #[serde(default)]
    pub tol: Option<f64>,
    /// Upper bound on the simulated time, 1/γ̇. Default: 2 × `periods` × the rigid-chain period,
    /// which ends runs whose end-to-end vector stops crossing the XZ plane (e.g. C0 = 0).
    #[serde(default)]
    pub t_max: Option<f64>,
}

fn default_height() -> f64 {
    25.0
}
fn default_periods() -> f64 {
    10.0
}

/// A validated run.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    pub fiber: Fiber,
    pub flow: Flow,
    pub height: f64,
    pub c0: f64,
    pub periods: f64,
    pub dt: f64,
    pub integrator: Integrator,
    pub tol: Option<f64>,
    pub t_max: f64,
}

impl RunSpec {
    pub fn new(fiber: FiberSpec, flow: Flow, c0: f64) -> Self {
        RunSpec { fiber, flow, height: default_height(), c0, periods: default_periods(), dt: None, integrator: Integrator::default(), tol: None, t_max: None }
    }

    pub fn validate(&self) -> Result<Run> {
        let fiber = self.fiber.validate()?;
        if !(self.height.is_finite() && self.height > 0.0) {
            return Err(invalid("height", self.height, "a finite number > 0"));
        }
        if self.c0.is_nan() || self.c0 < 0.0 {
            return Err(invalid("c0", self.c0, "a number ≥ 0, or inf"));
        }
        if !(self.periods.is_finite() && self.periods > 0.0) {
            return Err(invalid("periods", self.periods, "a finite number > 0"));
        }
        let tol = match self.tol {
            Some(tol) if !(tol.is_finite() && tol > 0.0) => return Err(invalid("tol", tol, "a finite number > 0")),
            Some(tol) if !self.integrator.has_error_estimate() => {
                return Err(invalid("tol", tol, format!("no `tol` with integrator `{}` (only bs32 and ros2 adapt their step)", self.integrator.name())))
            }
            Some(tol) => Some(tol),
            None if self.integrator.needs_tolerance() => Some(1e-6),
            None => None,
        };
        let dt = self.dt.unwrap_or_else(|| default_dt(&fiber, self.integrator, tol));
        if !(dt.is_finite() && dt > 0.0) {
            return Err(invalid("dt", dt, "a finite number > 0"));
        }
        let t_max = match self.t_max {
            Some(t) => t,
            None => {
                let rigid_period = crate::rigid::RigidChain::of(&fiber).period();
                2.0 * self.periods * rigid_period / self.flow.shear_rate(0.0, self.height)
            }
        };
        if !(t_max.is_finite() && t_max > 0.0) {
            return Err(invalid("t_max", t_max, "a finite number > 0 (required in a quiescent fluid)"));
        }
        Ok(Run { fiber, flow: self.flow, height: self.height, c0: self.c0, periods: self.periods, dt, integrator: self.integrator, tol, t_max })
    }
}

/// Fixed explicit steps: 1/ρ with ρ ≈ 3.9·k(B)*, half explicit Euler's stability limit, at most
/// 0.01. ROS2 and adaptive runs: 0.01 (accuracy, not stability, bounds them; adaptive runs start there).
fn default_dt(fiber: &Fiber, integrator: Integrator, tol: Option<f64>) -> f64 {
    if tol.is_some() || integrator == Integrator::Ros2 {
        0.01
    } else {
        (1.0 / (3.9 * fiber.max_k_bend())).min(0.01)
    }
}
