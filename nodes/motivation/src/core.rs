//! The motivation layer's core (paper III-A): perception in, [`Motivation`] out, no DDS,
//! no wall clock; time is the perception stamp (sim seconds).

use std::collections::HashMap;

use eslas_msgs::{DriveState, Motivation, Perception};
use thiserror::Error;

use crate::config::{ConfigError, DriveConfig, DriveMode, MissingPolicy, MotivationConfig};
use crate::expression::{EvaluationInput, Expression, PropertyInput};
use crate::reward::{select_drive, split_reward, wellbeing};

/// Something odd in one tick's input; the tick is still answered. The node logs these.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MotivationWarning {
    /// A tuple's value is NaN or infinite; the tuple is treated as not perceived.
    #[error(
        "perception tuple {object}.{property} = {value} is not finite; treated as not perceived"
    )]
    NonFiniteValue {
        /// Object id.
        object: String,
        /// Property id.
        property: String,
        /// The value.
        value: f64,
    },
    /// The stamp equals the previous one: nothing is integrated, the state is unchanged.
    #[error("perception stamp {now_s} s does not advance; state unchanged, rewards 0")]
    StampNotAdvancing {
        /// The stamp, seconds.
        now_s: f64,
    },
    /// The stamp is older than the previous one (e.g. a simulator restart): the core
    /// takes this perception as a new baseline, mu is kept.
    #[error("perception stamp {now_s} s is before the previous one ({previous_s} s); re-baselined, rewards 0")]
    TimeWentBackwards {
        /// The previous stamp, seconds.
        previous_s: f64,
        /// This stamp, seconds.
        now_s: f64,
    },
    /// A drive needs a property that is not available (out of sight under
    /// [`MissingPolicy::Freeze`], or never perceived yet): the drive is frozen this tick.
    #[error("drive `{drive}`: property `{property}` not perceived; excitation 0 this tick")]
    PropertyMissing {
        /// The drive.
        drive: String,
        /// The `object.property` missing.
        property: String,
    },
    /// The expression failed at run time or gave a non-finite number: excitation 0 this tick.
    #[error("drive `{drive}`: excitation `{expression}`: {message}; excitation 0 this tick")]
    EvaluationFailed {
        /// The drive.
        drive: String,
        /// The expression.
        expression: String,
        /// What happened.
        message: String,
    },
}

#[derive(Debug, Clone)]
struct DriveRuntime {
    config: DriveConfig,
    expression: Expression,
    needed: Vec<usize>,
    mu: f64,
    last_success_s: f64,
}

#[derive(Debug, Clone, Copy, Default)]
struct PropertyMemory {
    /// Last perceived value.
    held: Option<f64>,
    /// Perceived in the previous processed tick.
    seen_last_tick: bool,
}

/// The motivation layer: drives mu_i (Eq. (1)), their excitation (Fig. 3), the reward split
/// of Eq. (4), the drive selection max(0, mu_i - mu_theta_i) and the well-being (Fig. 2).
///
/// Each call to [`MotivationCore::process`] is one tick; `dt_s` is the difference of the
/// perception stamps. Deterministic: the same perceptions give the same motivations.
#[derive(Debug, Clone)]
pub struct MotivationCore {
    config: MotivationConfig,
    drives: Vec<DriveRuntime>,
    /// object id -> property id -> index into `config.properties`.
    index: HashMap<String, HashMap<String, usize>>,
    memory: Vec<PropertyMemory>,
    last_time_s: Option<f64>,
    warnings: Vec<MotivationWarning>,
}

impl MotivationCore {
    /// Builds the core; fails on any configuration error (naming the drive and expression).
    pub fn new(config: MotivationConfig) -> Result<Self, ConfigError> {
        let expressions = config.validate()?;
        let drives = config
            .drives
            .iter()
            .cloned()
            .zip(expressions)
            .map(|(c, expression)| DriveRuntime {
                needed: expression.needed_properties(),
                mu: c.initial,
                config: c,
                expression,
                last_success_s: 0.0,
            })
            .collect();
        let mut index: HashMap<String, HashMap<String, usize>> = HashMap::new();
        for (i, p) in config.properties.iter().enumerate() {
            if let Some((object, property)) = p.split_once('.') {
                index
                    .entry(object.to_string())
                    .or_default()
                    .insert(property.to_string(), i);
            }
        }
        let memory = vec![PropertyMemory::default(); config.properties.len()];
        Ok(Self {
            config,
            drives,
            index,
            memory,
            last_time_s: None,
            warnings: Vec::new(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &MotivationConfig {
        &self.config
    }

    /// Sets drive `drive`'s threshold mu_theta (Eq. (1), Fig. 3; parameter
    /// `drive.<name>.threshold`) from the next tick on: the drive selection follows it, the
    /// drive's mu and the layers above keep what they learned (paper III-A: a changed drive
    /// changes which strategy is followed, without relearning). Errors: no such drive, or a
    /// threshold that is negative or not finite.
    pub fn set_threshold(&mut self, drive: &str, threshold: f64) -> Result<(), String> {
        if !threshold.is_finite() || threshold < 0.0 {
            return Err(format!(
                "threshold must be a finite double >= 0, found {threshold}"
            ));
        }
        let d = self
            .drives
            .iter_mut()
            .find(|d| d.config.name == drive)
            .ok_or_else(|| format!("no drive named '{drive}'"))?;
        d.config.threshold = threshold;
        if let Some(c) = self.config.drives.iter_mut().find(|c| c.name == drive) {
            c.threshold = threshold;
        }
        Ok(())
    }

    /// The current mu of every drive, in configuration order (Eq. (1)).
    pub fn mu(&self) -> Vec<f64> {
        self.drives.iter().map(|d| d.mu).collect()
    }

    /// What was odd about the last processed perception (empty if nothing).
    pub fn warnings(&self) -> &[MotivationWarning] {
        &self.warnings
    }

    /// Back to the state before the first perception (mu = initial values, no memory).
    pub fn reset(&mut self) {
        for d in &mut self.drives {
            d.mu = d.config.initial;
            d.last_success_s = 0.0;
        }
        self.memory
            .iter_mut()
            .for_each(|m| *m = PropertyMemory::default());
        self.last_time_s = None;
        self.warnings.clear();
    }

    /// One tick: updates every drive mu_i >= 0 (Eq. (1)) from `perception` and returns the
    /// motivation stamped and ticked like the perception.
    ///
    /// * First perception: the baseline; rate drives keep their initial mu, level drives
    ///   take their expression's value; d(mu)/dt and rewards are 0.
    /// * Later perceptions: `dt_s` = stamp difference; a rate drive integrates
    ///   `mu = max(0, mu + e * dt_s)` and reports d(mu)/dt = e; a level drive sets
    ///   `mu = max(0, e)` and reports (mu - mu_prev) / dt_s. The reward -d(mu)/dt is split
    ///   by Eq. (4) with the drive's rho_theta.
    /// * A stamp that does not advance changes nothing; a stamp that goes back re-baselines.
    /// * NaN/infinite tuples are ignored; missing properties follow [`MissingPolicy`].
    pub fn process(&mut self, perception: &Perception) -> Motivation {
        self.warnings.clear();
        let now_s = perception.stamp.as_secs_f64();
        let current = self.read_perception(perception);

        let dt_s = match self.last_time_s {
            Some(prev) if now_s > prev => Some(now_s - prev),
            Some(prev) if now_s == prev => {
                self.warnings
                    .push(MotivationWarning::StampNotAdvancing { now_s });
                return self.output(perception, &vec![0.0; self.drives.len()]);
            }
            Some(prev) => {
                self.warnings.push(MotivationWarning::TimeWentBackwards {
                    previous_s: prev,
                    now_s,
                });
                None
            }
            None => None,
        };

        let inputs = self.property_inputs(&current, dt_s.unwrap_or(0.0));
        let mut dmu_dt = vec![0.0; self.drives.len()];
        let first = self.last_time_s.is_none();
        for (i, drive) in self.drives.iter_mut().enumerate() {
            if first {
                drive.last_success_s = now_s;
            }
            let Some(dt) = dt_s else {
                // Baseline: rate drives keep mu; level drives read their value (and after a
                // time jump also restart their success clock).
                if !first {
                    drive.last_success_s = now_s;
                }
                if drive.config.mode == DriveMode::Level {
                    if let Some(v) = evaluate(
                        drive,
                        &inputs,
                        &current,
                        0.0,
                        now_s,
                        &mut self.warnings,
                        &self.config.properties,
                    ) {
                        drive.mu = v.max(0.0);
                    }
                }
                continue;
            };
            let e = evaluate(
                drive,
                &inputs,
                &current,
                dt,
                now_s,
                &mut self.warnings,
                &self.config.properties,
            );
            let previous = drive.mu;
            let rate = match drive.config.mode {
                DriveMode::Rate => {
                    let e = e.unwrap_or(0.0);
                    drive.mu = (previous + e * dt).max(0.0);
                    e
                }
                DriveMode::Level => {
                    drive.mu = e.map_or(previous, |v| v.max(0.0));
                    (drive.mu - previous) / dt
                }
            };
            dmu_dt[i] = rate;
            let (lump, _) = split_reward(rate, drive.config.rho_theta);
            if lump > 0.0 {
                drive.last_success_s = now_s;
            }
        }

        for (m, c) in self.memory.iter_mut().zip(&current) {
            if c.is_some() {
                m.held = *c;
            }
            m.seen_last_tick = c.is_some();
        }
        self.last_time_s = Some(now_s);
        self.output(perception, &dmu_dt)
    }

    /// The finite values of the declared properties in this perception (first tuple wins).
    fn read_perception(&mut self, perception: &Perception) -> Vec<Option<f64>> {
        let mut current = vec![None; self.config.properties.len()];
        for t in &perception.tuples {
            let Some(&i) = self
                .index
                .get(&t.object_id)
                .and_then(|props| props.get(&t.property_id))
            else {
                continue;
            };
            if !t.value.is_finite() {
                self.warnings.push(MotivationWarning::NonFiniteValue {
                    object: t.object_id.clone(),
                    property: t.property_id.clone(),
                    value: t.value,
                });
                continue;
            }
            if current[i].is_none() {
                current[i] = Some(t.value);
            }
        }
        current
    }

    fn property_inputs(&self, current: &[Option<f64>], dt_s: f64) -> Vec<PropertyInput> {
        self.memory
            .iter()
            .zip(current)
            .map(|(m, c)| {
                let delta = match (c, m.held) {
                    (Some(c), Some(h)) if m.seen_last_tick => c - h,
                    _ => 0.0,
                };
                PropertyInput {
                    value: c.or(m.held),
                    delta,
                    rate: if dt_s > 0.0 { delta / dt_s } else { 0.0 },
                    seen: c.is_some(),
                }
            })
            .collect()
    }

    fn output(&self, perception: &Perception, dmu_dt: &[f64]) -> Motivation {
        let drives: Vec<DriveState> = self
            .drives
            .iter()
            .zip(dmu_dt)
            .map(|(d, &rate)| {
                let (reward_lump, reward_rate) = split_reward(rate, d.config.rho_theta);
                DriveState {
                    name: d.config.name.clone(),
                    mu: d.mu,
                    threshold: d.config.threshold,
                    dmu_dt: rate,
                    reward_lump,
                    reward_rate,
                }
            })
            .collect();
        let selected = select_drive(drives.iter().map(|d| (d.mu, d.threshold)));
        Motivation {
            stamp: perception.stamp,
            tick: perception.tick,
            selected: selected.map_or(-1, |i| i32::try_from(i).unwrap_or(i32::MAX)),
            selected_name: selected.map(|i| drives[i].name.clone()).unwrap_or_default(),
            wellbeing: wellbeing(drives.iter().map(|d| d.mu)),
            drives,
        }
    }
}

/// The drive's excitation this tick, or `None` (frozen) with a warning.
fn evaluate(
    drive: &DriveRuntime,
    inputs: &[PropertyInput],
    current: &[Option<f64>],
    dt_s: f64,
    now_s: f64,
    warnings: &mut Vec<MotivationWarning>,
    properties: &[String],
) -> Option<f64> {
    let missing = drive
        .needed
        .iter()
        .copied()
        .find(|&i| match drive.config.on_missing {
            MissingPolicy::Hold => inputs[i].value.is_none(),
            MissingPolicy::Freeze => current[i].is_none(),
        });
    if let Some(i) = missing {
        warnings.push(MotivationWarning::PropertyMissing {
            drive: drive.config.name.clone(),
            property: properties[i].clone(),
        });
        return None;
    }
    let input = EvaluationInput {
        properties: inputs.to_vec(),
        dt_s,
        time_s: now_s,
        time_since_success_s: now_s - drive.last_success_s,
        mu: drive.mu,
        threshold: drive.config.threshold,
    };
    let fail = |message: String| MotivationWarning::EvaluationFailed {
        drive: drive.config.name.clone(),
        expression: drive.expression.source().to_string(),
        message,
    };
    match drive.expression.evaluate(&input) {
        Ok(v) if v.is_finite() => Some(v),
        Ok(v) => {
            warnings.push(fail(format!("gave {v}")));
            None
        }
        Err(e) => {
            warnings.push(fail(e.to_string()));
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use eslas_msgs::builtin_interfaces::Time;
    use eslas_msgs::PerceptionTuple;

    fn perception(tick: u64, t_s: f64, tuples: &[(&str, &str, f64)]) -> Perception {
        Perception {
            stamp: Time::from_secs_f64(t_s),
            tick,
            tuples: tuples
                .iter()
                .map(|&(o, p, v)| PerceptionTuple::new(o, p, v))
                .collect(),
        }
    }

    fn config(properties: &[&str], drives: Vec<DriveConfig>) -> MotivationConfig {
        MotivationConfig {
            properties: properties.iter().map(|s| s.to_string()).collect(),
            drives,
        }
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-9
    }

    #[test]
    fn a_changed_threshold_changes_the_selected_drive() {
        // two constant drives: mu_a = 2, mu_b = 1.5; selection by max(0, mu - threshold)
        let mut core = MotivationCore::new(config(
            &[],
            vec![
                DriveConfig::rate("a", "0", 0.0, 2.0),
                DriveConfig::rate("b", "0", 0.0, 1.5),
            ],
        ))
        .unwrap();
        assert_eq!(core.process(&perception(0, 0.0, &[])).selected_name, "a");
        core.set_threshold("a", 1.9).unwrap();
        let m = core.process(&perception(1, 0.1, &[]));
        assert_eq!(
            (m.selected_name.as_str(), m.drives[0].threshold),
            ("b", 1.9)
        );
        assert_eq!(m.drives[0].mu, 2.0, "mu is kept");
        assert!(core
            .set_threshold("c", 1.0)
            .unwrap_err()
            .contains("no drive"));
        assert!(core.set_threshold("a", -1.0).is_err());
        assert!(core.set_threshold("a", f64::NAN).is_err());
    }

    #[test]
    fn rate_drive_integrates_hand_computed() {
        let mut core =
            MotivationCore::new(config(&[], vec![DriveConfig::rate("d", "0.5", 1.0, 2.0)]))
                .unwrap();
        let m0 = core.process(&perception(0, 10.0, &[]));
        assert_eq!(
            (
                m0.drives[0].mu,
                m0.drives[0].dmu_dt,
                m0.drives[0].reward_rate
            ),
            (2.0, 0.0, 0.0)
        );
        let m1 = core.process(&perception(1, 10.1, &[]));
        let d = &m1.drives[0];
        assert!(close(d.mu, 2.05), "{d:?}");
        assert_eq!((d.dmu_dt, d.reward_lump, d.reward_rate), (0.5, 0.0, -0.5));
        assert_eq!(d.threshold, 1.0);
        assert_eq!(m1.tick, 1);
        assert_eq!(m1.stamp, Time::from_secs_f64(10.1));
        assert!(close(m1.wellbeing, 2.05));
        assert_eq!((m1.selected, m1.selected_name.as_str()), (0, "d"));
    }

    #[test]
    fn rate_drive_is_clipped_at_zero_but_keeps_its_reward() {
        // mu >= 0 (Eq. 1); the reward is the excitation (the force on the drive).
        let mut core =
            MotivationCore::new(config(&[], vec![DriveConfig::rate("d", "-10", 0.0, 0.5)]))
                .unwrap();
        core.process(&perception(0, 0.0, &[]));
        let d = core.process(&perception(1, 0.1, &[])).drives[0].clone();
        assert_eq!(d.mu, 0.0);
        assert_eq!((d.dmu_dt, d.reward_lump, d.reward_rate), (-10.0, 10.0, 0.0));
    }

    #[test]
    fn level_drive_differentiates() {
        let mut core = MotivationCore::new(config(
            &["robot.base_distance"],
            vec![DriveConfig::level("home", "robot.base_distance", 1.0, 0.0)],
        ))
        .unwrap();
        let m = core.process(&perception(0, 0.0, &[("robot", "base_distance", 2.0)]));
        assert_eq!((m.drives[0].mu, m.drives[0].dmu_dt), (2.0, 0.0));
        let m = core.process(&perception(1, 0.5, &[("robot", "base_distance", 1.5)]));
        let d = &m.drives[0];
        assert_eq!(
            (d.mu, d.dmu_dt, d.reward_rate, d.reward_lump),
            (1.5, -1.0, 1.0, 0.0)
        );
        // a jump of 4 m in 0.5 s: d(mu)/dt = 8 > rho_theta = 5, a lump sum of -8
        let d = core
            .process(&perception(2, 1.0, &[("robot", "base_distance", 5.5)]))
            .drives[0]
            .clone();
        assert_eq!(
            (d.mu, d.dmu_dt, d.reward_lump, d.reward_rate),
            (5.5, 8.0, -8.0, 0.0)
        );
    }

    /// "deliver pucks" grows with the time since the last delivery; "stay near the base" is
    /// the distance to the base. Selection follows max(0, mu - mu_theta) and switches as the
    /// two priorities cross, both ways.
    #[test]
    fn two_competing_drives_switch_as_values_cross() {
        let deliver = DriveConfig::rate(
            "deliver_pucks",
            "if(robot.deliveries.delta > 0, -1000, 0.1)",
            0.5,
            0.0,
        );
        let home = DriveConfig::level("stay_near_base", "robot.base_distance", 1.0, 0.0);
        let mut core = MotivationCore::new(config(
            &["robot.deliveries", "robot.base_distance"],
            vec![deliver, home],
        ))
        .unwrap();
        let dt = 1.0;
        let mut selected = Vec::new();
        let mut deliveries = 0.0;
        for k in 0..40u64 {
            let t = k as f64 * dt;
            // The robot drives away from the base at 0.2 m/s until t = 20 s, then delivers and
            // comes back at 0.2 m/s.
            let base_distance = if t <= 20.0 {
                0.2 * t
            } else {
                (4.0 - 0.2 * (t - 20.0)).max(0.0)
            };
            if k == 21 {
                deliveries += 1.0;
            }
            let m = core.process(&perception(
                k,
                t,
                &[
                    ("robot", "deliveries", deliveries),
                    ("robot", "base_distance", base_distance),
                ],
            ));
            let p0 = (m.drives[0].mu - 0.5).max(0.0);
            let p1 = (m.drives[1].mu - 1.0).max(0.0);
            let expected = if p1 > p0 { 1 } else { 0 };
            assert_eq!(m.selected, expected, "tick {k}: priorities {p0} {p1}");
            assert_eq!(m.selected_name, m.drives[expected as usize].name);
            assert!(close(
                m.wellbeing,
                (m.drives[0].mu.powi(2) + m.drives[1].mu.powi(2)).sqrt()
            ));
            selected.push(m.selected);
        }
        // deliver: mu = 0.1 t, priority 0.1 t - 0.5; home: priority 0.2 t - 1 (t <= 20).
        // Both are 0 until t = 5, equal at t = 5 (tie -> deliver), home leads after.
        assert_eq!(&selected[..6], &[0, 0, 0, 0, 0, 0]);
        assert!(selected[6..=20].iter().all(|&s| s == 1), "{selected:?}");
        // Delivery at t = 21: deliver drops to 0; home keeps leading while away from base.
        assert_eq!(selected[21], 1);
        // Coming back: home's priority 3 - 0.2 (t - 20) falls, deliver's 0.1 (t - 21) - 0.5
        // rises; selection must switch back to deliver where they cross.
        // By hand: 3 - 0.2 (t - 20) = 0.1 (t - 21) - 0.5 at t = 32 (a tie, up to rounding).
        let back = selected[21..].iter().position(|&s| s == 0).map(|i| i + 21);
        assert!(matches!(back, Some(32 | 33)), "{selected:?}");
        assert!(
            selected[back.unwrap_or(0)..].iter().all(|&s| s == 0),
            "{selected:?}"
        );
    }

    #[test]
    fn ties_go_to_the_earlier_drive() {
        let a = DriveConfig::rate("a", "1", 0.0, 1.0);
        let b = DriveConfig::rate("b", "1", 0.0, 1.0);
        let mut core = MotivationCore::new(config(&[], vec![a, b])).unwrap();
        let m = core.process(&perception(0, 0.0, &[]));
        assert_eq!((m.selected, m.selected_name.as_str()), (0, "a"));
        assert!(close(m.wellbeing, 2f64.sqrt()));
    }

    #[test]
    fn hold_uses_the_last_value_with_zero_delta() {
        let d = DriveConfig::rate("d", "puck0.distance + puck0.distance.rate", 0.0, 0.0);
        let mut core = MotivationCore::new(config(&["puck0.distance"], vec![d])).unwrap();
        core.process(&perception(0, 0.0, &[("puck0", "distance", 1.0)]));
        let m = core.process(&perception(1, 1.0, &[("puck0", "distance", 2.0)]));
        assert_eq!(m.drives[0].dmu_dt, 3.0); // 2 + rate 1
                                             // out of sight: value 2 held, rate 0, no warning
        let m = core.process(&perception(2, 2.0, &[]));
        assert_eq!(m.drives[0].dmu_dt, 2.0);
        assert!(core.warnings().is_empty(), "{:?}", core.warnings());
        // back in sight after a gap: delta restarts at 0 (no spike)
        let m = core.process(&perception(3, 3.0, &[("puck0", "distance", 5.0)]));
        assert_eq!(m.drives[0].dmu_dt, 5.0);
        let m = core.process(&perception(4, 4.0, &[("puck0", "distance", 4.0)]));
        assert_eq!(m.drives[0].dmu_dt, 3.0);
    }

    #[test]
    fn never_perceived_property_freezes_the_drive() {
        let d = DriveConfig::rate("d", "puck0.distance", 0.0, 1.0);
        let mut core = MotivationCore::new(config(&["puck0.distance"], vec![d])).unwrap();
        core.process(&perception(0, 0.0, &[]));
        let m = core.process(&perception(1, 1.0, &[]));
        assert_eq!(
            (m.drives[0].mu, m.drives[0].dmu_dt, m.drives[0].reward_rate),
            (1.0, 0.0, 0.0)
        );
        assert_eq!(
            core.warnings(),
            &[MotivationWarning::PropertyMissing {
                drive: "d".into(),
                property: "puck0.distance".into()
            }]
        );
    }

    #[test]
    fn freeze_policy_stops_the_drive_while_out_of_sight() {
        let mut d = DriveConfig::rate("d", "puck0.distance", 0.0, 0.0);
        d.on_missing = MissingPolicy::Freeze;
        let mut core = MotivationCore::new(config(&["puck0.distance"], vec![d])).unwrap();
        core.process(&perception(0, 0.0, &[("puck0", "distance", 1.0)]));
        let m = core.process(&perception(1, 1.0, &[("puck0", "distance", 1.0)]));
        assert_eq!((m.drives[0].mu, m.drives[0].dmu_dt), (1.0, 1.0));
        let m = core.process(&perception(2, 2.0, &[("goal", "distance", 1.0)]));
        assert_eq!(
            (m.drives[0].mu, m.drives[0].dmu_dt, m.drives[0].reward_rate),
            (1.0, 0.0, 0.0)
        );
        assert_eq!(core.warnings().len(), 1);
    }

    #[test]
    fn seen_lets_an_expression_handle_absence_itself() {
        let d = DriveConfig::rate("d", "if(puck0.angle.seen, 0, 0.2)", 0.0, 0.0);
        let mut core = MotivationCore::new(config(&["puck0.angle"], vec![d])).unwrap();
        core.process(&perception(0, 0.0, &[]));
        assert_eq!(core.process(&perception(1, 1.0, &[])).drives[0].dmu_dt, 0.2);
        assert!(core.warnings().is_empty());
        assert_eq!(
            core.process(&perception(2, 2.0, &[("puck0", "angle", 0.1)]))
                .drives[0]
                .dmu_dt,
            0.0
        );
    }

    #[test]
    fn nan_values_are_ignored_without_panic() {
        let d = DriveConfig::rate("d", "puck0.distance.rate", 0.0, 0.0);
        let mut core = MotivationCore::new(config(&["puck0.distance"], vec![d])).unwrap();
        core.process(&perception(0, 0.0, &[("puck0", "distance", 1.0)]));
        let m = core.process(&perception(1, 1.0, &[("puck0", "distance", f64::NAN)]));
        assert_eq!(m.drives[0].dmu_dt, 0.0);
        assert!(m.drives[0].mu.is_finite() && m.wellbeing.is_finite());
        assert!(
            matches!(core.warnings(), [MotivationWarning::NonFiniteValue { object, .. }] if object == "puck0")
        );
        let m = core.process(&perception(
            2,
            2.0,
            &[
                ("puck0", "distance", f64::INFINITY),
                ("puck0", "distance", 0.5),
            ],
        ));
        // the infinite tuple is skipped, the finite duplicate read; after the gap delta is 0
        assert_eq!(m.drives[0].dmu_dt, 0.0);
        let m = core.process(&perception(3, 3.0, &[("puck0", "distance", 0.25)]));
        assert_eq!(m.drives[0].dmu_dt, -0.25);
    }

    #[test]
    fn non_finite_excitation_is_frozen_with_a_warning() {
        let d = DriveConfig::rate("d", "1 / puck0.distance", 0.0, 0.0);
        let mut core = MotivationCore::new(config(&["puck0.distance"], vec![d])).unwrap();
        core.process(&perception(0, 0.0, &[("puck0", "distance", 1.0)]));
        let m = core.process(&perception(1, 1.0, &[("puck0", "distance", 0.0)]));
        assert_eq!((m.drives[0].mu, m.drives[0].dmu_dt), (0.0, 0.0));
        assert!(
            matches!(core.warnings(), [MotivationWarning::EvaluationFailed { drive, .. }] if drive == "d")
        );
    }

    #[test]
    fn stamps_that_do_not_advance_or_go_back() {
        let d = DriveConfig::rate("d", "puck0.distance.delta * 10 + 1", 0.0, 0.0);
        let mut core = MotivationCore::new(config(&["puck0.distance"], vec![d])).unwrap();
        core.process(&perception(0, 5.0, &[("puck0", "distance", 1.0)]));
        // same stamp: nothing changes, the pending delta is not consumed
        let m = core.process(&perception(1, 5.0, &[("puck0", "distance", 3.0)]));
        assert_eq!((m.drives[0].mu, m.drives[0].dmu_dt), (0.0, 0.0));
        assert!(matches!(
            core.warnings(),
            [MotivationWarning::StampNotAdvancing { .. }]
        ));
        let m = core.process(&perception(2, 6.0, &[("puck0", "distance", 1.5)]));
        assert_eq!((m.drives[0].mu, m.drives[0].dmu_dt), (6.0, 6.0));
        // back in time: re-baseline, rewards 0, mu kept
        let m = core.process(&perception(3, 1.0, &[("puck0", "distance", 9.0)]));
        assert_eq!((m.drives[0].mu, m.drives[0].dmu_dt), (6.0, 0.0));
        assert!(matches!(
            core.warnings(),
            [MotivationWarning::TimeWentBackwards { .. }]
        ));
        let m = core.process(&perception(4, 2.0, &[("puck0", "distance", 9.0)]));
        assert_eq!((m.drives[0].mu, m.drives[0].dmu_dt), (7.0, 1.0));
    }

    #[test]
    fn time_since_success_counts_from_the_last_positive_lump_sum() {
        // mu rises with the time since success; a delivery (lump sum) restarts the clock.
        let d = DriveConfig::rate(
            "d",
            "if(robot.deliveries.delta > 0, -100, 0.01 * time_since_success_s)",
            0.0,
            0.0,
        );
        let mut core = MotivationCore::new(config(&["robot.deliveries"], vec![d])).unwrap();
        core.process(&perception(0, 100.0, &[("robot", "deliveries", 0.0)]));
        assert_eq!(
            core.process(&perception(1, 101.0, &[("robot", "deliveries", 0.0)]))
                .drives[0]
                .dmu_dt,
            0.01
        );
        assert!(close(
            core.process(&perception(2, 103.0, &[("robot", "deliveries", 0.0)]))
                .drives[0]
                .dmu_dt,
            0.03
        ));
        let m = core.process(&perception(3, 104.0, &[("robot", "deliveries", 1.0)]));
        assert_eq!(m.drives[0].reward_lump, 100.0);
        assert!(close(
            core.process(&perception(4, 106.0, &[("robot", "deliveries", 1.0)]))
                .drives[0]
                .dmu_dt,
            0.02
        ));
    }

    #[test]
    fn own_mu_can_decay() {
        let d = DriveConfig::rate("d", "-0.5 * mu", 0.0, 4.0);
        let mut core = MotivationCore::new(config(&[], vec![d])).unwrap();
        core.process(&perception(0, 0.0, &[]));
        let m = core.process(&perception(1, 1.0, &[]));
        assert_eq!((m.drives[0].mu, m.drives[0].dmu_dt), (2.0, -2.0));
        core.reset();
        assert_eq!(core.mu(), vec![4.0]);
    }

    #[test]
    fn deterministic() {
        let run = || {
            let mut core = MotivationCore::new(crate::config::tests::ctf_test_config()).unwrap();
            (0..50u64)
                .map(|k| {
                    let t = k as f64 * 0.05;
                    core.process(&perception(
                        k,
                        t,
                        &[
                            ("puck0", "angle", (k as f64 * 0.1).sin()),
                            ("puck0", "goal_distance", 3.0 - t * 0.3),
                        ],
                    ))
                })
                .collect::<Vec<_>>()
        };
        assert_eq!(run(), run());
    }
}
