//! Persistence of AMAF's knowledge (models, actions, scores, the CENTRAL LOG's recent
//! data): one versioned JSON file, written atomically (temporary file + rename), restored
//! at start. A corrupt or incompatible file is reported by name and never overwritten by
//! the loader.

use crate::config::AmafConfig;
use crate::core::Knowledge;
use eslas_runtime::checkpoint::CheckpointId;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Format version of the persistence file.
pub const FORMAT_VERSION: u32 = 1;

/// Persistence errors, each naming the file.
#[derive(Debug, Error)]
pub enum PersistError {
    /// Reading or writing failed.
    #[error("persist: I/O error on {path}: {source}")]
    Io {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// The file is not a valid AMAF knowledge file.
    #[error("persist: corrupt knowledge file {path}: {reason}")]
    Corrupt {
        /// File.
        path: PathBuf,
        /// Reason.
        reason: String,
    },
    /// The file is valid but incompatible with this build or configuration.
    #[error("persist: incompatible knowledge file {path}: {reason}")]
    Incompatible {
        /// File.
        path: PathBuf,
        /// Reason.
        reason: String,
    },
}

#[derive(Serialize, Deserialize)]
struct Snapshot {
    format: String,
    version: u32,
    dof: usize,
    knowledge: Knowledge,
}

#[derive(Serialize)]
struct SnapshotRef<'a> {
    format: &'a str,
    version: u32,
    dof: usize,
    knowledge: &'a Knowledge,
    /// The checkpoint this file holds (`eslas_runtime::checkpoint::read_id` reads it; the
    /// loader ignores it).
    #[serde(skip_serializing_if = "Option::is_none")]
    checkpoint: Option<&'a CheckpointId>,
}

/// Writes `k` to `path` atomically.
pub fn save(path: &Path, cfg: &AmafConfig, k: &Knowledge) -> Result<(), PersistError> {
    save_checkpoint(path, cfg, k, None)
}

/// [`save`] with checkpoint `id` in the file (its top-level field `checkpoint`).
pub fn save_checkpoint(
    path: &Path,
    cfg: &AmafConfig,
    k: &Knowledge,
    id: Option<&CheckpointId>,
) -> Result<(), PersistError> {
    let io = |source| PersistError::Io {
        path: path.to_path_buf(),
        source,
    };
    let snap = SnapshotRef {
        format: "eslas_amaf",
        version: FORMAT_VERSION,
        dof: cfg.dof,
        knowledge: k,
        checkpoint: id,
    };
    let text = serde_json::to_vec(&snap).map_err(|e| PersistError::Corrupt {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })?;
    if let Some(dir) = path.parent() {
        if !dir.as_os_str().is_empty() {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
    }
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    {
        let mut f = std::fs::File::create(&tmp).map_err(io)?;
        f.write_all(&text).map_err(io)?;
        f.sync_all().map_err(io)?;
    }
    std::fs::rename(&tmp, path).map_err(io)?;
    Ok(())
}

/// Reads the knowledge at `path`; `Ok(None)` if the file does not exist.
pub fn load(path: &Path, cfg: &AmafConfig) -> Result<Option<Knowledge>, PersistError> {
    let text = match std::fs::read(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(source) => {
            return Err(PersistError::Io {
                path: path.to_path_buf(),
                source,
            })
        }
    };
    let snap: Snapshot = serde_json::from_slice(&text).map_err(|e| PersistError::Corrupt {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })?;
    if snap.format != "eslas_amaf" {
        return Err(PersistError::Corrupt {
            path: path.to_path_buf(),
            reason: format!("format `{}`", snap.format),
        });
    }
    if snap.version != FORMAT_VERSION {
        return Err(PersistError::Incompatible {
            path: path.to_path_buf(),
            reason: format!(
                "version {} (this build reads {FORMAT_VERSION})",
                snap.version
            ),
        });
    }
    if snap.dof != cfg.dof {
        return Err(PersistError::Incompatible {
            path: path.to_path_buf(),
            reason: format!("dof {} but the configuration has {}", snap.dof, cfg.dof),
        });
    }
    let mut k = snap.knowledge;
    k.registry.rebuild();
    Ok(Some(k))
}
