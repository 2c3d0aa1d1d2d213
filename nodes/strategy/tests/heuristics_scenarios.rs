//! Each state-space heuristic on a world made to need it, driven through StrategyCore
//! (messages in, messages out): an aliased region is split by the transition heuristic,
//! a region with mixed failures by the failure heuristic, a reward-variance switch by the
//! reward heuristic; chain and sibling merges happen where Eq. (22), (23) say.
mod common;
use common::*;
use eslas_msgs::{SkillCatalog, SkillStatus};
use eslas_strategy::{Adaptation, AdaptationEvent, StrategyConfig, StrategyCore, StrategyInput};

/// A scripted world: `next(x, skill, tick) -> (x', duration, lump, rate, status)`.
struct Sim {
    x: f64,
    t: f64,
    lump: f64,
    rate: f64,
    k: u64,
    status: Option<SkillStatus>,
    cmd: Option<eslas_msgs::SkillCommand>,
}

impl Sim {
    fn new(x: f64) -> Self {
        Self {
            x,
            t: 1.0,
            lump: 0.0,
            rate: 0.0,
            k: 0,
            status: None,
            cmd: None,
        }
    }

    fn run(
        &mut self,
        core: &mut StrategyCore,
        ticks: usize,
        cat: &SkillCatalog,
        mut next: impl FnMut(f64, &str, u64) -> (f64, f64, f64, f64, u8),
    ) -> Vec<AdaptationEvent> {
        let mut seen = Vec::new();
        for _ in 0..ticks {
            let k = self.k;
            let inp = StrategyInput {
                perception: perception(k, self.t, self.x, 0.5),
                motivation: motivation(k, self.t, self.lump, self.rate),
                status: self.status.clone(),
                catalog: (k == 0).then(|| cat.clone()),
            };
            let out = core.process(&inp);
            assert!(out.warnings.is_empty(), "{:?}", out.warnings);
            seen.extend(out.adaptations.into_iter().map(|(_, e)| e));
            if let Some(c) = out.command {
                self.cmd = Some(c);
            }
            let c = self.cmd.clone().unwrap();
            let (nx, d, l, r, st) = next(self.x, &c.skill_id, k);
            self.x = nx;
            self.t += d;
            self.lump = l;
            self.rate = r;
            self.k += 1;
            self.status = Some(SkillStatus {
                command_id: c.command_id,
                skill_id: c.skill_id.clone(),
                status: st,
                tick: k,
                ..Default::default()
            });
        }
        seen
    }
}

fn drive(
    core: &mut StrategyCore,
    ticks: usize,
    x0: f64,
    cat: SkillCatalog,
    next: impl FnMut(f64, &str, u64) -> (f64, f64, f64, f64, u8),
) -> Vec<Adaptation> {
    Sim::new(x0)
        .run(core, ticks, &cat, next)
        .into_iter()
        .map(|e| e.kind)
        .collect()
}

fn one_skill() -> SkillCatalog {
    SkillCatalog {
        version: 1,
        skills: vec![skill("go")],
        ..Default::default()
    }
}

/// Only the skill, no optimism for train (so the scenario is about one action). The
/// scripted skill ends at every step, so the guard against instant options
/// (`instant_success_s`) is off: it would hand every other decision to `train`.
fn cfg() -> StrategyConfig {
    StrategyConfig {
        optimism: eslas_strategy::Optimism {
            visits: 1,
            train_visits: 1,
            ..eslas_strategy::Optimism::default()
        },
        instant_success_s: None,
        ..config()
    }
}

#[test]
fn reward_heuristic_splits_at_a_variance_switch() {
    // x walks 0 -> 10 in 0.25 m steps and wraps; rate constant for x < 5, noisy above.
    let mut core = StrategyCore::new(cfg()).unwrap();
    let mut n = 0u64;
    let seen = drive(&mut core, 300, 0.0, one_skill(), |x, _, _| {
        n += 1;
        let nx = if x + 0.25 >= 10.0 { 0.0 } else { x + 0.25 };
        let rate = if x < 5.0 {
            -0.01
        } else if n.is_multiple_of(2) {
            0.3
        } else {
            -0.3
        };
        (nx, 0.5, 0.0, rate, SkillStatus::SUCCESS)
    });
    assert!(seen.contains(&Adaptation::RewardSplit), "{seen:?}");
    let st = core.strategy(DRIVE).unwrap();
    // the first reward split separates x < 5 from x >= 5
    let a = st.lookup(&[0.2, 0.05]);
    let b = st.lookup(&[0.8, 0.05]);
    assert_ne!(a, b, "x = 2 and x = 8 are in different regions");
}

#[test]
fn no_reward_split_without_a_switch() {
    let mut core = StrategyCore::new(cfg()).unwrap();
    let seen = drive(&mut core, 300, 0.0, one_skill(), |x, _, _| {
        let nx = if x + 0.25 >= 10.0 { 0.0 } else { x + 0.25 };
        (nx, 0.5, 0.0, -0.01, SkillStatus::SUCCESS)
    });
    assert!(seen.is_empty(), "{seen:?}");
    assert_eq!(core.strategy(DRIVE).unwrap().regions().region_count(), 1);
}

#[test]
fn failure_heuristic_splits_mixed_failures() {
    // The skill fails for x < 5 and succeeds above; x jumps around at random.
    let mut core = StrategyCore::new(cfg()).unwrap();
    let mut rng = 12345u64;
    let seen = drive(&mut core, 200, 3.0, one_skill(), |x, _, _| {
        rng = rng
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let nx = (rng >> 11) as f64 / (1u64 << 53) as f64 * 10.0;
        let st = if x < 5.0 {
            SkillStatus::FAILURE
        } else {
            SkillStatus::SUCCESS
        };
        (nx, 1.0, 0.0, -0.01, st)
    });
    assert!(seen.contains(&Adaptation::FailureSplit), "{seen:?}");
    let st = core.strategy(DRIVE).unwrap();
    // after the split the failure rates are homogeneous per region
    let a = st.lookup(&[0.2, 0.05]);
    let b = st.lookup(&[0.8, 0.05]);
    assert_ne!(a, b);
    let go = 1;
    let fa = st.model().sa(a, go).and_then(|s| s.failure_rate()).unwrap();
    let fb = st.model().sa(b, go).and_then(|s| s.failure_rate()).unwrap();
    assert!(fa > 0.9 && fb < 0.1, "{fa} {fb}");
}

#[test]
fn transition_heuristic_splits_an_aliased_region() {
    // Phase 1 (80 ticks): the reward-switch walk of the reward test makes two regions,
    // L (x < 5) and R (x >= 5). Phase 2: L is aliased: from A = [0, 2.5) "go" earns +100
    // and jumps into R, from B = [2.5, 5) it costs -100 and lands in L again; from R it
    // lands in L. Rates in L are constant, failures never happen: only the transition
    // heuristic (Q(L, go, R) >> Q(L, go, L)) can separate A from B.
    let mut core = StrategyCore::new(StrategyConfig {
        transition_min_visits: 10,
        ..cfg()
    })
    .unwrap();
    let mut rng = 99u64;
    let mut n = 0u64;
    let seen = drive(&mut core, 600, 0.0, one_skill(), |x, _, k| {
        n += 1;
        rng = rng
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let u = (rng >> 11) as f64 / (1u64 << 53) as f64;
        let noisy = if n.is_multiple_of(2) { 0.3 } else { -0.3 };
        if k < 80 {
            let nx = if x + 0.25 >= 10.0 { 0.0 } else { x + 0.25 };
            return (
                nx,
                0.5,
                0.0,
                if x < 5.0 { -0.01 } else { noisy },
                SkillStatus::SUCCESS,
            );
        }
        if x < 2.5 {
            (5.0 + 5.0 * u, 1.0, 100.0, -0.01, SkillStatus::SUCCESS)
        } else if x < 5.0 {
            (5.0 * u, 1.0, -100.0, -0.01, SkillStatus::SUCCESS)
        } else {
            (5.0 * u, 1.0, 0.0, noisy, SkillStatus::SUCCESS)
        }
    });
    assert!(seen.contains(&Adaptation::TransitionSplit), "{seen:?}");
    let st = core.strategy(DRIVE).unwrap();
    assert_ne!(
        st.lookup(&[0.1, 0.05]),
        st.lookup(&[0.4, 0.05]),
        "A and B are separated"
    );
}

/// Phase 1 walk over [0, 15) in 0.25 m steps with rates -0.01 (A = [0, 5)), noisy
/// (B = [5, 10)) and +0.05 (C = [10, 15)): the reward heuristic makes the three regions.
fn three_zone_phase1(x: f64, n: u64) -> (f64, f64, f64, f64, u8) {
    let nx = if x + 0.25 >= 15.0 { 0.0 } else { x + 0.25 };
    let rate = if x < 5.0 {
        -0.01
    } else if x < 10.0 {
        if n.is_multiple_of(2) {
            0.3
        } else {
            -0.3
        }
    } else {
        0.05
    };
    (nx, 0.5, 0.0, rate, SkillStatus::SUCCESS)
}

/// Run until A, B and C are three different regions; their ids.
fn until_three_zones(
    core: &mut StrategyCore,
    sim: &mut Sim,
    cat: &SkillCatalog,
    mut next: impl FnMut(f64, &str, u64) -> (f64, f64, f64, f64, u8),
) -> [u32; 3] {
    for _ in 0..300 {
        let e = sim.run(core, 1, cat, &mut next);
        assert!(e.iter().all(|e| e.kind == Adaptation::RewardSplit), "{e:?}");
        let z = zones(core);
        if z[0] != z[1] && z[1] != z[2] && z[0] != z[2] {
            return z;
        }
    }
    panic!("no three zones: {:?}", zones(core));
}

fn zones(core: &StrategyCore) -> [u32; 3] {
    let st = core.strategy(DRIVE).unwrap();
    [
        st.lookup(&[0.25, 0.05]),
        st.lookup(&[0.75, 0.05]),
        st.lookup(&[1.25, 0.05]),
    ]
}

/// A core on [`cfg`] with the merges' value guard off (tolerance 1), for the tests of
/// Eq. (22) and Eq. (23) themselves.
fn without_value_guard() -> StrategyCore {
    StrategyCore::new(StrategyConfig {
        merge: eslas_strategy::config::Merge {
            value_tolerance: 1.0,
            ..Default::default()
        },
        ..cfg()
    })
    .unwrap()
}

#[test]
fn chain_merge_where_eq22_holds() {
    // The walk A -go-> B -go-> C -go-> A goes on with the same rates after phase 1.
    // Eq. (22) holds for (A, B): succ(A) = B, succ(B) = C, same action, C distinct; it
    // does not hold for (B, C) (succ(C) = A is not distinct from... it is, but then A, B, C
    // all qualify in turn): the first merge must be a chain merge of two consecutive zones.
    // The value guard is off (tolerance 1): this tests Eq. (22) itself.
    let mut core = without_value_guard();
    let mut sim = Sim::new(0.0);
    let mut n = 0u64;
    let cat = one_skill();
    let mut walk = |x: f64, _: &str, _: u64| {
        n += 1;
        three_zone_phase1(x, n)
    };
    let z = until_three_zones(&mut core, &mut sim, &cat, &mut walk);
    let mut e2 = Vec::new();
    for _ in 0..400 {
        e2.extend(sim.run(&mut core, 1, &cat, &mut walk));
        if e2.iter().any(|e| e.kind != Adaptation::RewardSplit) {
            break;
        }
    }
    let first = e2
        .iter()
        .find(|e| e.kind != Adaptation::RewardSplit)
        .expect("a merge");
    assert_eq!(first.kind, Adaptation::ChainMerge, "{e2:?}");
    let pair = [first.region, first.other];
    let consecutive = [(z[0], z[1]), (z[1], z[2]), (z[2], z[0])];
    assert!(
        consecutive.iter().any(|(a, b)| pair == [*a, *b]),
        "merged {pair:?}, zones {z:?}"
    );
}

#[test]
fn sibling_merge_where_eq23_holds() {
    // Phase 2: from A and from B "go" jumps into C; from C it jumps into A or B, with
    // the zones' rates unchanged. Eq. (23) holds for (A, B): succ(A) = succ(B) = C with
    // the same action; Eq. (22) does not (succ(C) is not deterministic).
    let mut core = without_value_guard();
    let mut sim = Sim::new(0.0);
    let mut n = 0u64;
    let cat = one_skill();
    let z = until_three_zones(&mut core, &mut sim, &cat, |x, _, _| {
        n += 1;
        three_zone_phase1(x, n)
    });
    let mut rng = 7u64;
    let e2 = sim.run(&mut core, 400, &cat, |x, _, _| {
        n += 1;
        rng = rng
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let u = (rng >> 11) as f64 / (1u64 << 53) as f64;
        let nx = if x < 10.0 { 10.0 + 5.0 * u } else { 10.0 * u };
        let (_, _, _, rate, st) = three_zone_phase1(x, n);
        (nx, 0.5, 0.0, rate, st)
    });
    let first = e2
        .iter()
        .find(|e| e.kind != Adaptation::RewardSplit && e.kind != Adaptation::TransitionSplit)
        .expect("a merge");
    assert_eq!(first.kind, Adaptation::SiblingMerge, "{e2:?}");
    let mut pair = [first.region, first.other];
    pair.sort();
    let mut ab = [z[0], z[1]];
    ab.sort();
    assert_eq!(pair, ab, "A and B merged, zones {z:?}");
}
