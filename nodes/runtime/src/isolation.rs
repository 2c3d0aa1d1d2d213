//! Is DDS traffic confined to this machine? The project's network rule: every process that
//! opens a DDS participant runs in a private network namespace that holds only loopback
//! (`/work/shared/bin/isolated`, `launch_scripts/test.sh`), or, where namespaces are not
//! permitted, with discovery restricted to loopback (`ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`,
//! the fallback of `launch_scripts/test.sh`). The DDS integration tests of every crate use
//! these checks before they start a node.

use std::path::Path;
use std::process::Command;

/// The `isolated` wrapper of this workplace (runs a command in a loopback-only namespace).
pub const ISOLATED: &str = "/work/shared/bin/isolated";

/// The network interfaces of this process's namespace (`/proc/self/net/dev` follows the
/// namespace; sysfs may not). Empty when the file cannot be read.
pub fn interfaces() -> Vec<String> {
    std::fs::read_to_string("/proc/self/net/dev")
        .map(|t| {
            t.lines()
                .skip(2)
                .filter_map(|l| l.split(':').next())
                .map(|n| n.trim().to_string())
                .collect()
        })
        .unwrap_or_default()
}

/// True inside a network namespace that holds only `lo`.
pub fn in_private_netns() -> bool {
    let ifaces = interfaces();
    !ifaces.is_empty() && ifaces.iter().all(|i| i == "lo")
}

/// True when DDS discovery is restricted to loopback by the environment
/// (`ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`).
pub fn localhost_discovery() -> bool {
    std::env::var("ROS_AUTOMATIC_DISCOVERY_RANGE")
        .is_ok_and(|v| v.eq_ignore_ascii_case("LOCALHOST"))
}

/// What [`ensure_isolated`] decided.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Isolation {
    /// Already isolated: go on here.
    Here,
    /// The test ran (and passed) in a fresh process under [`ISOLATED`]: do nothing here.
    RanIsolated,
    /// Not isolated and [`ISOLATED`] is absent: skipped (the reason is printed).
    Skipped,
}

/// Why [`ensure_isolated`] failed.
#[derive(Debug)]
pub enum IsolationError {
    /// [`ISOLATED`] could not be started.
    Spawn(std::io::Error),
    /// The test failed in the isolated process.
    Failed {
        /// The test's name.
        test: String,
        /// Its exit status.
        status: std::process::ExitStatus,
    },
}

impl std::fmt::Display for IsolationError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Spawn(e) => write!(f, "cannot start {ISOLATED}: {e}"),
            Self::Failed { test, status } => write!(f, "{test} failed under {ISOLATED}: {status}"),
        }
    }
}

impl std::error::Error for IsolationError {}

/// For a test of a libtest binary that opens DDS participants: when this process is in a
/// loopback-only namespace, [`Isolation::Here`]; else re-runs the test `name` alone in a new
/// process of the same binary under [`ISOLATED`] and reports how that went.
pub fn ensure_isolated(name: &str) -> Result<Isolation, IsolationError> {
    if in_private_netns() {
        return Ok(Isolation::Here);
    }
    if !Path::new(ISOLATED).exists() {
        eprintln!("SKIPPED {name}: not in a private network namespace and {ISOLATED} is absent");
        return Ok(Isolation::Skipped);
    }
    let exe = std::env::current_exe().map_err(IsolationError::Spawn)?;
    let status = Command::new(ISOLATED)
        .arg(exe)
        .args(["--exact", name, "--nocapture", "--test-threads=1"])
        .status()
        .map_err(IsolationError::Spawn)?;
    if status.success() {
        Ok(Isolation::RanIsolated)
    } else {
        Err(IsolationError::Failed {
            test: name.to_string(),
            status,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loopback_is_always_listed() {
        // every namespace has lo
        assert!(interfaces().iter().any(|i| i == "lo"), "{:?}", interfaces());
    }
}
