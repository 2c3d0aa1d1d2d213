//! Helpers shared by the DDS integration tests.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// Panics unless DDS traffic cannot leave this machine: either this process is in a private
/// network namespace holding only `lo` (`/work/shared/bin/isolated`, `launch_scripts/test.sh`),
/// or discovery is restricted to loopback (`ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`, the
/// fallback of `launch_scripts/test.sh` where namespaces are not permitted).
pub fn require_isolation() {
    use eslas_runtime::isolation::{in_private_netns, interfaces, localhost_discovery};
    assert!(
        in_private_netns() || localhost_discovery(),
        "DDS tests must run in a private network namespace (launch_scripts/test.sh, or /work/shared/bin/isolated cargo test) \
         or with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST; interfaces here: {:?}",
        interfaces()
    );
}

/// The repository root.
pub fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A child process killed on drop.
pub struct Proc(pub Child);

impl Proc {
    /// Sends SIGTERM.
    pub fn terminate(&self) {
        let _ = Command::new("kill")
            .args(["-TERM", &self.0.id().to_string()])
            .status();
    }

    /// Waits at most `timeout` for the exit.
    pub fn wait_timeout(&mut self, timeout: Duration) -> Option<ExitStatus> {
        let end = Instant::now() + timeout;
        loop {
            if let Ok(Some(s)) = self.0.try_wait() {
                return Some(s);
            }
            if Instant::now() > end {
                return None;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    }
}

impl Drop for Proc {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Starts the demo node with `ROS_DOMAIN_ID=domain` and the given ROS arguments.
pub fn spawn_demo(domain: u16, ros_args: &[&str]) -> Proc {
    let child = Command::new(env!("CARGO_BIN_EXE_eslas_demo_node"))
        .arg("--ros-args")
        .args(ros_args)
        .env("ROS_DOMAIN_ID", domain.to_string())
        .stdin(Stdio::null())
        .stdout(Stdio::inherit())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("start eslas_demo_node");
    Proc(child)
}
