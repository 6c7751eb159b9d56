//! The largest finite-time Lyapunov exponent by Benettin's method: a twin trajectory started
//! `d0` from the reference, its separation measured and scaled back to `d0` every `interval`
//! (so it stays in the linear regime and turns towards the fastest-growing direction); the
//! exponent is the summed log growth over the elapsed time. Its error is the standard error of
//! [`BATCHES`] batch means of the growth rate. Generic over the state: the run loop
//! ([`crate::run::simulate`]) feeds it the fiber's two states; the tests feed it Lorenz's.

use serde::Serialize;

/// Batches of the growth rate whose spread gives the exponent's standard error.
pub const BATCHES: usize = 10;

/// A Benettin estimate in progress.
#[derive(Clone, Debug)]
pub struct Benettin {
    /// The separation the twin is scaled back to.
    pub d0: f64,
    /// Time between renormalisations.
    pub interval: f64,
    next: f64,
    last: f64,
    /// The separation at the start of the current interval.
    base: f64,
    /// (elapsed time, log growth) of each interval.
    growth: Vec<(f64, f64)>,
}

/// What an estimate found, in units of γ̇.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Lyapunov {
    /// The largest finite-time exponent over the run.
    pub exponent: f64,
    /// Its standard error from batch means (NaN with fewer than two batches' worth of intervals).
    pub stderr: f64,
    /// Time of each renormalisation, and the running exponent then.
    pub running: Vec<(f64, f64)>,
    /// The exponent over the second half of the run only. Neighbouring regular (neutral) orbits
    /// separate linearly, d ∝ 1 + a t, so their exponent over [0, T] is ln(1 + aT)/T, positive and
    /// slow to fall, but over [T/2, T] about 2 ln 2/T whatever a: this is the reading a verdict of
    /// chaos needs, since a chaotic orbit's stays at its exponent.
    pub late: f64,
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt()
}

impl Benettin {
    /// Start at time `t0`: `twin` is moved to `d0` from `reference` along `direction` (any nonzero
    /// vector of the state's length), then `project`ed onto the state's constraints (the fiber's
    /// unit Euler parameters; the identity for a flat state space).
    pub fn start(t0: f64, d0: f64, interval: f64, reference: &[f64], direction: &[f64], twin: &mut [f64], project: impl FnOnce(&mut [f64])) -> Benettin {
        let norm = direction.iter().map(|x| x * x).sum::<f64>().sqrt();
        for ((w, r), e) in twin.iter_mut().zip(reference).zip(direction) {
            *w = r + d0 * e / norm;
        }
        project(twin);
        Benettin { d0, interval, next: t0 + interval, last: t0, base: distance(reference, twin), growth: Vec::new() }
    }

    /// Whether a renormalisation is due at time `t`.
    pub fn due(&self, t: f64) -> bool {
        t >= self.next
    }

    /// At time `t`: record the twin's growth since the last renormalisation, scale its separation
    /// from `reference` back to `d0` and `project` it onto the state's constraints; the separation
    /// it then has is the next interval's base (projection takes off what lay across them).
    pub fn renormalise(&mut self, t: f64, reference: &[f64], twin: &mut [f64], project: impl FnOnce(&mut [f64])) {
        let d = distance(reference, twin);
        self.growth.push((t - self.last, (d / self.base).ln()));
        for (w, r) in twin.iter_mut().zip(reference) {
            *w = r + (*w - r) * self.d0 / d;
        }
        project(twin);
        self.base = distance(reference, twin);
        self.last = t;
        self.next = t + self.interval;
    }

    /// The estimate so far.
    pub fn result(&self) -> Lyapunov {
        let mut running = Vec::with_capacity(self.growth.len());
        let (mut time, mut logs, mut t) = (0.0, 0.0, self.last - self.growth.iter().map(|g| g.0).sum::<f64>());
        for &(dt, ln) in &self.growth {
            (time, logs, t) = (time + dt, logs + ln, t + dt);
            running.push((t, logs / time));
        }
        let per_batch = self.growth.len() / BATCHES;
        let stderr = if per_batch == 0 {
            f64::NAN
        } else {
            let rates: Vec<f64> =
                self.growth.chunks_exact(per_batch).take(BATCHES).map(|b| b.iter().map(|g| g.1).sum::<f64>() / b.iter().map(|g| g.0).sum::<f64>()).collect();
            let mean = rates.iter().sum::<f64>() / rates.len() as f64;
            let var = rates.iter().map(|r| (r - mean) * (r - mean)).sum::<f64>() / (rates.len() - 1) as f64;
            (var / rates.len() as f64).sqrt()
        };
        let half = self.growth.len() / 2;
        let (late_time, late_logs) = self.growth[half..].iter().fold((0.0, 0.0), |(t, l), g| (t + g.0, l + g.1));
        let late = if late_time > 0.0 { late_logs / late_time } else { f64::NAN };
        Lyapunov { exponent: if time > 0.0 { logs / time } else { f64::NAN }, stderr, running, late }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One RK4 step of ẏ = f(y).
    fn rk4(f: impl Fn(&[f64]) -> Vec<f64>, y: &mut [f64], h: f64) {
        let shifted = |k: &[f64], s: f64| -> Vec<f64> { y.iter().zip(k).map(|(a, b)| a + s * b).collect() };
        let k1 = f(y);
        let k2 = f(&shifted(&k1, h / 2.0));
        let k3 = f(&shifted(&k2, h / 2.0));
        let k4 = f(&shifted(&k3, h));
        for i in 0..y.len() {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }

    /// Integrate reference and twin with steps `h` to `t_end`, renormalising as due.
    fn estimate(f: impl Fn(&[f64]) -> Vec<f64> + Copy, mut y: Vec<f64>, h: f64, t_end: f64, interval: f64) -> Lyapunov {
        let mut twin = vec![0.0; y.len()];
        let direction: Vec<f64> = (0..y.len()).map(|i| 1.0 + i as f64).collect();
        let mut b = Benettin::start(0.0, 1e-8, interval, &y, &direction, &mut twin, |_| {});
        let steps = (t_end / h).round() as usize;
        for k in 1..=steps {
            rk4(f, &mut y, h);
            rk4(f, &mut twin, h);
            let t = k as f64 * h;
            if b.due(t - 1e-12) {
                b.renormalise(t, &y, &mut twin, |_| {});
            }
        }
        b.result()
    }

    /// Lorenz (σ = 10, ρ = 28, β = 8/3): the largest exponent is 0.9056 (Sprott 2003, from long
    /// runs), after a transient onto the attractor.
    #[test]
    fn lorenz_s_largest_exponent_is_0_906() {
        let lorenz = |y: &[f64]| vec![10.0 * (y[1] - y[0]), y[0] * (28.0 - y[2]) - y[1], y[0] * y[1] - 8.0 / 3.0 * y[2]];
        let mut y = vec![1.0, 1.0, 1.0];
        for _ in 0..2000 {
            rk4(lorenz, &mut y, 0.01);
        }
        let l = estimate(lorenz, y, 0.01, 2000.0, 1.0);
        assert!((l.exponent - 0.9056).abs() < 0.03, "{} ± {}", l.exponent, l.stderr);
        assert!((l.late - 0.9056).abs() < 0.05, "a chaotic orbit's second half keeps the exponent: {}", l.late);
        assert!(l.stderr > 0.0 && l.stderr < 0.05, "a finite, small error: {}", l.stderr);
        assert!((l.exponent - 0.9056).abs() < 4.0 * l.stderr + 0.01, "within its error: {} ± {}", l.exponent, l.stderr);
        // A renormalisation every step end at or past each interval: about one per unit time.
        assert!((1900..=2000).contains(&l.running.len()), "{}", l.running.len());
    }

    /// ẏ = A y with A = [[0.3, 1], [0, −1]]: the separation grows as e^{0.3 t} once it has
    /// turned to the leading eigenvector, whatever it started along.
    #[test]
    fn a_linear_system_grows_at_its_largest_eigenvalue() {
        let linear = |y: &[f64]| vec![0.3 * y[0] + y[1], -y[1]];
        // From the fixed point at 0, so the twin's separation is all there is (no round-off of a growing reference).
        let l = estimate(linear, vec![0.0, 0.0], 0.01, 200.0, 0.5);
        assert!((l.exponent - 0.3).abs() < 0.01, "{}", l.exponent);
        assert!((l.late - 0.3).abs() < 0.005, "the second half's rate: {}", l.late);
        let late = l.running.iter().rev().nth(1).unwrap().1;
        assert!((late - 0.3).abs() < 0.01, "the running value settles: {late}");
        let stable = |y: &[f64]| vec![-0.5 * y[0], -2.0 * y[1]];
        let s = estimate(stable, vec![0.0, 0.0], 0.01, 100.0, 0.5);
        assert!((s.exponent + 0.5).abs() < 0.02, "a contracting system's largest rate is −0.5: {}", s.exponent);
    }
}
