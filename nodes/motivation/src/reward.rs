//! The reward split of Eq. (4) and the drive selection and well-being of Sec. III-A.

/// Eq. (4): splits the reward -d(mu)/dt of one drive into a lump sum r and a reward rate rho.
///
/// `(r, rho) = (-dmu_dt, 0)` if `|dmu_dt| > rho_theta`, else `(0, -dmu_dt)`. The comparison
/// is strict, so `|dmu_dt| == rho_theta` is a rate. Returns `(r, rho)`; a non-finite
/// `dmu_dt` gives `(0, 0)`.
pub fn split_reward(dmu_dt: f64, rho_theta: f64) -> (f64, f64) {
    if !dmu_dt.is_finite() {
        return (0.0, 0.0);
    }
    let reward = -dmu_dt;
    // `+ 0.0` turns a negative zero into a positive one.
    if dmu_dt.abs() > rho_theta {
        (reward + 0.0, 0.0)
    } else {
        (0.0, reward + 0.0)
    }
}

/// The drive to follow (Sec. III-B): the index of the largest `max(0, mu_i - mu_theta_i)`,
/// ties to the earlier drive; `None` for no drives. When every drive is satisfied all
/// priorities are 0 and the first drive is selected.
pub fn select_drive(mu_and_threshold: impl IntoIterator<Item = (f64, f64)>) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (i, (mu, threshold)) in mu_and_threshold.into_iter().enumerate() {
        let priority = (mu - threshold).max(0.0);
        match best {
            Some((_, p)) if priority <= p => {}
            _ => best = Some((i, priority)),
        }
    }
    best.map(|(i, _)| i)
}

/// The well-being (Fig. 2): the Euclidean norm of the motivation vector mu (Eq. (1)), its
/// distance to the origin; 0 means every drive fully accomplished.
pub fn wellbeing(mu: impl IntoIterator<Item = f64>) -> f64 {
    mu.into_iter().map(|m| m * m).sum::<f64>().sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq4_hand_computed() {
        // mu drops at 100/s with rho_theta = 5: |-100| > 5, a lump sum of +100.
        assert_eq!(split_reward(-100.0, 5.0), (100.0, 0.0));
        // mu rises at 0.01/s: a reward rate of -0.01.
        assert_eq!(split_reward(0.01, 5.0), (0.0, -0.01));
        // mu drops at 0.3/s: a reward rate of +0.3.
        assert_eq!(split_reward(-0.3, 5.0), (0.0, 0.3));
        // A fast rise is a negative lump sum.
        assert_eq!(split_reward(7.5, 5.0), (-7.5, 0.0));
        // The boundary is a rate (strict >), just above it a lump sum.
        assert_eq!(split_reward(5.0, 5.0), (0.0, -5.0));
        assert_eq!(split_reward(-5.0, 5.0), (0.0, 5.0));
        assert_eq!(split_reward(-5.001, 5.0), (5.001, 0.0));
        // The threshold matters: the same change under a smaller rho_theta is a lump sum.
        assert_eq!(split_reward(-0.3, 0.1), (0.3, 0.0));
        // No change: no reward, and no negative zeros.
        let (r, rho) = split_reward(0.0, 5.0);
        assert!(r == 0.0 && rho == 0.0 && rho.is_sign_positive() && r.is_sign_positive());
        assert_eq!(split_reward(f64::NAN, 5.0), (0.0, 0.0));
        assert_eq!(split_reward(f64::INFINITY, 5.0), (0.0, 0.0));
    }

    #[test]
    fn selection_by_least_satisfied_ties_by_order() {
        assert_eq!(select_drive([]), None);
        // priorities 0.5, 1.0, 0 -> second
        assert_eq!(select_drive([(1.5, 1.0), (3.0, 2.0), (0.0, 0.0)]), Some(1));
        // tie 1.0 vs 1.0 -> first
        assert_eq!(select_drive([(2.0, 1.0), (3.0, 2.0)]), Some(0));
        // all satisfied -> first
        assert_eq!(select_drive([(0.5, 1.0), (0.1, 2.0)]), Some(0));
        // the satisfaction margin does not matter, only the excess over the threshold
        assert_eq!(select_drive([(0.0, 10.0), (1.0, 0.5)]), Some(1));
    }

    #[test]
    fn wellbeing_is_the_norm() {
        assert_eq!(wellbeing([3.0, 4.0]), 5.0);
        assert_eq!(wellbeing([]), 0.0);
        assert_eq!(wellbeing([2.0]), 2.0);
    }
}
