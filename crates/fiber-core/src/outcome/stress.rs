//! What a run's stress readings conclude: the mean of its rotations' averages, with the error of
//! that mean by batch means over the rotations.

use crate::observe::stress::{StressReadings, StressValues};
use crate::outcome::statistics::batch_means;

impl StressReadings {
    /// The mean of the rotations' averages and its standard error by batch means (NaN with fewer
    /// than six rotations), component by component.
    pub fn mean(&self) -> (StressValues, StressValues) {
        let (mut mean, mut error) = ([f64::NAN; 9], [f64::NAN; 9]);
        for i in 0..9 {
            let series: Vec<f64> = self.each.iter().map(|r| r.to_array()[i]).collect();
            mean[i] = series.iter().sum::<f64>() / series.len() as f64;
            error[i] = batch_means(&series).1;
        }
        (mean.into(), error.into())
    }
}
