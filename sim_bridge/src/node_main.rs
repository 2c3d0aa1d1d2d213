//! The start and the end the bridge node binaries share: the command line, the node, its
//! configuration (a bad one stops the node with exit code 1) and the exit code of a run.

use eslas_runtime::config::ConfigError;
use eslas_runtime::{ros_error, Node, RosArgs};
use std::process::ExitCode;

/// Parses the command line, creates the node `name` and loads its configuration with
/// `load`. On an error it says so (stderr, or the node's log for the configuration) and
/// returns the exit code: 2 for a bad command line, 1 for a node that cannot start or a
/// bad configuration.
pub async fn start<C>(
    name: &str,
    load: impl FnOnce(&Node) -> Result<C, ConfigError>,
) -> Result<(Node, C), ExitCode> {
    let args = match RosArgs::from_env() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("{name}: {e}");
            return Err(ExitCode::from(2));
        }
    };
    let node = match Node::new(name, &args) {
        Ok(n) => n,
        Err(e) => {
            eprintln!("{name}: {e}");
            return Err(ExitCode::FAILURE);
        }
    };
    match load(&node) {
        Ok(c) => Ok((node, c)),
        Err(e) => {
            ros_error!(node, "configuration: {e}");
            node.shutdown().await;
            Err(ExitCode::FAILURE)
        }
    }
}

/// Logs the error of a run, shuts `node` down and returns the exit code: 0 after a run
/// that ended well, 2 after an error.
pub async fn finish(node: Node, result: Result<(), String>) -> ExitCode {
    let code = match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            ros_error!(node, "{e}");
            ExitCode::from(2)
        }
    };
    node.shutdown().await;
    code
}
