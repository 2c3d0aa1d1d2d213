//! Per-experiment records of a run, so that a run resumes where it stopped.
//!
//! An experiment depends only on its seed (the layers' and the world's random streams are
//! seeded from it), so a run of N experiments is the union of its experiments, in any order
//! and over any number of invocations. `eslas_experiment` writes every finished experiment
//! to `OUT/experiments/seed-<seed>.json` together with the run's [`RunKey`], and keeps the
//! wall seconds spent so far in `OUT/experiments/wall.json`. With `--resume`, an experiment
//! whose record is there with the same key is read instead of run again; without it, the
//! records of an earlier run are removed first.
//!
//! The key names everything an experiment's result depends on: the condition, the
//! experiment parameters, the effective configuration of every layer and the executable
//! itself (a CRC-32 of its bytes: another build may learn differently). A record with
//! another key, or one that cannot be read, is an error that names the file: results of two
//! builds or two configurations are never mixed, and nothing is silently run again over
//! a record.

use crate::summary::ExperimentResult;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Folder of the records inside a run's output folder.
pub const RECORDS_DIR: &str = "experiments";

/// What an experiment's result depends on besides its seed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunKey {
    /// Condition name (`learning`, `manual`, ...).
    pub condition: String,
    /// Pushes per experiment.
    pub pushes: u32,
    /// Safety bound of sim seconds per experiment.
    pub max_sim_s: f64,
    /// Sample period of the learning curves, sim seconds.
    pub sample_period_s: f64,
    /// The world changes of the run (`--change`), as text.
    pub changes: String,
    /// CRC-32 of the effective configuration of every layer (its `Debug` text: comments
    /// and formatting of the parameter files do not count, values do).
    pub config_crc32: u32,
    /// The executable that ran the experiments.
    pub executable: ExecutableId,
}

/// An executable, by its size and the CRC-32 of its bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ExecutableId {
    /// Size, bytes.
    pub bytes: u64,
    /// CRC-32 of the file.
    pub crc32: u32,
}

impl ExecutableId {
    /// The id of the file at `path`.
    pub fn of_file(path: &Path) -> Result<Self, RecordError> {
        let data = std::fs::read(path).map_err(io_error(path))?;
        Ok(Self {
            bytes: data.len() as u64,
            crc32: crc32fast::hash(&data),
        })
    }

    /// The id of the running executable.
    pub fn current() -> Result<Self, RecordError> {
        let path = std::env::current_exe().map_err(|source| RecordError::Io {
            path: "the running executable".into(),
            source,
        })?;
        Self::of_file(&path)
    }
}

/// CRC-32 of a text (the configuration digest of [`RunKey::config_crc32`]).
pub fn text_crc32(text: &str) -> u32 {
    crc32fast::hash(text.as_bytes())
}

/// Errors of the record store; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// File I/O.
    #[error("{path}: {source}")]
    Io {
        /// File or folder.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
    /// A record that is not valid JSON of its type (truncated, edited, another format).
    #[error("{path}: not a readable experiment record ({source}); remove it to run that experiment again")]
    Corrupt {
        /// File.
        path: String,
        /// Cause.
        source: serde_json::Error,
    },
    /// A record of another run: another build, configuration, condition or parameters.
    #[error("{path}: a record of another run ({what} differs); use another --out, or run without --resume to replace the records")]
    OtherRun {
        /// File.
        path: String,
        /// The first field of the key that differs.
        what: &'static str,
    },
    /// A record whose seed is not the one of its file name.
    #[error("{path}: holds seed {found}, not {expected}; remove it to run that experiment again")]
    WrongSeed {
        /// File.
        path: String,
        /// Seed of the file name.
        expected: u64,
        /// Seed inside.
        found: u64,
    },
}

#[derive(Serialize, Deserialize)]
struct ExperimentRecord {
    key: RunKey,
    result: ExperimentResult,
}

#[derive(Serialize, Deserialize)]
struct WallRecord {
    key: RunKey,
    wall_s: f64,
}

/// The records of one run in `OUT/experiments/`.
#[derive(Debug, Clone)]
pub struct RecordStore {
    dir: PathBuf,
    key: RunKey,
}

impl RecordStore {
    /// The store of the run with `key` whose output folder is `out` (the folder is created).
    pub fn open(out: &Path, key: RunKey) -> Result<Self, RecordError> {
        let dir = out.join(RECORDS_DIR);
        std::fs::create_dir_all(&dir).map_err(io_error(&dir))?;
        Ok(Self { dir, key })
    }

    /// The record file of `seed`.
    pub fn path_of(&self, seed: u64) -> PathBuf {
        self.dir.join(format!("seed-{seed}.json"))
    }

    fn wall_path(&self) -> PathBuf {
        self.dir.join("wall.json")
    }

    /// Removes every record (a run that does not resume starts empty).
    pub fn clear(&self) -> Result<(), RecordError> {
        for entry in std::fs::read_dir(&self.dir).map_err(io_error(&self.dir))? {
            let p = entry.map_err(io_error(&self.dir))?.path();
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            let record = name.starts_with("seed-") && name.ends_with(".json");
            let ours = record || name == "wall.json" || name.ends_with(".json.tmp");
            if ours {
                std::fs::remove_file(&p).map_err(io_error(&p))?;
            }
        }
        Ok(())
    }

    fn check_key(&self, path: &Path, key: &RunKey) -> Result<(), RecordError> {
        let k = &self.key;
        let what = if key.condition != k.condition {
            "the condition"
        } else if key.pushes != k.pushes {
            "the pushes per experiment"
        } else if key.max_sim_s != k.max_sim_s || key.sample_period_s != k.sample_period_s {
            "--max-sim-s or --sample-period-s"
        } else if key.changes != k.changes {
            "the --change list"
        } else if key.config_crc32 != k.config_crc32 {
            "the configuration"
        } else if key.executable != k.executable {
            "the executable (another build)"
        } else {
            return Ok(());
        };
        Err(RecordError::OtherRun {
            path: path.display().to_string(),
            what,
        })
    }

    /// The recorded result of `seed`, relabelled as experiment `experiment` of this run;
    /// `None` if there is no record.
    pub fn load(
        &self,
        seed: u64,
        experiment: u32,
    ) -> Result<Option<ExperimentResult>, RecordError> {
        let path = self.path_of(seed);
        let Some(rec) = read_json::<ExperimentRecord>(&path)? else {
            return Ok(None);
        };
        self.check_key(&path, &rec.key)?;
        let mut r = rec.result;
        if r.seed != seed || r.pushes.iter().any(|p| p.seed != seed) {
            return Err(RecordError::WrongSeed {
                path: path.display().to_string(),
                expected: seed,
                found: r.seed,
            });
        }
        r.experiment = experiment;
        for p in &mut r.pushes {
            p.experiment = experiment;
        }
        Ok(Some(r))
    }

    /// Writes the record of a finished experiment ([`write_json`]: whole or absent).
    pub fn save(&self, result: &ExperimentResult) -> Result<(), RecordError> {
        let path = self.path_of(result.seed);
        let rec = ExperimentRecord {
            key: self.key.clone(),
            result: result.clone(),
        };
        write_json(&path, &rec)
    }

    /// Wall seconds the earlier invocations of this run spent, up to the last experiment
    /// each finished (0 without a record).
    pub fn prior_wall_s(&self) -> Result<f64, RecordError> {
        let path = self.wall_path();
        let Some(rec) = read_json::<WallRecord>(&path)? else {
            return Ok(0.0);
        };
        self.check_key(&path, &rec.key)?;
        Ok(if rec.wall_s.is_finite() && rec.wall_s >= 0.0 {
            rec.wall_s
        } else {
            0.0
        })
    }

    /// Records `wall_s` as the wall seconds of the run so far.
    pub fn save_wall_s(&self, wall_s: f64) -> Result<(), RecordError> {
        let path = self.wall_path();
        let rec = WallRecord {
            key: self.key.clone(),
            wall_s,
        };
        write_json(&path, &rec)
    }
}

/// The JSON file at `path` as a `T`; `None` if there is no such file.
fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<Option<T>, RecordError> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(io_error(path)(e)),
    };
    serde_json::from_str(&text)
        .map(Some)
        .map_err(|source| RecordError::Corrupt {
            path: path.display().to_string(),
            source,
        })
}

/// Writes `value` as JSON to `path`: to a temporary file first, then renamed, so the file
/// is whole or absent, also when the run is killed.
fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<(), RecordError> {
    let text = serde_json::to_string(value).map_err(|source| RecordError::Corrupt {
        path: path.display().to_string(),
        source,
    })?;
    let tmp = path.with_extension("json.tmp");
    std::fs::write(&tmp, text).map_err(io_error(&tmp))?;
    std::fs::rename(&tmp, path).map_err(io_error(path))
}

/// The [`RecordError::Io`] of an I/O error on `path`.
fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> RecordError {
    let path = path.display().to_string();
    move |source| RecordError::Io { path, source }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::summary::PushRecord;

    fn key() -> RunKey {
        RunKey {
            condition: "oracle".into(),
            pushes: 2,
            max_sim_s: 1000.0,
            sample_period_s: 50.0,
            changes: "[]".into(),
            config_crc32: 7,
            executable: ExecutableId { bytes: 1, crc32: 2 },
        }
    }

    fn result(seed: u64, experiment: u32) -> ExperimentResult {
        ExperimentResult {
            experiment,
            seed,
            pushes: vec![PushRecord {
                experiment,
                seed,
                push: 1,
                push_time_s: 12.5,
                delivered: true,
                sim_end_s: 13.5,
                regions: 1,
                experience: 4,
                reward: 100.0,
            }],
            series: vec![],
            sim_s: 13.5,
        }
    }

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("eslas-records-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn a_saved_experiment_is_read_back_relabelled() {
        let out = dir("roundtrip");
        let store = RecordStore::open(&out, key()).unwrap();
        assert!(store.load(1003, 2).unwrap().is_none());
        store.save(&result(1003, 2)).unwrap();
        let back = store.load(1003, 0).unwrap().unwrap();
        assert_eq!(back.experiment, 0);
        assert_eq!(back.pushes[0].experiment, 0);
        assert_eq!(back.pushes[0].push_time_s, 12.5);
        assert_eq!(back.seed, 1003);
        let _ = std::fs::remove_dir_all(&out);
    }

    #[test]
    fn a_record_of_another_run_is_an_error_naming_what_differs() {
        let out = dir("other");
        RecordStore::open(&out, key())
            .unwrap()
            .save(&result(5, 0))
            .unwrap();
        let mut k = key();
        k.executable.crc32 = 3;
        let e = RecordStore::open(&out, k).unwrap().load(5, 0).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("seed-5.json") && msg.contains("another build"),
            "{msg}"
        );
        let mut k = key();
        k.config_crc32 = 8;
        let e = RecordStore::open(&out, k).unwrap().load(5, 0).unwrap_err();
        assert!(e.to_string().contains("the configuration"), "{e}");
        let _ = std::fs::remove_dir_all(&out);
    }

    #[test]
    fn a_corrupt_or_misplaced_record_is_an_error_naming_the_file() {
        let out = dir("corrupt");
        let store = RecordStore::open(&out, key()).unwrap();
        store.save(&result(9, 0)).unwrap();
        let p = store.path_of(9);
        let text = std::fs::read_to_string(&p).unwrap();
        std::fs::write(&p, &text[..text.len() / 2]).unwrap();
        let e = store.load(9, 0).unwrap_err();
        assert!(matches!(e, RecordError::Corrupt { .. }), "{e}");
        assert!(e.to_string().contains("seed-9.json"), "{e}");
        // a record copied under another seed's name
        std::fs::write(store.path_of(10), &text).unwrap();
        let e = store.load(10, 0).unwrap_err();
        assert!(matches!(e, RecordError::WrongSeed { found: 9, .. }), "{e}");
        let _ = std::fs::remove_dir_all(&out);
    }

    #[test]
    fn wall_seconds_add_up_and_clear_removes_only_records() {
        let out = dir("wall");
        let store = RecordStore::open(&out, key()).unwrap();
        assert_eq!(store.prior_wall_s().unwrap(), 0.0);
        store.save_wall_s(41.5).unwrap();
        assert_eq!(store.prior_wall_s().unwrap(), 41.5);
        store.save(&result(1, 0)).unwrap();
        let other = out.join(RECORDS_DIR).join("notes.txt");
        std::fs::write(&other, "kept").unwrap();
        store.clear().unwrap();
        assert!(store.load(1, 0).unwrap().is_none());
        assert_eq!(store.prior_wall_s().unwrap(), 0.0);
        assert!(other.exists());
        let _ = std::fs::remove_dir_all(&out);
    }

    #[test]
    fn the_executable_id_follows_the_bytes() {
        let out = dir("exe");
        std::fs::create_dir_all(&out).unwrap();
        let f = out.join("bin");
        std::fs::write(&f, b"abc").unwrap();
        let a = ExecutableId::of_file(&f).unwrap();
        std::fs::write(&f, b"abd").unwrap();
        let b = ExecutableId::of_file(&f).unwrap();
        assert_eq!(a.bytes, 3);
        assert_ne!(a, b);
        let _ = std::fs::remove_dir_all(&out);
    }
}
