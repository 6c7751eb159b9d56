//! Hydrodynamic resistance of an isolated bead (Eqs. 32–33) in the paper's units:
//! ζt = 6πηa = 3 (force per velocity), ζr = 8πηa³ = 1 (torque per angular velocity), with a = σ/2.
//! Without walls every bead has these isotropic values, which is what makes the last term of
//! Eq. 28 vanish (Σ_l b_hl = 0); wall resistance (Sec. II D) would make them per-bead tensors.

/// Translational resistance of an isolated bead, πσ²ηγ̇ per σγ̇.
pub const ZETA_T: f64 = 3.0;
/// Rotational resistance of an isolated bead, πσ³ηγ̇ per γ̇.
pub const ZETA_R: f64 = 1.0;
