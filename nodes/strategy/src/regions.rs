//! Abstract regions s in S by nearest neighbour over the stored start states (Sec.
//! III-B.3, footnote 3): every stored point (an interaction's scaled start state o_t1)
//! carries a region label; an observation belongs to the region of its nearest stored
//! point. Splitting a region relabels some of its points; the experience heuristic
//! removes points. The spatial index is a `kiddo` 5 k-d tree with add/remove/query at
//! run time.
//!
//! kiddo's mutable tree cannot hold more than its bucket size of items at exactly the
//! same coordinates, so points with identical coordinates are grouped: only the first
//! of a group is in the tree, and the group answers with that point's label.

use crate::interaction::InteractionId;
use kiddo::{KdTree, SquaredEuclidean};
use std::collections::{BTreeMap, BTreeSet, HashMap};
use thiserror::Error;

/// Region id (stable while the region exists; never reused).
pub type RegionId = u32;

/// Error of the region index.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RegionError {
    /// A point has the wrong number of coordinates.
    #[error("region index: point has {got} coordinates, expected {expected}")]
    Dims {
        /// Given.
        got: usize,
        /// Expected.
        expected: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("region index: point {0} has a non-finite coordinate")]
    NotFinite(InteractionId),
    /// The id is already stored.
    #[error("region index: point {0} already stored")]
    Duplicate(InteractionId),
    /// The id is not stored.
    #[error("region index: point {0} unknown")]
    UnknownPoint(InteractionId),
    /// The dimension is not supported.
    #[error("region index: {0} dimensions not supported (1..=8)")]
    Unsupported(usize),
}

macro_rules! trees {
    ($($v:ident = $k:literal),*) => {
        enum Tree { $($v(Box<KdTree<f64, $k>>)),* }
        impl Tree {
            fn new(k: usize) -> Option<Self> {
                match k { $($k => Some(Tree::$v(Box::new(KdTree::new()))),)* _ => None }
            }
            fn add(&mut self, p: &[f64], item: u64) {
                match self { $(Tree::$v(t) => if let Ok(a) = <[f64; $k]>::try_from(p) { t.add(&a, item) },)* }
            }
            fn remove(&mut self, p: &[f64], item: u64) {
                match self { $(Tree::$v(t) => if let Ok(a) = <[f64; $k]>::try_from(p) { t.remove(&a, item); },)* }
            }
            fn nearest(&self, p: &[f64]) -> Option<(f64, u64)> {
                match self { $(Tree::$v(t) => {
                    if t.size() == 0 { return None; }
                    let a = <[f64; $k]>::try_from(p).ok()?;
                    let n = t.nearest_one::<SquaredEuclidean>(&a);
                    Some((n.distance, n.item))
                })* }
            }
        }
    };
}
trees!(
    D1 = 1,
    D2 = 2,
    D3 = 3,
    D4 = 4,
    D5 = 5,
    D6 = 6,
    D7 = 7,
    D8 = 8
);

struct Point {
    coords: Vec<f64>,
    region: RegionId,
}

/// The region index: points, labels, members per region.
pub struct Regions {
    dims: usize,
    tree: Tree,
    points: HashMap<InteractionId, Point>,
    groups: HashMap<Vec<u64>, Vec<InteractionId>>,
    members: BTreeMap<RegionId, BTreeSet<InteractionId>>,
    next_region: RegionId,
}

impl std::fmt::Debug for Regions {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Regions")
            .field("dims", &self.dims)
            .field("points", &self.points.len())
            .field("regions", &self.members.len())
            .finish()
    }
}

fn key(p: &[f64]) -> Vec<u64> {
    // +0.0 and -0.0 are the same point.
    p.iter()
        .map(|v| if *v == 0.0 { 0 } else { v.to_bits() })
        .collect()
}

impl Regions {
    /// An index of `dims`-dimensional points with one empty region, id 0 (at the start all
    /// states belong to one region, Sec. III-B.3).
    pub fn new(dims: usize) -> Result<Self, RegionError> {
        let tree = Tree::new(dims).ok_or(RegionError::Unsupported(dims))?;
        let mut members = BTreeMap::new();
        members.insert(0, BTreeSet::new());
        Ok(Self {
            dims,
            tree,
            points: HashMap::new(),
            groups: HashMap::new(),
            members,
            next_region: 1,
        })
    }

    /// Rebuild from saved parts: regions (id, points) and the next free region id.
    pub fn restore(
        dims: usize,
        regions: &[RegionId],
        points: impl IntoIterator<Item = (InteractionId, Vec<f64>, RegionId)>,
        next_region: RegionId,
    ) -> Result<Self, RegionError> {
        let mut r = Self::new(dims)?;
        r.members.clear();
        for id in regions {
            r.members.insert(*id, BTreeSet::new());
        }
        if r.members.is_empty() {
            r.members.insert(0, BTreeSet::new());
        }
        for (id, c, reg) in points {
            r.members.entry(reg).or_default();
            r.insert(id, c, reg)?;
        }
        r.next_region = next_region.max(r.members.keys().next_back().map_or(0, |m| m + 1));
        Ok(r)
    }

    /// Dimension d.
    pub fn dims(&self) -> usize {
        self.dims
    }

    /// Number of stored points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// True with no stored points.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Number of regions.
    pub fn region_count(&self) -> usize {
        self.members.len()
    }

    /// Region ids, ascending.
    pub fn region_ids(&self) -> impl Iterator<Item = RegionId> + '_ {
        self.members.keys().copied()
    }

    /// True if the region exists.
    pub fn contains_region(&self, r: RegionId) -> bool {
        self.members.contains_key(&r)
    }

    /// The next id a new region gets.
    pub fn next_region_id(&self) -> RegionId {
        self.next_region
    }

    /// Points of region `r`, ascending by id (= by time).
    pub fn members(&self, r: RegionId) -> Option<&BTreeSet<InteractionId>> {
        self.members.get(&r)
    }

    /// Create a new, empty region.
    pub fn new_region(&mut self) -> RegionId {
        let id = self.next_region;
        self.next_region += 1;
        self.members.insert(id, BTreeSet::new());
        id
    }

    /// Delete an empty region (no-op if it has points or is the last region).
    pub fn remove_region_if_empty(&mut self, r: RegionId) -> bool {
        if self.members.len() > 1 && self.members.get(&r).is_some_and(|m| m.is_empty()) {
            self.members.remove(&r);
            true
        } else {
            false
        }
    }

    /// The label of a stored point.
    pub fn region_of_point(&self, id: InteractionId) -> Option<RegionId> {
        self.points.get(&id).map(|p| p.region)
    }

    /// Coordinates of a stored point.
    pub fn coords(&self, id: InteractionId) -> Option<&[f64]> {
        self.points.get(&id).map(|p| p.coords.as_slice())
    }

    fn check(&self, id: InteractionId, c: &[f64]) -> Result<(), RegionError> {
        if c.len() != self.dims {
            return Err(RegionError::Dims {
                got: c.len(),
                expected: self.dims,
            });
        }
        if c.iter().any(|v| !v.is_finite()) {
            return Err(RegionError::NotFinite(id));
        }
        Ok(())
    }

    /// Store point `id` at `coords` with label `region` (created if missing).
    pub fn insert(
        &mut self,
        id: InteractionId,
        coords: Vec<f64>,
        region: RegionId,
    ) -> Result<(), RegionError> {
        self.check(id, &coords)?;
        if self.points.contains_key(&id) {
            return Err(RegionError::Duplicate(id));
        }
        let g = self.groups.entry(key(&coords)).or_default();
        if g.is_empty() {
            self.tree.add(&coords, id);
        }
        g.push(id);
        self.members.entry(region).or_default().insert(id);
        self.points.insert(id, Point { coords, region });
        Ok(())
    }

    /// Remove point `id`; returns its label.
    pub fn remove(&mut self, id: InteractionId) -> Result<RegionId, RegionError> {
        let p = self
            .points
            .remove(&id)
            .ok_or(RegionError::UnknownPoint(id))?;
        let k = key(&p.coords);
        if let Some(g) = self.groups.get_mut(&k) {
            let was_rep = g.first() == Some(&id);
            g.retain(|x| *x != id);
            if was_rep {
                self.tree.remove(&p.coords, id);
                if let Some(next) = g.first() {
                    self.tree.add(&p.coords, *next);
                }
            }
            if g.is_empty() {
                self.groups.remove(&k);
            }
        }
        if let Some(m) = self.members.get_mut(&p.region) {
            m.remove(&id);
        }
        Ok(p.region)
    }

    /// Move point `id` to region `to` (created if missing); returns the old label.
    pub fn relabel(&mut self, id: InteractionId, to: RegionId) -> Result<RegionId, RegionError> {
        let p = self
            .points
            .get_mut(&id)
            .ok_or(RegionError::UnknownPoint(id))?;
        let from = p.region;
        if from != to {
            p.region = to;
            if let Some(m) = self.members.get_mut(&from) {
                m.remove(&id);
            }
            self.members.entry(to).or_default().insert(id);
        }
        Ok(from)
    }

    /// The nearest stored point to `coords` (its id and squared distance).
    pub fn nearest_point(&self, coords: &[f64]) -> Option<(InteractionId, f64)> {
        if coords.len() != self.dims || coords.iter().any(|v| !v.is_finite()) {
            return None;
        }
        self.tree.nearest(coords).map(|(d, i)| (i, d))
    }

    /// The region of an observation: the label of its nearest stored point, or the lowest
    /// region id when nothing is stored yet.
    pub fn lookup(&self, coords: &[f64]) -> RegionId {
        self.nearest_point(coords)
            .and_then(|(i, _)| self.region_of_point(i))
            .unwrap_or_else(|| self.members.keys().next().copied().unwrap_or(0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn starts_with_one_region_and_lookups_by_nearest_neighbour() {
        let mut r = Regions::new(2).unwrap();
        assert_eq!(r.region_count(), 1);
        assert_eq!(r.lookup(&[0.3, 0.3]), 0);
        let b = r.new_region();
        r.insert(1, vec![0.0, 0.0], 0).unwrap();
        r.insert(2, vec![1.0, 1.0], b).unwrap();
        assert_eq!(r.lookup(&[0.2, 0.1]), 0);
        assert_eq!(r.lookup(&[0.9, 0.6]), b);
        r.relabel(1, b).unwrap();
        assert_eq!(r.lookup(&[0.2, 0.1]), b);
        assert_eq!(r.members(b).unwrap().len(), 2);
        assert!(r.remove_region_if_empty(0));
        assert_eq!(r.region_count(), 1);
        assert!(!r.remove_region_if_empty(b), "the last region stays");
    }

    #[test]
    fn remove_and_many_duplicates() {
        let mut r = Regions::new(3).unwrap();
        for i in 0..200 {
            r.insert(i, vec![0.5, 0.5, 0.5], 0).unwrap();
        }
        r.insert(1000, vec![2.0, 2.0, 2.0], 0).unwrap();
        for i in 0..199 {
            r.remove(i).unwrap();
        }
        assert_eq!(r.nearest_point(&[0.4, 0.5, 0.5]).unwrap().0, 199);
        r.remove(199).unwrap();
        assert_eq!(r.nearest_point(&[0.4, 0.5, 0.5]).unwrap().0, 1000);
        assert!(matches!(r.remove(5), Err(RegionError::UnknownPoint(5))));
    }

    #[test]
    fn rejects_bad_points() {
        let mut r = Regions::new(2).unwrap();
        assert!(matches!(
            r.insert(1, vec![0.0], 0),
            Err(RegionError::Dims { .. })
        ));
        assert!(matches!(
            r.insert(1, vec![f64::NAN, 0.0], 0),
            Err(RegionError::NotFinite(1))
        ));
        r.insert(1, vec![0.0, 0.0], 0).unwrap();
        assert!(matches!(
            r.insert(1, vec![1.0, 0.0], 0),
            Err(RegionError::Duplicate(1))
        ));
        assert!(Regions::new(9).is_err());
        assert_eq!(r.nearest_point(&[f64::NAN, 0.0]), None);
    }

    #[test]
    fn restore_rebuilds() {
        let r =
            Regions::restore(1, &[0, 3], vec![(1, vec![0.0], 0), (2, vec![1.0], 3)], 4).unwrap();
        assert_eq!(r.lookup(&[0.9]), 3);
        assert_eq!(r.next_region_id(), 4);
    }
}
