//! `eslas_experiment --resume`: a run interrupted after some experiments and resumed gives
//! the pushes of a run in one go; records of another run, and corrupt ones, are refused
//! with the file's name.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("eslas-resume-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// `eslas_experiment --condition oracle --seed 1001 --quiet --jobs 2` with `args`.
fn run(out: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_eslas_experiment"))
        .current_dir(root())
        .args([
            "--condition",
            "oracle",
            "--seed",
            "1001",
            "--quiet",
            "--jobs",
            "2",
        ])
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .expect("run eslas_experiment")
}

fn ok(o: Output) -> Output {
    assert!(
        o.status.success(),
        "eslas_experiment failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// Runs `args`, which must fail, and returns the error output.
fn refused(out: &Path, args: &[&str]) -> String {
    let o = run(out, args);
    assert!(
        !o.status.success(),
        "eslas_experiment {args:?} did not fail"
    );
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn summary(out: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(out.join("summary.json")).expect("summary.json");
    serde_json::from_str(&text).expect("summary JSON")
}

/// The summary without the fields that differ between invocations by design.
fn comparable(mut s: serde_json::Value) -> serde_json::Value {
    if let Some(m) = s.as_object_mut() {
        m.remove("wall_s");
        m.remove("resumed_experiments");
    }
    s
}

#[test]
fn a_resumed_run_equals_a_run_in_one_go() {
    let whole = out_dir("whole");
    ok(run(&whole, &["--experiments", "3", "--pushes", "2"]));
    let parts = out_dir("parts");
    ok(run(&parts, &["--experiments", "2", "--pushes", "2"]));
    let o = ok(run(
        &parts,
        &["--experiments", "3", "--pushes", "2", "--resume"],
    ));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("2 of 3 experiments recorded, 1 to run"),
        "{err}"
    );
    let read = |d: &Path| std::fs::read_to_string(d.join("pushes.csv")).expect("pushes.csv");
    assert_eq!(read(&whole), read(&parts));
    assert_eq!(summary(&parts)["resumed_experiments"], 2);
    assert_eq!(summary(&whole)["resumed_experiments"], 0);
    assert_eq!(comparable(summary(&whole)), comparable(summary(&parts)));
    // nothing left to run: the same again
    ok(run(
        &parts,
        &["--experiments", "3", "--pushes", "2", "--resume"],
    ));
    assert_eq!(read(&whole), read(&parts));
    assert_eq!(summary(&parts)["resumed_experiments"], 3);
    let _ = std::fs::remove_dir_all(&whole);
    let _ = std::fs::remove_dir_all(&parts);
}

#[test]
fn records_of_another_run_or_corrupt_ones_are_refused_by_name() {
    let out = out_dir("refused");
    ok(run(&out, &["--experiments", "2", "--pushes", "2"]));
    // another number of pushes is another run
    let err = refused(&out, &["--experiments", "2", "--pushes", "3", "--resume"]);
    assert!(
        err.contains("seed-1001.json") && err.contains("the pushes per experiment"),
        "{err}"
    );
    // so is another configuration (a world variant)
    let err = refused(
        &out,
        &[
            "--experiments",
            "2",
            "--pushes",
            "2",
            "--resume",
            "--variant",
            "config/variants/arena8.yaml",
        ],
    );
    assert!(err.contains("the configuration"), "{err}");
    // a truncated record
    let rec = out.join("experiments/seed-1002.json");
    let text = std::fs::read_to_string(&rec).expect("record");
    std::fs::write(&rec, &text[..text.len() / 3]).expect("truncate");
    let err = refused(&out, &["--experiments", "2", "--pushes", "2", "--resume"]);
    assert!(
        err.contains("seed-1002.json") && err.contains("not a readable experiment record"),
        "{err}"
    );
    // without --resume the records are replaced and every experiment runs
    ok(run(&out, &["--experiments", "2", "--pushes", "2"]));
    assert_eq!(summary(&out)["resumed_experiments"], 0);
    ok(run(
        &out,
        &["--experiments", "2", "--pushes", "2", "--resume"],
    ));
    assert_eq!(summary(&out)["resumed_experiments"], 2);
    let _ = std::fs::remove_dir_all(&out);
}
