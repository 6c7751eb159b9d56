//! The drift of a flexible fiber's orbit (Table II): does the rock angle λxz, read at each XZ-plane
//! crossing, move toward larger orbit constants (↑), smaller (↓), or neither (×)?
//!
//! The rule: fit λxz against the rotation number (crossing k is rotation k/2, the start included)
//! by least squares. The arrow is ↑ or ↓ by the sign of the slope when the slope is at least
//! `min_rate` degrees per rotation *and* at least `z` standard errors from zero; otherwise ×
//! (no drift distinguishable from zero, or an orbit that has settled). The rate and its standard
//! error are kept beside the arrow, since drift at k(B)* ≥ 50 is slow and its sign can change.
//!
//! An orbit that climbs to the shear plane (λxz = 90°) or falls to the vorticity axis (0°) and stays
//! there has answered the question a straight line would blur: when λxz comes within `reach` of 90°
//! (or 0°) and stays within it for the rest of the run (at least [`REACHED_CROSSINGS`] crossings),
//! the arrow is ↑ (or ↓) with `reached` set to the crossing where it got there, and the rate is
//! fitted over the crossings up to it. A run that starts there (C0 = ∞) and stays has not drifted.

use crate::outcome::statistics::mean_and_stderr;
use serde::{Deserialize, Serialize};

/// Thresholds of the drift rule.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriftRule {
    /// Smallest |slope| of λxz that counts as drift, degrees per rotation. Default 0.05
    /// (0.5° in 10 rotations, above the paper's "under 0.3° in 10 periods" of rigid-like fibers).
    #[serde(default = "default_min_rate")]
    pub min_rate: f64,
    /// The slope must be this many standard errors from zero. Default 3.
    #[serde(default = "default_z")]
    pub z: f64,
    /// Within this many degrees of 90° (or 0°) λxz has reached the plane (the axis). Default 0.01°.
    #[serde(default = "default_reach")]
    pub reach: f64,
}

/// Crossings (two rotations) λxz must stay within `reach` of the plane to have reached it.
pub const REACHED_CROSSINGS: usize = 4;

fn default_min_rate() -> f64 {
    0.05
}
fn default_z() -> f64 {
    3.0
}
fn default_reach() -> f64 {
    0.01
}

impl Default for DriftRule {
    fn default() -> Self {
        DriftRule { min_rate: default_min_rate(), z: default_z(), reach: default_reach() }
    }
}

/// Direction of the drift, with the integer codes the results file stores.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[repr(i8)]
pub enum Arrow {
    /// ↑, toward larger C (code +1).
    Up = 1,
    /// ×, no distinguishable drift (code 0).
    None = 0,
    /// ↓, toward smaller C (code −1).
    Down = -1,
}

impl Arrow {
    /// Every arrow, by code.
    pub const ALL: [Arrow; 3] = [Arrow::Down, Arrow::None, Arrow::Up];

    /// `up`, `no-drift` or `down`: the results file's and the readers' label (never `None`,
    /// which a table of data would read as missing).
    pub fn label(self) -> &'static str {
        match self {
            Arrow::Up => "up",
            Arrow::None => "no-drift",
            Arrow::Down => "down",
        }
    }

    /// ↑, × or ↓.
    pub fn symbol(self) -> &'static str {
        match self {
            Arrow::Up => "↑",
            Arrow::None => "×",
            Arrow::Down => "↓",
        }
    }
}

/// The drift of one run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Drift {
    /// ↑, × or ↓.
    pub arrow: Arrow,
    /// Fitted slope of λxz, degrees per rotation (NaN with fewer than three crossings).
    pub rate: f64,
    /// Its standard error (0 for an exact fit; NaN with fewer than three crossings).
    pub rate_stderr: f64,
    /// The crossing (index, the start 0) where λxz reached 90° (↑) or 0° (↓) to stay, if it did.
    pub reached: Option<usize>,
}

impl DriftRule {
    /// The drift of λxz given at successive crossings (the start first).
    pub fn classify(&self, lambda_xz: &[f64]) -> Drift {
        if let Some((k, arrow)) = self.reached(lambda_xz) {
            let fit = self.fit(&lambda_xz[..=k]);
            return Drift { arrow, reached: Some(k), ..fit };
        }
        self.fit(lambda_xz)
    }

    /// The crossing where λxz reached 90° or 0° and stayed within `reach` of it to the end (at least
    /// [`REACHED_CROSSINGS`] crossings), with the arrow it means; none if it started there.
    fn reached(&self, lambda_xz: &[f64]) -> Option<(usize, Arrow)> {
        let n = lambda_xz.len();
        [(90.0, Arrow::Up), (0.0, Arrow::Down)].into_iter().find_map(|(plane, arrow)| {
            let near = |l: &f64| (l - plane).abs() <= self.reach;
            let away = lambda_xz.iter().rposition(|l| !near(l))?;
            (n - (away + 1) >= REACHED_CROSSINGS).then_some((away + 1, arrow))
        })
    }

    /// The least-squares drift of a λxz series.
    fn fit(&self, lambda_xz: &[f64]) -> Drift {
        let n = lambda_xz.len();
        if n < 3 {
            return Drift { arrow: Arrow::None, rate: f64::NAN, rate_stderr: f64::NAN, reached: None };
        }
        let x = |k: usize| k as f64 / 2.0;
        let x_mean = (0..n).map(x).sum::<f64>() / n as f64;
        let y_mean = lambda_xz.iter().sum::<f64>() / n as f64;
        let sxx: f64 = (0..n).map(|k| (x(k) - x_mean).powi(2)).sum();
        let sxy: f64 = lambda_xz.iter().enumerate().map(|(k, y)| (x(k) - x_mean) * (y - y_mean)).sum();
        let rate = sxy / sxx;
        let residual: f64 = lambda_xz.iter().enumerate().map(|(k, y)| (y - y_mean - rate * (x(k) - x_mean)).powi(2)).sum();
        let rate_stderr = (residual / (n - 2) as f64 / sxx).sqrt();
        self.judge(rate, rate_stderr)
    }

    /// The arrow of a rate and its standard error: ↑ or ↓ by its sign when |rate| ≥ `min_rate`
    /// and ≥ `z` standard errors, × otherwise.
    pub fn judge(&self, rate: f64, rate_stderr: f64) -> Drift {
        let significant = rate.abs() >= self.min_rate && rate.abs() >= self.z * rate_stderr;
        let arrow = match (significant, rate > 0.0) {
            (false, _) => Arrow::None,
            (true, true) => Arrow::Up,
            (true, false) => Arrow::Down,
        };
        Drift { arrow, rate, rate_stderr, reached: None }
    }

    /// The drift of an ensemble (members of one job from perturbed starts): the arrow of the
    /// members' mean rate judged with the standard error of that mean (the statistical arrow of a
    /// cell whose single trajectories do not converge), and how many members drift each way. Members
    /// that all reached the same plane agree whatever their rates: that is the arrow then.
    pub fn over_members(&self, members: &[Drift]) -> EnsembleDrift {
        let (mean, stderr) = mean_and_stderr(members.iter().map(|d| d.rate));
        let count = |a: Arrow| members.iter().filter(|d| d.arrow == a).count();
        let reached = members.iter().filter(|d| d.reached.is_some()).count();
        let mut judged = self.judge(mean, stderr);
        if let Some(first) = members.first().filter(|_| reached == members.len()) {
            if members.iter().all(|d| d.arrow == first.arrow) {
                judged.arrow = first.arrow;
            }
        }
        EnsembleDrift { mean: judged, up: count(Arrow::Up), none: count(Arrow::None), down: count(Arrow::Down), reached }
    }
}

/// The drift of an ensemble ([`DriftRule::over_members`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct EnsembleDrift {
    /// The arrow of the members' mean rate, the mean and its standard error.
    pub mean: Drift,
    /// Members drifting ↑.
    pub up: usize,
    /// Members with no drift.
    pub none: usize,
    /// Members drifting ↓.
    pub down: usize,
    /// Members whose λxz reached 90° or 0° to stay.
    pub reached: usize,
}

impl EnsembleDrift {
    /// Members behind the mean's arrow.
    pub fn agreeing(&self) -> usize {
        match self.mean.arrow {
            Arrow::Up => self.up,
            Arrow::None => self.none,
            Arrow::Down => self.down,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_steady_rise_is_up_with_its_slope() {
        // λ rises 0.5° per crossing = 1° per rotation, exactly.
        let lambda: Vec<f64> = (0..11).map(|k| 60.0 + 0.5 * k as f64).collect();
        let d = DriftRule::default().classify(&lambda);
        assert_eq!(d.arrow, Arrow::Up);
        assert!((d.rate - 1.0).abs() < 1e-12);
        assert!(d.rate_stderr < 1e-12);
    }

    #[test]
    fn noise_without_trend_is_no_drift() {
        let lambda = [70.0, 70.3, 69.8, 70.2, 69.9, 70.1, 70.0, 69.7, 70.3];
        let d = DriftRule::default().classify(&lambda);
        assert_eq!(d.arrow, Arrow::None, "{d:?}");
        assert!(d.rate.abs() < d.rate_stderr * 3.0);
    }

    #[test]
    fn a_slow_but_clean_fall_below_min_rate_is_no_drift() {
        let lambda: Vec<f64> = (0..21).map(|k| 45.0 - 0.01 * k as f64).collect();
        let d = DriftRule::default().classify(&lambda);
        assert!((d.rate + 0.02).abs() < 1e-12);
        assert_eq!(d.arrow, Arrow::None);
        assert_eq!(DriftRule { min_rate: 0.01, ..DriftRule::default() }.classify(&lambda).arrow, Arrow::Down);
    }

    /// Members' rates 1.0, 1.2, 0.8, 1.0: mean 1.0, standard error of the mean √(0.08/3/4) = 0.0816.
    #[test]
    fn an_ensemble_s_arrow_is_its_mean_rate_s() {
        let member = |rate: f64, arrow| Drift { arrow, rate, rate_stderr: 0.5, reached: None };
        let rule = DriftRule::default();
        let e = rule.over_members(&[member(1.0, Arrow::Up), member(1.2, Arrow::Up), member(0.8, Arrow::None), member(1.0, Arrow::Up)]);
        assert!((e.mean.rate - 1.0).abs() < 1e-15 && (e.mean.rate_stderr - (0.08f64 / 12.0).sqrt()).abs() < 1e-15);
        assert_eq!((e.mean.arrow, e.up, e.none, e.down, e.agreeing()), (Arrow::Up, 3, 1, 0, 3));
        let split = rule.over_members(&[member(1.0, Arrow::Up), member(-1.0, Arrow::Down), member(0.9, Arrow::Up), member(-1.1, Arrow::Down)]);
        assert_eq!((split.mean.arrow, split.agreeing()), (Arrow::None, 0), "members split both ways: no statistical drift");
    }

    #[test]
    fn a_climb_that_saturates_at_90_degrees_has_reached_the_plane_there() {
        // 60° rising 5° a crossing to 90° at crossing 6, then 90° ± 0.002° for the rest of 20.
        let lambda: Vec<f64> = (0..20).map(|k| if k < 6 { 60.0 + 5.0 * k as f64 } else { 90.0 - 0.002 * (k % 2) as f64 }).collect();
        let d = DriftRule::default().classify(&lambda);
        assert_eq!((d.arrow, d.reached), (Arrow::Up, Some(6)));
        // The rate is the climb's (10° a rotation over crossings 0..=6), not the blur of the whole run.
        assert!((d.rate - 10.0).abs() < 1e-9, "{d:?}");
        let blurred = DriftRule::default().fit(&lambda).rate;
        assert!(blurred < 5.0, "the straight line over the run reads {blurred}");
        // The same fall to 0°.
        let falling: Vec<f64> = lambda.iter().map(|l| 90.0 - l).collect();
        assert_eq!(DriftRule::default().classify(&falling).reached, Some(6));
        assert_eq!(DriftRule::default().classify(&falling).arrow, Arrow::Down);
    }

    #[test]
    fn an_approach_that_never_settles_within_reach_has_not_reached() {
        // λ approaching 90° as 90 − 10·0.8^k: within 0.01° only after crossing 31, the last 3 of 34.
        let lambda: Vec<f64> = (0..34).map(|k| 90.0 - 10.0 * 0.8f64.powi(k)).collect();
        let d = DriftRule::default().classify(&lambda);
        assert_eq!(d.reached, None, "{d:?}");
        assert_eq!(d.arrow, Arrow::Up);
        // Leaving the plane again: not reached either.
        let mut left = vec![80.0, 85.0, 90.0, 90.0, 90.0, 90.0, 90.0];
        left.push(89.5);
        assert_eq!(DriftRule::default().classify(&left).reached, None);
    }

    #[test]
    fn members_that_all_reach_the_plane_agree_whatever_their_rates() {
        let member = |rate: f64| Drift { arrow: Arrow::Up, rate, rate_stderr: 0.5, reached: Some(8) };
        // Rates 0.01 to 3°/rotation: their mean is not 3 errors from zero, but every member got there.
        let e = DriftRule::default().over_members(&[member(0.01), member(3.0), member(0.02), member(0.04)]);
        assert_eq!((e.mean.arrow, e.reached), (Arrow::Up, 4));
        let mut mixed = vec![member(0.01), member(3.0), member(0.02)];
        mixed.push(Drift { reached: None, ..member(0.04) });
        assert_eq!(DriftRule::default().over_members(&mixed).mean.arrow, Arrow::None);
    }

    #[test]
    fn a_settled_orbit_is_no_drift() {
        let lambda = [90.0; 9];
        assert_eq!(DriftRule::default().classify(&lambda).arrow, Arrow::None);
    }

    #[test]
    fn too_few_crossings_give_no_rate() {
        let d = DriftRule::default().classify(&[30.0, 31.0]);
        assert_eq!(d.arrow, Arrow::None);
        assert!(d.rate.is_nan());
    }
}
