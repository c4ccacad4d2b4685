//! Conflicts between the agents' current paths (SEMANTICS.md section 2): two agents on one
//! vertex at one time (under `stay` also an agent standing on its goal after its plan ended), a
//! swap along normal edges, slow edges used in opposite directions with starts at most one step
//! apart. Nothing else conflicts.

use crate::hash::{uvt, vt, FxMap};
use crate::problem::{Path, INTRANSIT};
use std::rc::Rc;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// a and b on v at t, both within their plans.
    Vertex { v: u32, t: u32 },
    /// a stands on its goal v since its plan ended (L_a < t); b is on v at t.
    Target { v: u32, t: u32 },
    /// a moves u -> v at t, b moves v -> u at t (normal edges).
    Edge { u: u32, v: u32, t: u32 },
    /// a starts slow u -> v at ta, b starts slow v -> u at tb, |ta - tb| <= 1.
    Slow { u: u32, v: u32, ta: u32, tb: u32 },
}

#[derive(Clone, Copy, Debug)]
pub struct Conflict {
    pub a: u32,
    pub b: u32,
    pub kind: Kind,
}

impl Conflict {
    pub fn time(&self) -> u32 {
        match self.kind {
            Kind::Vertex { t, .. } | Kind::Target { t, .. } | Kind::Edge { t, .. } => t,
            Kind::Slow { ta, tb, .. } => ta.min(tb),
        }
    }
}

/// All conflicts of the paths (at least one per conflicting pair and place); `limit` stops
/// early (counting only).
pub fn find(paths: &[Rc<Path>], stay: bool, limit: usize) -> Vec<Conflict> {
    let mut out = Vec::new();
    let total: usize = paths.iter().map(|p| p.pos.len()).sum();
    let mut occ: FxMap<u64, u32> = FxMap::default();
    occ.reserve(total);
    let mut normal: FxMap<u64, u32> = FxMap::default();
    let mut slow: FxMap<u64, u32> = FxMap::default();
    let mut goal_of: FxMap<u32, (u32, u32)> = FxMap::default();
    if stay {
        for (a, p) in paths.iter().enumerate() {
            goal_of.insert(*p.pos.last().unwrap(), (a as u32, p.len()));
        }
    }
    for (a, p) in paths.iter().enumerate() {
        let a = a as u32;
        let pos = &p.pos;
        for (t, &v) in pos.iter().enumerate() {
            if v == INTRANSIT {
                continue;
            }
            let t = t as u32;
            match occ.get(&vt(v, t)) {
                Some(&b) => out.push(Conflict { a: b, b: a, kind: Kind::Vertex { v, t } }),
                None => {
                    occ.insert(vt(v, t), a);
                }
            }
            if stay {
                if let Some(&(b, lb)) = goal_of.get(&v) {
                    if b != a && t > lb {
                        out.push(Conflict { a: b, b: a, kind: Kind::Target { v, t } });
                    }
                }
            }
        }
        let mut t = 0usize;
        while t + 1 < pos.len() {
            let (x, tt) = (pos[t], t as u32);
            if pos[t + 1] == INTRANSIT {
                let y = pos[t + 2];
                for s in [tt.wrapping_sub(1), tt, tt + 1] {
                    if s == u32::MAX {
                        continue;
                    }
                    if let Some(&b) = slow.get(&uvt(y, x, s)) {
                        out.push(Conflict { a, b, kind: Kind::Slow { u: x, v: y, ta: tt, tb: s } });
                    }
                }
                slow.insert(uvt(x, y, tt), a);
                t += 2;
            } else {
                let y = pos[t + 1];
                if y != x {
                    if let Some(&b) = normal.get(&uvt(y, x, tt)) {
                        out.push(Conflict { a, b, kind: Kind::Edge { u: x, v: y, t: tt } });
                    }
                    normal.insert(uvt(x, y, tt), a);
                }
                t += 1;
            }
        }
        if out.len() >= limit {
            break;
        }
    }
    out
}
