//! Conflicts between the agents' current paths (SEMANTICS.md section 2): two agents on one
//! vertex at one time (under `stay` also an agent standing on its goal after its plan ended), a
//! swap along normal edges, slow edges used in opposite directions with starts at most one step
//! apart. Nothing else conflicts.

use crate::hash::{uvt, vt, FxMap, FxSet};
use crate::problem::{Path, INTRANSIT};
use crate::relax::{Atom, AtomKind, Relax};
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
    /// Relaxed programs: a and b both parked on v at t (both ended their plans there before t).
    Parked { v: u32, t: u32 },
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
            Kind::Vertex { t, .. } | Kind::Target { t, .. } | Kind::Edge { t, .. } | Kind::Parked { t, .. } => t,
            Kind::Slow { ta, tb, .. } => ta.min(tb),
        }
    }
}

impl Conflict {
    /// The violate_* atom this conflict is (relaxed programs).
    pub fn atom(&self, relax: &Relax) -> Atom {
        let (a, b) = (self.a, self.b);
        match self.kind {
            Kind::Vertex { v, t } | Kind::Target { v, t } | Kind::Parked { v, t } => relax.collision(a, b, t, v),
            Kind::Edge { u, v, t } => relax.crossing(AtomKind::Swap, a, b, t, u, v),
            Kind::Slow { u, v, ta, tb } => {
                if ta == tb {
                    relax.crossing(AtomKind::Slow2, a, b, ta, u, v)
                } else if ta == tb + 1 {
                    Atom { kind: AtomKind::Slow1, a, b, t: ta, x: u, y: v }
                } else {
                    Atom { kind: AtomKind::Slow1, a: b, b: a, t: tb, x: v, y: u }
                }
            }
        }
    }
}

/// The conflicts of a relaxed program's paths that are not accepted: as `find`, and agents
/// that stand where their plans ended (parked until the horizon; under `stay` on their goals)
/// meet those within their plans there, and two parked agents meet each other. An agent that
/// stands on its goal under `stay` and another that ended on the same vertex are not reported
/// after the later end (the exact count, relax::violations, has them until the longest plan
/// ends: cbs.rs checks the answer with it).
pub fn find_relaxed(
    paths: &[Rc<Path>],
    goals: &[u32],
    stay: bool,
    horizon: u32,
    relax: &Relax,
    accepted: &FxSet<Atom>,
    limit: usize,
) -> Vec<Conflict> {
    let mut out = Vec::new();
    let skip = |c: &Conflict| !accepted.is_empty() && accepted.contains(&c.atom(relax));
    let mut occ: FxMap<u64, Vec<u32>> = FxMap::default();
    let mut normal: FxMap<u64, Vec<u32>> = FxMap::default();
    let mut slow: FxMap<u64, Vec<u32>> = FxMap::default();
    let mut stands: FxMap<u32, Vec<(u32, u32, bool)>> = FxMap::default();
    for (a, p) in paths.iter().enumerate() {
        let last = *p.pos.last().unwrap();
        if p.parked || (stay && last == goals[a]) {
            stands.entry(last).or_default().push((a as u32, p.len(), p.parked));
        }
    }
    for (b, p) in paths.iter().enumerate() {
        let b = b as u32;
        let pos = &p.pos;
        for (t, &v) in pos.iter().enumerate() {
            if v == INTRANSIT {
                continue;
            }
            let t = t as u32;
            let here = occ.entry(vt(v, t)).or_default();
            for &a in here.iter() {
                let c = Conflict { a, b, kind: Kind::Vertex { v, t } };
                if !skip(&c) {
                    out.push(c);
                }
            }
            here.push(b);
            if let Some(st) = stands.get(&v) {
                for &(a, la, _) in st {
                    if a != b && t > la {
                        let c = Conflict { a, b, kind: Kind::Target { v, t } };
                        if !skip(&c) {
                            out.push(c);
                        }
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
                    if let Some(who) = slow.get(&uvt(y, x, s)) {
                        for &a in who {
                            let c = Conflict { a: b, b: a, kind: Kind::Slow { u: x, v: y, ta: tt, tb: s } };
                            if !skip(&c) {
                                out.push(c);
                            }
                        }
                    }
                }
                slow.entry(uvt(x, y, tt)).or_default().push(b);
                t += 2;
            } else {
                let y = pos[t + 1];
                if y != x {
                    if let Some(who) = normal.get(&uvt(y, x, tt)) {
                        for &a in who {
                            let c = Conflict { a: b, b: a, kind: Kind::Edge { u: x, v: y, t: tt } };
                            if !skip(&c) {
                                out.push(c);
                            }
                        }
                    }
                    normal.entry(uvt(x, y, tt)).or_default().push(b);
                }
                t += 1;
            }
        }
        if out.len() >= limit {
            return out;
        }
    }
    for (&v, st) in &stands {
        for (i, &(a, la, pa)) in st.iter().enumerate() {
            for &(b, lb, pb) in &st[i + 1..] {
                if !(pa && pb) {
                    continue;
                }
                for t in la.max(lb) + 1..=horizon {
                    let c = Conflict { a, b, kind: Kind::Parked { v, t } };
                    if !skip(&c) {
                        out.push(c);
                        break;
                    }
                }
            }
        }
    }
    out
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
