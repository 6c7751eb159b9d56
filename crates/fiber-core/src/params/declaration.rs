//! The declaration of every run parameter ([`PARAMS`]): its key, kind, default, range, unit and
//! documentation, with the checks and defaults read from it.

use super::choices::{BendShape, ExcludedVolume, Flow, Hydrodynamics, Integrator, MuBarDefinition, Solver, Switch, TwistReading, Wall};
use crate::error::{invalid, Result};
use std::f64::consts::PI;

/// One parameter value as files and the command line give it.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// A non-negative integer.
    Count(usize),
    /// A number.
    Number(f64),
    /// One of a choice's names.
    Choice(&'static str),
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Count(n) => write!(f, "{n}"),
            // Tolerances and small steps read better as 1e-7 than as 0.0000001, and huge values
            // as 1e308 than as 309 digits.
            Value::Number(x) if *x != 0.0 && x.is_finite() && !(1e-3..1e16).contains(&x.abs()) => write!(f, "{x:e}"),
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
    /// This value.
    Value(Value),
    /// Computed from the other parameters, as described.
    Derived(&'static str),
}

/// The values a parameter accepts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Range {
    /// An integer from `min` to `max` (the bound keeps a typo like 10¹² from allocating before
    /// the memory check can refuse it).
    Count {
        /// The smallest.
        min: usize,
        /// The largest.
        max: usize,
    },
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
    /// A Poisson ratio, in (−1, 0.5].
    PoissonRatio,
    /// One of the choice's names.
    Named,
}

impl Range {
    /// Whether `x` is in the range.
    pub fn contains(self, x: f64) -> bool {
        match self {
            Range::Count { min, max } => x >= min as f64 && x <= max as f64,
            Range::NonNegative => x.is_finite() && x >= 0.0,
            Range::Positive => x.is_finite() && x > 0.0,
            Range::NonNegativeOrInfinite => x >= 0.0,
            Range::BendAngle => (0.0..PI).contains(&x),
            Range::TwistAngle => x > -PI && x <= PI,
            Range::PoissonRatio => x > -1.0 && x <= 0.5,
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
            Range::PoissonRatio => ("a number in (−1, 0.5]", "numbers in (−1, 0.5]"),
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
    /// What its values are.
    pub kind: Kind,
    /// Its default.
    pub default: ParamDefault,
    /// The values it accepts.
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
    param(
        "n_beads",
        Count,
        Derived("15; for a fiber in SI units (`fiber_length`), its length over 1.2 diameters, rounded"),
        Range::Count { min: 2, max: 10_000_000 },
        "",
        "Number of beads N.",
    ),
    param(
        "k1",
        Number,
        Derived("0.1; for a fiber in SI units, (L/(N d) − 1)/2: the beads span its length"),
        Range::NonNegative,
        "σ",
        "Ball length beyond the sphere surface.",
    ),
    param("k2", Number, Derived("as k1"), Range::NonNegative, "σ", "Socket length beyond the sphere surface."),
    param("k_bend", Kind::PerJoint, Required, Range::NonNegative, "", "Bending stiffness k(B)* of each joint; k(B) = EI/(2a) for small deflections (or set by `mu_bar`)."),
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
    param(
        "mu_bar",
        Number,
        Derived("from k_bend: 3 N⁴ ℓ² / k(B)* (the chain's), or 8 L⁴ / (k(B)* ℓ c) (slender-body theory's)"),
        Range::Positive,
        "",
        "Elastoviscous number μ̄ = ζ⊥ L⁴ / (E I) (L = N ℓ, E I = k(B) ℓ; the flow's rate as unit), ζ⊥ as `mu_bar_definition` says: given instead of k_bend, it sets k_bend (the chain's: 3 N⁴ ℓ² / μ̄; docs/buckling.md).",
    ),
    param(
        "mu_bar_definition",
        Kind::Choice(MuBarDefinition::NAMES),
        is(Value::Choice("chain")),
        Range::Named,
        "",
        "Which μ̄ `mu_bar` is: chain (the free-draining chain's drag, ζ⊥ = 3πησ/ℓ), slender-radius (slender-body theory's ζ⊥ = 8πη/c, c = −ln(ε² e), ε = σ/(2L)) or slender-diameter (ε = σ/L).",
    ),
    // The flow and the start.
    param(
        "c0",
        Number,
        Required,
        Range::NonNegativeOrInfinite,
        "",
        "Orbit constant C0 of the straight start in the XZ plane (inf: along the flow); not in extensional flow, whose start is along its compressional axis (NaN in /jobs).",
    ),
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
        Derived("fixed explicit steps: 1/(3.9·k_bend), at most 0.01; Rosenbrock and adaptive runs: 0.01"),
        Range::Positive,
        "1/γ̇",
        "Time step (the first step of an adaptive run).",
    ),
    param(
        "integrator",
        Kind::Choice(Integrator::NAMES),
        is(Value::Choice("auto")),
        Range::Named,
        "",
        "Time integrator: `auto` chooses bdf, ros34pw2 whenever `lyapunov` is set (stored as the method chosen); explicit Euler is the paper's.",
    ),
    param(
        "tol",
        Number,
        Derived("none (fixed steps; NaN in /jobs); 1e-8 for bdf (and auto), 1e-6 for bs32"),
        Range::Positive,
        "rad",
        "Local error tolerance: set, the step adapts (bs32, ros2, ros34pw2, bdf).",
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
        is(Value::Choice("auto")),
        Range::Named,
        "",
        "How Z ω = t is solved: lu (dense, O(N³), the reference; with interactions the dense hinge forces), chain (hinge forces, O(N), the same ω to round-off; free-draining only), krylov (with interactions: conjugate gradients, the mobility applied in O(N²), to a tenth of `tol`) or auto (chain without interactions; with them lu, and krylov from 25 beads; stored as the way chosen).",
    ),
    param(
        "twist_reading",
        Kind::Choice(TwistReading::NAMES),
        is(Value::Choice("gradient")),
        Range::Named,
        "",
        "Reading of the twisting torque, Eq. 25: gradient (of the energy, conservative), axial (signed, along the inboard axis), printed-a/-b (unsigned, as printed: restore one sense of twist).",
    ),
    param(
        "hydrodynamics",
        Kind::Choice(Hydrodynamics::NAMES),
        is(Value::Choice("free-draining")),
        Range::Named,
        "",
        "Bead–bead hydrodynamic interactions: free-draining (none, the paper's), rpy (Rotne–Prager–Yamakawa), rpy-wall (with the wall at y = −H/2 in the mobility; needs wall = repulsion).",
    ),
    param(
        "lyapunov",
        Number,
        is(Value::Number(0.0)),
        Range::NonNegative,
        "1/γ̇",
        "Renormalisation interval of a twin trajectory that measures the largest finite-time Lyapunov exponent (Benettin); 0: not measured (a measured run costs twice).",
    ),
    // The start's perturbation: what makes the members of an ensemble differ.
    param(
        "perturb",
        Number,
        is(Value::Number(0.0)),
        Range::BendAngle,
        "rad",
        "Amplitude of a random bend and twist of every joint of the straight start (each joint turned by up to this about each axis, drawn from `seed`); 0: the straight start.",
    ),
    param("seed", Count, is(Value::Count(0)), Range::Count { min: 0, max: u32::MAX as usize }, "", "Seed of the start's perturbation: the same seed, the same start, on any machine (a sweep's `ensemble = K` runs seeds 0 … K − 1)."),
    param(
        "bend0",
        Number,
        is(Value::Number(0.0)),
        Range::BendAngle,
        "rad",
        "Bend of the start: every joint turned by this in the plane of the start and the flow's gradient (or, in extension, of its two axes), as `bend_shape` says; 0: straight. A seed for buckling (docs/buckling.md).",
    ),
    param("bend_shape", Kind::Choice(BendShape::NAMES), is(Value::Choice("c")), Range::Named, "", "Shape of the start's bend: c (an arc) or s (the second half turned back)."),
    // What the run reads besides its orbit.
    param(
        "stress",
        Kind::Choice(Switch::NAMES),
        is(Value::Choice("off")),
        Range::Named,
        "",
        "The fiber's stress (its stresslet; η_p, N1, N2) averaged over each rotation and read at each crossing; on costs about two evaluations per step (docs/stress.md).",
    ),
    param(
        "skip",
        Number,
        Derived("none: MSER cuts the start-up each series shows, at most half the run (NaN in /jobs)"),
        Range::NonNegative,
        "rotation",
        "Whole rotations left out of every time average (λxz, the orbit constant, η_p, N1, N2) as the start-up (docs/stress.md).",
    ),
    // The fiber and its fluid in SI units (docs/units.md): given, they set n_beads (unless given),
    // k1, k2, k_bend and k_twist; NaN in /jobs for a run in the model's units.
    param("fiber_length", Number, Derived("none: the model's units"), Range::Positive, "m", "The fiber's length L: N ℓ σ."),
    param("fiber_diameter", Number, Derived("none"), Range::Positive, "m", "The fiber's diameter d: the bead diameter σ."),
    param("youngs_modulus", Number, Derived("from bending_rigidity: 64 E I/(π d⁴)"), Range::Positive, "Pa", "Young's modulus E of the fiber, a solid round rod (or give bending_rigidity)."),
    param(
        "bending_rigidity",
        Number,
        Derived("from youngs_modulus: E π d⁴/64"),
        Range::Positive,
        "N m²",
        "Bending rigidity E I: k(B)* = E I/(π η γ̇ ℓ σ⁴).",
    ),
    param(
        "shear_modulus",
        Number,
        Derived("from poisson_ratio: E/(2(1 + ν))"),
        Range::Positive,
        "Pa",
        "Shear modulus G: the torsional rigidity G J = G π d⁴/32 sets k(T)* = G J/(π η γ̇ ℓ σ⁴).",
    ),
    param(
        "poisson_ratio",
        Number,
        Derived("0.5 (G J = E I/(1 + ν) = 2/3 E I, the paper's k(T)/k(B)); from shear_modulus: E/(2G) − 1"),
        Range::PoissonRatio,
        "",
        "Poisson ratio ν of the fiber (or give shear_modulus).",
    ),
    param("viscosity", Number, Derived("none"), Range::Positive, "Pa s", "The fluid's viscosity η."),
    param(
        "strain_rate",
        Number,
        Derived("none"),
        Range::Positive,
        "1/s",
        "The flow's rate (γ̇ in shear, the parabolic profile's at y = 0 where the fiber starts; ε̇ in extension): its inverse is the model's time unit.",
    ),
];

/// The number of beads without a fiber in SI units to choose it.
pub const N_BEADS: usize = 15;

/// k1 and k2 without a fiber in SI units to set them: the paper's.
pub const BEAD_GAP: f64 = 0.1;

/// The declaration of `key`.
pub fn param_of(key: &str) -> Option<&'static Param> {
    PARAMS.iter().find(|p| p.key == key)
}

pub(crate) fn declared(key: &'static str) -> &'static Param {
    param_of(key).unwrap_or_else(|| panic!("`{key}` is not declared in PARAMS"))
}

/// The declared default of a parameter with a fixed default value.
pub(crate) fn default_number(key: &'static str) -> f64 {
    match &declared(key).default {
        ParamDefault::Value(Value::Number(x)) => *x,
        ParamDefault::Value(Value::Count(n)) => *n as f64,
        other => panic!("`{key}` has no numeric default: {other:?}"),
    }
}

pub(crate) fn default_choice<T>(key: &'static str, from_name: fn(&str) -> Option<T>) -> T {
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

pub(crate) fn check_all(key: &'static str, values: Vec<f64>) -> Result<Vec<f64>> {
    let range = declared(key).range;
    match values.iter().find(|v| !range.contains(**v)) {
        Some(v) => Err(invalid(key, v, range.expected(true))),
        None => Ok(values),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::PerJoint;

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
        assert_eq!(Integrator::NAMES, ["euler", "heun", "rk4", "bs32", "ros2", "ros34pw2", "bdf", "auto"]);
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
