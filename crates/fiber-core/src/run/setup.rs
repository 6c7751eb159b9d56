//! From what a user describes ([`RunSpec`]) to the checked run everything downstream trusts
//! ([`Run`]): the ranges declared in [`crate::params::PARAMS`], the checks that join two keys, and
//! the defaults that need the physics (the step from the stiffness, `t_max` from the rigid period).

use crate::error::{invalid, Result};
use crate::params::{
    check, BendShape, Fiber, FiberSpec, Flow, Hydrodynamics, Integrator, MuBarDefinition, PerJoint, Physical, RunSpec, Solver, Switch, Value, Wall,
};
use crate::physics::continuum;
use crate::physics::rigid::RigidChain;
use crate::physics::scene::Scene;
use crate::solve;
use serde::Serialize;

/// A validated run: every default resolved (`tol` stays `None` for fixed steps).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Run {
    #[serde(flatten)]
    /// The validated fiber.
    pub fiber: Fiber,
    /// `c0` of [`PARAMS`](crate::params::PARAMS) (NaN in extensional flow).
    pub c0: f64,
    /// `mu_bar` of [`PARAMS`](crate::params::PARAMS): as given, or the fiber's (its first joint's
    /// stiffness).
    pub mu_bar: f64,
    /// `mu_bar_definition` of [`PARAMS`](crate::params::PARAMS): which μ̄ `mu_bar` is.
    pub mu_bar_definition: MuBarDefinition,
    /// `flow` of [`PARAMS`](crate::params::PARAMS).
    pub flow: Flow,
    /// `height` of [`PARAMS`](crate::params::PARAMS).
    pub height: f64,
    /// `periods` of [`PARAMS`](crate::params::PARAMS).
    pub periods: f64,
    /// `dt` of [`PARAMS`](crate::params::PARAMS).
    pub dt: f64,
    /// `integrator` of [`PARAMS`](crate::params::PARAMS).
    pub integrator: Integrator,
    /// `tol` of [`PARAMS`](crate::params::PARAMS).
    pub tol: Option<f64>,
    /// `t_max` of [`PARAMS`](crate::params::PARAMS).
    pub t_max: f64,
    /// `wall` of [`PARAMS`](crate::params::PARAMS).
    pub wall: Wall,
    /// `d_shift` of [`PARAMS`](crate::params::PARAMS).
    pub d_shift: f64,
    /// `eps_min` of [`PARAMS`](crate::params::PARAMS).
    pub eps_min: f64,
    /// `d_cm0` of [`PARAMS`](crate::params::PARAMS).
    pub d_cm0: f64,
    /// `solver` of [`PARAMS`](crate::params::PARAMS).
    pub solver: Solver,
    /// `hydrodynamics` of [`PARAMS`](crate::params::PARAMS).
    pub hydrodynamics: Hydrodynamics,
    /// `lyapunov` of [`PARAMS`](crate::params::PARAMS): 0, or the twin's renormalisation interval.
    pub lyapunov: f64,
    /// `perturb` of [`PARAMS`](crate::params::PARAMS): the start's random bend and twist, radians.
    pub perturb: f64,
    /// `seed` of [`PARAMS`](crate::params::PARAMS): the seed of that perturbation.
    pub seed: usize,
    /// `stress` of [`PARAMS`](crate::params::PARAMS): whether the run reads the fiber's stress.
    pub stress: Switch,
    /// `skip` of [`PARAMS`](crate::params::PARAMS): whole rotations cut from every time average
    /// (`None`: MSER chooses).
    pub skip: Option<f64>,
    /// `bend0` of [`PARAMS`](crate::params::PARAMS): the start's bend at every joint, radians.
    pub bend0: f64,
    /// `bend_shape` of [`PARAMS`](crate::params::PARAMS).
    pub bend_shape: BendShape,
    #[serde(flatten)]
    /// The fiber and fluid in SI units, given or derived (NaN: a run in the model's units).
    pub physical: Physical,
}

impl Run {
    /// The value of parameter `key` as sweeps store it (a per-joint one as its first joint's, an
    /// unset `tol` as NaN), without serde: a sweep keys each of its jobs by these (sweep-runner's
    /// tests hold them to the serialised run for every key).
    pub fn value(&self, key: &str) -> Option<Value> {
        let f = &self.fiber;
        let first = |v: &[f64]| Value::Number(v[0]);
        Some(match key {
            "n_beads" => Value::Count(f.n_beads),
            "k1" => Value::Number(f.k1),
            "k2" => Value::Number(f.k2),
            "k_bend" => first(&f.k_bend),
            "k_twist" => first(&f.k_twist),
            "theta_eq" => first(&f.theta_eq),
            "phi_eq" => first(&f.phi_eq),
            "f0" => Value::Number(f.f0),
            "excluded_volume" => Value::Choice(f.excluded_volume.name()),
            "twist_reading" => Value::Choice(f.twist_reading.name()),
            "c0" => Value::Number(self.c0),
            "mu_bar" => Value::Number(self.mu_bar),
            "mu_bar_definition" => Value::Choice(self.mu_bar_definition.name()),
            "flow" => Value::Choice(self.flow.name()),
            "height" => Value::Number(self.height),
            "periods" => Value::Number(self.periods),
            "dt" => Value::Number(self.dt),
            "integrator" => Value::Choice(self.integrator.name()),
            "tol" => Value::Number(self.tol.unwrap_or(f64::NAN)),
            "t_max" => Value::Number(self.t_max),
            "wall" => Value::Choice(self.wall.name()),
            "d_shift" => Value::Number(self.d_shift),
            "eps_min" => Value::Number(self.eps_min),
            "d_cm0" => Value::Number(self.d_cm0),
            "solver" => Value::Choice(self.solver.name()),
            "hydrodynamics" => Value::Choice(self.hydrodynamics.name()),
            "lyapunov" => Value::Number(self.lyapunov),
            "perturb" => Value::Number(self.perturb),
            "seed" => Value::Count(self.seed),
            "stress" => Value::Choice(self.stress.name()),
            "skip" => Value::Number(self.skip.unwrap_or(f64::NAN)),
            "bend0" => Value::Number(self.bend0),
            "bend_shape" => Value::Choice(self.bend_shape.name()),
            "fiber_length" => Value::Number(self.physical.fiber_length),
            "fiber_diameter" => Value::Number(self.physical.fiber_diameter),
            "youngs_modulus" => Value::Number(self.physical.youngs_modulus),
            "bending_rigidity" => Value::Number(self.physical.bending_rigidity),
            "shear_modulus" => Value::Number(self.physical.shear_modulus),
            "poisson_ratio" => Value::Number(self.physical.poisson_ratio),
            "viscosity" => Value::Number(self.physical.viscosity),
            "strain_rate" => Value::Number(self.physical.strain_rate),
            _ => return None,
        })
    }

    /// Memory the run's model and stepper hold, bytes: with the dense solver the 3N×3N system
    /// (a Rosenbrock method keeps one more of that size, its own LU of Z + γhK), the N×N Gram matrix and with wall
    /// resistance two N×N sums; with interactions the 6N×6N mobility, its product with the
    /// constraints (6N×3N) and the hinges' system (3N×3N), and for a Rosenbrock method three more 3N×3N;
    /// with the Krylov solver its preconditioner's G, factor and inverse (3N×3N each) and the product's tiles.
    /// Everything else, the chain solver included, is O(N) and left out.
    pub fn memory_bytes(&self) -> f64 {
        let n = self.fiber.n_beads as f64;
        if self.solver == Solver::Krylov {
            // Its preconditioner's G, then its factor and inverse in its place, and the factor's
            // inverse between them: two (3N)² floats; the product's tiles, about 3N²/4 doubles.
            return 8.0 * (4.5 + 4.5 + 0.75) * n * n;
        }
        if self.hydrodynamics != Hydrodynamics::FreeDraining {
            let shifted = if self.integrator.is_stiffness_aware() { 27.0 } else { 0.0 };
            return 8.0 * (36.0 + 18.0 + 9.0 + shifted) * n * n;
        }
        let (dense, square) = match self.solver {
            Solver::Lu => (if self.integrator.is_stiffness_aware() { 2.0 } else { 1.0 }, if self.wall == Wall::Hydro { 3.0 } else { 1.0 }),
            Solver::Chain | Solver::Krylov | Solver::Auto => (0.0, 0.0),
        };
        8.0 * (dense * 9.0 * n * n + square * n * n)
    }

    /// A per-fiber stress (πησ³) as its intrinsic counterpart per volume fraction, as [η] is of η_p
    /// (the fiber's volume a cylinder of diameter σ and length N ℓ).
    pub fn intrinsic(&self, per_fiber: f64) -> f64 {
        continuum::intrinsic_viscosity(&self.fiber, per_fiber)
    }

    /// The intrinsic viscosity [η] from η_p; NaN in extension, where S_xy/ε̇ is no viscosity (the
    /// extensional one's share is N1/ε̇).
    pub fn intrinsic_viscosity(&self, eta_p: f64) -> f64 {
        if self.flow == Flow::Extensional {
            f64::NAN
        } else {
            self.intrinsic(eta_p)
        }
    }

    /// The effects the run computes besides the joints.
    pub fn scene(&self) -> Scene {
        Scene { flow: self.flow, height: self.height, wall: self.wall, d_shift: self.d_shift, eps_min: self.eps_min, hydrodynamics: self.hydrodynamics }
    }

    /// Height y of the starting centre of mass (0 unless `d_cm0` moves it).
    pub fn start_height(&self) -> f64 {
        self.d_cm0 - 0.5 * self.height
    }
}

impl RunSpec {
    /// The run, checked against the declared ranges and the checks that join two keys, its derived defaults resolved.
    pub fn validate(&self) -> Result<Run> {
        let (fiber, mu_bar, physical) = self.fiber_and_mu_bar()?;
        let solver = solve::resolved(self.solver, self.hydrodynamics, fiber.n_beads);
        let height = check("height", self.height)?;
        let extensional = self.flow == Flow::Extensional;
        let c0 = match self.c0 {
            Some(c0) if extensional => {
                return Err(invalid(
                    "c0",
                    c0,
                    "unset in extensional flow: its fiber starts along the compressional axis y, at the stagnation point (no orbit constant)",
                ))
            }
            Some(c0) => check("c0", c0)?,
            None if extensional => f64::NAN,
            None => {
                return Err(invalid(
                    "c0",
                    "missing",
                    "the orbit constant C0 of the straight start, a number ≥ 0 or inf (only extensional flow starts without one)",
                ))
            }
        };
        if extensional {
            refuse_in_extension(self)?;
        }
        let periods = check("periods", self.periods)?;
        let d_shift = check("d_shift", self.d_shift)?;
        let eps_min = check("eps_min", self.eps_min)?;
        let d_cm0 = check("d_cm0", self.d_cm0.unwrap_or(0.5 * height))?;
        if self.wall != Wall::None && d_cm0 <= 0.5 {
            return Err(invalid("d_cm0", d_cm0, "more than a bead radius (0.5) from the wall: the straight start puts every bead at d_cm0"));
        }
        let given_tol = self.tol.map(|tol| check("tol", tol)).transpose()?;
        let integrator = match self.integrator {
            // A Lyapunov twin steps exactly as its reference, which a multistep method's history
            // does not allow, and needs an L-stable method (at an explicit method's stability
            // bound its separation grows in the fastest bending mode, docs/chaos.md): ROS34PW2.
            Integrator::Auto if self.lyapunov > 0.0 => Integrator::Ros34pw2,
            // bdf took the fewest solves of the methods here on every fiber measured
            // (docs/accuracy.md, "Steps set by the accuracy: bdf").
            Integrator::Auto => Integrator::Bdf,
            chosen => chosen,
        };
        let tol = match given_tol {
            Some(tol) if !integrator.has_error_estimate() => {
                return Err(invalid(
                    "tol",
                    tol,
                    format!("no `tol` with integrator `{}` (only bs32, ros2, ros34pw2 and bdf adapt their step)", integrator.name()),
                ));
            }
            Some(tol) => Some(tol),
            None if integrator.needs_tolerance() || self.integrator == Integrator::Auto => Some(default_tol(integrator)),
            None => None,
        };
        if integrator == Integrator::Bdf && self.lyapunov > 0.0 {
            return Err(invalid(
                "lyapunov",
                self.lyapunov,
                "0 with `integrator` = \"bdf\" (a Lyapunov twin steps exactly as its reference, and a multistep method's steps depend on its own history: take ros34pw2, which `auto` chooses for such runs)",
            ));
        }
        let dt = match self.dt {
            Some(dt) => check("dt", dt)?,
            None => match default_dt(&fiber, integrator, tol) {
                dt if dt.is_finite() && dt > 0.0 => dt,
                _ => {
                    return Err(invalid(
                        "k_bend",
                        Value::Number(fiber.max_k_bend()),
                        "a stiffness whose default step 1/(3.9·k_bend) is a number > 0: give `dt`, or a smaller `k_bend`",
                    ))
                }
            },
        };
        let t_max = match self.t_max {
            Some(t) => check("t_max", t)?,
            None => {
                let rate = self.flow.shear_rate(d_cm0 - 0.5 * height, height);
                let t_max = 2.0 * periods * RigidChain::of(&fiber).period() / rate;
                if extensional {
                    return Err(invalid(
                        "t_max",
                        t_max,
                        "a finite number > 0 (required in extensional flow: its fiber does not rotate, so no count of rotations ends the run)",
                    ));
                }
                if rate == 0.0 {
                    return Err(invalid("t_max", t_max, "a finite number > 0 (required where the fluid at the start is at rest: a quiescent fluid)"));
                }
                if !t_max.is_finite() {
                    return Err(invalid(
                        "periods",
                        Value::Number(periods),
                        "a number of rotations whose run length, 2 × periods × the rigid-chain period, is finite",
                    ));
                }
                t_max
            }
        };
        Ok(Run {
            fiber,
            c0,
            mu_bar,
            mu_bar_definition: self.mu_bar_definition,
            flow: self.flow,
            height,
            periods,
            dt,
            integrator,
            tol,
            t_max,
            wall: self.wall,
            d_shift,
            eps_min,
            d_cm0,
            solver,
            hydrodynamics: check_hydrodynamics(self.hydrodynamics, self.wall, self.solver)?,
            lyapunov: check("lyapunov", self.lyapunov)?,
            perturb: check("perturb", self.perturb)?,
            seed: check("seed", self.seed as f64).map(|_| self.seed)?,
            stress: self.stress,
            skip: self.skip.map(|s| check("skip", s)).transpose()?,
            bend0: check("bend0", self.bend0)?,
            bend_shape: self.bend_shape,
            physical,
        })
    }
}

impl RunSpec {
    /// The validated fiber, its bending stiffness from `mu_bar` where that is given instead of
    /// `k_bend` (uniform: 3 N⁴ ℓ² / μ̄ for the chain's μ̄), and its elastoviscous number in
    /// `mu_bar_definition`'s terms: as given, or the fiber's;
    /// for a fiber in SI units, its beads, spacing and stiffnesses from those.
    fn fiber_and_mu_bar(&self) -> Result<(Fiber, f64, Physical)> {
        let Some((physical, model)) = self.physical.resolve(self.fiber.n_beads)? else {
            let (fiber, mu_bar) = self.model_fiber_and_mu_bar(&self.fiber)?;
            return Ok((fiber, mu_bar, Physical::NONE));
        };
        let spec = &self.fiber;
        let set = "unset for a fiber in SI units (`fiber_length` and the others set k1, k2, k_bend and k_twist; μ̄ follows)";
        let given = [
            ("k1", spec.k1),
            ("k2", spec.k2),
            ("k_bend", Some(spec.k_bend.first()).filter(|_| spec.k_bend.is_given())),
            ("k_twist", spec.k_twist.as_ref().map(PerJoint::first)),
            ("mu_bar", self.mu_bar),
        ];
        if let Some((key, value)) = given.into_iter().find_map(|(key, v)| v.map(|v| (key, v))) {
            return Err(invalid(key, value, set));
        }
        let resolved = FiberSpec {
            n_beads: Some(model.n_beads),
            k1: Some(model.k),
            k2: Some(model.k),
            k_bend: PerJoint::Uniform(model.k_bend),
            k_twist: Some(PerJoint::Uniform(model.k_twist)),
            ..spec.clone()
        };
        let (fiber, mu_bar) = self.model_fiber_and_mu_bar(&resolved)?;
        Ok((fiber, mu_bar, physical))
    }

    /// [`Self::fiber_and_mu_bar`] of a fiber in the model's units.
    fn model_fiber_and_mu_bar(&self, spec: &FiberSpec) -> Result<(Fiber, f64)> {
        match (self.mu_bar, spec.k_bend.is_given()) {
            (Some(mu), true) => Err(invalid("mu_bar", mu, "unset where `k_bend` is given (each sets the other: give one)")),
            (Some(mu), false) => {
                let mu = check("mu_bar", mu)?;
                let k_bend = continuum::k_bend_at(spec.resolved_n_beads(), spec.resolved_bond_length(), mu, self.mu_bar_definition);
                Ok((FiberSpec { k_bend: PerJoint::Uniform(k_bend), ..spec.clone() }.validate()?, mu))
            }
            (None, true) => {
                let fiber = spec.validate()?;
                let mu = continuum::elastoviscous_number_as(&fiber, self.mu_bar_definition);
                Ok((fiber, mu))
            }
            (None, false) => {
                Err(invalid("k_bend", "missing", "a bending stiffness ≥ 0, or `mu_bar` (the elastoviscous number), or the fiber in SI units, to set it"))
            }
        }
    }
}

/// What extensional flow does not take, each refused naming its key: a wall (the flow has no
/// wall to refer to) and a start moved off the stagnation point.
fn refuse_in_extension(spec: &RunSpec) -> Result<()> {
    if spec.wall != Wall::None {
        return Err(invalid("wall", spec.wall.name(), "none in extensional flow (it has no wall; planar extension about the origin)"));
    }
    if let Some(d_cm0) = spec.d_cm0 {
        return Err(invalid("d_cm0", d_cm0, "unset in extensional flow: its fiber starts at the stagnation point (the origin)"));
    }
    Ok(())
}

/// `hydrodynamics` against the keys it joins: interactions need the dense solver (the chain's O(N)
/// elimination holds for per-bead resistances only), and each wall treatment counts the wall once.
fn check_hydrodynamics(hydrodynamics: Hydrodynamics, wall: Wall, solver: Solver) -> Result<Hydrodynamics> {
    let name = hydrodynamics.name();
    if hydrodynamics != Hydrodynamics::FreeDraining && solver == Solver::Chain {
        return Err(invalid("hydrodynamics", name, "free-draining with `solver` = \"chain\" (its O(N) elimination needs each bead's own resistance; interactions make it dense: use `solver` = \"lu\" or \"krylov\")"));
    }
    if hydrodynamics == Hydrodynamics::FreeDraining && solver == Solver::Krylov {
        return Err(invalid("solver", solver.name(), "lu, chain or auto with `hydrodynamics` = \"free-draining\" (krylov iterates on the beads' interactions; without them the chain's O(N) elimination is exact: `solver` = \"chain\")"));
    }
    match (hydrodynamics, wall) {
        (Hydrodynamics::Rpy, Wall::Hydro) => Err(invalid(
            "hydrodynamics",
            name,
            "free-draining with `wall` = \"hydro\" (the per-bead wall resistance of Eqs. 34–36 does not combine with interactions: for the wall in the mobility take `hydrodynamics` = \"rpy-wall\" with `wall` = \"repulsion\")",
        )),
        (Hydrodynamics::RpyWall, Wall::None | Wall::Hydro) => Err(invalid(
            "hydrodynamics",
            name,
            format!(
                "`wall` = \"repulsion\" with it, not \"{}\" (rpy-wall puts the wall's hydrodynamics in the mobility, so \"hydro\" would count them twice; the repulsion keeps the beads off the wall, which the mobility alone does not)",
                wall.name()
            ),
        )),
        _ => Ok(hydrodynamics),
    }
}

/// The tolerance of an adaptive run that names none: for bdf 10⁻⁸, where the stiff fiber's period
/// (rotation 2, k(B)* = 2500) is within 5·10⁻⁶ of the closed form (2.2·10⁻⁶ measured; at 10⁻⁶ it
/// is 2.7·10⁻⁵: `tol` bounds each step's error, and a period sums some 300 of them), for the
/// others 10⁻⁶ (bs32's step is held far below it by stability; docs/accuracy.md).
fn default_tol(integrator: Integrator) -> f64 {
    if integrator == Integrator::Bdf {
        1e-8
    } else {
        1e-6
    }
}

/// ρ, the decay rate of the fastest elastic mode, taken as 3.9·k(B)*: a little above the 3.7·k(B)*
/// measured at N = 15 (explicit Euler stable to dt = 2/ρ, docs/accuracy.md), so that steps and
/// choices made from it err on the safe side. It is what holds an explicit step.
pub fn fastest_joint_rate(fiber: &Fiber) -> f64 {
    3.9 * fiber.max_k_bend()
}

/// Fixed explicit steps: 1/ρ with ρ ≈ 3.9·k(B)*, half explicit Euler's stability limit, at most
/// 0.01. Rosenbrock and adaptive runs: 0.01 (accuracy, not stability, bounds them; adaptive runs start there).
fn default_dt(fiber: &Fiber, integrator: Integrator, tol: Option<f64>) -> f64 {
    if tol.is_some() || integrator.is_stiffness_aware() {
        0.01
    } else {
        (1.0 / fastest_joint_rate(fiber)).min(0.01)
    }
}
