//! Forced segments: a split for a vertex conflict on a run of an agent's MDD singletons.
//!
//! Agent x is plain (its search state is its vertex and time) and its MDD holds the paths of
//! length L under the node's constraints. Say its MDD is a single vertex x_s at every time s of
//! a run k..=T (no intransit step) that holds the conflict's time t, and the other agent y is on
//! x_t at t. Split:
//!     x is not on x_T at T,   or   y is on none of (x_s, s) for s in k..=T (nor swaps with x
//!     along the run).
//! Sound: take any plan of the subtree in which x is on x_T at T. Its part up to T, followed by
//! an MDD path's part from (x_T, T) on, is a path of length L under the node's constraints
//! (each is a vertex, an edge at a time, or a bound on the length), so it is in the MDD, and so
//! x is on x_s at s for every s of the run (k < T). There y on any (x_s, s), or swapping with x
//! along the run, collides. The first branch is cardinal for x (every path of length L holds
//! x_T at T); the second cuts all of y's ways of meeting x on the run, where the plain split cuts
//! one, so a y that follows x out of a door (den312d, a room's exit: the pair that took the core
//! hundreds of nodes and EECBS's rectangle reasoning one) no longer goes on as a chain of splits.

use crate::lowlevel::{Mdd, MULTI};
use crate::problem::{Constraint, INTRANSIT};

/// The split for a vertex conflict on v at t, x being forced onto v at t by its MDD of length
/// `len`: x's branch and y's, or None where the run is the conflict alone (the plain split).
pub fn split(v: u32, t: u32, len: u32, mdd: &Mdd) -> Option<(Constraint, Vec<Constraint>)> {
    let forced = |s: u32| {
        let x = mdd.only(s);
        (s <= len && x != MULTI && x != INTRANSIT).then_some(x)
    };
    if forced(t) != Some(v) {
        return None;
    }
    let k = (0..t).rev().take_while(|&s| forced(s).is_some()).last().unwrap_or(t);
    let end = (t + 1..=len).take_while(|&s| forced(s).is_some()).last().unwrap_or(t);
    if k == end {
        return None;
    }
    let cell = |s: u32| forced(s).expect("a run of singletons");
    let mut other: Vec<Constraint> = (k..=end).map(|s| Constraint::Vertex { v: cell(s), t: s }).collect();
    for s in k..end {
        let (u, w) = (cell(s), cell(s + 1));
        if u != w {
            other.push(Constraint::EdgeStart { u: w, v: u, t: s });
        }
    }
    Some((Constraint::Vertex { v: cell(end), t: end }, other))
}
