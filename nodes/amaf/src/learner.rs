//! The learning modules' pass (paper IV-H): every `learning.interval_ticks` the ACTION
//! MANAGER reads the CENTRAL LOG, and on the schedule [`AmafConfig::learn_interval_at`]
//! the PREDICTION MODEL MANAGER and BEHAVIOR MODEL MANAGER fit their models before it.
//! Inline in lockstep mode (deterministic); in free-running mode the fits run on a worker
//! thread over the log's transitions and decisions, and their models are adopted at the
//! first tick after the worker is done.

use crate::behavior::BehaviorModelManager;
use crate::config::AmafConfig;
use crate::core::{Knowledge, Warnings};
use crate::log::CentralLog;
use crate::prediction::PredictionModelManager;

/// What a background learning pass fits (the expensive part of IV-H's learning modules).
struct LearnedModels {
    prediction: PredictionModelManager,
    behavior: BehaviorModelManager,
    /// The log's transitions and decisions the pass read (moved to the worker, handed back).
    log: CentralLog,
}

/// A learning pass running on a worker thread over a snapshot of the CENTRAL LOG.
struct BackgroundPass {
    handle: std::thread::JoinHandle<Option<LearnedModels>>,
}

/// Which fits a learning pass runs before the ACTION MANAGER.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Fits {
    /// Whether the model managers fit at all.
    pub fit: bool,
    /// Every prediction model (else the best of each property:
    /// `PredictionModelManager::learn_with`).
    pub full: bool,
}

impl Fits {
    /// The fits due at AMAF's age `age_ticks` (after the tick), None when no pass is due.
    pub fn due(age_ticks: u64, cfg: &AmafConfig) -> Option<Self> {
        if !age_ticks.is_multiple_of(cfg.learning.interval_ticks.max(1)) {
            return None;
        }
        let interval = cfg.learn_interval_at(age_ticks);
        Some(Self {
            fit: age_ticks.is_multiple_of(interval),
            full: age_ticks.is_multiple_of(interval.saturating_mul(cfg.learning.full_fit_every)),
        })
    }
}

/// The learning modules' scheduler: where the pass runs and the pass in flight.
pub(crate) struct Learner {
    /// Whether the fits run on a worker thread.
    background: bool,
    pass: Option<BackgroundPass>,
    passes_adopted: u64,
    /// Holds the worker before its fit until the test sends (tests only).
    #[cfg(test)]
    pub(crate) gate: Option<std::sync::mpsc::Receiver<()>>,
}

impl Learner {
    /// A learner running its fits on a worker thread if `background`.
    pub fn new(background: bool) -> Self {
        Self {
            background,
            pass: None,
            passes_adopted: 0,
            #[cfg(test)]
            gate: None,
        }
    }

    /// Whether the fits run on a worker thread.
    #[cfg(test)]
    pub fn background(&self) -> bool {
        self.background
    }

    /// Whether a background pass is running.
    pub fn in_flight(&self) -> bool {
        self.pass.is_some()
    }

    /// Background passes whose models were adopted.
    pub fn passes_adopted(&self) -> u64 {
        self.passes_adopted
    }

    /// Chooses where the fits run; turning the worker off waits for its pass.
    pub fn set_background(&mut self, on: bool, k: &mut Knowledge, warnings: &mut Warnings) {
        if !on {
            self.wait(k, warnings);
        }
        self.background = on;
    }

    /// Drops a running pass's models (after waiting for it): the knowledge was replaced.
    pub fn discard(&mut self) {
        if let Some(pass) = self.pass.take() {
            let _ = pass.handle.join();
        }
    }

    /// Waits for a running background pass and adopts its models. Returns whether there
    /// was one.
    pub fn wait(&mut self, k: &mut Knowledge, warnings: &mut Warnings) -> bool {
        match self.pass.take() {
            Some(pass) => {
                self.adopt(pass, k, warnings);
                true
            }
            None => false,
        }
    }

    /// Adopts the models of a finished background pass (non-blocking).
    pub fn poll(&mut self, k: &mut Knowledge, warnings: &mut Warnings) {
        if self.pass.as_ref().is_some_and(|p| p.handle.is_finished()) {
            if let Some(pass) = self.pass.take() {
                self.adopt(pass, k, warnings);
            }
        }
    }

    fn adopt(&mut self, pass: BackgroundPass, k: &mut Knowledge, warnings: &mut Warnings) {
        match pass.handle.join() {
            Ok(None) => warnings.push("learning pass: the worker got no log; models kept".into()),
            Ok(Some(m)) => {
                k.prediction = m.prediction;
                k.behavior = m.behavior;
                // the log again: what the pass read, then what was logged meanwhile
                let mut log = m.log;
                for t in k.log.transitions.drain(..) {
                    log.push_transition(t);
                }
                for d in k.log.decisions.drain(..) {
                    log.push_decision(d);
                }
                k.log.transitions = log.transitions;
                k.log.decisions = log.decisions;
                for (module, ranking) in log.rankings {
                    k.log.rankings.insert(module, ranking);
                }
                self.passes_adopted += 1;
            }
            Err(_) => warnings.push(
                "learning pass: the worker thread panicked; models kept, older log entries lost"
                    .into(),
            ),
        }
    }

    /// The learning phase of a tick: AMAF's age advances, and the pass due at it (if any)
    /// runs, inline or with its fits on the worker. Returns whether the ACTION MANAGER
    /// changed the catalog (its version is bumped).
    pub fn tick(&mut self, k: &mut Knowledge, cfg: &AmafConfig, warnings: &mut Warnings) -> bool {
        k.age_ticks += 1;
        match Fits::due(k.age_ticks, cfg) {
            Some(fits) if self.background => self.pass_in_background(fits, k, cfg, warnings),
            Some(fits) => pass_inline(fits, k, cfg),
            None => false,
        }
    }

    /// Starts a background pass over a snapshot of the log if `fits.fit`; the ACTION
    /// MANAGER runs inline (cheap), before it. A pass is not started while the previous
    /// one is still running.
    fn pass_in_background(
        &mut self,
        fits: Fits,
        k: &mut Knowledge,
        cfg: &AmafConfig,
        warnings: &mut Warnings,
    ) -> bool {
        let changed = manage_actions(k, cfg);
        if !fits.fit || self.pass.is_some() {
            return changed;
        }
        // The worker takes the log's transitions and decisions (moved, not copied: the tick
        // stays short); the performing modules never read them, and the ones logged during
        // the pass are appended when it is adopted.
        let mut log = CentralLog::new(k.log.transition_window, k.log.decision_window);
        log.transitions = std::mem::take(&mut k.log.transitions);
        log.decisions = std::mem::take(&mut k.log.decisions);
        let work = LearnedModels {
            prediction: k.prediction.clone(),
            behavior: k.behavior.clone(),
            log,
        };
        // handed over through a slot, so that a failed spawn gives the log back
        let slot = std::sync::Arc::new(std::sync::Mutex::new(Some(work)));
        let theirs = std::sync::Arc::clone(&slot);
        let registry = k.registry.clone();
        let cfg_worker = cfg.clone();
        let full = fits.full;
        #[cfg(test)]
        let gate = self.gate.take();
        let spawned = std::thread::Builder::new()
            .name("amaf-learning".into())
            .spawn(move || {
                #[cfg(test)]
                if let Some(g) = gate {
                    let _ = g.recv();
                }
                let taken = theirs.lock().ok().and_then(|mut w| w.take());
                taken.map(|mut w| {
                    w.prediction
                        .learn_with(&mut w.log, &registry, &cfg_worker, &|_| true, full);
                    w.behavior.learn(&mut w.log, &cfg_worker);
                    w
                })
            });
        match spawned {
            Ok(handle) => self.pass = Some(BackgroundPass { handle }),
            Err(e) => {
                warnings.push(format!(
                    "learning pass: no worker thread ({e}); learning inline"
                ));
                if let Some(w) = slot.lock().ok().and_then(|mut w| w.take()) {
                    k.log.transitions = w.log.transitions;
                    k.log.decisions = w.log.decisions;
                }
                fit_models(full, k, cfg);
            }
        }
        changed
    }
}

/// A learning pass inline: the PREDICTION and BEHAVIOR MODEL MANAGERs' fits (if
/// `fits.fit`), then the ACTION MANAGER. Returns whether the catalog changed.
pub(crate) fn pass_inline(fits: Fits, k: &mut Knowledge, cfg: &AmafConfig) -> bool {
    k.actions.create_basic(cfg, &k.registry);
    if fits.fit {
        fit_models(fits.full, k, cfg);
    }
    learn_actions(k, cfg)
}

/// The ACTION MANAGER's part of a pass: creates the basic actions of new properties and
/// scores the actions (maturity). Returns whether the catalog changed.
fn manage_actions(k: &mut Knowledge, cfg: &AmafConfig) -> bool {
    k.actions.create_basic(cfg, &k.registry);
    learn_actions(k, cfg)
}

fn learn_actions(k: &mut Knowledge, cfg: &AmafConfig) -> bool {
    let changed = k.actions.learn(&mut k.log, cfg);
    if changed {
        k.catalog_version = k.catalog_version.max(1) + 1;
    }
    changed
}

/// The PREDICTION and BEHAVIOR MODEL MANAGERs' fits, inline (every prediction model if
/// `full`, else the best of each property: `PredictionModelManager::learn_with`).
fn fit_models(full: bool, k: &mut Knowledge, cfg: &AmafConfig) {
    k.prediction
        .learn_with(&mut k.log, &k.registry, cfg, &|_| true, full);
    k.behavior.learn(&mut k.log, cfg);
}

#[cfg(test)]
mod tests {
    use crate::core::testing::{config, run};
    use crate::core::AmafCore;

    #[test]
    fn lockstep_learns_inline_free_running_on_a_worker() {
        assert!(!AmafCore::new(config(true))
            .unwrap()
            .learner_mut()
            .background());
        assert!(AmafCore::new(config(false))
            .unwrap()
            .learner_mut()
            .background());
    }

    /// The free-running core keeps answering ticks while its learning pass runs on the
    /// worker (held there by a gate until the test opens it), then adopts exactly the models
    /// an inline pass fits on the same log.
    #[test]
    fn background_learning_keeps_ticking_and_adopts_the_inline_result() {
        let mut inline = AmafCore::new(config(false)).unwrap();
        inline.set_background_learning(false);
        let mut bg = AmafCore::new(config(false)).unwrap();
        let (open, gate) = std::sync::mpsc::channel();
        bg.learner_mut().gate = Some(gate);
        let (mut xa, mut xb) = (0.5, 0.5);
        // exploration only (`exploration.duration_ticks` not reached): both cores see the same log
        let ea = run(&mut inline, &mut xa, 0, 250);
        let eb = run(&mut bg, &mut xb, 0, 250);
        assert_eq!(ea, eb);
        assert!(
            !inline.knowledge().prediction.is_empty(),
            "inline pass fitted"
        );
        assert!(bg.learning_in_flight(), "the pass runs on the worker");
        assert!(bg.knowledge().prediction.is_empty(), "not adopted yet");
        // 100 more ticks while the worker is held at the gate: every tick is answered
        let more = run(&mut bg, &mut xb, 250, 100);
        assert_eq!(more.len(), 100);
        assert!(bg.learning_in_flight());
        assert_eq!(bg.learning_passes_adopted(), 0);
        open.send(()).unwrap();
        assert!(bg.wait_learning());
        assert_eq!(bg.learning_passes_adopted(), 1);
        assert!(!bg.learning_in_flight());
        assert_eq!(
            bg.knowledge().prediction,
            inline.knowledge().prediction,
            "the worker fitted on the snapshot of tick 250"
        );
        assert_eq!(bg.knowledge().behavior, inline.knowledge().behavior);
        assert_eq!(
            bg.knowledge().log.rankings.get("prediction_models"),
            inline.knowledge().log.rankings.get("prediction_models")
        );
        // the next pass starts at tick 500 (age 500); waiting for it keeps the test free of
        // timing (a later tick would adopt it as soon as the worker is done)
        run(&mut bg, &mut xb, 350, 150);
        bg.wait_learning();
        assert_eq!(bg.learning_passes_adopted(), 2);
        assert!(bg.knowledge().prediction != inline.knowledge().prediction);
    }
}
