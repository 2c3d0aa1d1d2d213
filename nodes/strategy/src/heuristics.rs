//! The state-space heuristics of Sec. III-B.3 as pure tests on the model statistics
//! (the strategy applies the splits and merges they call for, see [`crate::strategy`]):
//!
//! - transition heuristic: [`qvar`] (Eq. (15)-(18)) against theta_TV, and [`two_means_split`]
//!   to cluster the greedy traces by their Q values (two clusters per split);
//! - failure heuristic: [`failure_inhomogeneous`] (Eq. (19));
//! - reward heuristic: [`reward_switch`] (Eq. (20));
//! - simplification heuristic: [`succ_det`] (Eq. (21)), [`chain_merge`] (Eq. (22)),
//!   [`sibling_merge`] (Eq. (23));
//! - every split follows the axis-aligned cut ([`best_stump`]) that best reproduces the
//!   heuristic's two clusters, so that the new regions are spatially coherent under the
//!   nearest-neighbour abstraction (labelling the clustered points directly leaves the
//!   two regions interleaved, and their transition model meaningless).
//!
//! Readings (documented choices):
//! - Eq. (18): the mean of the Q values is the P-weighted mean (it equals Q(s, a) of
//!   Eq. (10)); V_max is max |V| (the paper assumes a positive V_max).
//! - Eq. (21): with `ignore_self_loops`, P is taken over the transitions that leave s
//!   (a region is usually left after several self-transitions, so P(s'|s, a) > 0.8 would
//!   otherwise hold only for the region itself). s, s' and s'' must be distinct.

use crate::interaction::ActionIdx;
use crate::model::SaStats;
use crate::regions::RegionId;

/// QVar of Eq. (18): sum_{s' in succ_a(s)} P(s'|s,a) / (V_max^2 |succ_a(s)|) (Qbar - Q(s,a,s'))^2,
/// with Q(s, a, s') of Eq. (15), (16). 0 when V_max is 0 or there is no successor. The
/// transition heuristic splits when it exceeds theta_TV: the Var of Eq. (17).
pub fn qvar(sa: &SaStats, v: impl Fn(RegionId) -> f64, v_max: f64, beta_per_s: f64) -> f64 {
    if sa.n == 0 || sa.succ.is_empty() || v_max.abs() < 1e-12 {
        return 0.0;
    }
    let qs: Vec<(f64, f64)> = sa
        .succ
        .keys()
        .map(|s2| (sa.p(*s2), sa.q_to(*s2, v(*s2), beta_per_s)))
        .collect();
    let mean: f64 = qs.iter().map(|(p, q)| p * q).sum();
    let m = qs.len() as f64;
    qs.iter()
        .map(|(p, q)| p / (v_max * v_max * m) * (mean - q) * (mean - q))
        .sum()
}

/// Eq. (19): theta_f < f < 1 - theta_f.
pub fn failure_inhomogeneous(f: f64, theta_f: f64) -> bool {
    theta_f < f && f < 1.0 - theta_f
}

fn var(xs: &[f64]) -> f64 {
    if xs.is_empty() {
        return 0.0;
    }
    let n = xs.len() as f64;
    let m = xs.iter().sum::<f64>() / n;
    xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / n
}

/// Eq. (20): an index k splitting the reward rates (oldest first) into `rates[..k]` and
/// `rates[k..]` with one part of variance <= `var_zero` and longer than theta_l and the
/// other of variance > theta_RV (each part at least 2 long). Of all such k the one with
/// the longest low-variance part.
pub fn reward_switch(rates: &[f64], theta_rv: f64, var_zero: f64, theta_l: usize) -> Option<usize> {
    let n = rates.len();
    let mut best: Option<(usize, usize)> = None; // (low length, k)
    for k in 2..n.saturating_sub(1) {
        let (a, b) = rates.split_at(k);
        let (va, vb) = (var(a), var(b));
        let low = if va <= var_zero && vb > theta_rv && a.len() > theta_l {
            Some(a.len())
        } else if va > theta_rv && vb <= var_zero && b.len() > theta_l {
            Some(b.len())
        } else {
            None
        };
        if let Some(l) = low {
            if best.is_none_or(|(bl, _)| l > bl) {
                best = Some((l, k));
            }
        }
    }
    best.map(|(_, k)| k)
}

/// Eq. (21): the successor s' of (s, a) if P(s'|s, a) > p_det, else None. With
/// `ignore_self_loops`, P over the transitions leaving s (and s' != s).
pub fn succ_det(
    sa: &SaStats,
    s: RegionId,
    p_det: f64,
    ignore_self_loops: bool,
) -> Option<RegionId> {
    let total = if ignore_self_loops {
        sa.n - sa.succ.get(&s).map_or(0, |t| t.n)
    } else {
        sa.n
    };
    if total == 0 {
        return None;
    }
    sa.succ
        .iter()
        .filter(|(s2, _)| !(ignore_self_loops && **s2 == s))
        .find(|(_, t)| f64::from(t.n) / f64::from(total) > p_det)
        .map(|(s2, _)| *s2)
}

/// Eq. (22) with s' = `x`: if succ(x, pi(x)) = y, succ(y, pi(y)) = s and pi(x) = pi(y)
/// (x, y, s distinct), the chain (x, y) to merge.
pub fn chain_merge(
    x: RegionId,
    pi: impl Fn(RegionId) -> Option<ActionIdx>,
    succ: impl Fn(RegionId, ActionIdx) -> Option<RegionId>,
) -> Option<(RegionId, RegionId)> {
    let a = pi(x)?;
    let y = succ(x, a)?;
    if y == x || pi(y)? != a {
        return None;
    }
    let s = succ(y, a)?;
    (s != x && s != y).then_some((x, y))
}

/// Eq. (23) with s' = `x` and candidates s'' from `others` (the regions with a transition
/// into succ(x, pi(x))): the first y with succ(y, pi(y)) = succ(x, pi(x)) = s and pi(y) = pi(x).
pub fn sibling_merge(
    x: RegionId,
    others: impl IntoIterator<Item = RegionId>,
    pi: impl Fn(RegionId) -> Option<ActionIdx>,
    succ: impl Fn(RegionId, ActionIdx) -> Option<RegionId>,
) -> Option<(RegionId, RegionId)> {
    let a = pi(x)?;
    let s = succ(x, a)?;
    if s == x {
        return None;
    }
    others
        .into_iter()
        .find(|&y| y != x && y != s && pi(y) == Some(a) && succ(y, a) == Some(s))
        .map(|y| (x, y))
}

/// Optimal two-cluster split of 1-D values (exact 2-means by a sorted scan): the
/// threshold t such that values <= t form one cluster, each cluster at least
/// `min_size` long. None with fewer distinct values or too few points.
///
/// The transition heuristic's clustering of the greedy traces by their Q values (Eq. (17)
/// text: "for each cluster, one region is created"), always into two clusters.
pub fn two_means_split(values: &[f64], min_size: usize) -> Option<f64> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    let min_size = min_size.max(1);
    if v.len() < 2 * min_size {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let total: f64 = v.iter().sum();
    let mut left = 0.0;
    let mut best: Option<(f64, f64)> = None; // (between-class score, threshold)
    for i in 0..n - 1 {
        left += v[i];
        let nl = (i + 1) as f64;
        if i + 1 < min_size || n - i - 1 < min_size || v[i] == v[i + 1] {
            continue;
        }
        let nr = (n - i - 1) as f64;
        let ml = left / nl;
        let mr = (total - left) / nr;
        let score = nl * nr * (ml - mr) * (ml - mr);
        if best.is_none_or(|(b, _)| score > b) {
            best = Some((score, (v[i] + v[i + 1]) / 2.0));
        }
    }
    best.map(|(_, t)| t)
}

/// An axis-aligned cut of the state space: points with `coords[dim] > threshold` go to
/// the side `above`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stump {
    /// Dimension cut.
    pub dim: usize,
    /// Cut value (scaled units).
    pub threshold: f64,
    /// The label of the points above the cut.
    pub above: bool,
    /// Balanced accuracy of the cut on the labelled points, in [0.5, 1].
    pub accuracy: f64,
}

impl Stump {
    /// The side of a point.
    pub fn side(&self, coords: &[f64]) -> bool {
        if coords.get(self.dim).is_some_and(|v| *v > self.threshold) {
            self.above
        } else {
            !self.above
        }
    }
}

/// The axis-aligned cut that best separates two labelled clusters (balanced accuracy),
/// with at least `min_side` labelled points on each side. A split of a region follows
/// this cut, so the two new regions are spatially coherent (a cluster of Q values,
/// failures or reward rates is turned into a region by the cut that reproduces it best).
pub fn best_stump(samples: &[(&[f64], bool)], min_side: usize) -> Option<Stump> {
    let n = samples.len();
    let n_true = samples.iter().filter(|x| x.1).count();
    let n_false = n - n_true;
    if n_true == 0 || n_false == 0 || n < 2 * min_side.max(1) {
        return None;
    }
    let dims = samples[0].0.len();
    let mut best: Option<Stump> = None;
    let mut idx: Vec<usize> = (0..n).collect();
    for d in 0..dims {
        idx.sort_by(|a, b| samples[*a].0[d].total_cmp(&samples[*b].0[d]));
        let mut left_true = 0usize;
        for (i, &k) in idx.iter().enumerate().take(n - 1) {
            if samples[k].1 {
                left_true += 1;
            }
            let left = i + 1;
            let (v, w) = (samples[k].0[d], samples[idx[i + 1]].0[d]);
            if left < min_side || n - left < min_side || v == w {
                continue;
            }
            let left_false = left - left_true;
            let (right_true, right_false) = (n_true - left_true, n_false - left_false);
            // true above: TPR = right_true / n_true, TNR = left_false / n_false
            let acc_above =
                0.5 * (right_true as f64 / n_true as f64 + left_false as f64 / n_false as f64);
            let acc_below =
                0.5 * (left_true as f64 / n_true as f64 + right_false as f64 / n_false as f64);
            let (acc, above) = if acc_above >= acc_below {
                (acc_above, true)
            } else {
                (acc_below, false)
            };
            if best.is_none_or(|b| acc > b.accuracy) {
                best = Some(Stump {
                    dim: d,
                    threshold: 0.5 * (v + w),
                    above,
                    accuracy: acc,
                });
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::TransStats;

    fn sa(succ: &[(RegionId, u32, f64, f64, f64)]) -> SaStats {
        // (s', n, gamma, sigma_r, sigma_rho)
        let mut x = SaStats::default();
        for &(s2, n, g, r, rho) in succ {
            x.n += n;
            x.succ.insert(
                s2,
                TransStats {
                    n,
                    gamma_hat: g,
                    sigma_r: r,
                    sigma_rho: rho,
                },
            );
        }
        x
    }

    #[test]
    fn qvar_by_hand() {
        // s' = 1: P = 3/4, gamma 0.5, r 0, rho 0, V(1) = 10 -> Q = 5
        // s' = 2: P = 1/4, gamma 0.5, r 0, rho 0, V(2) = 2  -> Q = 1
        let x = sa(&[(1, 3, 0.5, 0.0, 0.0), (2, 1, 0.5, 0.0, 0.0)]);
        let v = |s: RegionId| if s == 1 { 10.0 } else { 2.0 };
        // mean = 0.75*5 + 0.25*1 = 4; QVar = [0.75 (4-5)^2 + 0.25 (4-1)^2] / (V_max^2 * 2), V_max = 10
        let want = (0.75 * 1.0 + 0.25 * 9.0) / (100.0 * 2.0);
        assert!((qvar(&x, v, 10.0, 0.1) - want).abs() < 1e-12);
        assert_eq!(qvar(&x, v, 0.0, 0.1), 0.0);
        // with lump and rate: Q = gamma (r/n + V) + lambda rho/n
        let y = sa(&[(1, 2, 0.5, 4.0, 2.0)]);
        assert!((y.q_to(1, 10.0, 0.1) - (0.5 * (2.0 + 10.0) + 5.0 * 1.0)).abs() < 1e-12);
        assert_eq!(qvar(&y, v, 10.0, 0.1), 0.0, "one successor: no variance");
    }

    #[test]
    fn eq19_bounds() {
        assert!(!failure_inhomogeneous(0.0, 0.01));
        assert!(!failure_inhomogeneous(1.0, 0.01));
        assert!(!failure_inhomogeneous(0.005, 0.01));
        assert!(failure_inhomogeneous(0.5, 0.01));
        assert!(failure_inhomogeneous(0.02, 0.01));
        assert!(!failure_inhomogeneous(0.3, 0.4));
    }

    #[test]
    fn eq20_finds_a_switch_from_low_to_high_variance() {
        let mut r = vec![-0.01; 10];
        r.extend([0.3, -0.2, 0.4, -0.3, 0.2, -0.4, 0.35, -0.25, 0.3, -0.3]);
        assert_eq!(reward_switch(&r, 0.01, 1e-9, 6), Some(10));
        // reversed: high then low
        let rev: Vec<f64> = r.iter().rev().copied().collect();
        assert_eq!(reward_switch(&rev, 0.01, 1e-9, 6), Some(10));
        // the low part too short (theta_l = 6 needs > 6)
        let mut s = vec![-0.01; 6];
        s.extend([
            0.3, -0.2, 0.4, -0.3, 0.2, -0.4, 0.35, -0.25, 0.3, -0.3, 0.3, -0.3, 0.3, -0.3,
        ]);
        assert_eq!(reward_switch(&s, 0.01, 1e-9, 6), None);
        // no high-variance part
        assert_eq!(reward_switch(&[-0.01; 20], 0.01, 1e-9, 6), None);
        // everything noisy
        let noisy: Vec<f64> = (0..20)
            .map(|i| if i % 2 == 0 { 0.3 } else { -0.3 })
            .collect();
        assert_eq!(reward_switch(&noisy, 0.01, 1e-9, 6), None);
    }

    #[test]
    fn eq21_deterministic_successor() {
        let x = sa(&[(1, 9, 0.5, 0.0, 0.0), (2, 1, 0.5, 0.0, 0.0)]);
        assert_eq!(succ_det(&x, 0, 0.8, false), Some(1));
        let y = sa(&[(1, 7, 0.5, 0.0, 0.0), (2, 3, 0.5, 0.0, 0.0)]);
        assert_eq!(succ_det(&y, 0, 0.8, false), None);
        // self loops: 0 -> 0 twenty times, 0 -> 3 five times
        let z = sa(&[(0, 20, 0.9, 0.0, 0.0), (3, 5, 0.9, 0.0, 0.0)]);
        assert_eq!(succ_det(&z, 0, 0.8, false), None, "0.8 of all is self");
        assert_eq!(succ_det(&z, 0, 0.8, true), Some(3));
    }

    #[test]
    fn eq22_and_eq23() {
        // 1 -a-> 2 -a-> 3, 4 -a-> 3, 5 -b-> 3
        let pi = |s: RegionId| match s {
            1 | 2 | 4 => Some(0),
            5 => Some(1),
            3 => Some(1),
            _ => None,
        };
        let succ = |s: RegionId, _a: ActionIdx| match s {
            1 => Some(2),
            2 | 4 | 5 => Some(3),
            _ => None,
        };
        assert_eq!(chain_merge(1, pi, succ), Some((1, 2)));
        assert_eq!(chain_merge(2, pi, succ), None, "succ(3) is None");
        assert_eq!(sibling_merge(2, [2, 4, 5], pi, succ), Some((2, 4)));
        assert_eq!(sibling_merge(5, [2, 4], pi, succ), None, "different action");
        // chain into a cycle x -> y -> x is not a chain
        let succ2 = |s: RegionId, _a: ActionIdx| if s == 1 { Some(2) } else { Some(1) };
        assert_eq!(chain_merge(1, pi, succ2), None);
    }

    #[test]
    fn stump_finds_the_separating_axis() {
        let pts: Vec<[f64; 2]> = (0..20)
            .map(|i| [((i * 7) % 20) as f64 / 20.0, i as f64 / 20.0])
            .collect();
        // label: second coordinate > 0.5
        let samples: Vec<(&[f64], bool)> = pts.iter().map(|p| (&p[..], p[1] > 0.5)).collect();
        let s = best_stump(&samples, 3).unwrap();
        assert_eq!(s.dim, 1);
        assert!(s.above && s.accuracy == 1.0);
        assert!(s.threshold > 0.5 && s.threshold < 0.55);
        assert!(s.side(&[0.0, 0.9]) && !s.side(&[0.0, 0.1]));
        // a single class has no cut
        let one: Vec<(&[f64], bool)> = pts.iter().map(|p| (&p[..], true)).collect();
        assert!(best_stump(&one, 1).is_none());
    }

    #[test]
    fn two_means() {
        let v = [1.0, 1.1, 0.9, 5.0, 5.2, 4.8, 5.1];
        let t = two_means_split(&v, 2).unwrap();
        assert!(t > 1.1 && t < 4.8);
        assert_eq!(two_means_split(&[1.0, 1.0, 1.0, 1.0], 1), None);
        assert_eq!(two_means_split(&[1.0, 5.0], 2), None);
        assert_eq!(
            two_means_split(&[0.0, 10.0, 10.0, 10.0], 2),
            None,
            "a cluster of one is too small"
        );
        let t = two_means_split(&[0.0, 0.5, 10.0, 10.0, 10.0], 2).unwrap();
        assert!(t > 0.5 && t < 10.0);
    }
}
