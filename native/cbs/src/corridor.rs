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
//! agents' static distances (constraints and other agents ignored), which are lower bounds; the
//! argument needs nothing of batteries, waypoints or query constraints, so it holds for every agent
//! whose start is not inside the corridor. It applies only where both branches cut the agents'
//! current paths (else the plain split is used).

use crate::floor::Floor;
use crate::hash::FxSet;
use crate::heuristic::UNREACHABLE;
use crate::problem::{Constraint, Path};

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
pub fn split(
    floor: &Floor,
    v: u32,
    t: u32,
    p1: &Path,
    p2: &Path,
    dist: &mut dyn FnMut(u32, Option<&FxSet<u32>>) -> std::rc::Rc<Vec<u32>>,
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
    let to_e2 = dist(e2, None);
    let to_e1 = dist(e1, None);
    let to_e2_out = dist(e2, Some(&interior));
    let to_e1_out = dist(e1, Some(&interior));
    let t1 = to_e2[s1 as usize];
    let t2 = to_e1[s2 as usize];
    let t1o = to_e2_out[s1 as usize];
    let t2o = to_e1_out[s2 as usize];
    if t1 >= UNREACHABLE || t2 >= UNREACHABLE {
        return None;
    }
    let r1 = (t1o.min(UNREACHABLE) as i64 - 1).min(t2 as i64 + k as i64);
    let r2 = (t2o.min(UNREACHABLE) as i64 - 1).min(t1 as i64 + k as i64);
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
