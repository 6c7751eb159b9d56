//! The project's vocabulary. Every run parameter is declared once, in [`PARAMS`]: its key, kind,
//! default, valid range, unit and one line of documentation. Every choice is declared once, as an
//! enum with its names ([`choice!`]). The options of `fibersweep one`, the keys of sweep files and
//! their checks, the `/jobs` columns of the results file, its schema and the README's parameter
//! table are all made from these; a test holds the typed [`FiberSpec`] / [`RunSpec`] (and the
//! validated [`Fiber`] / [`crate::Run`]) to the same keys.
//!
//! Units are the paper's: length σ (bead diameter), time 1/γ̇, force πσ²ηγ̇. This module sits below
//! the physics and the steppers: it imports nothing of the model. The defaults that need the
//! physics (`dt`, `t_max`) are resolved in [`crate::setup`].
//!
//! Adding a parameter: one entry in [`PARAMS`], the field of the same name in the spec and in the
//! validated form below, its check in `validate`, and the physics that uses it.

use crate::error::{invalid, Result};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Declares a choice: an enum whose variants each have one name, used in sweep files, on the
/// command line and (capitalised) as the HDF5 enum member. A variant's code in the results file is
/// its position: append new variants at the end.
macro_rules! choice {
    ($(#[$meta:meta])* pub enum $name:ident { $($(#[$vmeta:meta])* $variant:ident = $text:literal,)+ }) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
        pub enum $name {
            $($(#[$vmeta])* #[serde(rename = $text)] $variant,)+
        }
        impl $name {
            pub const ALL: &'static [$name] = &[$($name::$variant,)+];
            pub const NAMES: &'static [&'static str] = &[$($text,)+];
            /// The name used in files and on the command line.
            pub fn name(self) -> &'static str {
                Self::NAMES[self as usize]
            }
            /// The choice of this name.
            pub fn from_name(name: &str) -> Option<Self> {
                Self::NAMES.iter().position(|n| *n == name).map(|i| Self::ALL[i])
            }
        }
    };
}

choice! {
    /// The imposed flow (Sec. II E); physics in [`crate::flow`].
    pub enum Flow {
        /// U = (γ̇ s, 0, 0): uniform shear rate γ̇.
        Simple = "simple",
        /// U = (γ̇ H [1 − (1 − s/H)²], 0, 0): no slip at the wall, centreline at s = H, local shear
        /// rate γ̇ (2 − 2s/H), which is γ̇ at y = 0 (model.md's reading of the printed profile).
        Parabolic = "parabolic",
        /// No flow: for relaxation of a deformed fiber.
        Quiescent = "quiescent",
    }
}

choice! {
    /// The time integrator; the methods are in [`crate::integrate`].
    pub enum Integrator {
        /// Explicit (forward) Euler, order 1, as in the paper: one solve per step, stable for
        /// dt < 2/ρ with ρ ≈ 3.7·k(B)* (N = 15).
        Euler = "euler",
        /// Heun's method (explicit trapezoid), order 2, two solves per step; stable for dt < 2/ρ.
        Heun = "heun",
        /// Classic Runge–Kutta, order 4, four solves per step; stable for dt < 2.785/ρ.
        Rk4 = "rk4",
        /// Bogacki–Shampine 3(2), adaptive with `tol`: three solves per step (first same as last).
        Bs32 = "bs32",
        /// ROS2, a second-order, L-stable Rosenbrock-W method: the joints' stiffness is treated
        /// implicitly (linearised), so the step is not bound by ρ. Two LU factorisations per step.
        /// Adaptive when `tol` is set (embedded first-order estimate).
        Ros2 = "ros2",
    }
}

choice! {
    /// How the twisting torque of Eq. 25 is read; physics in [`crate::joints`]. With t_i the
    /// inboard bead's axis, u_i and u_o the two beads' twist reference vectors (body ŷ) and p the
    /// projection of u_o on the plane normal to t_i, the printed angle is the one from u_i to p.
    pub enum TwistReading {
        /// −∂E/∂(rotation) of E = ½ k(T) (φ − φeq)², φ the twist of the swing–twist decomposition:
        /// conservative; along t_i at a straight joint, with a small off-axis part when bent.
        Gradient = "gradient",
        /// φ the signed angle about t_i from u_i to p; torque −k(T)(φ − φeq) t_i on the outboard
        /// bead, the opposite on the inboard one: along t_i as Eq. 25 prints it, restoring either
        /// sense, but not the gradient of an energy once the joint is bent.
        Axial = "axial",
        /// Eq. 25 literally, the angle from its arccos: unsigned, φ ∈ [0, π], torque −k(T)(φ − φeq) t_i
        /// on the outboard bead with the overall sign that makes Eq. 24's bending restoring: it
        /// restores positive twist (u_o turned right-handedly about t_i from u_i) and drives negative.
        PrintedA = "printed-a",
        /// The unsigned angle with the printed overall sign, +k(T)(φ − φeq) t_i on the outboard bead:
        /// restores negative twist and drives positive.
        PrintedB = "printed-b",
    }
}

choice! {
    /// How each evaluation solves Z ω = t (the same instant either way, to round-off).
    pub enum Solver {
        /// faer's dense LU of the 3N×3N Z, O(N³): the reference, and the only choice once bead–bead
        /// hydrodynamic interactions make the beads' resistance dense.
        Lu = "lu",
        /// The chain's hinge forces by block-tridiagonal elimination, O(N) ([`crate::chain`]).
        Chain = "chain",
    }
}

choice! {
    /// What the wall at y = −H/2 does (Sec. II D); physics in [`crate::wall`].
    pub enum Wall {
        /// No wall acts on the fiber (the flow profile still refers to it).
        None = "none",
        /// The short-range repulsion of Eq. 20 only.
        Repulsion = "repulsion",
        /// The repulsion plus the wall's hydrodynamic resistance on each bead (Eqs. 34–36).
        Hydro = "hydro",
    }
}

choice! {
    /// How the excluded-volume force of Eq. 19, F0·exp(−10·x), measures the separation x.
    pub enum ExcludedVolume {
        /// x = |r_n − r_m| − σ, the surface gap: a real repulsion at contact (F0 at touching beads).
        Gap = "gap",
        /// x = |r_n − r_m| as the OCR prints it: about 5·10⁻⁵ F0 at contact, so it excludes nothing.
        Centre = "centre",
    }
}

/// One parameter value as files and the command line give it.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Count(usize),
    Number(f64),
    Choice(&'static str),
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Count(n) => write!(f, "{n}"),
            // Tolerances and small steps read better as 1e-7 than as 0.0000001.
            Value::Number(x) if *x != 0.0 && x.is_finite() && x.abs() < 1e-3 => write!(f, "{x:e}"),
            Value::Number(x) => write!(f, "{x}"),
            Value::Choice(s) => f.write_str(s),
        }
    }
}

/// What a parameter's values are.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kind {
    /// A non-negative integer (HDF5 uint32).
    Count,
    /// A number (float64).
    Number,
    /// A number per joint: one value in files and on the command line (stored as that value), or a
    /// list of N − 1 through the library.
    PerJoint,
    /// One of these names (an HDF5 enum of uint8, codes in this order).
    Choice(&'static [&'static str]),
}

/// A parameter's default.
#[derive(Clone, Debug, PartialEq)]
pub enum ParamDefault {
    /// Every run must give it.
    Required,
    Value(Value),
    /// Computed from the other parameters, as described.
    Derived(&'static str),
}

/// The values a parameter accepts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Range {
    /// An integer from `min` to `max` (the bound keeps a typo like 10¹² from allocating before
    /// the memory check can refuse it).
    Count { min: usize, max: usize },
    /// A finite number ≥ 0.
    NonNegative,
    /// A finite number > 0.
    Positive,
    /// A number ≥ 0, or +∞.
    NonNegativeOrInfinite,
    /// An angle in [0, π) radians.
    BendAngle,
    /// An angle in (−π, π] radians.
    TwistAngle,
    /// One of the choice's names.
    Named,
}

impl Range {
    pub fn contains(self, x: f64) -> bool {
        match self {
            Range::Count { min, max } => x >= min as f64 && x <= max as f64,
            Range::NonNegative => x.is_finite() && x >= 0.0,
            Range::Positive => x.is_finite() && x > 0.0,
            Range::NonNegativeOrInfinite => x >= 0.0,
            Range::BendAngle => (0.0..PI).contains(&x),
            Range::TwistAngle => x > -PI && x <= PI,
            Range::Named => true,
        }
    }

    /// What is expected, for one value or (`per_joint`) for each of a list.
    pub fn expected(self, per_joint: bool) -> String {
        let (one, each) = match self {
            Range::Count { min, max } => return format!("an integer ≥ {min} (and at most {max})"),
            Range::NonNegative => ("a finite number ≥ 0", "finite numbers ≥ 0"),
            Range::Positive => ("a finite number > 0", "finite numbers > 0"),
            Range::NonNegativeOrInfinite => ("a number ≥ 0, or inf", "numbers ≥ 0, or inf"),
            Range::BendAngle => ("an angle in [0, π) radians", "angles in [0, π) radians"),
            Range::TwistAngle => ("an angle in (−π, π] radians", "angles in (−π, π] radians"),
            Range::Named => ("one of the names", "one of the names"),
        };
        (if per_joint { each } else { one }).to_string()
    }
}

/// The declaration of one parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    /// The key in sweep files, `/jobs` and (with `-` for `_`) on the command line.
    pub key: &'static str,
    pub kind: Kind,
    pub default: ParamDefault,
    pub range: Range,
    /// Unit in the paper's scales (empty: dimensionless).
    pub unit: &'static str,
    /// One line of documentation.
    pub doc: &'static str,
}

const fn param(key: &'static str, kind: Kind, default: ParamDefault, range: Range, unit: &'static str, doc: &'static str) -> Param {
    Param { key, kind, default, range, unit, doc }
}

use Kind::{Count, Number};
use ParamDefault::{Derived, Required};

/// A default value.
const fn is(value: Value) -> ParamDefault {
    ParamDefault::Value(value)
}

/// Every run parameter, in the order of the `/jobs` columns (append new ones at the end of their group).
pub const PARAMS: &[Param] = &[
    // The fiber.
    param("n_beads", Count, is(Value::Count(15)), Range::Count { min: 2, max: 10_000_000 }, "", "Number of beads N."),
    param("k1", Number, is(Value::Number(0.1)), Range::NonNegative, "σ", "Ball length beyond the sphere surface."),
    param("k2", Number, is(Value::Number(0.1)), Range::NonNegative, "σ", "Socket length beyond the sphere surface."),
    param("k_bend", Kind::PerJoint, Required, Range::NonNegative, "", "Bending stiffness k(B)* of each joint; k(B) = EI/(2a) for small deflections."),
    param("k_twist", Kind::PerJoint, Derived("2/3 of k_bend, as in the paper"), Range::NonNegative, "", "Twisting stiffness k(T)* of each joint."),
    param("theta_eq", Kind::PerJoint, is(Value::Number(0.0)), Range::BendAngle, "rad", "Equilibrium bend angle θ_eq of each joint (permanent deformation)."),
    param("phi_eq", Kind::PerJoint, is(Value::Number(0.0)), Range::TwistAngle, "rad", "Equilibrium twist angle φ_eq of each joint."),
    param(
        "f0",
        Number,
        is(Value::Number(1.0)),
        Range::NonNegative,
        "",
        "Strength F0* of the bead–bead excluded volume (Eq. 19) and of the wall repulsion (Eq. 20); 0 switches both off.",
    ),
    param(
        "excluded_volume",
        Kind::Choice(ExcludedVolume::NAMES),
        is(Value::Choice("gap")),
        Range::Named,
        "",
        "Separation x in F0·exp(−10x): the surface gap, or the centre distance as printed; bonded neighbours never repel.",
    ),
    // The flow and the start.
    param("c0", Number, Required, Range::NonNegativeOrInfinite, "", "Orbit constant C0 of the straight start in the XZ plane (inf: along the flow)."),
    param("flow", Kind::Choice(Flow::NAMES), is(Value::Choice("simple")), Range::Named, "", "Imposed flow."),
    param(
        "height",
        Number,
        is(Value::Number(25.0)),
        Range::Positive,
        "σ",
        "Channel height H: the wall (the flow profiles' reference, and the one that acts) is at y = −H/2.",
    ),
    // The numerics.
    param("periods", Number, is(Value::Number(10.0)), Range::Positive, "rotation", "Run length in rotations (two XZ-plane crossings each)."),
    param(
        "dt",
        Number,
        Derived("fixed explicit steps: 1/(3.9·k_bend), at most 0.01; ros2 and adaptive runs: 0.01"),
        Range::Positive,
        "1/γ̇",
        "Time step (the first step of an adaptive run).",
    ),
    param("integrator", Kind::Choice(Integrator::NAMES), is(Value::Choice("euler")), Range::Named, "", "Time integrator (explicit Euler is the paper's)."),
    param(
        "tol",
        Number,
        Derived("none (fixed steps; NaN in /jobs); 1e-6 for bs32"),
        Range::Positive,
        "rad",
        "Local error tolerance: set, the step adapts (bs32, ros2).",
    ),
    param(
        "t_max",
        Number,
        Derived("2 × periods × the rigid-chain period"),
        Range::Positive,
        "1/γ̇",
        "Upper bound on simulated time; ends runs that stop crossing the XZ plane.",
    ),
    // The wall at y = −H/2 (Sec. II D).
    param(
        "wall",
        Kind::Choice(Wall::NAMES),
        is(Value::Choice("none")),
        Range::Named,
        "",
        "What the wall does: nothing, repulsion (Eq. 20), or hydro (repulsion plus wall resistance, Eqs. 34–36).",
    ),
    param("d_shift", Number, is(Value::Number(0.0)), Range::NonNegative, "σ", "Shift of the wall repulsion, Eq. 20: F0·exp(−10(gap − d_shift))."),
    param(
        "eps_min",
        Number,
        is(Value::Number(1e-6)),
        Range::Positive,
        "",
        "Smallest gap ε = gap/a at which the wall resistance is evaluated (the lubrication terms diverge as ε → 0).",
    ),
    param(
        "d_cm0",
        Number,
        Derived("H/2: the start at y = 0"),
        Range::Positive,
        "σ",
        "Distance of the starting centre of mass from the wall (every bead of the straight start is at it).",
    ),
    param(
        "solver",
        Kind::Choice(Solver::NAMES),
        is(Value::Choice("lu")),
        Range::Named,
        "",
        "How Z ω = t is solved: lu (dense, O(N³), the reference) or chain (hinge forces, O(N), the same ω to round-off).",
    ),
    param(
        "twist_reading",
        Kind::Choice(TwistReading::NAMES),
        is(Value::Choice("gradient")),
        Range::Named,
        "",
        "Reading of the twisting torque, Eq. 25: gradient (of the energy, conservative), axial (signed, along the inboard axis), printed-a/-b (unsigned, as printed: restore one sense of twist).",
    ),
];

/// The declaration of `key`.
pub fn param_of(key: &str) -> Option<&'static Param> {
    PARAMS.iter().find(|p| p.key == key)
}

fn declared(key: &'static str) -> &'static Param {
    param_of(key).unwrap_or_else(|| panic!("`{key}` is not declared in PARAMS"))
}

/// The declared default of a parameter with a fixed default value.
fn default_number(key: &'static str) -> f64 {
    match &declared(key).default {
        ParamDefault::Value(Value::Number(x)) => *x,
        ParamDefault::Value(Value::Count(n)) => *n as f64,
        other => panic!("`{key}` has no numeric default: {other:?}"),
    }
}

fn default_choice<T>(key: &'static str, from_name: fn(&str) -> Option<T>) -> T {
    match &declared(key).default {
        ParamDefault::Value(Value::Choice(name)) => from_name(name).unwrap_or_else(|| panic!("`{key}`: default {name} is not a name")),
        other => panic!("`{key}` has no default choice: {other:?}"),
    }
}

/// `x` within the declared range of `key`, or the error that names both.
pub(crate) fn check(key: &'static str, x: f64) -> Result<f64> {
    let range = declared(key).range;
    if range.contains(x) {
        Ok(x)
    } else {
        Err(invalid(key, x, range.expected(false)))
    }
}

fn check_all(key: &'static str, values: Vec<f64>) -> Result<Vec<f64>> {
    let range = declared(key).range;
    match values.iter().find(|v| !range.contains(**v)) {
        Some(v) => Err(invalid(key, v, range.expected(true))),
        None => Ok(values),
    }
}

/// A per-joint quantity: one value for every joint, or a list with one entry per joint (N−1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PerJoint {
    Uniform(f64),
    List(Vec<f64>),
}

impl PerJoint {
    fn expand(&self, key: &'static str, joints: usize) -> Result<Vec<f64>> {
        let values = match self {
            PerJoint::Uniform(v) => vec![*v; joints],
            PerJoint::List(l) if l.len() == joints => l.clone(),
            PerJoint::List(l) => return Err(invalid(key, format!("a list of {}", l.len()), format!("one value or a list of {joints} (one per joint)"))),
        };
        check_all(key, values)
    }
}

/// The fiber as a user describes it (the keys of [`PARAMS`]' first group).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FiberSpec {
    pub n_beads: usize,
    pub k1: f64,
    pub k2: f64,
    pub k_bend: PerJoint,
    /// None: 2/3 of `k_bend`.
    pub k_twist: Option<PerJoint>,
    pub theta_eq: PerJoint,
    pub phi_eq: PerJoint,
    pub f0: f64,
    pub excluded_volume: ExcludedVolume,
    pub twist_reading: TwistReading,
}

impl FiberSpec {
    /// A fiber with uniform stiffness and every other key at its declared default.
    pub fn uniform(n_beads: usize, k1: f64, k2: f64, k_bend: f64) -> Self {
        FiberSpec {
            n_beads,
            k1,
            k2,
            k_bend: PerJoint::Uniform(k_bend),
            k_twist: None,
            theta_eq: PerJoint::Uniform(default_number("theta_eq")),
            phi_eq: PerJoint::Uniform(default_number("phi_eq")),
            f0: default_number("f0"),
            excluded_volume: default_choice("excluded_volume", ExcludedVolume::from_name),
            twist_reading: default_choice("twist_reading", TwistReading::from_name),
        }
    }

    pub fn validate(&self) -> Result<Fiber> {
        let n = self.n_beads;
        if !declared("n_beads").range.contains(n as f64) {
            return Err(invalid("n_beads", n, declared("n_beads").range.expected(false)));
        }
        let joints = n - 1;
        let k_bend = self.k_bend.expand("k_bend", joints)?;
        let k_twist = match &self.k_twist {
            Some(k) => k.expand("k_twist", joints)?,
            None => k_bend.iter().map(|k| k * 2.0 / 3.0).collect(),
        };
        Ok(Fiber {
            n_beads: n,
            k1: check("k1", self.k1)?,
            k2: check("k2", self.k2)?,
            k_bend,
            k_twist,
            theta_eq: self.theta_eq.expand("theta_eq", joints)?,
            phi_eq: self.phi_eq.expand("phi_eq", joints)?,
            f0: check("f0", self.f0)?,
            excluded_volume: self.excluded_volume,
            twist_reading: self.twist_reading,
        })
    }
}

/// A validated fiber: per-joint arrays have N−1 entries (joint `a` joins bead `a` to bead `a+1`, 0-based).
#[derive(Clone, Debug, PartialEq, Serialize)]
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
    pub twist_reading: TwistReading,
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

/// One run of one fiber, as a user describes it: every key of [`PARAMS`]. `None` takes the
/// derived default; validated by [`RunSpec::validate`] (in [`crate::setup`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunSpec {
    #[serde(flatten)]
    pub fiber: FiberSpec,
    pub c0: f64,
    pub flow: Flow,
    pub height: f64,
    pub periods: f64,
    pub dt: Option<f64>,
    pub integrator: Integrator,
    pub tol: Option<f64>,
    pub t_max: Option<f64>,
    pub wall: Wall,
    pub d_shift: f64,
    pub eps_min: f64,
    /// None: H/2.
    pub d_cm0: Option<f64>,
    pub solver: Solver,
}

impl RunSpec {
    /// A run of `fiber` from orbit constant `c0` in `flow`, every other key at its declared default.
    pub fn new(fiber: FiberSpec, flow: Flow, c0: f64) -> Self {
        RunSpec {
            fiber,
            c0,
            flow,
            height: default_number("height"),
            periods: default_number("periods"),
            dt: None,
            integrator: default_choice("integrator", Integrator::from_name),
            tol: None,
            t_max: None,
            wall: default_choice("wall", Wall::from_name),
            d_shift: default_number("d_shift"),
            eps_min: default_number("eps_min"),
            d_cm0: None,
            solver: default_choice("solver", Solver::from_name),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_choice_default_is_one_of_its_names_and_every_range_admits_its_default() {
        for p in PARAMS {
            match (&p.kind, &p.default) {
                (Kind::Choice(names), ParamDefault::Value(Value::Choice(d))) => assert!(names.contains(d), "{}", p.key),
                (Kind::Choice(_), other) => panic!("{}: a choice needs a default name, has {other:?}", p.key),
                (_, ParamDefault::Value(Value::Number(x))) => assert!(p.range.contains(*x), "{}", p.key),
                (Kind::Count, ParamDefault::Value(Value::Count(n))) => assert!(p.range.contains(*n as f64), "{}", p.key),
                (_, ParamDefault::Value(v)) => panic!("{}: default {v:?} of the wrong kind", p.key),
                _ => {}
            }
        }
    }

    #[test]
    fn choice_names_round_trip_and_codes_are_positions() {
        for (i, f) in Flow::ALL.iter().enumerate() {
            assert_eq!(Flow::from_name(f.name()), Some(*f));
            assert_eq!(*f as usize, i);
        }
        assert_eq!(Integrator::NAMES, ["euler", "heun", "rk4", "bs32", "ros2"]);
        assert_eq!(Integrator::from_name("rk45"), None);
    }

    #[test]
    fn ranges_say_what_they_expect() {
        assert_eq!(check("k1", -1.0).unwrap_err().to_string(), "parameter `k1` = -1: expected a finite number ≥ 0");
        assert!(check("c0", f64::INFINITY).is_ok() && check("c0", f64::NAN).is_err());
        assert!(check("height", f64::INFINITY).is_err());
        let bend = PerJoint::List(vec![0.1, PI]).expand("theta_eq", 2).unwrap_err();
        assert!(bend.to_string().contains("angles in [0, π) radians"), "{bend}");
    }
}
