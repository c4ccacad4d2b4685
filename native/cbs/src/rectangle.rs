//! Rectangle reasoning with barriers (after Li et al., "Symmetry-breaking constraints for
//! grid-based multi-agent path finding", AAAI 2019, and the barrier form of their later work),
//! derived again, from the agents' starts, for this model.
//!
//! Applies only on a grid floor whose every edge joins 4-neighbours (checked when the floor is
//! built). Being on v at time M(s, v) = |v.r - s.r| + |v.c - s.c| then means the agent moved
//! from its start s (fixed at time 0 in every plan) one unit step closer to v at every step: no
//! wait, no slow edge (two steps), no detour. Orient the grid (flip rows and/or columns) so that
//! both agents' starts lie up-left of the conflict vertex v, both at distance t (the conflict's
//! time): the starts are on one anti-diagonal, a1 above-right of a2 (s1.r < s2.r, s1.c > s2.c).
//! For a row R and a column C:
//!     if a1 is on some (R, c) with c <= C at time M(s1, (R, c))  [barrier B1]
//!     and a2 is on some (r, C) with r <= R at time M(s2, (r, C))  [barrier B2],
//! then they collide: both move monotonically until T1, T2 and stay on a common anti-diagonal, so
//! f(t) = row(a1) - row(a2) changes by at most 1 per step; f(0) < 0, and at min(T1, T2) f >= 0
//! (if T1 <= T2, row(a2) <= r <= R = row(a1); if T2 < T1, col(a1) <= c <= C = col(a2), the same
//! on an anti-diagonal), so f is 0 at some step: the same vertex at the same time. Hence every
//! plan avoids all of B1 for a1 or all of B2 for a2, whatever the agents' batteries, waypoints
//! or query constraints. R and C are taken from where the current paths stop moving
//! monotonically (the rectangle's far corner, but see below), falling back to v itself; the
//! split is used only where each barrier cuts its agent's current path.
//!
//! Anchors (after the MDD-based rectangles of CBSH, "RM"). Nothing above needs the start to be at
//! time 0: an anchor (s, k), a place every plan of the subtree that meets the barrier holds,
//! serves as well, the barrier's times counted from k. With anchors at times k1 <= k2, s1 must be
//! above-right of s2, weakly (s1.r <= s2.r, s1.c >= s2.c, not the same cell): at k2 a2 is on s2
//! and a1's column is >= s1.c >= s2.c, so on their common anti-diagonal a1 is not below a2
//! (f <= 0; f = 0 is already a collision), and the argument runs from k2 (from k1 if k2 < k1,
//! by rows); both barriers come after max(k1, k2) (B1's cells lie at rows >= s2.r, columns >=
//! s1.c, B2's the same).
//!
//! For a plain agent (no battery levels, waypoints or query monitors: its search state is its
//! vertex and time) with its MDD of the paths of length L under the node's constraints (its
//! current length when the MDD was built): if (s, k) is a singleton of the MDD and the barrier
//! is cut down to its cells in the MDD, then any plan of the subtree on a barrier cell (b, T)
//! holds (s, k). Take a path of the MDD through (b, T); the plan up to T and that path from T on
//! is again a path of length L under the node's constraints (every constraint is on a vertex or
//! an edge at a time, or on the length), so it is in the MDD, so it is on s at k, and k < T.
//! The anchor of each agent is its earliest singleton from which its path runs monotonically to
//! v; a start needs no cut.
//!
//! More: such a plan is on a cell of the MDD's level at every time up to T (the same path). So
//! where the anchors are not placed as above (one inside the other's rectangle: two agents
//! coming up one wide corridor side by side), the earlier-anchored agent's level at the later
//! anchor's time k serves: if every cell of a1's level at k on the anti-diagonal of s2 has a
//! column >= s2.c (or every cell of a2's level at k1 on s1's anti-diagonal a column <= s1.c),
//! then f(k) <= 0 for every plan that meets a barrier cut to that agent's MDD, and the argument
//! runs from k, with the barriers' cells before k dropped.
//!
//! The far corner (R, C). Any R >= v.r, C >= v.c serve; the split gains most where every path
//! of each agent's MDD crosses its barrier, for then both branches cost their agent a step (a
//! cardinal rectangle). An MDD singleton g of an agent after t, beyond v at Manhattan time (its
//! latest), makes every MDD path run monotonically from the anchor to g; with g2.r <= g1.r and
//! g1.c <= g2.c, R = g2.r and C = g1.c make a1 cross row R at a column in s1.c..=g1.c and a2
//! cross column C at a row in s2.r..=g2.r. Tried first; then the current paths' monotone exits
//! (above), then v.

use crate::floor::Floor;
use crate::lowlevel::{Mdd, MULTI};
use crate::problem::{Constraint, Path, INTRANSIT};

/// An orientation of the grid: (row, col) with rows and/or columns flipped.
type Orient = dyn Fn((i64, i64)) -> (i64, i64);

/// (row, col) of vertex i on the grid.
#[inline]
fn rc(cols: u32, v: u32) -> (i64, i64) {
    ((v / cols) as i64, (v % cols) as i64)
}

/// The last vertex of the path's monotone run (in orientation (dr, dc)) starting at time t.
fn exit(p: &Path, t: u32, cols: u32, dr: i64, dc: i64) -> (i64, i64) {
    let pos = &p.pos;
    let mut i = t as usize;
    let (mut r, mut c) = rc(cols, pos[i]);
    while i + 1 < pos.len() && pos[i + 1] != INTRANSIT {
        let (r2, c2) = rc(cols, pos[i + 1]);
        let step = (r2 - r) * dr + (c2 - c) * dc;
        if step != 1 || (r2 - r) * dr < 0 || (c2 - c) * dc < 0 {
            break;
        }
        (r, c) = (r2, c2);
        i += 1;
    }
    (r, c)
}

/// The barrier cells (oriented coordinates) and times for a1 along row `row`, columns from
/// `from` to `to` (oriented), reached from s (at time `at`) at Manhattan time; with an MDD, only
/// its cells.
#[allow(clippy::too_many_arguments)]
fn barrier(
    s: (i64, i64),
    at: u32,
    cut: Option<&Mdd>,
    fixed: i64,
    from: i64,
    to: i64,
    along_row: bool,
    orient: (i64, i64),
    rows: u32,
    cols: u32,
) -> Vec<(u32, u32)> {
    let mut out = Vec::new();
    for x in from..=to {
        let (r, c) = if along_row { (fixed, x) } else { (x, fixed) };
        let (gr, gc) = (r * orient.0, c * orient.1);
        if gr < 0 || gc < 0 || gr >= rows as i64 || gc >= cols as i64 {
            continue;
        }
        let t = (r - s.0) + (c - s.1);
        if t < 0 {
            continue;
        }
        let (v, t) = ((gr as u32) * cols + gc as u32, at + t as u32);
        if cut.is_none_or(|m| m.has(t, v)) {
            out.push((v, t));
        }
    }
    out
}

fn hits(p: &Path, b: &[(u32, u32)]) -> bool {
    b.iter().any(|&(v, t)| p.pos.get(t as usize) == Some(&v))
}

/// The agent's anchor: the earliest time from which its path runs to v (at t) monotonically in
/// orientation o, on its start or (with its MDD) on a singleton.
fn anchor(p: &Path, v: (i64, i64), t: u32, cols: u32, o: &Orient, mdd: Option<&Mdd>) -> Option<u32> {
    (0..t).find(|&k| {
        let x = p.pos[k as usize];
        if x == INTRANSIT || !(k == 0 || mdd.is_some_and(|m| m.only(k) == x)) {
            return false;
        }
        let s = o(rc(cols, x));
        v.0 >= s.0 && v.1 >= s.1 && (v.0 - s.0) + (v.1 - s.1) == (t - k) as i64
    })
}

/// How a rectangle split was found (the stats count each form).
#[derive(Clone, Copy, Debug)]
pub struct Form {
    /// An anchor is not a start (an MDD singleton).
    pub anchored: bool,
    /// The anchors are placed by an MDD level, not by their cells.
    pub by_level: bool,
    /// The far corner makes every MDD path cross its barrier.
    pub crossed: bool,
}

/// A rectangle split: the two barriers (agent 0 = the caller's a, 1 = b) as vertex constraints,
/// and how it was found.
pub struct Split {
    pub barriers: [Vec<Constraint>; 2],
    pub form: Form,
}

/// The agent's latest MDD singleton after t that lies beyond v (at t) in orientation o at
/// Manhattan time: every path of the MDD runs from v's side of the grid to it monotonically.
fn exit_singleton(m: &Mdd, len: u32, v: (i64, i64), t: u32, cols: u32, o: &Orient) -> Option<(i64, i64)> {
    (t + 1..=len).rev().find_map(|k| {
        let x = m.only(k);
        if x == MULTI || x == INTRANSIT {
            return None;
        }
        let g = o(rc(cols, x));
        (g.0 >= v.0 && g.1 >= v.1 && (g.0 - v.0) + (g.1 - v.1) == (k - t) as i64).then_some(g)
    })
}

/// Whether every cell of the MDD's level at time k on anti-diagonal d (oriented r + c) has its
/// column >= c (`right`) or <= c.
fn level_side(m: &Mdd, k: u32, d: i64, c: i64, right: bool, cols: u32, o: &Orient) -> bool {
    let Some(level) = m.levels.get(k as usize) else {
        return false;
    };
    level.iter().all(|&x| {
        let y = o(rc(cols, x));
        y.0 + y.1 != d || if right { y.1 >= c } else { y.1 <= c }
    })
}

/// The rectangle split for a vertex conflict of agents with paths p1, p2 on v at t, or None.
/// `mdds`: each agent's MDD where it is plain (its anchors may then be singletons).
pub fn split(floor: &Floor, v: u32, t: u32, p1: &Path, p2: &Path, mdds: [Option<&Mdd>; 2]) -> Option<Split> {
    let (rows, cols) = floor.grid?;
    if !floor.grid_edges || t == 0 {
        return None;
    }
    for (dr, dc) in [(1i64, 1i64), (1, -1), (-1, 1), (-1, -1)] {
        let o = move |(r, c): (i64, i64)| (r * dr, c * dc);
        let vv = o(rc(cols, v));
        let (Some(ka), Some(kb)) = (anchor(p1, vv, t, cols, &o, mdds[0]), anchor(p2, vv, t, cols, &o, mdds[1])) else {
            continue;
        };
        let sa = o(rc(cols, p1.pos[ka as usize]));
        let sb = o(rc(cols, p2.pos[kb as usize]));
        // "one" is above-right of "two": weakly by their anchors (on one row the right one, on
        // one column the upper one; anchors on one anti-diagonal, starts at time 0, are so
        // strictly), or by the earlier-anchored agent's MDD level at the later anchor's time
        for swap in [false, true] {
            let (s1, s2, k1, k2, q1, q2, m1, m2) =
                if swap { (sb, sa, kb, ka, p2, p1, mdds[1], mdds[0]) } else { (sa, sb, ka, kb, p1, p2, mdds[0], mdds[1]) };
            if s1 == s2 && k1 == k2 {
                continue;
            }
            let weak = s1 != s2 && s1.0 <= s2.0 && s1.1 >= s2.1;
            let by_level = !weak
                && if k1 <= k2 {
                    m1.is_some_and(|m| level_side(m, k2, s2.0 + s2.1, s2.1, true, cols, &o))
                } else {
                    m2.is_some_and(|m| level_side(m, k1, s1.0 + s1.1, s1.1, false, cols, &o))
                };
            if !weak && !by_level {
                continue;
            }
            // by level, the earlier agent's barrier is cut to its MDD even from its start, and
            // both barriers start at the later anchor's time
            let (cut1, cut2) = (
                (k1 > 0 || (by_level && k1 <= k2)).then_some(m1).flatten(),
                (k2 > 0 || (by_level && k2 < k1)).then_some(m2).flatten(),
            );
            let from = if by_level { k1.max(k2) } else { 0 };
            let x1 = o(exit(q1, t, cols, dr, dc));
            let x2 = o(exit(q2, t, cols, dr, dc));
            let mut candidates = Vec::with_capacity(3);
            // the far corner where every MDD path of each crosses its barrier (both branches
            // then cost their agent a step), then the current paths' monotone exits, then v
            if let (Some(m1), Some(m2)) = (m1, m2) {
                let g1 = exit_singleton(m1, q1.len(), vv, t, cols, &o);
                let g2 = exit_singleton(m2, q2.len(), vv, t, cols, &o);
                if let (Some(g1), Some(g2)) = (g1, g2) {
                    if g2.0 <= g1.0 && g1.1 <= g2.1 {
                        candidates.push((g2.0, g1.1, true));
                    }
                }
            }
            if x2.0 <= x1.0 && x1.1 <= x2.1 {
                candidates.push((x2.0, x1.1, false));
            }
            candidates.push((vv.0, vv.1, false));
            for (rr, cc, crossed) in candidates {
                let mut b1 = barrier(s1, k1, cut1, rr, s1.1, cc, true, (dr, dc), rows, cols);
                let mut b2 = barrier(s2, k2, cut2, cc, s2.0, rr, false, (dr, dc), rows, cols);
                b1.retain(|&(_, t)| t >= from);
                b2.retain(|&(_, t)| t >= from);
                if b1.is_empty() || b2.is_empty() || !hits(q1, &b1) || !hits(q2, &b2) {
                    continue;
                }
                let c1: Vec<Constraint> = b1.iter().map(|&(v, t)| Constraint::Vertex { v, t }).collect();
                let c2: Vec<Constraint> = b2.iter().map(|&(v, t)| Constraint::Vertex { v, t }).collect();
                let barriers = if swap { [c2, c1] } else { [c1, c2] };
                let form = Form { anchored: k1 > 0 || k2 > 0, by_level, crossed };
                return Some(Split { barriers, form });
            }
        }
    }
    None
}
