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
//! monotonically (the rectangle's far corner), falling back to v itself; the split is used only
//! where each barrier cuts its agent's current path.

use crate::floor::Floor;
use crate::problem::{Constraint, Path, INTRANSIT};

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
/// `from` to `to` (oriented), reached from s at Manhattan time.
fn barrier(
    s: (i64, i64),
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
        out.push(((gr as u32) * cols + gc as u32, t as u32));
    }
    out
}

fn hits(p: &Path, b: &[(u32, u32)]) -> bool {
    b.iter().any(|&(v, t)| p.pos.get(t as usize) == Some(&v))
}

/// The rectangle split for a vertex conflict of agents with paths p1, p2 on v at t: the two
/// barriers (agent 0 = the caller's a, 1 = b) as vertex constraints, or None.
pub fn split(floor: &Floor, v: u32, t: u32, p1: &Path, p2: &Path) -> Option<[Vec<Constraint>; 2]> {
    let (rows, cols) = floor.grid?;
    if !floor.grid_edges || t == 0 {
        return None;
    }
    for (dr, dc) in [(1i64, 1i64), (1, -1), (-1, 1), (-1, -1)] {
        let o = |(r, c): (i64, i64)| (r * dr, c * dc);
        let vv = o(rc(cols, v));
        let sa = o(rc(cols, p1.pos[0]));
        let sb = o(rc(cols, p2.pos[0]));
        let ok = |s: (i64, i64)| vv.0 >= s.0 && vv.1 >= s.1 && (vv.0 - s.0) + (vv.1 - s.1) == t as i64;
        if !ok(sa) || !ok(sb) || sa.0 == sb.0 {
            continue;
        }
        // name them: top (smaller oriented row) is "one", the other "two"
        let swap = sa.0 > sb.0;
        let (s1, s2, q1, q2) = if swap { (sb, sa, p2, p1) } else { (sa, sb, p1, p2) };
        let x1 = o(exit(q1, t, cols, dr, dc));
        let x2 = o(exit(q2, t, cols, dr, dc));
        let mut candidates = Vec::with_capacity(2);
        if x2.0 <= x1.0 && x1.1 <= x2.1 {
            candidates.push((x2.0, x1.1));
        }
        candidates.push(vv);
        for (rr, cc) in candidates {
            let b1 = barrier(s1, rr, s1.1, cc, true, (dr, dc), rows, cols);
            let b2 = barrier(s2, cc, s2.0, rr, false, (dr, dc), rows, cols);
            if b1.is_empty() || b2.is_empty() || !hits(q1, &b1) || !hits(q2, &b2) {
                continue;
            }
            let c1: Vec<Constraint> = b1.iter().map(|&(v, t)| Constraint::Vertex { v, t }).collect();
            let c2: Vec<Constraint> = b2.iter().map(|&(v, t)| Constraint::Vertex { v, t }).collect();
            return Some(if swap { [c2, c1] } else { [c1, c2] });
        }
    }
    None
}
