//! Each agent's own cost-to-go, ignoring the other agents and time: a backward search from its
//! goal over (vertex, waypoints seen, charge level), lexicographic in (steps, charges). It is an
//! admissible and consistent heuristic for the low level: every plan the low level may find is a
//! walk of this relaxed graph. Where the state space is too large, the fallback (distances to the
//! goal and through each unvisited waypoint, battery ignored) is weaker but still admissible.

use crate::floor::Floor;
use crate::hash::{uv, FxSet};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

pub const UNREACHABLE: u32 = u32::MAX >> 8;
/// The largest (vertex, mask, level) table computed: 16 M entries (64 MB).
pub const TABLE_CAP: usize = 16 << 20;

#[derive(Clone, PartialEq, Eq, Hash, Debug)]
pub struct HeuristicKey {
    pub goal: u32,
    pub waypoints: Vec<u32>,
    /// The battery can run out within the horizon (init battery <= horizon): levels are tracked.
    pub tracked: bool,
    pub no_vertex: Vec<u32>,
    pub no_edge: Vec<u64>,
    /// Stations where the agent may not charge (qc1), or all of them (qc4 with m = 1).
    pub stations_off: Vec<u32>,
    pub no_charges: bool,
}

pub struct Heuristic {
    pub waypoints: Vec<u32>,
    pub full: u32,
    nmask: usize,
    nlevel: usize,
    /// (steps << 8) | min(charges, 255) per (vertex, mask, level), or dist-only fallback tables.
    table: Vec<u32>,
    fallback: Option<Fallback>,
    pub states: usize,
}

struct Fallback {
    to_goal: Vec<u32>,
    to_waypoint: Vec<Vec<u32>>,
}

impl Heuristic {
    /// (steps, charges) still to go from v having seen `mask`, with charge `level` (0 when untracked).
    #[inline]
    pub fn get(&self, v: u32, mask: u32, level: u32) -> (u32, u32) {
        if let Some(fb) = &self.fallback {
            let mut best = fb.to_goal[v as usize];
            for (i, w) in self.waypoints.iter().enumerate() {
                if mask & (1 << i) == 0 {
                    let d = fb.to_waypoint[i][v as usize].saturating_add(fb.to_goal[*w as usize]);
                    best = best.max(d.min(UNREACHABLE));
                }
            }
            return (best, 0);
        }
        let l = (level as usize).min(self.nlevel - 1);
        let x = self.table[(v as usize * self.nmask + mask as usize) * self.nlevel + l];
        if x == u32::MAX {
            (UNREACHABLE, 0)
        } else {
            (x >> 8, x & 0xff)
        }
    }

    pub fn bit(&self, v: u32) -> u32 {
        match self.waypoints.iter().position(|&w| w == v) {
            Some(i) => 1 << i,
            None => 0,
        }
    }

    pub fn compute(floor: &Floor, key: &HeuristicKey) -> Heuristic {
        let mut waypoints = key.waypoints.clone();
        waypoints.sort_unstable();
        waypoints.dedup();
        let nw = waypoints.len();
        let full = if nw >= 32 { u32::MAX } else { (1u32 << nw) - 1 };
        let no_vertex: FxSet<u32> = key.no_vertex.iter().copied().collect();
        let no_edge: FxSet<u64> = key.no_edge.iter().copied().collect();
        let nlevel = if key.tracked { floor.max_battery as usize + 1 } else { 1 };
        let nmask = 1usize << nw.min(24);
        let size = floor.n.saturating_mul(nmask).saturating_mul(nlevel);
        if nw <= 16 && size <= TABLE_CAP {
            let off: FxSet<u32> = key.stations_off.iter().copied().collect();
            let table = lex_backward(floor, key, &waypoints, nmask, nlevel, &no_vertex, &no_edge, &off);
            return Heuristic { waypoints, full, nmask, nlevel, table, fallback: None, states: size };
        }
        let to_goal = distances_to(floor, key.goal, &no_vertex, &no_edge);
        let to_waypoint = waypoints.iter().map(|&w| distances_to(floor, w, &no_vertex, &no_edge)).collect();
        Heuristic {
            waypoints,
            full,
            nmask: 1,
            nlevel: 1,
            table: Vec::new(),
            fallback: Some(Fallback { to_goal, to_waypoint }),
            states: 0,
        }
    }
}

/// Steps to `target` from every vertex along the edges (Dial's buckets: edges cost 1 or 2).
pub fn distances_to(floor: &Floor, target: u32, no_vertex: &FxSet<u32>, no_edge: &FxSet<u64>) -> Vec<u32> {
    let mut dist = vec![UNREACHABLE; floor.n];
    if floor.obstacle[target as usize] || no_vertex.contains(&target) {
        return dist;
    }
    dist[target as usize] = 0;
    let mut buckets: Vec<Vec<u32>> = vec![vec![target]];
    let mut d = 0;
    while d < buckets.len() {
        let bucket = std::mem::take(&mut buckets[d]);
        for y in bucket {
            if dist[y as usize] != d as u32 {
                continue;
            }
            for &(x, dur) in floor.pred(y) {
                if no_vertex.contains(&x) || (!no_edge.is_empty() && no_edge.contains(&uv(x, y))) {
                    continue;
                }
                let nd = d + dur as usize;
                if (nd as u32) < dist[x as usize] {
                    dist[x as usize] = nd as u32;
                    if buckets.len() <= nd {
                        buckets.resize(nd + 1, Vec::new());
                    }
                    buckets[nd].push(x);
                }
            }
        }
        d += 1;
    }
    dist
}

#[allow(clippy::too_many_arguments)]
fn lex_backward(
    floor: &Floor,
    key: &HeuristicKey,
    waypoints: &[u32],
    nmask: usize,
    nlevel: usize,
    no_vertex: &FxSet<u32>,
    no_edge: &FxSet<u64>,
    off: &FxSet<u32>,
) -> Vec<u32> {
    let n = floor.n;
    let tracked = nlevel > 1;
    let top = (nlevel - 1) as u32;
    let full = (nmask - 1) as u32;
    let mut bit = vec![0u32; n];
    for (i, &w) in waypoints.iter().enumerate() {
        bit[w as usize] = 1 << i;
    }
    let blocked = |x: u32| floor.obstacle[x as usize] || no_vertex.contains(&x);
    let can_charge = |x: u32| tracked && !key.no_charges && floor.station[x as usize] && !off.contains(&x);
    let idx = |v: u32, m: u32, l: u32| (v as usize * nmask + m as usize) * nlevel + l as usize;
    let mut cost = vec![u64::MAX; n * nmask * nlevel];
    let mut heap: BinaryHeap<Reverse<(u64, u32)>> = BinaryHeap::new();
    if !blocked(key.goal) {
        for l in 0..nlevel as u32 {
            let i = idx(key.goal, full, l);
            cost[i] = 0;
            heap.push(Reverse((0, i as u32)));
        }
    }
    let pack = |steps: u64, ch: u64| (steps << 16) | ch.min(0xffff);
    while let Some(Reverse((c, i))) = heap.pop() {
        let i = i as usize;
        if cost[i] != c {
            continue;
        }
        let (steps, ch) = (c >> 16, c & 0xffff);
        let l2 = (i % nlevel) as u32;
        let m2 = ((i / nlevel) % nmask) as u32;
        let y = (i / nlevel / nmask) as u32;
        let mut relax = |j: usize, nc: u64, heap: &mut BinaryHeap<Reverse<(u64, u32)>>| {
            if nc < cost[j] {
                cost[j] = nc;
                heap.push(Reverse((nc, j as u32)));
            }
        };
        // predecessors: a wait on y (dur 1), or an edge x -> y (dur 1 or 2)
        let mut preds: Vec<(u32, u8)> = Vec::with_capacity(5);
        preds.push((y, 0)); // duration 0 marks the wait
        for &(x, dur) in floor.pred(y) {
            if blocked(x) || (!no_edge.is_empty() && no_edge.contains(&uv(x, y))) {
                continue;
            }
            preds.push((x, dur));
        }
        for &(x, dur0) in &preds {
            let wait = dur0 == 0;
            let dur = if wait { 1 } else { dur0 as u32 };
            let by = bit[y as usize];
            let masks: [Option<u32>; 2] = if wait {
                [Some(m2), None]
            } else if by != 0 {
                [Some(m2), Some(m2 & !by)]
            } else {
                [Some(m2), None]
            };
            for m in masks.into_iter().flatten() {
                let bx = bit[x as usize];
                if bx != 0 && m & bx == 0 {
                    continue; // standing on a waypoint, it has seen it
                }
                if !tracked {
                    relax(idx(x, m, 0), pack(steps + dur as u64, ch), &mut heap);
                    continue;
                }
                let l = l2 + dur;
                if l <= top {
                    relax(idx(x, m, l), pack(steps + dur as u64, ch), &mut heap);
                }
                if can_charge(x) && ((dur == 1 && l2 == top) || (dur == 2 && top >= 1 && l2 == top - 1)) {
                    for l in 1..=top {
                        relax(idx(x, m, l), pack(steps + dur as u64, ch + 1), &mut heap);
                    }
                }
            }
        }
    }
    cost.into_iter()
        .map(|c| {
            if c == u64::MAX {
                u32::MAX
            } else {
                let steps = (c >> 16).min(UNREACHABLE as u64 - 1) as u32;
                (steps << 8) | ((c & 0xffff).min(255) as u32)
            }
        })
        .collect()
}
