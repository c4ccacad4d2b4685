//! The agents' heuristics of one floor, computed once per key and kept: a session's many
//! questions on one floor compute each agent's cost-to-go once. Apart from the floor, so that
//! `floor.rs` and `heuristic.rs` do not include each other.

use crate::floor::Floor;
use crate::hash::FxMap;
use crate::heuristic::{Heuristic, HeuristicKey};
use std::sync::{Arc, Mutex};

/// The cache is small: one entry per distinct agent and restriction (cleared past 4,096).
#[derive(Default)]
pub struct Heuristics {
    map: Mutex<FxMap<HeuristicKey, Arc<Heuristic>>>,
}

impl Heuristics {
    pub fn get(&self, floor: &Floor, key: HeuristicKey) -> Arc<Heuristic> {
        if let Some(h) = self.map.lock().unwrap().get(&key) {
            return h.clone();
        }
        let h = Arc::new(Heuristic::compute(floor, &key));
        let mut cache = self.map.lock().unwrap();
        if cache.len() > 4096 {
            cache.clear();
        }
        cache.insert(key, h.clone());
        h
    }

    pub fn len(&self) -> usize {
        self.map.lock().unwrap().len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}
