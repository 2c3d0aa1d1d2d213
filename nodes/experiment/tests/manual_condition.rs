//! The manual condition runs eslas_ctf's handcrafted skill set (`HandcraftedSkills` in
//! `AmafCore::with_skill_set`) and reproduces, to the bit, the pushes of the handcrafted
//! skills AMAF had before they moved to the task crate: the first pushes of two experiments
//! of `eslas_experiment --condition manual --seed 1 --config config/ctf.yaml` equal those of
//! the baseline commit 457bf6e (its pushes.csv, experiments 0 and 3).

use eslas_experiment::config::load_layer_configs;
use eslas_experiment::pipeline::{run_experiment, Condition, ExperimentParams};
use std::path::Path;

/// (push time s, sim end s, regions, experience, reward) of pushes 1-4, from the baseline.
type Pinned = [(f64, f64, u32, u32, f64); 4];

const EXPERIMENT_0_SEED_1: Pinned = [
    (21.8, 22.8, 2, 51, 1.6521874983840787),
    (21.200000000000003, 44.0, 2, 96, 101.67378150036302),
    (21.1, 65.1, 3, 141, 100.87792202018338),
    (35.6, 100.69999999999999, 3, 232, 101.08761913209716),
];

const EXPERIMENT_3_SEED_4: Pinned = [
    (
        22.400000000000002,
        23.400000000000002,
        2,
        42,
        1.6899590089270278,
    ),
    (26.5, 49.9, 4, 102, 101.12952299194409),
    (31.400000000000002, 81.3, 4, 169, 101.47373318129208),
    (17.8, 99.1, 4, 211, 100.90922833185854),
];

#[test]
fn the_manual_condition_reproduces_the_baseline_pushes() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/ctf.yaml");
    let cfg = load_layer_configs(&path).expect("config/ctf.yaml");
    let params = ExperimentParams {
        condition: Condition::Manual,
        pushes: 4,
        max_sim_s: 200_000.0,
        sample_period_s: 50.0,
        changes: Vec::new(),
    };
    for (experiment, seed, pinned) in [(0, 1, EXPERIMENT_0_SEED_1), (3, 4, EXPERIMENT_3_SEED_4)] {
        let r = run_experiment(&cfg, &params, experiment, seed).expect("experiment");
        let got: Vec<(u64, u64, u32, u32, u64)> = r
            .pushes
            .iter()
            .map(|p| {
                assert!(p.delivered, "seed {seed}: push {} not delivered", p.push);
                let bits = (p.push_time_s.to_bits(), p.sim_end_s.to_bits());
                (bits.0, bits.1, p.regions, p.experience, p.reward.to_bits())
            })
            .collect();
        let want: Vec<(u64, u64, u32, u32, u64)> = pinned
            .iter()
            .map(|&(t, end, regions, experience, reward)| {
                (
                    t.to_bits(),
                    end.to_bits(),
                    regions,
                    experience,
                    reward.to_bits(),
                )
            })
            .collect();
        assert_eq!(
            got, want,
            "experiment {experiment} (seed {seed}): {:?}",
            r.pushes
        );
    }
}
