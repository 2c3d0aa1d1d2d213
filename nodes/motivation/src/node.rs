//! The motivation layer as a ROS 2 node (feature `node`): [`MotivationNode`], driven by
//! [`eslas_runtime::layer_node`]. The binary `eslas_motivation` runs it.

use eslas_msgs::{Motivation, Perception};
use eslas_runtime::layer_node::{publish_or_log, Inputs, LayerNode, Pacing, Route, Warnings};
use eslas_runtime::{
    ros_info, LogLevel, Node, NodeError, ParamChange, ParamSpec, ParamValue, Publisher, Qos, Range,
    TickSet,
};

use crate::config::MotivationConfig;
use crate::core::{MotivationCore, MotivationWarning};
use crate::driver::config_from_parameters;

/// The motivation node: a [`MotivationCore`] answering every perception (lockstep: each
/// tick once, in order) with a motivation.
#[derive(Debug)]
pub struct MotivationNode {
    core: MotivationCore,
}

impl LayerNode for MotivationNode {
    const NAME: &'static str = "eslas_motivation";
    const JOIN_KINDS: &'static [&'static str] = &["perception"];
    type Config = MotivationConfig;
    type Input = Perception;
    type Step = Perception;
    type Output = Motivation;
    type Publishers = Publisher<Motivation>;

    /// The drive configuration ([`config_from_parameters`]); a bad one refuses to start.
    fn load_config(node: &Node) -> Result<MotivationConfig, String> {
        config_from_parameters(node.params()).map_err(|e| e.to_string())
    }

    fn config_sources() -> Vec<&'static str> {
        vec![include_str!("config.rs")]
    }

    /// Every drive's threshold mu_theta (`drive.<name>.threshold`) is settable: a changed
    /// drive changes which strategy the layers above follow, without relearning (III-A).
    fn settable_params(&self) -> Vec<ParamSpec> {
        self.core
            .config()
            .drives
            .iter()
            .map(|d| {
                ParamSpec::settable(
                    &format!("drive.{}.threshold", d.name),
                    ParamValue::Double(d.threshold),
                    &format!(
                        "mu_theta of drive '{}' (Eq. 1, Fig. 3): the drive is satisfied when mu < threshold; drive units, >= 0; settable at run time (takes effect at the next tick, nothing is relearned)",
                        d.name
                    ),
                )
                .with_range(Range::floating(0.0, f64::MAX))
            })
            .collect()
    }

    fn set_param(&mut self, change: &ParamChange) -> Result<(), String> {
        let drive = change
            .name
            .strip_prefix("drive.")
            .and_then(|n| n.strip_suffix(".threshold"));
        match (drive, &change.value) {
            (Some(drive), ParamValue::Double(t)) => self.core.set_threshold(drive, *t),
            _ => Err(format!("'{}' is not settable", change.name)),
        }
    }

    fn new(config: MotivationConfig, _pacing: Pacing, _node: &Node) -> Result<Self, String> {
        let core = MotivationCore::new(config).map_err(|e| e.to_string())?;
        Ok(Self { core })
    }

    /// `perception` in, `motivation` out (always [`Qos::Lockstep`]: reliable,
    /// transient-local, so it matches volatile and transient-local readers).
    fn connect(
        &self,
        node: &Node,
        inputs: &mut Inputs<Perception>,
    ) -> Result<Publisher<Motivation>, NodeError> {
        let sub = inputs.tick_topic::<Perception>(node, "perception", |p| p)?;
        let publ = node.publisher::<Motivation>("motivation", Qos::Lockstep)?;
        let drives: Vec<&str> = self
            .core
            .config()
            .drives
            .iter()
            .map(|d| d.name.as_str())
            .collect();
        ros_info!(
            node,
            "{} mode: {sub} (QoS {}) -> {} (QoS lockstep); drives: {}",
            inputs.pacing().name(),
            inputs.pacing().input_qos().name(),
            publ.topic(),
            drives.join(", ")
        );
        Ok(publ)
    }

    /// Lockstep: a tick is its perception; free-running: every perception is a step.
    fn route(&mut self, p: Perception, pacing: Pacing) -> Route<Perception, Perception> {
        match pacing {
            Pacing::Lockstep => Route::Join {
                kind: 0,
                tick: p.tick,
                msg: p,
            },
            Pacing::FreeRunning => Route::Step(p),
        }
    }

    fn join_rule(_tick: u64, slots: &[Option<Perception>]) -> bool {
        slots[0].is_some()
    }

    fn assemble(&mut self, mut set: TickSet<Perception>) -> Option<Perception> {
        set.take(0)
    }

    /// [`MotivationCore::process`]; its warnings by kind (out-of-sight properties at debug
    /// level).
    fn step(&mut self, p: Perception, _node: &Node, warnings: &mut Warnings) -> Motivation {
        let m = self.core.process(&p);
        for w in self.core.warnings() {
            let level = match w {
                MotivationWarning::PropertyMissing { .. } => LogLevel::Debug,
                _ => LogLevel::Warn,
            };
            warnings.report(&warning_kind(w), level, &w.to_string());
        }
        m
    }

    async fn publish(&self, m: Motivation, publ: &Publisher<Motivation>, node: &Node) {
        let tick = m.tick;
        publish_or_log(node, publ, m, tick).await;
    }
}

/// The kind of a warning, for counting.
fn warning_kind(w: &MotivationWarning) -> String {
    match w {
        MotivationWarning::NonFiniteValue {
            object, property, ..
        } => format!("nan {object}.{property}"),
        MotivationWarning::StampNotAdvancing { .. } => "stamp".to_string(),
        MotivationWarning::TimeWentBackwards { .. } => "back".to_string(),
        MotivationWarning::PropertyMissing { drive, property } => {
            format!("missing {drive} {property}")
        }
        MotivationWarning::EvaluationFailed { drive, .. } => format!("eval {drive}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use eslas_msgs::builtin_interfaces::Time;
    use eslas_msgs::PerceptionTuple;
    use eslas_runtime::layer_node::Dispatch;
    use eslas_runtime::Logger;

    fn p(tick: u64) -> Perception {
        Perception {
            stamp: Time::from_secs_f64(1.0 + tick as f64 * 0.1),
            tick,
            tuples: vec![PerceptionTuple::new("puck0", "angle", 2.0)],
        }
    }

    /// The ticks of the perceptions the driver hands to the core, one message at a time.
    fn stepped(pacing: Pacing, ticks: &[u64]) -> Vec<Option<u64>> {
        let mut node = MotivationNode {
            core: MotivationCore::new(crate::config::tests::ctf_test_config()).unwrap(),
        };
        let mut d = Dispatch::<MotivationNode>::new(pacing);
        let mut w = Warnings::new(Logger::stderr("test", LogLevel::Error));
        ticks
            .iter()
            .map(|t| {
                let s = d
                    .receive(&mut node, p(*t), &mut w)
                    .or_else(|| d.next_ready(&mut node, &w));
                assert!(d.next_ready(&mut node, &w).is_none());
                s.map(|s| s.tick)
            })
            .collect()
    }

    #[test]
    fn lockstep_answers_each_tick_once_in_order() {
        // Duplicates and answered ticks are dropped; tick 3 before tick 2 is beyond the
        // window of one tick (dropped), so tick 2 is still answered when it comes.
        assert_eq!(
            stepped(Pacing::Lockstep, &[0, 1, 1, 0, 3, 2]),
            [Some(0), Some(1), None, None, None, Some(2)]
        );
    }

    #[test]
    fn lockstep_hands_the_core_the_perceptions_unchanged() {
        let mut node = MotivationNode {
            core: MotivationCore::new(crate::config::tests::ctf_test_config()).unwrap(),
        };
        let mut core = MotivationCore::new(crate::config::tests::ctf_test_config()).unwrap();
        let mut d = Dispatch::<MotivationNode>::new(Pacing::Lockstep);
        let mut w = Warnings::new(Logger::stderr("test", LogLevel::Error));
        for tick in 0..20 {
            assert!(d.receive(&mut node, p(tick), &mut w).is_none());
            let step = d.next_ready(&mut node, &w).unwrap();
            assert_eq!(step, p(tick));
            assert_eq!(node.core.process(&step), core.process(&p(tick)));
        }
    }

    #[test]
    fn free_running_processes_everything() {
        assert_eq!(
            stepped(Pacing::FreeRunning, &[0, 1, 1, 0, 2]),
            [Some(0), Some(1), Some(1), Some(0), Some(2)]
        );
    }
}
