//! Persistence: the experience, the regions (every stored interaction with its region
//! label) and the values of every drive's strategy, the action set and the counters, in
//! a versioned JSON file written atomically (temporary file in the same directory,
//! fsync, rename). The SMDP model is rebuilt from the interactions on load (it is a
//! function of them, Eq. (12), (13)), and the saved values are restored as they were, so a
//! restarted node continues with the same policy.
//!
//! A file that cannot be parsed, or was written by another format version or for
//! another state space, is an error naming the file; it is never overwritten silently
//! ([`load_or_new`] only creates a fresh core when the file does not exist).

use crate::config::StrategyConfig;
use crate::core::{ActionDef, CoreError, StrategyCore};
use crate::interaction::{Interaction, InteractionId};
use crate::regions::RegionId;
use crate::strategy::{AdaptationCounts, RestoreParts, Strategy};
use eslas_runtime::checkpoint::CheckpointId;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Format name in every file.
pub const FORMAT: &str = "eslas_strategy_state";
/// Format version; files of another version are refused.
pub const VERSION: u32 = 1;

/// Error saving or loading.
#[derive(Debug, Error)]
pub enum PersistError {
    /// Reading or writing failed.
    #[error("strategy state `{path}`: {source}")]
    Io {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// The file is not a valid state file.
    #[error("strategy state `{path}` is corrupt: {reason}")]
    Corrupt {
        /// File.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// The file is valid but was written by another version or configuration.
    #[error("strategy state `{path}` is incompatible: {reason}")]
    Incompatible {
        /// File.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// The configuration is invalid.
    #[error(transparent)]
    Core(#[from] CoreError),
}

#[derive(Debug, Serialize, Deserialize)]
struct Header {
    format: String,
    version: u32,
}

#[derive(Debug, Serialize, Deserialize)]
struct SavedAction {
    skill_id: String,
    targets: Vec<String>,
    available: bool,
}

#[derive(Debug, Serialize, Deserialize)]
struct SavedStrategy {
    drive: String,
    regions: Vec<RegionId>,
    next_region: RegionId,
    values: Vec<(RegionId, f64)>,
    recorded: u64,
    counts: [u64; 5],
    interactions: Vec<(Interaction, RegionId)>,
}

#[derive(Debug, Serialize, Deserialize)]
struct Saved {
    format: String,
    version: u32,
    state_dims: Vec<String>,
    state_scales: Vec<f64>,
    beta_per_s: f64,
    actions: Vec<SavedAction>,
    catalog_version: Option<u32>,
    next_id: InteractionId,
    command_id: u64,
    followed: String,
    epsilon: f64,
    decisions: u64,
    strategies: Vec<SavedStrategy>,
    /// The checkpoint this file holds (`eslas_runtime::checkpoint`); absent in files of
    /// older builds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    checkpoint: Option<CheckpointId>,
}

fn saved_strategy(st: &Strategy) -> SavedStrategy {
    let c = st.counts();
    let mut values: Vec<(RegionId, f64)> = st
        .planner()
        .values()
        .iter()
        .map(|(k, v)| (*k, *v))
        .collect();
    values.sort_by_key(|x| x.0);
    SavedStrategy {
        drive: st.drive().to_string(),
        regions: st.regions().region_ids().collect(),
        next_region: st.regions().next_region_id(),
        values,
        recorded: st.recorded(),
        counts: [
            c.transition_splits,
            c.failure_splits,
            c.reward_splits,
            c.chain_merges,
            c.sibling_merges,
        ],
        interactions: st
            .experience()
            .filter_map(|i| st.regions().region_of_point(i.id).map(|r| (i.clone(), r)))
            .collect(),
    }
}

/// Save atomically to `path` (temporary file + rename).
pub fn save(core: &StrategyCore, path: &Path) -> Result<(), PersistError> {
    save_checkpoint(core, path, None)
}

/// [`save`] with checkpoint `id` in the file (its top-level field `checkpoint`, read by
/// `eslas_runtime::checkpoint::read_id`).
pub fn save_checkpoint(
    core: &StrategyCore,
    path: &Path,
    id: Option<&CheckpointId>,
) -> Result<(), PersistError> {
    let saved = Saved {
        format: FORMAT.into(),
        version: VERSION,
        state_dims: core.cfg.state_dims.clone(),
        state_scales: core.cfg.state_scales.clone(),
        beta_per_s: core.cfg.beta_per_s,
        actions: core
            .actions
            .iter()
            .map(|a| SavedAction {
                skill_id: a.skill_id.clone(),
                targets: a.targets.clone(),
                available: a.available,
            })
            .collect(),
        catalog_version: core.catalog_version,
        next_id: core.next_id,
        command_id: core.command_id,
        followed: core.followed().to_string(),
        epsilon: core.explorer.epsilon(),
        decisions: core.explorer.decisions(),
        strategies: core.strategies.values().map(saved_strategy).collect(),
        checkpoint: id.cloned(),
    };
    let io = |source| PersistError::Io {
        path: path.to_path_buf(),
        source,
    };
    let bytes = serde_json::to_vec(&saved).map_err(|e| PersistError::Corrupt {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })?;
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "state".into());
    let tmp = dir.join(format!(".{name}.tmp"));
    {
        let mut f = std::fs::File::create(&tmp).map_err(io)?;
        f.write_all(&bytes).map_err(io)?;
        f.sync_all().map_err(io)?;
    }
    std::fs::rename(&tmp, path).map_err(io)?;
    Ok(())
}

/// Load a core saved by [`save`], with `cfg` (whose state space must match the file's).
pub fn load(cfg: StrategyConfig, path: &Path) -> Result<StrategyCore, PersistError> {
    let bytes = std::fs::read(path).map_err(|source| PersistError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let corrupt = |reason: String| PersistError::Corrupt {
        path: path.to_path_buf(),
        reason,
    };
    let incompatible = |reason: String| PersistError::Incompatible {
        path: path.to_path_buf(),
        reason,
    };
    let header: Header = serde_json::from_slice(&bytes).map_err(|e| corrupt(e.to_string()))?;
    if header.format != FORMAT {
        return Err(incompatible(format!(
            "format `{}`, expected `{FORMAT}`",
            header.format
        )));
    }
    if header.version != VERSION {
        return Err(incompatible(format!(
            "version {}, this build reads {VERSION}",
            header.version
        )));
    }
    let saved: Saved = serde_json::from_slice(&bytes).map_err(|e| corrupt(e.to_string()))?;
    if saved.state_dims != cfg.state_dims || saved.state_scales != cfg.state_scales {
        return Err(incompatible(format!(
            "state {:?} / scales {:?}, configured {:?} / {:?}",
            saved.state_dims, saved.state_scales, cfg.state_dims, cfg.state_scales
        )));
    }
    if saved.beta_per_s != cfg.beta_per_s {
        return Err(incompatible(format!(
            "beta {} , configured {}",
            saved.beta_per_s, cfg.beta_per_s
        )));
    }
    if saved.actions.first().map(|a| a.skill_id.as_str()) != Some(eslas_msgs::SkillCommand::TRAIN) {
        return Err(corrupt("the first action is not `train`".into()));
    }
    let mut core = StrategyCore::new(cfg.clone())?;
    core.actions = saved
        .actions
        .into_iter()
        .map(|a| ActionDef {
            skill_id: a.skill_id,
            targets: a.targets,
            available: a.available,
        })
        .collect();
    core.catalog_version = saved.catalog_version;
    core.explorer.restore(saved.epsilon, saved.decisions);
    let n_actions = core.actions.len() as u32;
    for s in saved.strategies {
        for (i, _) in &s.interactions {
            if i.action >= n_actions {
                return Err(corrupt(format!(
                    "drive `{}`: interaction {} uses action {} of {}",
                    s.drive, i.id, i.action, n_actions
                )));
            }
            if i.start.len() != cfg.state_dims.len() || i.end.len() != cfg.state_dims.len() {
                return Err(corrupt(format!(
                    "drive `{}`: interaction {} has a state of the wrong size",
                    s.drive, i.id
                )));
            }
            if i.id >= saved.next_id {
                return Err(corrupt(format!(
                    "drive `{}`: interaction {} not below next id {}",
                    s.drive, i.id, saved.next_id
                )));
            }
        }
        let mut st = Strategy::new(&s.drive, &cfg).map_err(|e| corrupt(e.to_string()))?;
        let c = s.counts;
        st.restore_parts(RestoreParts {
            interactions: s.interactions,
            pending: None,
            region_ids: s.regions,
            next_region: s.next_region,
            values: s.values,
            recorded: s.recorded,
            counts: AdaptationCounts {
                transition_splits: c[0],
                failure_splits: c[1],
                reward_splits: c[2],
                chain_merges: c[3],
                sibling_merges: c[4],
            },
        })
        .map_err(|e| corrupt(e.to_string()))?;
        core.insert_restored(s.drive, st);
    }
    core.set_restored_counters(saved.next_id, saved.command_id, saved.followed);
    Ok(core)
}

/// [`load`] if `path` exists, else a fresh core. A file that exists but cannot be loaded
/// is an error (the caller must not overwrite it).
pub fn load_or_new(cfg: StrategyConfig, path: &Path) -> Result<(StrategyCore, bool), PersistError> {
    if path.exists() {
        Ok((load(cfg, path)?, true))
    } else {
        Ok((StrategyCore::new(cfg)?, false))
    }
}
