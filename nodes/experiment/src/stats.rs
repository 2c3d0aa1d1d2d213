//! Summary statistics of the evaluation protocol: mean and 95 % confidence interval of the
//! mean (Student's t, as the paper's Fig. 13 reports over 200 experiments).

use statrs::distribution::{ContinuousCDF, StudentsT};

/// Mean and half-width of the two-sided 95 % confidence interval of the mean.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeanCi {
    /// Sample mean.
    pub mean: f64,
    /// Half-width t_{0.975, n-1} * s / sqrt(n); `None` for fewer than two samples.
    pub ci95: Option<f64>,
    /// Number of samples.
    pub n: usize,
}

/// Mean and 95 % CI of `values` (non-finite values are skipped). `None` when empty.
pub fn mean_ci95(values: &[f64]) -> Option<MeanCi> {
    let v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    let n = v.len();
    if n == 0 {
        return None;
    }
    let mean = v.iter().sum::<f64>() / n as f64;
    if n < 2 {
        return Some(MeanCi {
            mean,
            ci95: None,
            n,
        });
    }
    let var = v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1) as f64;
    let t = StudentsT::new(0.0, 1.0, (n - 1) as f64)
        .ok()?
        .inverse_cdf(0.975);
    Some(MeanCi {
        mean,
        ci95: Some(t * var.sqrt() / (n as f64).sqrt()),
        n,
    })
}

/// Arithmetic mean of the finite values, `None` when there are none.
pub fn mean(values: &[f64]) -> Option<f64> {
    mean_ci95(values).map(|m| m.mean)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ci_matches_hand_computation() {
        // values 1..=5: mean 3, s = sqrt(2.5), t_{0.975,4} = 2.776445
        let m = mean_ci95(&[1.0, 2.0, 3.0, 4.0, 5.0]).unwrap();
        assert!((m.mean - 3.0).abs() < 1e-12);
        let expect = 2.776_445_105 * 2.5f64.sqrt() / 5f64.sqrt();
        assert!((m.ci95.unwrap() - expect).abs() < 1e-6, "{:?}", m);
    }

    #[test]
    fn degenerate_inputs() {
        assert!(mean_ci95(&[]).is_none());
        assert_eq!(mean_ci95(&[f64::NAN, 2.0]).unwrap().ci95, None);
        assert_eq!(mean(&[f64::INFINITY, 4.0]), Some(4.0));
    }
}
