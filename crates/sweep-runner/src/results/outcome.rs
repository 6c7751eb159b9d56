//! The outcome fields of a `/jobs` row and the codes they are stored as (HDF5 enums derived from
//! the enums they record), and the groups the series are counted in.

use crate::job::Status;
use fiber_core::{Arrow, Class, Shape};
use hdf5::types::{EnumMember, EnumType, IntSize, TypeDescriptor};
use hdf5::H5Type;
use std::marker::PhantomData;

/// An HDF5 enum of one byte (`signed` or not) with these members (label, code): every code the
/// results file stores, its members spelled as sweep files and the readers spell them.
pub fn enum_of_byte<'a>(signed: bool, members: impl Iterator<Item = (&'a str, i64)>) -> TypeDescriptor {
    TypeDescriptor::Enum(EnumType {
        size: IntSize::U1,
        signed,
        members: members.map(|(name, code)| EnumMember { name: name.to_string(), value: code as u64 }).collect(),
    })
}

// SAFETY: a `repr(i8)` enum, described as a signed enum of size 1 whose members are its codes.
unsafe impl H5Type for Status {
    fn type_descriptor() -> TypeDescriptor {
        enum_of_byte(true, Status::ALL.iter().map(|s| (s.label(), *s as i8 as i64)))
    }
}

/// A drift arrow (`fiber_core::Arrow`) as the results file stores it: an HDF5 enum of int8 whose
/// members are the arrow's labels (`down` −1, `no-drift` 0, `up` +1).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[repr(transparent)]
pub struct DriftCode(pub i8);

impl DriftCode {
    /// No drift (×): also what a job without an outcome stores.
    pub const NONE: DriftCode = DriftCode(0);

    /// The code of an arrow.
    pub fn of(arrow: Arrow) -> DriftCode {
        DriftCode(arrow as i8)
    }
    /// The arrow of a code (× for a code of none).
    pub fn arrow(self) -> Arrow {
        Arrow::ALL.into_iter().find(|a| *a as i8 == self.0).unwrap_or(Arrow::None)
    }
    /// ↑, × or ↓.
    pub fn symbol(self) -> &'static str {
        self.arrow().symbol()
    }
}

// SAFETY: a transparent i8, described as an enum of size 1 whose members cover its codes.
unsafe impl H5Type for DriftCode {
    fn type_descriptor() -> TypeDescriptor {
        enum_of_byte(true, Arrow::ALL.iter().map(|a| (a.label(), *a as i8 as i64)))
    }
}

/// A class of half rotations as the results file stores it: codes 1, 2, … under their labels.
pub trait Coded: Copy + Eq + std::fmt::Debug + 'static {
    /// Every class, by code.
    const ALL: &'static [Self];
    /// Its code (≥ 1; 0 is no class).
    fn code(self) -> u8;
    /// Its label.
    fn label(self) -> &'static str;
}

impl Coded for Class {
    const ALL: &'static [Class] = &Class::ALL;
    fn code(self) -> u8 {
        Class::code(self)
    }
    fn label(self) -> &'static str {
        Class::label(self)
    }
}

impl Coded for Shape {
    const ALL: &'static [Shape] = &Shape::ALL;
    fn code(self) -> u8 {
        Shape::code(self)
    }
    fn label(self) -> &'static str {
        Shape::label(self)
    }
}

/// A half rotation's class as the results file stores it: an HDF5 enum of uint8 whose members
/// are the class's labels, and `none` (0) where no half rotation ends (the start crossing; a job
/// without one). [`ClassCode`]: Arlov's (`rigid`, `1`, `2`, `3A`, `3B`, `3C1`, `3C2`, the paper's
/// labels); [`ShapeCode`]: the shape classes (`rigid`, `C`, `S`, `snake`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(transparent)]
pub struct Code<C>(pub u8, PhantomData<C>);

/// Arlov's class of a half rotation, as stored.
pub type ClassCode = Code<Class>;
/// The shape class of a half rotation, as stored.
pub type ShapeCode = Code<Shape>;

impl<C: Coded> Code<C> {
    /// No class: the start crossing, or a job without a half rotation.
    pub const NONE: Code<C> = Code(0, PhantomData);

    /// The code of a class (or of none).
    pub fn of(class: Option<C>) -> Code<C> {
        Code(class.map_or(0, C::code), PhantomData)
    }
    /// A stored code as it was read.
    pub fn from_code(code: u8) -> Code<C> {
        Code(code, PhantomData)
    }
    /// The class of a code.
    pub fn class(self) -> Option<C> {
        C::ALL.iter().copied().find(|c| c.code() == self.0)
    }
    /// The label (`none` for no class).
    pub fn label(self) -> &'static str {
        self.class().map_or("none", C::label)
    }
}

// SAFETY: a transparent u8, described as an enum of size 1 whose members cover its codes.
unsafe impl<C: Coded> H5Type for Code<C> {
    fn type_descriptor() -> TypeDescriptor {
        let members = std::iter::once(Code::<C>::NONE).chain(C::ALL.iter().map(|c| Code::of(Some(*c))));
        enum_of_byte(false, members.map(|c| (c.label(), c.0 as i64)))
    }
}

/// The outcome fields of a `/jobs` row, after `job_id` and the parameter columns ([`super::row`]).
/// Field meanings and units: `results-schema/README.md`.
#[derive(H5Type, Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct JobOutcome {
    /// How the job ended.
    pub status: Status,
    /// The drift arrow.
    pub drift: DriftCode,
    /// The drift rate of λxz, degrees per rotation.
    pub drift_rate: f64,
    /// Its standard error.
    pub drift_rate_stderr: f64,
    /// The crossing where λxz reached 90° (↑) or 0° (↓) to stay; 0 if it did not (a run that
    /// starts there has not reached it).
    pub drift_reached: u32,
    /// The time of that crossing, 1/γ̇ (NaN if none).
    pub drift_reached_t: f64,
    /// λxz at the first crossing, degrees.
    pub lambda_first: f64,
    /// λxz at the last crossing, degrees.
    pub lambda_last: f64,
    /// The mean period T γ̇ over the last half of the complete rotations (at least one).
    pub period_mean_last: f64,
    /// Complete rotations.
    pub rotations: u32,
    /// Simulated time at the end, 1/γ̇.
    pub t_end: f64,
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps.
    pub rejected: u64,
    /// Linear solves: evaluations and the factorizations made with a solve.
    pub solves: u64,
    /// Evaluations of the rates.
    pub evaluations: u64,
    /// Factorisations of Z + γhK.
    pub factorizations: u64,
    /// Newton iterations (bdf).
    pub newton_iterations: u64,
    /// Conjugate-gradient iterations (`solver` = krylov).
    pub krylov_iterations: u64,
    /// Factorisations of that solver's preconditioner.
    pub preconditioner_factorizations: u64,
    /// Seconds the run took.
    pub wall_time: f64,
    /// 1 converged, 0 not, −1 not checked.
    pub converged: i8,
    /// The finer run's drift arrow.
    pub check_drift: DriftCode,
    /// The finer run's last λxz, degrees.
    pub check_lambda_last: f64,
    /// The finer run's steps.
    pub check_steps: u64,
    /// Seconds the finer run took.
    pub check_wall_time: f64,
    /// Where the job's per-crossing series start.
    pub crossing_offset: u64,
    /// Its crossings (the start included).
    pub crossing_count: u64,
    /// Where its per-rotation series start.
    pub rotation_offset: u64,
    /// Its complete rotations.
    pub rotation_count: u64,
    /// Distance of the final centre of mass from the wall, σ.
    pub d_cm_final: f64,
    /// 1 pole-vaulted, 0 not, −1 no wall.
    pub pole_vault: i8,
    /// The period against the same fiber's unbounded one (NaN without a wall).
    pub period_ratio: f64,
    /// The class of the last half rotation, and how many half rotations in a row end the run in it.
    pub class_last: ClassCode,
    /// Half rotations in a row that end the run in `class_last`.
    pub class_last_streak: u32,
    /// The finer run's `class_last` (none when not checked).
    pub check_class_last: ClassCode,
    /// The shape class (rigid, C, S, snake) of the last half rotation.
    pub shape_last: ShapeCode,
    /// Half rotations of each shape class over the whole run: rigid.
    pub count_shape_rigid: u32,
    /// C-buckled.
    pub count_c: u32,
    /// S-buckled.
    pub count_s: u32,
    /// Snake turns.
    pub count_snake: u32,
    /// Half rotations of each class over the whole run.
    pub count_rigid: u32,
    /// Half rotations in Group 1.
    pub count_1: u32,
    /// In Group 2.
    pub count_2: u32,
    /// In Group 3A.
    pub count_3a: u32,
    /// In Group 3B.
    pub count_3b: u32,
    /// In Group 3C1.
    pub count_3c1: u32,
    /// In Group 3C2.
    pub count_3c2: u32,
    /// Where the job's snapshots start.
    pub snapshot_offset: u64,
    /// Its snapshots.
    pub snapshot_count: u64,
    /// Where its snapshots' coordinates start.
    pub xyz_offset: u64,
    /// Its coordinates (3 N per snapshot).
    pub xyz_count: u64,
    /// The largest finite-time Lyapunov exponent, γ̇ (NaN when not measured).
    pub lyapunov_exponent: f64,
    /// Its standard error from batch means.
    pub lyapunov_stderr: f64,
    /// The exponent over the second half of the run (what tells chaos from a neutral orbit).
    pub lyapunov_late: f64,
    /// λxz averaged over the second half of the run's crossings, degrees.
    pub lambda_mean: f64,
    /// Its standard error by batch means.
    pub lambda_mean_stderr: f64,
    /// The apparent orbit constant averaged over the same crossings.
    pub orbit_constant_mean: f64,
    /// Its standard error by batch means.
    pub orbit_constant_stderr: f64,
    /// The fiber's share of the shear viscosity η_p = S_xy/γ̇, the mean of its rotations' averages,
    /// πησ³ per fiber (NaN when the run does not read the stress).
    pub eta_p_mean: f64,
    /// Its standard error by batch means over the rotations.
    pub eta_p_stderr: f64,
    /// N1/γ̇ = (S_xx − S_yy)/γ̇, the same mean.
    pub n1_mean: f64,
    /// Its standard error.
    pub n1_stderr: f64,
    /// N2/γ̇ = (S_yy − S_zz)/γ̇, the same mean.
    pub n2_mean: f64,
    /// Its standard error.
    pub n2_stderr: f64,
    /// How the apparent orbit constant's values trend over the crossings averaged, per rotation
    /// (from the batch means; NaN: too short).
    pub orbit_constant_trend: f64,
    /// Its standard error.
    pub orbit_constant_trend_stderr: f64,
    /// How η_p's rotations trend over those averaged, per rotation: beyond 4.6 of its error the
    /// mean drifts (an integrator's error accumulating, or the fiber's motion), and its error does
    /// not cover what a longer run would read.
    pub eta_p_trend: f64,
    /// Its standard error.
    pub eta_p_trend_stderr: f64,
    /// The same for N1/γ̇.
    pub n1_trend: f64,
    /// Its standard error.
    pub n1_trend_stderr: f64,
    /// The same for N2/γ̇.
    pub n2_trend: f64,
    /// Its standard error.
    pub n2_trend_stderr: f64,
    /// The intrinsic viscosity [η] = (η_suspension − η)/(η φ) of a dilute suspension of these
    /// fibers, from `eta_p_mean` (φ by the fiber's volume as a cylinder of the bead diameter and
    /// length N ℓ σ: [η] = 4 η_p / (N ℓ); NaN without the stress).
    pub intrinsic_viscosity: f64,
    /// Its standard error (from `eta_p_stderr`).
    pub intrinsic_viscosity_stderr: f64,
    /// Slender-body theory's elastoviscous number of the fiber, 8πη L⁴ / (E I c), c = −ln(ε² e),
    /// ε = σ/(2L): the literature's μ̄ beside the chain's own `mu_bar` (docs/buckling.md).
    pub mu_bar_slender: f64,
    /// For a fiber in SI units (else NaN): `period_mean_last` in seconds.
    pub period_seconds: f64,
    /// The suspension's added viscosity per volume fraction, (η_suspension − η)/φ = η [η], Pa s.
    pub added_viscosity: f64,
    /// Its standard error.
    pub added_viscosity_stderr: f64,
    /// The suspension's first normal stress difference per volume fraction, N1/φ, Pa.
    pub n1_per_volume_fraction: f64,
    /// Its standard error.
    pub n1_per_volume_fraction_stderr: f64,
    /// The second, N2/φ, Pa.
    pub n2_per_volume_fraction: f64,
    /// Its standard error.
    pub n2_per_volume_fraction_stderr: f64,
    /// Evaluations the stress readings took (0 when not read).
    pub stress_evaluations: u64,
    /// The run that computed it: its index in `/runs`.
    pub run_index: u32,
    /// When it finished, Unix seconds.
    pub finished_at: f64,
}

impl JobOutcome {
    /// Seconds the job took: its run's and its finer run's (when checked) wall times.
    pub fn seconds(&self) -> f64 {
        self.wall_time + if self.check_wall_time.is_finite() { self.check_wall_time } else { 0.0 }
    }

    /// The crossing where λxz reached the plane (or the axis) to stay, if it did.
    pub fn reached(&self) -> Option<usize> {
        (self.drift_reached > 0).then_some(self.drift_reached as usize)
    }

    /// The half rotations counted in `class`.
    pub fn count_of(&self, class: Class) -> u32 {
        let mut o = *self;
        *o.count_mut(class)
    }

    /// The half rotations counted in shape class `shape`.
    pub fn shape_count_of(&self, shape: Shape) -> u32 {
        let mut o = *self;
        *o.shape_count_mut(shape)
    }

    pub(super) fn shape_count_mut(&mut self, shape: Shape) -> &mut u32 {
        match shape {
            Shape::Rigid => &mut self.count_shape_rigid,
            Shape::CBuckled => &mut self.count_c,
            Shape::SBuckled => &mut self.count_s,
            Shape::SnakeTurn => &mut self.count_snake,
        }
    }

    pub(super) fn count_mut(&mut self, class: Class) -> &mut u32 {
        match class {
            Class::Rigid => &mut self.count_rigid,
            Class::FlexibleSpin => &mut self.count_1,
            Class::SpinRotation => &mut self.count_2,
            Class::Springy => &mut self.count_3a,
            Class::UTurn => &mut self.count_3b,
            Class::SLoopTurn => &mut self.count_3c1,
            Class::PureSTurn => &mut self.count_3c2,
        }
    }

    /// Where the series of group `per` start and how many entries they have.
    pub fn span(&self, per: Per) -> (u64, u64) {
        let mut o = *self;
        let (offset, count) = o.group_mut(per);
        (*offset, *count)
    }

    /// The offset and count of group `per`.
    pub(super) fn group_mut(&mut self, per: Per) -> (&mut u64, &mut u64) {
        match per {
            Per::Crossing => (&mut self.crossing_offset, &mut self.crossing_count),
            Per::Rotation => (&mut self.rotation_offset, &mut self.rotation_count),
            Per::Snapshot => (&mut self.snapshot_offset, &mut self.snapshot_count),
            Per::Coordinate => (&mut self.xyz_offset, &mut self.xyz_count),
        }
    }

    /// The outcome without what depends on when and where it was written (wall times, offsets,
    /// the run and the time that wrote it): what two runs of the same job must agree on.
    pub fn placed_nowhere(self) -> JobOutcome {
        let mut o = JobOutcome { wall_time: 0.0, check_wall_time: 0.0, run_index: 0, finished_at: 0.0, ..self };
        Per::ALL.into_iter().for_each(|per| *o.group_mut(per).0 = 0);
        o
    }
}

/// What a series has one entry per: a row's `<group>_offset` and `<group>_count` select its part.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Per {
    /// XZ-plane crossing (the start included); the half-rotation series give, at crossing k, the
    /// half rotation that ends there (none at the first).
    Crossing,
    /// Complete rotation.
    Rotation,
    /// Snapshot of the bead centres (`[sweep] record = "last_rotation"`).
    Snapshot,
    /// Coordinate of a bead centre in a snapshot: x, y, z of bead 0, bead 1, … of each snapshot.
    Coordinate,
}

impl Per {
    /// Every group, in the order of the row's offsets.
    pub const ALL: [Per; 4] = [Per::Crossing, Per::Rotation, Per::Snapshot, Per::Coordinate];
}
