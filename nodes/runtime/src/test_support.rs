//! Helpers the nodes' tests share (not part of the runtime's API): a node binary run
//! briefly on a parameter file, and variants of a parameter file's text.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::Duration;

/// The Python interpreter with the independent ROS 2 peers (`cyclonedds`, `rosbags`,
/// `mcap`): `$ESLAS_PYTHON` if set and not empty (test.sh exports it), else the
/// repository's `.venv/bin/python` (launch_scripts/setup_venv.sh makes it).
pub fn python() -> PathBuf {
    match std::env::var_os("ESLAS_PYTHON") {
        Some(p) if !p.is_empty() => PathBuf::from(p),
        _ => Path::new(env!("CARGO_MANIFEST_DIR")).join("../../.venv/bin/python"),
    }
}

/// A command that runs the Cyclone DDS service client `nodes/runtime/tests/python/service_peer.py`
/// (parameter services and `/reset`, in either request layout) with [`python`]; the caller adds
/// its arguments.
pub fn service_peer() -> Command {
    let mut c = Command::new(python());
    c.arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/service_peer.py"));
    c
}

/// Starts the node binary `exe` with `--ros-args --params-file params_file -p
/// use_sim_time:=false` and `extra`, in the DDS domain `domain`, logging warnings, stdout
/// discarded and stderr as `stderr` says.
///
/// # Panics
/// When the binary cannot be started.
pub fn start_node(
    exe: &str,
    params_file: &Path,
    domain: u16,
    extra: &[&str],
    stderr: Stdio,
) -> Child {
    Command::new(exe)
        .args(["--ros-args", "--params-file"])
        .arg(params_file)
        .args(["-p", "use_sim_time:=false"])
        .args(extra)
        .env("ROS_DOMAIN_ID", domain.to_string())
        .env("RUST_LOG", "warn")
        .stdout(Stdio::null())
        .stderr(stderr)
        .spawn()
        .unwrap()
}

/// Stops `child` with SIGINT after 1.5 s when it did not exit by itself, and returns its
/// exit code and stderr (which must be piped).
///
/// # Panics
/// When the child cannot be waited for.
pub fn stop_briefly(child: Child) -> (Option<i32>, String) {
    std::thread::sleep(Duration::from_millis(1500));
    let _ = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status();
    let out = child.wait_with_output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The exit code and stderr of the node binary `exe` started as [`start_node`] does and
/// stopped (SIGINT) after 1.5 s when it did not exit by itself.
pub fn run_briefly(
    exe: &str,
    params_file: &Path,
    domain: u16,
    extra: &[&str],
) -> (Option<i32>, String) {
    stop_briefly(start_node(exe, params_file, domain, extra, Stdio::piped()))
}

/// `text` with every `from` replaced by `to`.
///
/// # Panics
/// When `from` does not occur in `text`.
pub fn replaced(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "{from}");
    text.replace(from, to)
}

/// The 1-based line of `text` that starts (after indentation) with `prefix`: the first
/// one in the section that starts with the line `section:` when `section` is given, the
/// first one in the whole text otherwise.
///
/// # Panics
/// When the section or the line is not there.
pub fn line_of(text: &str, section: Option<&str>, prefix: &str) -> usize {
    let (start, before) = match section {
        Some(s) => {
            let start = text.find(&format!("\n{s}:")).unwrap();
            (start, text[..start].lines().count())
        }
        None => (0, 1),
    };
    text[start..]
        .lines()
        .position(|l| l.trim_start().starts_with(prefix))
        .unwrap()
        + before
}

/// Asserts that `text` (an error message) contains every one of `parts`.
///
/// # Panics
/// When a part is missing, showing the part and `text`.
#[track_caller]
pub fn assert_contains(text: &str, parts: &[&str]) {
    for part in parts {
        assert!(text.contains(part), "{part:?} is not in: {text}");
    }
}

/// One node's section of a parameter file's text, read with the node's configuration
/// loader `load`: the configuration tests' variants of the file (one text replaced), their
/// errors and the file's lines.
pub struct SectionTest<C, E> {
    /// The file's name in messages (`config/ctf.yaml`).
    pub file: &'static str,
    /// The file's text.
    pub text: &'static str,
    /// The node's fully qualified name (`/eslas_amaf`), whose section is read.
    pub node: &'static str,
    /// The configuration loader.
    pub load: fn(&crate::Parameters) -> Result<C, E>,
}

impl<C, E> SectionTest<C, E> {
    /// The section of `node` in `text`, the file `file`, read with `load`.
    pub const fn new(
        file: &'static str,
        text: &'static str,
        node: &'static str,
        load: fn(&crate::Parameters) -> Result<C, E>,
    ) -> Self {
        Self {
            file,
            text,
            node,
            load,
        }
    }
}

impl<C: std::fmt::Debug, E: std::fmt::Display> SectionTest<C, E> {
    /// The node's parameters in `text` (a variant of the file).
    ///
    /// # Panics
    /// When `text` is not a parameter file.
    pub fn params(&self, text: &str) -> crate::Parameters {
        crate::Parameters::from_yaml_str(self.file, text, self.node).unwrap()
    }

    /// The file's text with every `from` replaced by `to` ([`replaced`]).
    pub fn replaced(&self, from: &str, to: &str) -> String {
        replaced(self.text, from, to)
    }

    /// The loader's error on the file with `from` replaced by `to`.
    ///
    /// # Panics
    /// When `from` does not occur, or the loader accepts the variant.
    pub fn error_with(&self, from: &str, to: &str) -> String {
        (self.load)(&self.params(&self.replaced(from, to)))
            .unwrap_err()
            .to_string()
    }

    /// Asserts that [`SectionTest::error_with`]`(from, to)` contains every one of `parts`.
    #[track_caller]
    pub fn assert_error(&self, from: &str, to: &str, parts: &[&str]) {
        assert_contains(&self.error_with(from, to), parts);
    }

    /// The 1-based line of the node's section that starts (after indentation) with
    /// `prefix` ([`line_of`]; the section is the node's name without its `/`).
    pub fn line_of(&self, prefix: &str) -> usize {
        line_of(self.text, Some(self.node.trim_start_matches('/')), prefix)
    }
}
