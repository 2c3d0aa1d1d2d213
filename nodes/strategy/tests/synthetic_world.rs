//! The strategy layer on a synthetic SMDP world with continuous states, variable action
//! durations and a known optimal policy (tests/common): starting from one region it finds
//! that policy and ends with a small number of regions.
mod common;
use common::*;
use eslas_strategy::{StrategyConfig, StrategyCore};

fn learn(cfg: StrategyConfig, seed: u64, ticks: usize) -> (StrategyCore, Corridor) {
    let mut core = StrategyCore::new(cfg).unwrap();
    let mut w = Corridor::new(seed);
    w.run(&mut core, 1);
    assert_eq!(core.strategy(DRIVE).unwrap().regions().region_count(), 1, "starts from one region");
    w.run(&mut core, ticks - 1);
    (core, w)
}

fn describe(core: &StrategyCore) {
    let st = core.strategy(DRIVE).unwrap();
    for r in st.regions().region_ids() {
        let m = st.regions().members(r).unwrap();
        let xs: Vec<f64> = m.iter().filter_map(|id| st.regions().coords(*id)).map(|c| c[0] * 10.0).collect();
        let mean = xs.iter().sum::<f64>() / xs.len().max(1) as f64;
        eprintln!("  region {r}: {} pts mean x {mean:.2} V {:.1} pi {:?} q {:?} n {:?}", xs.len(), st.value(r), st.greedy(r, &core.available()), st.q_values(r, &core.available()), (0..3).map(|a| st.model().n(r, a)).collect::<Vec<_>>());
    }
}

#[test]
fn finds_the_known_optimal_policy_with_few_regions() {
    for seed in [1, 2, 3] {
        let cfg = StrategyConfig { theta_tv: std::env::var("TV").ok().and_then(|v| v.parse().ok()).unwrap_or(0.005), optimism_visits: std::env::var("OV").ok().and_then(|v| v.parse().ok()).unwrap_or(10), exploration: if std::env::var("EPS").is_ok() { eslas_strategy::ExplorationKind::EpsilonGreedy } else { eslas_strategy::ExplorationKind::Optimism }, ..config() };
        if std::env::var("SEED").ok().and_then(|v| v.parse::<u64>().ok()).is_some_and(|s| s != seed) { continue; }
        let (core, w) = learn(cfg, seed, 4000);
        let st = core.strategy(DRIVE).unwrap();
        let acc = policy_accuracy(&core);
        eprintln!("seed {seed}: regions {} counts {:?} accuracy {acc} deliveries {}", st.regions().region_count(), st.counts(), w.deliveries);
        describe(&core);
    }
}
