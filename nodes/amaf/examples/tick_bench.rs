//! Per-tick cost of the AMAF core in lockstep mode (release), with a digest of every output:
//!
//! ```text
//! cargo run --release -p eslas_amaf --example tick_bench [-- <ticks> <skill_ticks>]
//! ```
//! Method: AMAF learns in-process on the CTF simulator core (`eslas_sim::World`, lockstep
//! budget counted in model evaluations, seed 11) for `ticks` (default 3000) ticks in the
//! training modality, then runs `skill_ticks` (default 600) ticks of mature skills (or keeps
//! training when none is mature). Prints the CPU time per tick split into ticks with and
//! without an inline learning pass, and an FNV-1a digest of every motor effort and skill
//! status: a speed change that leaves the digest unchanged left the outputs bit-identical.
//! For instruction counts that do not depend on the machine's load, run it under
//! `valgrind --tool=callgrind` (figures: docs/lab/2026-12-14-amaf-compute-benchmarks.md).

#[path = "../tests/common/mod.rs"]
mod common;

use common::*;
use eslas_amaf::{AmafCore, AmafOutput};
use std::time::Instant;

struct Digest(u64);

impl Digest {
    fn eat(&mut self, x: u64) {
        for b in x.to_le_bytes() {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }
    fn output(&mut self, o: &AmafOutput) {
        self.eat(o.effort.tick);
        for e in &o.effort.effort {
            self.eat(e.to_bits());
        }
        self.eat(o.status.status as u64);
        self.eat(o.status.progress.to_bits());
        self.eat(o.status.error.to_bits());
        self.eat(o.status.catalog_version as u64);
        for b in o.status.skill_id.bytes() {
            self.eat(b as u64);
        }
    }
}

fn cpu_s() -> f64 {
    // user + system time of this thread's process from /proc (no extra dependency)
    let Ok(s) = std::fs::read_to_string("/proc/self/stat") else {
        return f64::NAN;
    };
    let f: Vec<&str> = s
        .rsplit_once(')')
        .map(|(_, r)| r.split_whitespace().collect())
        .unwrap_or_default();
    let tck = 100.0; // USER_HZ on Linux
    let ut: f64 = f.get(11).and_then(|v| v.parse().ok()).unwrap_or(f64::NAN);
    let st: f64 = f.get(12).and_then(|v| v.parse().ok()).unwrap_or(f64::NAN);
    (ut + st) / tck
}

/// This thread's CPU time in ns (first field of /proc/thread-self/schedstat), read with
/// `pread` from a file kept open; NaN where unavailable.
struct ThreadCpu(Option<std::fs::File>);

impl ThreadCpu {
    fn open() -> Self {
        Self(std::fs::File::open("/proc/thread-self/schedstat").ok())
    }
    fn ns(&self) -> f64 {
        use std::os::unix::fs::FileExt;
        let mut buf = [0u8; 128];
        let Some(f) = &self.0 else { return f64::NAN };
        let n = f.read_at(&mut buf, 0).unwrap_or(0);
        std::str::from_utf8(&buf[..n])
            .ok()
            .and_then(|s| s.split_whitespace().next())
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(f64::NAN)
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let ticks: u64 = args.first().and_then(|s| s.parse().ok()).unwrap_or(3000);
    let skill_ticks: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(600);
    let seed = 11;
    let cfg = ctf_config(seed);
    let interval = cfg.learning.interval_ticks;
    let mut amaf = AmafCore::new(cfg).expect("config");
    let mut world = ctf_world(seed);
    let mut digest = Digest(0xcbf2_9ce4_8422_2325);
    let (mut t_learn, mut n_learn, mut t_plain, mut n_plain) = (0.0, 0u64, 0.0, 0u64);
    let (mut c_learn, mut c_plain) = (0.0, 0.0);
    let thread_cpu = ThreadCpu::open();
    let mut timed =
        |amaf: &mut AmafCore, p: &eslas_msgs::Perception, c: Option<&eslas_msgs::SkillCommand>| {
            let c0 = thread_cpu.ns();
            let t = Instant::now();
            let out = amaf.process(p, c);
            let dt = t.elapsed().as_secs_f64();
            let dc = (thread_cpu.ns() - c0) * 1e-9;
            if amaf.knowledge().age_ticks.is_multiple_of(interval) {
                t_learn += dt;
                c_learn += dc;
                n_learn += 1;
            } else {
                t_plain += dt;
                c_plain += dc;
                n_plain += 1;
            }
            out
        };
    let c0 = cpu_s();
    let w0 = Instant::now();
    for i in 0..ticks {
        let p = world.perception();
        let cmd =
            (i == 0).then(|| command(1_000_000, p.tick, eslas_msgs::SkillCommand::TRAIN, &[]));
        let out = timed(&mut amaf, &p, cmd.as_ref());
        digest.output(&out);
        world.step(&out.effort);
    }
    let skills: Vec<(String, String)> = amaf
        .catalog()
        .skills
        .iter()
        .flat_map(|s| {
            s.default_targets
                .iter()
                .map(move |t| (s.id.clone(), t.clone()))
        })
        .collect();
    let mut k = 0;
    let mut id = 1u64;
    while k < skill_ticks {
        let skill = skills.get((id as usize) % skills.len().max(1)).cloned();
        world.reset();
        for j in 0..150 {
            if k >= skill_ticks {
                break;
            }
            let p = world.perception();
            let cmd = (j == 0).then(|| match &skill {
                Some((s, t)) => command(id, p.tick, s, &[t.as_str()]),
                None => command(id, p.tick, eslas_msgs::SkillCommand::TRAIN, &[]),
            });
            let out = timed(&mut amaf, &p, cmd.as_ref());
            digest.output(&out);
            world.step(&out.effort);
            k += 1;
        }
        id += 1;
    }
    let wall = w0.elapsed().as_secs_f64();
    let cpu = cpu_s() - c0;
    let st = amaf.stats();
    println!(
        "{} ticks ({ticks} training + {skill_ticks} running {} mature skill/target pairs), seed {seed}",
        ticks + skill_ticks,
        skills.len()
    );
    println!("digest of every effort and status: {:016x}", digest.0);
    println!(
        "AMAF wall time per tick: {:.1} us mean over all ticks; {:.1} us on the {n_plain} ticks without a learning pass; {:.1} ms per learning pass ({n_learn} passes)",
        1e6 * (t_learn + t_plain) / (n_learn + n_plain).max(1) as f64,
        1e6 * t_plain / n_plain.max(1) as f64,
        1e3 * t_learn / n_learn.max(1) as f64,
    );
    println!(
        "AMAF CPU time per tick (thread, schedstat): {:.1} us mean over all ticks; {:.1} us without a learning pass; {:.1} ms per learning pass",
        1e6 * (c_learn + c_plain) / (n_learn + n_plain).max(1) as f64,
        1e6 * c_plain / n_plain.max(1) as f64,
        1e3 * c_learn / n_learn.max(1) as f64,
    );
    println!(
        "decisions {}, model evaluations {} ({:.0} per decision), exploration ticks {}",
        st.decisions,
        st.evaluations,
        st.evaluations as f64 / st.decisions.max(1) as f64,
        st.exploration_ticks
    );
    println!(
        "process CPU {cpu:.2} s (incl. the simulator core), wall {wall:.2} s; load average: {}",
        std::fs::read_to_string("/proc/loadavg")
            .unwrap_or_default()
            .trim()
    );
}
