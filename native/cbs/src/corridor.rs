//! Corridor reasoning (after Li et al., "Pairwise symmetry reasoning for multi-agent path
//! finding search", AIJ 2021), derived again for this model.
//!
//! A corridor is a chain e1 = c0, c1, .., ck = e2 whose inner vertices c1..c(k-1) have exactly two
//! neighbours, joined by NORMAL edges in both directions (a normal move may cross an opposite slow
//! traversal in this model, so slow or one-way edges void the argument). When a1 crosses it from
//! e1 to e2 and a2 from e2 to e1 and they conflict inside, every plan has
//!     a1 not on e2 at any time 0..=R1   or   a2 not on e1 at any time 0..=R2,
//!     R1 = min(t1'(e2) - 1, t2(e1) + k),   R2 = min(t2'(e1) - 1, t1(e2) + k),
//! where t(e) is a lower bound on the agent's first arrival at e and t'(e) a lower bound on its
//! first arrival at e not coming out of the corridor. Proof: if both fail, a1 first reaches e2 at
//! T1 <= R1 < t1'(e2), so it came out of the corridor, and since it did not start inside (required
//! below) it entered at e1 at some E1 and stayed inside until T1 >= E1 + k; likewise a2 with E2, T2.
//! Two agents on a line cannot pass each other without a vertex collision or a normal-edge swap, so
//! the intervals [E1, T1] and [E2, T2] are disjoint: T1 < E2 gives T2 >= E2 + k > t1(e2) + k >= R2,
//! T2 < E1 gives T1 > t2(e1) + k >= R1, a contradiction either way. The bounds used here are the
//! earliest arrivals under the agent's vertex, range and edge constraints of the node (its other
//! constraints, its battery, waypoints and the other agents ignored): every plan of the subtree
//! keeps those constraints, so they are lower bounds there. The argument needs nothing of
//! batteries, waypoints or query constraints, so it holds for every agent whose start is not
//! inside the corridor. It applies only where both branches cut the agents' current paths (else
//! the plain split is used). Static distances alone (as first built) give the same split with
//! smaller ranges, which the search then has to split again, often many times, on room floors'
//! doors.

use crate::floor::Floor;
use crate::hash::{uvt, vt, FxMap, FxSet};
use crate::heuristic::UNREACHABLE;
use crate::problem::{Constraint, Path, NEVER};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// An agent's vertex, range and edge constraints: what its arrival bounds respect.
#[derive(Default)]
pub struct Blocks {
    vertex: FxSet<u64>,
    ranges: FxMap<u32, Vec<(u32, u32)>>,
    edge: FxSet<u64>,
    /// The latest time a constraint names: beyond it the static distance is exact.
    last: u32,
}

impl Blocks {
    pub fn of<'c>(cons: impl Iterator<Item = &'c Constraint>) -> Blocks {
        let mut b = Blocks::default();
        for c in cons {
            match *c {
                Constraint::Vertex { v, t } => {
                    b.vertex.insert(vt(v, t));
                    b.last = b.last.max(t);
                }
                Constraint::Range { v, lo, hi } => {
                    b.ranges.entry(v).or_default().push((lo, hi));
                    b.last = b.last.max(if hi == NEVER { lo } else { hi });
                }
                Constraint::EdgeStart { u, v, t } => {
                    b.edge.insert(uvt(u, v, t));
                    b.last = b.last.max(t);
                }
                _ => {}
            }
        }
        b
    }

    fn vertex_ok(&self, v: u32, t: u32) -> bool {
        !self.vertex.contains(&vt(v, t))
            && self.ranges.get(&v).is_none_or(|rs| !rs.iter().any(|&(lo, hi)| lo <= t && t <= hi))
    }

    /// A lower bound on the first time an agent on `start` at 0 reaches `target`, never earlier
    /// than `cap` is needed (the bound is min(arrival, cap)): a space-time A* over (vertex, time)
    /// with `to_target` (static distances to the target, UNREACHABLE where a vertex is blocked) as
    /// its heuristic, which is exact beyond the last constrained time (a range to NEVER counts
    /// up to its start only, so the bound stays below there).
    pub fn arrival(&self, floor: &Floor, start: u32, target: u32, to_target: &[u32], cap: u32) -> u32 {
        let h = |v: u32| to_target[v as usize];
        if h(start) >= UNREACHABLE {
            return UNREACHABLE.min(cap);
        }
        let mut open: BinaryHeap<Reverse<(u32, Reverse<u32>, u32)>> = BinaryHeap::new();
        let mut closed: FxSet<u64> = FxSet::default();
        open.push(Reverse((h(start), Reverse(0), start)));
        while let Some(Reverse((f, Reverse(t), v))) = open.pop() {
            if f >= cap {
                return cap;
            }
            if v == target || t >= self.last {
                return f;
            }
            if !closed.insert(vt(v, t)) {
                continue;
            }
            let mut push = |w: u32, tw: u32| {
                if h(w) < UNREACHABLE && self.vertex_ok(w, tw) && !closed.contains(&vt(w, tw)) {
                    open.push(Reverse((tw + h(w), Reverse(tw), w)));
                }
            };
            push(v, t + 1);
            for &(w, d) in floor.succ(v) {
                if !self.edge.contains(&uvt(v, w, t)) {
                    push(w, t + d as u32);
                }
            }
        }
        UNREACHABLE.min(cap)
    }
}

/// Undirected neighbours of v joined both ways by normal edges, or None if v has an edge that
/// is slow or one-way.
fn neighbours(floor: &Floor, v: u32) -> Option<Vec<u32>> {
    let out = floor.succ(v);
    let inn = floor.pred(v);
    if out.len() != inn.len() {
        return None;
    }
    let mut ns = Vec::with_capacity(out.len());
    for &(w, d) in out {
        if d != 1 || floor.edge(w, v) != Some(1) {
            return None;
        }
        ns.push(w);
    }
    Some(ns)
}

fn inner(floor: &Floor, v: u32) -> Option<[u32; 2]> {
    match neighbours(floor, v) {
        Some(ns) if ns.len() == 2 => Some([ns[0], ns[1]]),
        _ => None,
    }
}

/// The corridor through inner vertex v: (chain from e1 to e2 inclusive), or None.
pub fn corridor_at(floor: &Floor, v: u32) -> Option<Vec<u32>> {
    let [l, r] = inner(floor, v)?;
    let walk = |mut prev: u32, mut cur: u32| -> Option<Vec<u32>> {
        let mut out = vec![cur];
        let mut steps = 0;
        while let Some([a, b]) = inner(floor, cur) {
            let next = if a == prev { b } else { a };
            prev = cur;
            cur = next;
            out.push(cur);
            steps += 1;
            if cur == v || steps > floor.n {
                return None; // a cycle of inner vertices
            }
        }
        Some(out)
    };
    let left = walk(v, l)?;
    let right = walk(v, r)?;
    let mut chain: Vec<u32> = left.into_iter().rev().collect();
    chain.push(v);
    chain.extend(right);
    if chain.first() == chain.last() {
        return None;
    }
    Some(chain)
}

/// The endpoint the agent was last on before t, and the one it is first on after t, if any.
fn crossing(path: &Path, t: u32, e1: u32, e2: u32) -> Option<(u32, u32)> {
    let p = &path.pos;
    let t = (t as usize).min(p.len() - 1);
    let before = p[..=t].iter().rev().find(|&&x| x == e1 || x == e2).copied()?;
    let after = p[t..].iter().find(|&&x| x == e1 || x == e2).copied()?;
    Some((before, after))
}

fn first_at(path: &Path, v: u32) -> Option<u32> {
    path.pos.iter().position(|&x| x == v).map(|t| t as u32)
}

/// The corridor split for a conflict between a1 (path p1, start s1) and a2 at inner vertex v
/// around time t: the two branches' constraints, or None where the reasoning does not apply.
/// `arrive(i, e, blocked, cap)`: agent i's (0: a1, 1: a2) arrival bound at e, avoiding `blocked`
/// ([`Blocks::arrival`]).
pub fn split(
    floor: &Floor,
    v: u32,
    t: u32,
    p1: &Path,
    p2: &Path,
    arrive: &mut dyn FnMut(usize, u32, Option<&FxSet<u32>>, u32) -> u32,
) -> Option<[(u32, Constraint); 2]> {
    let chain = corridor_at(floor, v)?;
    let (e1, e2) = (chain[0], *chain.last().unwrap());
    let k = (chain.len() - 1) as u32;
    let interior: FxSet<u32> = chain[1..chain.len() - 1].iter().copied().collect();
    let (s1, s2) = (p1.pos[0], p2.pos[0]);
    if interior.contains(&s1) || interior.contains(&s2) {
        return None;
    }
    // directions: a1 from e1 to e2 and a2 from e2 to e1 (swap the names of the ends to fit a1)
    let (b1, f1) = crossing(p1, t, e1, e2)?;
    let (b2, f2) = crossing(p2, t, e1, e2)?;
    if b1 == f1 || b2 == f2 || b1 != f2 || b2 != f1 {
        return None;
    }
    let (e1, e2) = (b1, f1); // a1 goes e1 -> e2, a2 goes e2 -> e1
    let t1 = arrive(0, e2, None, UNREACHABLE);
    let t2 = arrive(1, e1, None, UNREACHABLE);
    if t1 >= UNREACHABLE || t2 >= UNREACHABLE {
        return None;
    }
    // beyond these caps the bypass bounds no longer shorten the ranges
    let t1o = arrive(0, e2, Some(&interior), t2 + k + 1);
    let t2o = arrive(1, e1, Some(&interior), t1 + k + 1);
    let r1 = (t1o as i64 - 1).min(t2 as i64 + k as i64);
    let r2 = (t2o as i64 - 1).min(t1 as i64 + k as i64);
    if r1 < 0 || r2 < 0 {
        return None;
    }
    let (r1, r2) = (r1 as u32, r2 as u32);
    // both branches must cut the current paths
    if !first_at(p1, e2).is_some_and(|x| x <= r1) || !first_at(p2, e1).is_some_and(|x| x <= r2) {
        return None;
    }
    Some([(0, Constraint::Range { v: e2, lo: 0, hi: r1 }), (1, Constraint::Range { v: e1, lo: 0, hi: r2 })])
}
