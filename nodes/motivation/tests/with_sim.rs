//! The default CTF drive on the real CTF world (eslas_sim core, no DDS) driven by its
//! scripted oracle: every delivery the world reports gives exactly one +100 lump sum, at
//! the tick of the delivery; pushing earns a positive reward rate on average.

use eslas_ctf::oracle::Oracle;
use eslas_ctf::push::PushPhase;
use eslas_motivation::MotivationCore;
use eslas_msgs::EpisodeEvent;
use eslas_sim::{World, WorldConfig};

#[test]
fn oracle_pushes_earn_the_ctf_rewards() {
    let config = WorldConfig::default();
    let mut world = World::new(config.clone()).unwrap();
    let mut oracle = Oracle::new(&config);
    let mut core = MotivationCore::new(eslas_ctf::motivation::config()).unwrap();
    let mut delivery_ticks = Vec::new();
    let mut lump_ticks = Vec::new();
    let (mut push_rate_sum, mut push_ticks) = (0.0, 0u64);
    let dt_s = config.dt_s;
    let mut total_return = 0.0;
    for _ in 0..6000 {
        let perception = world.perception();
        let m = core.process(&perception);
        assert!(
            core.warnings().is_empty(),
            "tick {}: {:?}",
            perception.tick,
            core.warnings()
        );
        let d = &m.drives[0];
        assert!(d.mu >= 0.0 && m.wellbeing.is_finite());
        total_return += d.reward_lump + d.reward_rate * dt_s;
        if d.reward_lump != 0.0 {
            assert_eq!(d.reward_lump, 100.0, "tick {}", m.tick);
            lump_ticks.push(m.tick);
        }
        let gt = world.ground_truth();
        let effort = oracle.effort(&gt);
        if oracle.phase() == PushPhase::Push {
            push_rate_sum += d.reward_rate;
            push_ticks += 1;
        }
        for e in world.step(&effort) {
            if e.outcome == EpisodeEvent::DELIVERED {
                delivery_ticks.push(e.tick);
            }
        }
        if delivery_ticks.len() >= 2 && lump_ticks.len() >= 2 {
            break;
        }
    }
    eprintln!("deliveries at ticks {delivery_ticks:?}, mean push rate {:.3}/s over {push_ticks} ticks, return {total_return:.2}", push_rate_sum / push_ticks as f64);
    assert!(
        delivery_ticks.len() >= 2,
        "the oracle delivered only {delivery_ticks:?}"
    );
    // The perception of the tick stamped on the event shows the new count: that tick's
    // motivation carries the lump sum.
    assert_eq!(lump_ticks, delivery_ticks);
    let mean_push_rate = push_rate_sum / push_ticks as f64;
    assert!(
        mean_push_rate > 0.05,
        "mean reward rate while pushing {mean_push_rate}"
    );
    // Beyond the lump sums, the rates (push gains minus idling) add up positive.
    let rate_return = total_return - 100.0 * lump_ticks.len() as f64;
    assert!(rate_return > 0.0, "return from rates {rate_return}");
}
