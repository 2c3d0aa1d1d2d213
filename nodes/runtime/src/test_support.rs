//! Helpers the nodes' tests share (not part of the runtime's API): the Python interpreter
//! with the independent ROS 2 peers, a node binary started, stopped or run briefly on a
//! parameter file, a test's own peer node and its waits, and variants of a parameter
//! file's text.

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::OnceLock;
use std::time::Duration;

/// The modules of the independent ROS 2 peers (`cyclonedds`, `rosbags`, `mcap`,
/// `mcap-ros2-support`) that [`python`] checks its interpreter imports.
const PEER_MODULES: &str = "cyclonedds.domain, rosbags, mcap, mcap_ros2";

/// The Python interpreter with the independent ROS 2 peers (`cyclonedds`, `rosbags`,
/// `mcap`, `mcap-ros2-support`), found once per test binary (parallel tests share it, and
/// launch_scripts/setup_venv.sh runs at most once):
/// 1. `$ESLAS_PYTHON` when set and not empty (launch_scripts/test.sh exports it); nothing
///    else is tried when it is set and lacks the peers;
/// 2. else the repository's `.venv/bin/python` when it is there and imports the peers;
/// 3. else the python that launch_scripts/setup_venv.sh prints on the last line of its
///    stdout (it makes or completes `.venv`, with pip: this needs the network).
///
/// # Panics
/// When none of these gives an interpreter that imports the peers: the message names the
/// interpreter or the script that failed and why (the test fails, it never skips).
pub fn python() -> PathBuf {
    static PYTHON: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    match PYTHON.get_or_init(find_python) {
        Ok(py) => py.clone(),
        Err(e) => panic!(
            "no python with the independent ROS 2 peers ({PEER_MODULES}): {e}. \
             Run launch_scripts/setup_venv.sh, or set ESLAS_PYTHON to a python that has them."
        ),
    }
}

/// The search of [`python`], without the cache; the error says what failed.
fn find_python() -> Result<PathBuf, String> {
    // nodes/runtime -> the repository
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .nth(2)
        .unwrap_or(Path::new("."));
    find_python_in(std::env::var_os("ESLAS_PYTHON"), root)
}

/// [`find_python`] with the value of `ESLAS_PYTHON` `eslas_python` and the repository `root`.
fn find_python_in(eslas_python: Option<OsString>, root: &Path) -> Result<PathBuf, String> {
    if let Some(p) = eslas_python.filter(|p| !p.is_empty()) {
        let py = PathBuf::from(p);
        return imports_peers(&py)
            .map(|()| py)
            .map_err(|e| format!("ESLAS_PYTHON={e}"));
    }
    let venv = root.join(".venv/bin/python");
    let venv_error = if venv.exists() {
        match imports_peers(&venv) {
            Ok(()) => return Ok(venv),
            Err(e) => format!("{e}, so "),
        }
    } else {
        format!("{} does not exist, so ", venv.display())
    };
    let script = root.join("launch_scripts/setup_venv.sh");
    let failed = |why: String| format!("{venv_error}{} was run and {why}", script.display());
    let out = Command::new("bash")
        .arg(&script)
        .stdin(Stdio::null())
        .output()
        .map_err(|e| failed(format!("could not be started: {e}")))?;
    if !out.status.success() {
        let stderr = String::from_utf8_lossy(&out.stderr);
        let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
        // pip's retries come first; its last lines say what failed
        let tail = lines[lines.len().saturating_sub(3)..].join("\n");
        return Err(failed(format!("failed ({}): {tail}", out.status)));
    }
    let stdout = String::from_utf8_lossy(&out.stdout);
    let printed = stdout.lines().map(str::trim).rfind(|l| !l.is_empty());
    let py = PathBuf::from(printed.ok_or_else(|| failed("printed no python path".into()))?);
    imports_peers(&py).map(|()| py).map_err(failed)
}

/// Whether the interpreter `py` imports [`PEER_MODULES`]; the error names `py` and says why
/// not (it cannot be started, or the import failed and what Python said).
fn imports_peers(py: &Path) -> Result<(), String> {
    let out = Command::new(py)
        .args(["-c", &format!("import {PEER_MODULES}")])
        .stdin(Stdio::null())
        .output()
        .map_err(|e| format!("{} cannot be started: {e}", py.display()))?;
    if out.status.success() {
        return Ok(());
    }
    let stderr = String::from_utf8_lossy(&out.stderr);
    let last = stderr.lines().rfind(|l| !l.trim().is_empty()).unwrap_or("");
    Err(format!(
        "{} cannot import the peers ({}): {}",
        py.display(),
        out.status,
        last.trim()
    ))
}

/// The repository's parameter file config/ctf.yaml.
pub fn ctf_yaml() -> PathBuf {
    // nodes/runtime -> the repository
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/ctf.yaml")
}

/// A command that runs the Cyclone DDS service client `nodes/runtime/tests/python/service_peer.py`
/// (parameter services and `/reset`, in either request layout) with [`python`]; the caller adds
/// its arguments.
pub fn service_peer() -> Command {
    let mut c = Command::new(python());
    c.arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/service_peer.py"));
    c
}

/// The JSON report [`service_peer`] prints on the last line of its stdout `stdout`.
///
/// # Panics
/// When that line is not JSON: the message quotes the output.
pub fn peer_report(stdout: &[u8]) -> serde_json::Value {
    let text = String::from_utf8_lossy(stdout);
    serde_json::from_str(text.lines().last().unwrap_or(""))
        .unwrap_or_else(|e| panic!("bad service peer output {text:?}: {e}"))
}

/// The parameter names a [`peer_report`] lists (its `list`).
///
/// # Panics
/// When the report has no list.
pub fn listed_names(report: &serde_json::Value) -> Vec<&str> {
    report["list"]
        .as_array()
        .unwrap_or_else(|| panic!("no parameter list in {report}"))
        .iter()
        .filter_map(|n| n.as_str())
        .collect()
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

/// Sends SIGINT to `child` (a node's clean shutdown).
fn interrupt(child: &Child) {
    let _ = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status();
}

/// Stops `child` with SIGINT after 1.5 s when it did not exit by itself, and returns its
/// exit code and stderr (which must be piped).
///
/// # Panics
/// When the child cannot be waited for.
pub fn stop_briefly(child: Child) -> (Option<i32>, String) {
    std::thread::sleep(Duration::from_millis(1500));
    interrupt(&child);
    let out = child.wait_with_output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Stops the node `child` with SIGINT and waits (up to 5 s) for its exit.
///
/// # Panics
/// When the node exits unsuccessfully, or has not exited 5 s after SIGINT (it is killed
/// then).
#[track_caller]
pub fn stop_node(mut child: Child) {
    interrupt(&child);
    for _ in 0..50 {
        if let Ok(Some(status)) = child.try_wait() {
            assert!(status.success(), "node exited with {status}");
            return;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    let _ = child.kill();
    let _ = child.wait();
    panic!("node did not stop within 5 s of SIGINT");
}

/// Whether the test `name` of the calling test binary goes on in this process: true when
/// the process is isolated already; false when [`crate::isolation::ensure_isolated`] ran
/// the test in an isolated process of its own (and it passed) or skipped it (saying so).
///
/// # Panics
/// When the isolated run could not be started or failed.
pub fn isolated_here(name: &str) -> bool {
    crate::isolation::ensure_isolated(name).unwrap() == crate::isolation::Isolation::Here
}

/// A test's own ROS 2 node `name` (no command-line arguments) in the DDS domain `domain`.
///
/// # Panics
/// When the node cannot be made (no tokio runtime, no DDS participant).
#[cfg(feature = "dds")]
pub fn peer(name: &str, domain: u16) -> crate::Node {
    let args = crate::RosArgs::parse(Vec::<String>::new()).unwrap();
    let env =
        crate::DdsEnv::from_vars(|k| (k == "ROS_DOMAIN_ID").then(|| domain.to_string())).unwrap();
    crate::Node::with_env(name, &args, env).unwrap()
}

/// The next message of `sub`, or None when none comes within `timeout`.
#[cfg(feature = "dds")]
pub async fn next<T>(sub: &crate::Subscription<T>, timeout: Duration) -> Option<T>
where
    T: eslas_msgs::RosMessage + serde::de::DeserializeOwned + 'static,
{
    tokio::time::timeout(timeout, sub.recv()).await.ok()
}

/// How long a lockstep test waits for the answer to the tick `tick`: 30 s for tick 0 (the
/// node starts and discovers the test's peer meanwhile), 5 s for a later one.
pub fn answer_timeout(tick: u64) -> Duration {
    if tick == 0 {
        Duration::from_secs(30)
    } else {
        Duration::from_secs(5)
    }
}

/// Asserts that `sub` receives nothing more within 0.5 s: no extra `what` was published.
///
/// # Panics
/// When a message comes.
#[cfg(feature = "dds")]
pub async fn assert_no_more<T>(sub: &crate::Subscription<T>, what: &str)
where
    T: eslas_msgs::RosMessage + serde::de::DeserializeOwned + 'static,
{
    assert!(
        next(sub, Duration::from_millis(500)).await.is_none(),
        "an extra {what} was published"
    );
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

/// Asserts that a node run `run`, its exit code and stderr ([`run_briefly`],
/// [`stop_briefly`]), ended with the exit code `code` and that the stderr contains every one
/// of `parts` ([`assert_contains`]).
///
/// # Panics
/// When the code differs (showing the stderr) or a part is missing.
#[track_caller]
pub fn assert_exit(run: (Option<i32>, String), code: i32, parts: &[&str]) {
    let (got, stderr) = run;
    assert_eq!(got, Some(code), "{stderr}");
    assert_contains(&stderr, parts);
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

#[cfg(test)]
mod tests {
    use super::*;

    // The fake interpreters are links to `true` (imports everything) and `false` (imports
    // nothing), not scripts written here: a file written while a parallel test forks can
    // fail to start ("text file busy"). The fake setup_venv.sh is a script: bash reads it.

    /// `root/rel`, made a link to the program `name` (`true` or `false`).
    fn fake_python(root: &Path, rel: &str, name: &str) -> PathBuf {
        let program = ["/usr/bin", "/bin"]
            .iter()
            .map(|d| Path::new(d).join(name))
            .find(|p| p.exists())
            .unwrap();
        let path = root.join(rel);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        let _ = std::fs::remove_file(&path);
        std::os::unix::fs::symlink(program, &path).unwrap();
        path
    }

    /// Writes the fake launch_scripts/setup_venv.sh of the repository `root`: `text`.
    fn fake_setup(root: &Path, text: &str) -> PathBuf {
        let path = root.join("launch_scripts/setup_venv.sh");
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, text).unwrap();
        path
    }

    #[test]
    fn eslas_python_is_used_when_set_and_not_empty() {
        let dir = tempfile::tempdir().unwrap();
        let good = fake_python(dir.path(), "bin/py", "true");
        let venv = fake_python(dir.path(), ".venv/bin/python", "true");
        let found = find_python_in(Some(good.clone().into()), dir.path());
        assert_eq!(found, Ok(good));
        // empty counts as unset: the venv
        assert_eq!(find_python_in(Some(OsString::new()), dir.path()), Ok(venv));
    }

    #[test]
    fn a_set_eslas_python_that_fails_is_named_and_nothing_else_is_tried() {
        let dir = tempfile::tempdir().unwrap();
        let bad = fake_python(dir.path(), "bin/py", "false");
        fake_python(dir.path(), ".venv/bin/python", "true");
        let e = find_python_in(Some(bad.clone().into()), dir.path()).unwrap_err();
        let named = format!("ESLAS_PYTHON={} cannot import the peers", bad.display());
        assert_contains(&e, &[&named, "exit status: 1"]);
        let missing = dir.path().join("no/python");
        let e = find_python_in(Some(missing.clone().into()), dir.path()).unwrap_err();
        let named = format!("ESLAS_PYTHON={} cannot be started", missing.display());
        assert_contains(&e, &[&named]);
    }

    #[test]
    fn without_a_venv_setup_venv_runs_and_what_it_prints_last_is_used() {
        let dir = tempfile::tempdir().unwrap();
        let good = fake_python(dir.path(), "elsewhere/python", "true");
        fake_setup(
            dir.path(),
            &format!("echo installing >&2; echo; echo {}; echo", good.display()),
        );
        assert_eq!(find_python_in(None, dir.path()), Ok(good));
    }

    #[test]
    fn a_venv_without_the_peers_is_completed_by_setup_venv() {
        let dir = tempfile::tempdir().unwrap();
        let venv = fake_python(dir.path(), ".venv/bin/python", "false");
        let good = fake_python(dir.path(), "bin/true", "true");
        // setup_venv.sh "installs the peers" into the venv and prints its python
        let install = format!("ln -sf {} {1}; echo {1}", good.display(), venv.display());
        fake_setup(dir.path(), &install);
        assert_eq!(find_python_in(None, dir.path()), Ok(venv));
    }

    #[test]
    fn a_failing_setup_venv_is_named_with_what_it_said_and_why_it_ran() {
        let dir = tempfile::tempdir().unwrap();
        let setup = fake_setup(dir.path(), "echo 'pip: no network' >&2; exit 3");
        let e = find_python_in(None, dir.path()).unwrap_err();
        let venv = dir.path().join(".venv/bin/python");
        assert_contains(
            &e,
            &[
                &format!("{} does not exist, so ", venv.display()),
                &format!("{} was run and failed", setup.display()),
                "exit status: 3",
                "pip: no network",
            ],
        );
        // it ran but printed nothing
        fake_setup(dir.path(), "true");
        let e = find_python_in(None, dir.path()).unwrap_err();
        assert_contains(&e, &["was run and printed no python path"]);
        // it printed a python without the peers
        let bad = fake_python(dir.path(), "bin/py", "false");
        fake_setup(dir.path(), &format!("echo {}", bad.display()));
        let e = find_python_in(None, dir.path()).unwrap_err();
        let named = format!("was run and {} cannot import the peers", bad.display());
        assert_contains(&e, &[&named]);
    }
}
