//! Checkpoints of a node set's knowledge (docs/interfaces.md, "Knowledge that survives
//! crashes"). Pure: no DDS, no clock; file I/O only.
//!
//! Every layer with persistence writes its knowledge file with a [`CheckpointId`] (the
//! run and the tick it was saved after) in a top-level field `checkpoint`, and keeps the
//! checkpoint before it beside it ([`previous`], `<file>.prev`). In lockstep every layer
//! saves after the same ticks, so the files of the set hold the same ids; the two layer
//! processes do not save at the same instant, though, so a `kill -9` between them can
//! leave one layer a checkpoint ahead. On resume, [`choose`] picks the newest checkpoint
//! that every layer of the set holds (its file or its `.prev`): a consistent pair. A set
//! without one is a mismatch, treated like a corrupt file (set aside, refuse to start
//! unless `start_fresh`).
//!
//! When to save: [`EpisodeClock`] marks an episode end from the perception alone (a
//! configured property that counts time since the episode began goes back), which every
//! layer sees in the same tick.

use std::path::{Path, PathBuf};

use eslas_msgs::Perception;
use serde::{Deserialize, Serialize};

/// Which checkpoint a knowledge file holds: written into every layer's file.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct CheckpointId {
    /// The run that wrote it (parameter `run_id`, set per launch by the launch script).
    pub run: String,
    /// The tick it was saved after (lockstep: the same in every layer; free-running: the
    /// node's last perception).
    pub tick: u64,
    /// Written in lockstep (then the tick is common to the set).
    pub lockstep: bool,
}

impl CheckpointId {
    /// Do two layers' checkpoints form a matched pair? The same run and, when both were
    /// written in lockstep, the same tick (free-running layers save on their own
    /// schedules, so only the run is common).
    pub fn matches(&self, other: &CheckpointId) -> bool {
        self.run == other.run && (!(self.lockstep && other.lockstep) || self.tick == other.tick)
    }
}

impl std::fmt::Display for CheckpointId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "run `{}` tick {}{}",
            self.run,
            self.tick,
            if self.lockstep { "" } else { " (free-running)" }
        )
    }
}

/// What a knowledge file holds, as far as the set check is concerned.
#[derive(Debug, Clone, PartialEq)]
pub enum FileId {
    /// No such file.
    Absent,
    /// A file with this checkpoint (`None`: written before checkpoint ids existed).
    Id(Option<CheckpointId>),
    /// A file that does not parse as JSON with a valid `checkpoint` field.
    Unreadable(String),
}

/// `<path>.prev`: the checkpoint before the one at `path`.
pub fn previous(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push(".prev");
    PathBuf::from(name)
}

/// Reads the checkpoint id of the knowledge file at `path` (its top-level field
/// `checkpoint`).
pub fn read_id(path: &Path) -> FileId {
    let text = match std::fs::read(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return FileId::Absent,
        Err(e) => return FileId::Unreadable(e.to_string()),
    };
    #[derive(Deserialize)]
    struct Head {
        #[serde(default)]
        checkpoint: Option<CheckpointId>,
    }
    match serde_json::from_slice::<Head>(&text) {
        Ok(h) => FileId::Id(h.checkpoint),
        Err(e) => FileId::Unreadable(e.to_string()),
    }
}

/// Keeps the checkpoint at `path` as [`previous`] before a new one is written (a rename;
/// nothing to do when there is none yet).
pub fn keep_previous(path: &Path) -> Result<(), String> {
    match std::fs::rename(path, previous(path)) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(format!(
            "{}: cannot keep the previous checkpoint: {e}",
            path.display()
        )),
    }
}

/// What [`choose`] decided for one layer.
#[derive(Debug, Clone, PartialEq)]
pub enum Choice {
    /// No file of the set exists: learn from scratch.
    Fresh,
    /// Load the file at this path (the layer's file or its `.prev`).
    Load(PathBuf),
    /// The layer's own file cannot be read (corrupt): the reason.
    Corrupt(String),
    /// The set holds no checkpoint common to every layer: why.
    Mismatch(String),
}

/// The checkpoint layer `own` resumes from, given the knowledge files of the other layers
/// of the set (`peers`, their paths as in parameter `knowledge_set`): the newest one (own
/// file before own `.prev`) whose id every peer holds in its file or its `.prev`. Without
/// peers, the own file as it is. A peer's unreadable file is a mismatch (that peer reports
/// it as corrupt and sets it aside, so no layer resumes alone); an unreadable `.prev`
/// counts as absent.
pub fn choose(own: &Path, peers: &[PathBuf]) -> Choice {
    let cur = read_id(own);
    if let FileId::Unreadable(e) = &cur {
        return Choice::Corrupt(e.clone());
    }
    let prev_path = previous(own);
    let prev = match read_id(&prev_path) {
        FileId::Unreadable(_) => FileId::Absent,
        p => p,
    };
    // each peer's file read once (knowledge files can be large)
    let mut peer_ids: Vec<(PathBuf, Vec<Option<CheckpointId>>)> = Vec::with_capacity(peers.len());
    for p in peers {
        let file = match read_id(p) {
            FileId::Unreadable(e) => {
                return Choice::Mismatch(format!(
                    "the set's file {} cannot be read ({e}): no matched pair",
                    p.display()
                ))
            }
            f => f,
        };
        let ids = [file, read_id(&previous(p))]
            .into_iter()
            .filter_map(|f| match f {
                FileId::Id(id) => Some(id),
                _ => None,
            })
            .collect();
        peer_ids.push((p.clone(), ids));
    }
    let own_ids: Vec<(PathBuf, Option<CheckpointId>)> =
        [(own.to_path_buf(), cur), (prev_path, prev)]
            .into_iter()
            .filter_map(|(p, f)| match f {
                FileId::Id(id) => Some((p, id)),
                _ => None,
            })
            .collect();
    let any_peer = peer_ids.iter().any(|(_, ids)| !ids.is_empty());
    if own_ids.is_empty() {
        return if any_peer {
            Choice::Mismatch(format!(
                "{} has no checkpoint while {} has one",
                own.display(),
                names_with(&peer_ids)
            ))
        } else {
            Choice::Fresh
        };
    }
    if peers.is_empty() {
        return Choice::Load(own_ids[0].0.clone());
    }
    let same = |a: &Option<CheckpointId>, b: &Option<CheckpointId>| match (a, b) {
        (Some(a), Some(b)) => a.matches(b),
        (None, None) => true,
        _ => false,
    };
    for (path, id) in &own_ids {
        if peer_ids
            .iter()
            .all(|(_, ids)| ids.iter().any(|p| same(id, p)))
        {
            return Choice::Load(path.clone());
        }
    }
    let show = |ids: &[Option<CheckpointId>]| {
        if ids.is_empty() {
            "nothing".to_string()
        } else {
            ids.iter()
                .map(|i| {
                    i.as_ref()
                        .map_or("no checkpoint id".into(), |i| i.to_string())
                })
                .collect::<Vec<_>>()
                .join(" / ")
        }
    };
    let own_list: Vec<Option<CheckpointId>> = own_ids.iter().map(|(_, i)| i.clone()).collect();
    let peers_list = peer_ids
        .iter()
        .map(|(p, ids)| format!("{} holds {}", p.display(), show(ids)))
        .collect::<Vec<_>>()
        .join("; ");
    Choice::Mismatch(format!(
        "not a matched pair: {} holds {}; {peers_list}",
        own.display(),
        show(&own_list)
    ))
}

fn names_with(peers: &[(PathBuf, Vec<Option<CheckpointId>>)]) -> String {
    peers
        .iter()
        .filter(|(_, ids)| !ids.is_empty())
        .map(|(p, _)| p.display().to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// Marks episode ends from the perception: parameter `episode_clock`, an
/// `object.property` of the perception that counts time since the current episode began
/// (e.g. the simulator's episode time). The tick whose value is below the last one's
/// begins a new episode: the previous one ended. Every layer reads the same perception of
/// a tick, so every layer sees the end in the same tick. Nothing task-specific in the
/// code: the property is configuration.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct EpisodeClock {
    key: Option<(String, String)>,
    last: Option<f64>,
}

impl EpisodeClock {
    /// From `object.property` (`""`: no clock, never an episode end). An error names what
    /// is wrong.
    pub fn new(spec: &str) -> Result<Self, String> {
        if spec.is_empty() {
            return Ok(Self::default());
        }
        match spec.split_once('.') {
            Some((o, p)) if !o.is_empty() && !p.is_empty() => Ok(Self {
                key: Some((o.to_string(), p.to_string())),
                last: None,
            }),
            _ => Err(format!(
                "episode_clock: `{spec}` is not `object.property` (\"\" = none)"
            )),
        }
    }

    /// Does `p` begin a new episode (its clock went back)? A perception without the
    /// property, or with a non-finite value, changes nothing.
    pub fn ended(&mut self, p: &Perception) -> bool {
        let Some((o, q)) = &self.key else {
            return false;
        };
        let Some(v) = p
            .tuples
            .iter()
            .find(|t| t.object_id == *o && t.property_id == *q)
            .map(|t| t.value)
            .filter(|v| v.is_finite())
        else {
            return false;
        };
        let ended = self.last.is_some_and(|l| v < l);
        self.last = Some(v);
        ended
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use eslas_msgs::PerceptionTuple;

    fn id(run: &str, tick: u64) -> CheckpointId {
        CheckpointId {
            run: run.into(),
            tick,
            lockstep: true,
        }
    }

    fn write(path: &Path, id: Option<&CheckpointId>) {
        let v = serde_json::json!({ "format": "x", "checkpoint": id });
        std::fs::write(path, serde_json::to_vec(&v).unwrap()).unwrap();
    }

    #[test]
    fn the_newest_common_checkpoint_is_chosen() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a.json"), dir.path().join("b.json"));
        let peers = vec![b.clone()];
        assert_eq!(choose(&a, &peers), Choice::Fresh);
        // the same tick in both: the own file
        write(&a, Some(&id("r", 299)));
        write(&b, Some(&id("r", 299)));
        assert_eq!(choose(&a, &peers), Choice::Load(a.clone()));
        // a killed between the two saves of tick 599: b resumes from its .prev
        keep_previous(&b).unwrap();
        write(&b, Some(&id("r", 599)));
        assert_eq!(
            choose(&b, std::slice::from_ref(&a)),
            Choice::Load(previous(&b))
        );
        assert_eq!(choose(&a, &peers), Choice::Load(a.clone()));
        // files of two different runs: a mismatch, named
        write(&a, Some(&id("other", 599)));
        std::fs::remove_file(previous(&b)).unwrap();
        match choose(&a, &peers) {
            Choice::Mismatch(why) => {
                assert!(why.contains("run `other` tick 599"), "{why}");
                assert!(why.contains("run `r` tick 599"), "{why}");
            }
            c => panic!("{c:?}"),
        }
        // one layer's files gone, the other's there
        std::fs::remove_file(&a).unwrap();
        assert!(matches!(choose(&a, &peers), Choice::Mismatch(_)));
        assert!(matches!(
            choose(&b, std::slice::from_ref(&a)),
            Choice::Mismatch(_)
        ));
        // a corrupt own file; for the other layer, a mismatch
        std::fs::write(&a, "{\"format\": tr").unwrap();
        assert!(matches!(choose(&a, &peers), Choice::Corrupt(_)));
        assert!(matches!(
            choose(&b, std::slice::from_ref(&a)),
            Choice::Mismatch(_)
        ));
        // free-running ids match by run
        let fr = |t| CheckpointId {
            lockstep: false,
            ..id("r", t)
        };
        write(&a, Some(&fr(10)));
        write(&b, Some(&fr(17)));
        assert_eq!(choose(&a, &peers), Choice::Load(a.clone()));
        // no peers: the own file as it is
        assert_eq!(choose(&a, &[]), Choice::Load(a.clone()));
        // files without ids (older builds) match each other only
        write(&a, None);
        std::fs::remove_file(previous(&a)).ok();
        write(&b, None);
        assert_eq!(choose(&a, &peers), Choice::Load(a.clone()));
        write(&b, Some(&fr(17)));
        assert!(matches!(choose(&a, &peers), Choice::Mismatch(_)));
    }

    #[test]
    fn an_episode_ends_when_its_clock_goes_back() {
        let p = |v: f64| Perception {
            tuples: vec![PerceptionTuple::new("robot", "episode_time_s", v)],
            ..Default::default()
        };
        let mut c = EpisodeClock::new("robot.episode_time_s").unwrap();
        let ends: Vec<bool> = [0.0, 0.1, 0.2, 0.0, f64::NAN, 0.1, 0.0]
            .iter()
            .map(|v| c.ended(&p(*v)))
            .collect();
        assert_eq!(ends, [false, false, false, true, false, false, true]);
        assert!(!c.ended(&Perception::default()));
        let mut none = EpisodeClock::new("").unwrap();
        assert!(!none.ended(&p(0.0)) && !none.ended(&p(-1.0)));
        assert!(EpisodeClock::new("robot")
            .unwrap_err()
            .contains("object.property"));
    }
}
