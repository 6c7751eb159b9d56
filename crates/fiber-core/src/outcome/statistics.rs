//! The two estimates of a mean's error that outcomes use: over independent values (an ensemble's
//! members) and over a correlated sequence (a run's crossings) by batch means.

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
