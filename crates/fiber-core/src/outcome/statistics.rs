//! The two estimates of a mean's error that outcomes use: over independent values (an ensemble's
//! members) and over a correlated sequence (a run's crossings or rotations) by batch means, after
//! the sequence's start-up is cut (MSER).

/// The mean of the finite values and its standard error (their spread over √(count); NaN for
/// fewer than two): what an ensemble's members are summed up by.
pub fn mean_and_stderr(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let v: Vec<f64> = values.filter(|x| x.is_finite()).collect();
    let k = v.len() as f64;
    let mean = v.iter().sum::<f64>() / k;
    let stderr = if v.len() > 1 { (v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (k - 1.0) / k).sqrt() } else { f64::NAN };
    (mean, stderr)
}

/// Batches a time average's error is estimated from.
pub const TIME_AVERAGE_BATCHES: usize = 6;

/// The mean of a correlated sequence (one value per half rotation) and its standard error by batch
/// means: the sequence cut into [`TIME_AVERAGE_BATCHES`] consecutive batches of equal length (the
/// remainder at the front dropped, so the latest values count), whose means are treated as
/// independent. The error is NaN with fewer values than batches; the mean is NaN without values.
pub fn batch_means(values: &[f64]) -> (f64, f64) {
    let per_batch = values.len() / TIME_AVERAGE_BATCHES;
    if per_batch == 0 {
        return (values.iter().sum::<f64>() / values.len() as f64, f64::NAN);
    }
    let kept = &values[values.len() - per_batch * TIME_AVERAGE_BATCHES..];
    mean_and_stderr(kept.chunks_exact(per_batch).map(|b| b.iter().sum::<f64>() / per_batch as f64))
}

/// The start-up to cut from a correlated sequence before it is averaged, by MSER (White 1997):
/// the number `d` of leading values, at most half of them, that minimises the squared standard
/// error of the mean of the rest taken as independent, Σ_{i≥d} (x_i − x̄_d)² / (n − d)². A
/// transient (the straight start's first rotation) raises the sum far more than dropping it
/// shrinks the count. Of the cuts within twice the least statistic the smallest is taken: a slow
/// trend (an integrator's drift at its tolerance) lowers the statistic a little with every value
/// dropped, and would otherwise always cut half the run.
pub fn mser_cut(values: &[f64]) -> usize {
    let n = values.len();
    let mut statistic = vec![f64::INFINITY; n / 2 + 1];
    // Welford's sums over the tail values[d..], grown from the end.
    let (mut mean, mut m2) = (0.0, 0.0);
    for d in (0..n).rev() {
        let k = (n - d) as f64;
        let delta = values[d] - mean;
        mean += delta / k;
        m2 += delta * (values[d] - mean);
        if d <= n / 2 {
            statistic[d] = m2 / (k * k);
        }
    }
    let least = statistic.iter().copied().fold(f64::INFINITY, f64::min);
    statistic.iter().position(|&s| s <= 2.0 * least).unwrap_or(0)
}

/// A time average over a run: the mean of a correlated sequence after its start-up
/// ([`mser_cut`]), with the mean's error by [`batch_means`] over what is left (NaN when fewer
/// values than batches are left: too short to estimate), and how many leading values were cut.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeAverage {
    /// The mean of the values kept.
    pub mean: f64,
    /// Its standard error (NaN: too short to estimate).
    pub stderr: f64,
    /// Leading values cut as start-up.
    pub cut: usize,
}

/// The time average of `values` with the first `cut` left out (see [`TimeAverage`]).
pub fn time_average(values: &[f64], cut: usize) -> TimeAverage {
    let (mean, stderr) = batch_means(&values[cut.min(values.len())..]);
    TimeAverage { mean, stderr, cut }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn independent_values_give_the_textbook_error() {
        // 1, 2, 3, 4: mean 2.5, sample variance 5/3, error √(5/12).
        let (mean, err) = mean_and_stderr([1.0, 2.0, 3.0, 4.0, f64::NAN].into_iter());
        assert_eq!(mean, 2.5);
        assert!((err - (5.0f64 / 12.0).sqrt()).abs() < 1e-15);
        assert!(mean_and_stderr([7.0].into_iter()).1.is_nan());
    }

    #[test]
    fn mser_cuts_a_start_up_and_keeps_a_stationary_sequence() {
        // The (10, ∞) fiber's η_p per rotation: the straight start's first rotation, then steady.
        let eta = [18.7582003, 18.5639179, 18.5639196, 18.5639212, 18.5639241, 18.5639249, 18.5639271];
        assert_eq!(mser_cut(&eta), 1);
        let average = time_average(&eta, mser_cut(&eta));
        assert!((average.mean - eta[1..].iter().sum::<f64>() / 6.0).abs() < 1e-12 && average.stderr < 1e-5, "{average:?}");
        // A longer transient, decaying over four values, is cut whole.
        let decaying: Vec<f64> = (0..24).map(|i| 5.0 + if i < 4 { 10.0 / (i + 1) as f64 } else { 0.0 } + 0.01 * ((i * 7) % 3) as f64).collect();
        assert_eq!(mser_cut(&decaying), 4);
        // A sequence without a start-up keeps every value (an alternating one as much as a constant one).
        assert_eq!(mser_cut(&[2.0; 12]), 0);
        let alternating: Vec<f64> = (0..12).map(|i| if i % 2 == 0 { 1.0 } else { -1.0 }).collect();
        assert_eq!(mser_cut(&alternating), 0);
        // Too short to estimate: fewer values left than batches.
        assert!(time_average(&eta[..6], 1).stderr.is_nan());
    }

    /// A stationary AR(1) sequence (correlation 0.8 from one value to the next): the batch-means
    /// error of one realisation against the scatter of the means of 400 independent ones.
    #[test]
    fn the_time_average_s_error_matches_the_scatter_of_independent_runs() {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut normal = || {
            // Box–Muller from two uniform draws of xorshift64*.
            let mut uniform = || {
                state ^= state >> 12;
                state ^= state << 25;
                state ^= state >> 27;
                (state.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
            };
            let (u, v) = (uniform().max(1e-300), uniform());
            (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
        };
        let (mut means, mut errors) = (Vec::new(), Vec::new());
        for _ in 0..400 {
            let mut x = 0.0;
            let run: Vec<f64> = (0..240)
                .map(|_| {
                    x = 0.8 * x + normal();
                    x
                })
                .collect();
            let average = time_average(&run, mser_cut(&run));
            means.push(average.mean);
            errors.push(average.stderr);
        }
        let scatter = mean_and_stderr(means.iter().copied()).1 * (means.len() as f64).sqrt();
        let typical = errors.iter().sum::<f64>() / errors.len() as f64;
        assert!(typical / scatter > 0.5 && typical / scatter < 2.0, "stated {typical:.4} against the scatter {scatter:.4} of independent runs");
    }

    #[test]
    fn batch_means_see_the_correlation_that_a_naive_error_misses() {
        // A slow square wave (runs of 4 equal values) over 24 values: the naive error treats 24
        // values as independent; batches of 4 are the wave's runs, 6 of them, ±1 alternating.
        let wave: Vec<f64> = (0..24).map(|i| if (i / 4) % 2 == 0 { 1.0 } else { -1.0 }).collect();
        let (mean, err) = batch_means(&wave);
        assert_eq!(mean, 0.0);
        // Batch means ±1: sample variance 6/5, error √(6/5/6) = √0.2.
        assert!((err - 0.2f64.sqrt()).abs() < 1e-15, "{err}");
        let naive = mean_and_stderr(wave.iter().copied()).1;
        assert!(err > 2.0 * naive, "batch means {err} against naive {naive}");
        // The remainder is dropped at the front: a leading outlier does not count.
        let mut longer = vec![1000.0];
        longer.extend(&wave);
        assert_eq!(batch_means(&longer), (mean, err));
        // Too short for batches: the mean, and no error.
        let (m, e) = batch_means(&[1.0, 3.0]);
        assert_eq!(m, 2.0);
        assert!(e.is_nan());
    }
}
