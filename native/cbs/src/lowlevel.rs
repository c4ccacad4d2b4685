//! The low level: space-time A* for one agent over (vertex, time, charge level, waypoints seen,
//! query-automaton state), minimising (plan length, charges) lexicographically under the node's
//! constraint table, with ties broken by the fewest conflicts with the other agents' paths (the
//! conflict avoidance table). The same successor function builds MDDs (all optimal paths).

use crate::control::Stopper;
use crate::floor::Floor;
use crate::hash::{uv, uvt, vt, FxMap};
use crate::heuristic::UNREACHABLE;
use crate::problem::{AgentData, Path, Table, INTRANSIT, NEVER, WAITS};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

pub struct Ctx<'a> {
    pub floor: &'a Floor,
    pub horizon: u32,
    pub stay: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct St {
    pub pos: u32,
    pub t: u32,
    pub level: u32,
    pub mask: u32,
    /// Query automaton: bit i < windows = "has been away from window i's vertex since it began";
    /// the next bits = "has traversed must_traverse[j]".
    pub auto: u32,
    pub ch: u32,
    /// Relaxed battery: it is empty and has paid for running out (it goes on for free).
    pub paid: bool,
}

impl St {
    /// The state's identity at time t (levels are clamped to the time left, below 2^19).
    #[inline]
    pub(crate) fn key(&self, t: u32, with_ch: bool) -> u128 {
        let mut k = self.pos as u128
            | (t as u128) << 22
            | ((((self.level as u128) << 1) | self.paid as u128) & 0xfffff) << 42
            | (self.mask as u128 & 0xffff) << 62
            | (self.auto as u128) << 78;
        if with_ch {
            k |= (self.ch as u128 & 0x3ffff) << 110;
        }
        k
    }
}

/// The conflict avoidance table: where the other agents are, for tie-breaking.
#[derive(Default)]
pub struct Cat {
    pub vertex: FxMap<u64, u16>,
    pub normal: FxMap<u64, u16>,
    pub slow: FxMap<u64, u16>,
    /// Under `stay`: goal vertex -> (agent, its plan length), who stands there from then on
    /// (and where an agent is parked, relaxed programs).
    pub goal_of: FxMap<u32, (u32, u32)>,
    /// Relaxed programs whose goals are relaxed: per vertex the times agents are on it (where
    /// ending a plan and parking meets them).
    pub times: Option<FxMap<u32, Vec<u32>>>,
}

impl Cat {
    pub fn add(&mut self, agent: u32, path: &Path, stay: bool) {
        let p = &path.pos;
        for (t, &v) in p.iter().enumerate() {
            if v != INTRANSIT {
                *self.vertex.entry(vt(v, t as u32)).or_insert(0) += 1;
                if let Some(times) = self.times.as_mut() {
                    times.entry(v).or_default().push(t as u32);
                }
            }
        }
        let mut t = 0;
        while t + 1 < p.len() {
            if p[t + 1] == INTRANSIT {
                *self.slow.entry(uvt(p[t], p[t + 2], t as u32)).or_insert(0) += 1;
                t += 2;
            } else {
                if p[t + 1] != p[t] {
                    *self.normal.entry(uvt(p[t], p[t + 1], t as u32)).or_insert(0) += 1;
                }
                t += 1;
            }
        }
        if stay || path.parked {
            self.goal_of.insert(*p.last().unwrap(), (agent, path.len()));
        }
    }
}

pub struct CatView<'a> {
    pub cat: &'a Cat,
    pub me: u32,
    pub old: Option<&'a Path>,
}

impl CatView<'_> {
    #[inline]
    fn own(&self, t: u32, v: u32) -> bool {
        self.old.is_some_and(|p| p.pos.get(t as usize) == Some(&v))
    }
    /// The other agents' visits of v after t (where a plan that ends on v at t stays).
    pub(crate) fn after(&self, v: u32, t: u32) -> u32 {
        let Some(times) = self.cat.times.as_ref() else { return 0 };
        let mut c = times.get(&v).map_or(0, |ts| ts.iter().filter(|&&s| s > t).count() as u32);
        if let Some(old) = self.old {
            let own = old.pos.iter().enumerate().filter(|&(s, &x)| x == v && s as u32 > t).count() as u32;
            c = c.saturating_sub(own);
        }
        c
    }

    #[inline]
    pub(crate) fn at(&self, p: u32, t: u32) -> u32 {
        let mut c = *self.cat.vertex.get(&vt(p, t)).unwrap_or(&0) as u32;
        if c > 0 && self.own(t, p) {
            c -= 1;
        }
        if let Some(&(who, l)) = self.cat.goal_of.get(&p) {
            if who != self.me && t > l {
                c += 1;
            }
        }
        c
    }
    #[inline]
    pub(crate) fn moving(&self, x: u32, y: u32, t: u32, slow: bool) -> u32 {
        if !slow {
            let mut c = *self.cat.normal.get(&uvt(y, x, t)).unwrap_or(&0) as u32;
            if c > 0 && self.own(t, y) && self.own(t + 1, x) {
                c -= 1;
            }
            return c;
        }
        let mut c = 0;
        for s in [t.wrapping_sub(1), t, t + 1] {
            if s == u32::MAX {
                continue;
            }
            let mut k = *self.cat.slow.get(&uvt(y, x, s)).unwrap_or(&0) as u32;
            if k > 0 && self.own(s, y) && self.own(s + 1, INTRANSIT) && self.own(s + 2, x) {
                k -= 1;
            }
            c += k;
        }
        c
    }
}

/// One agent's search problem under one constraint table.
pub struct Search<'a> {
    pub ctx: &'a Ctx<'a>,
    pub agent: &'a AgentData,
    pub table: &'a Table,
    /// The latest it may finish: horizon, length constraints, an upper bound on the sum.
    pub cap: u32,
    pub(crate) earliest: u32,
    pub(crate) nwin: u32,
    pub(crate) tr_full: u32,
    pub(crate) with_ch: bool,
    pub(crate) collapse_after: u32,
}

#[derive(Clone, Copy)]
struct ANode {
    st: St,
    parent: u32,
    charged: bool,
    conf: u32,
    closed: bool,
}

pub const MULTI: u32 = u32::MAX - 1;

/// All optimal paths of an agent, projected on time: the one position (or INTRANSIT) every such
/// path has at t, or MULTI.
pub struct Mdd {
    pub single: Vec<u32>,
    /// The vertices of the paths at each time, sorted (rectangle reasoning's barriers).
    pub levels: Vec<Vec<u32>>,
}

impl Mdd {
    #[inline]
    pub fn only(&self, t: u32) -> u32 {
        *self.single.get(t as usize).unwrap_or(&MULTI)
    }

    /// Whether some path of the MDD is on v at t.
    pub fn has(&self, t: u32, v: u32) -> bool {
        self.levels.get(t as usize).is_some_and(|l| l.binary_search(&v).is_ok())
    }

    pub fn bytes(&self) -> usize {
        self.single.len() * 4 + self.levels.iter().map(|l| l.len() * 4 + 24).sum::<usize>() + 64
    }
}

impl<'a> Search<'a> {
    pub fn new(ctx: &'a Ctx<'a>, agent: &'a AgentData, table: &'a Table, extra_cap: u32) -> Search<'a> {
        let r = &agent.rules;
        let cap = ctx.horizon.min(table.len_max).min(r.max_len).min(extra_cap);
        let mut earliest = table.earliest_goal(agent.spec.goal);
        if table.impossible || table.end_at.is_some_and(|(w, _)| w != agent.spec.goal) {
            earliest = NEVER; // a plan of this search ends on its goal
        }
        let nwin = r.windows.len() as u32;
        let ntr = r.must_traverse.len() as u32;
        let tr_full = if ntr == 0 { 0 } else { ((1u32 << ntr) - 1) << nwin };
        let last = table.last_time.max(if earliest == NEVER { 0 } else { earliest });
        Search {
            ctx,
            agent,
            table,
            cap,
            earliest,
            nwin,
            tr_full,
            with_ch: r.max_charges.is_some(),
            collapse_after: last.saturating_add(1),
        }
    }

    #[inline]
    pub(crate) fn clamp(&self, level: u32, t: u32) -> u32 {
        if self.agent.tracked {
            level.min(self.cap.saturating_sub(t))
        } else {
            0
        }
    }

    /// Entering position p (a vertex or INTRANSIT) at time t with automaton state `auto`.
    #[inline]
    pub(crate) fn enter(&self, auto: u32, t: u32, p: u32) -> Option<u32> {
        let r = &self.agent.rules;
        if p != INTRANSIT {
            if !r.no_vertex.is_empty() && r.no_vertex.contains(&p) {
                return None;
            }
            if !self.table.vertex_ok(p, t) {
                return None;
            }
        }
        if !r.must_at.is_empty() {
            if let Some(&x) = r.must_at.get(&t) {
                if x != p {
                    return None;
                }
            }
        }
        if !self.table.must_at.is_empty() {
            if let Some(&x) = self.table.must_at.get(&t) {
                if x != p {
                    return None;
                }
            }
        }
        if self.nwin == 0 {
            return Some(auto);
        }
        let mut a = auto;
        for (i, &(x, s, e)) in r.windows.iter().enumerate() {
            let b = 1u32 << i;
            if t < s || t > e {
                a &= !b;
                continue;
            }
            let mut away = if t == s { false } else { a & b != 0 };
            away |= p != x;
            if t == e && !away {
                return None; // on x at every time s..=e
            }
            if away {
                a |= b;
            } else {
                a &= !b;
            }
        }
        Some(a)
    }

    #[inline]
    pub(crate) fn traversed(&self, auto: u32, x: u32, y: u32) -> u32 {
        let mut a = auto;
        for (j, &(u, v)) in self.agent.rules.must_traverse.iter().enumerate() {
            if u == x && v == y {
                a |= 1 << (self.nwin + j as u32);
            }
        }
        a
    }

    pub fn start(&self) -> Option<St> {
        let s = &self.agent.spec;
        let auto = self.enter(0, 0, s.start)?;
        Some(St {
            pos: s.start,
            t: 0,
            level: self.clamp(s.battery, 0),
            mask: self.agent.heur.bit(s.start),
            auto,
            ch: 0,
            paid: false,
        })
    }

    #[inline]
    pub fn finish_ok(&self, s: &St) -> bool {
        s.pos == self.agent.spec.goal
            && s.mask == self.agent.heur.full
            && s.t >= self.earliest
            && s.t <= self.cap
            && (self.tr_full == 0 || s.auto & self.tr_full == self.tr_full)
    }

    #[inline]
    pub fn h(&self, s: &St) -> (u32, u32) {
        let (mut l, c) = self.agent.heur.get(s.pos, s.mask, s.level);
        if self.earliest > s.t {
            l = l.max(self.earliest - s.t);
        }
        (l, c)
    }

    /// Every successor of s: (state, charged at s.t, slow edge).
    #[inline]
    pub fn expand(&self, s: &St, mut f: impl FnMut(St, bool, bool)) {
        let a = self.agent;
        let r = &a.rules;
        if a.tracked && s.level == 0 {
            return; // an empty battery ends the plan here
        }
        if s.t >= self.cap {
            return;
        }
        let floor = self.ctx.floor;
        let x = s.pos;
        let t = s.t;
        let here = a.can_charge
            && floor.station[x as usize]
            && !r.no_charge.contains(&x)
            && !r.no_charge_time.contains(&t)
            && !r.no_charge_at.contains(&vt(x, t))
            && r.max_charges.is_none_or(|m| s.ch < m);
        let options: &[bool] = if here { &[false, true] } else { &[false] };
        let forced = if self.table.must_edge.is_empty() { None } else { self.table.must_edge.get(&t).copied() };
        let wait_ok = forced.is_none()
            && (r.no_wait.is_empty() || !r.no_wait.contains(&x))
            && (r.no_wait_at.is_empty() || !r.no_wait_at.contains(&vt(x, t)));
        for &charged in options {
            let l1 = if !a.tracked {
                0
            } else if charged {
                floor.max_battery
            } else {
                s.level - 1
            };
            let ch = s.ch + charged as u32;
            if wait_ok {
                let auto0 = if self.tr_full == 0 { s.auto } else { self.traversed(s.auto, x, WAITS) };
                if let Some(auto) = self.enter(auto0, t + 1, x) {
                    f(St { pos: x, t: t + 1, level: self.clamp(l1, t + 1), mask: s.mask, auto, ch, paid: false }, charged, false);
                }
            }
            for &(y, dur) in floor.succ(x) {
                if forced.is_some_and(|(u, v)| (u, v) != (x, y)) {
                    continue;
                }
                if !r.no_edge.is_empty() && r.no_edge.contains(&uv(x, y)) {
                    continue;
                }
                if !self.table.edge.is_empty() && self.table.edge.contains(&uvt(x, y, t)) {
                    continue;
                }
                let auto0 = if self.tr_full == 0 { s.auto } else { self.traversed(s.auto, x, y) };
                let mask = s.mask | a.heur.bit(y);
                if dur == 1 {
                    if let Some(auto) = self.enter(auto0, t + 1, y) {
                        f(St { pos: y, t: t + 1, level: self.clamp(l1, t + 1), mask, auto, ch, paid: false }, charged, false);
                    }
                } else {
                    if t + 2 > self.cap || (a.tracked && l1 < 1) {
                        continue;
                    }
                    let Some(mid) = self.enter(auto0, t + 1, INTRANSIT) else { continue };
                    if let Some(auto) = self.enter(mid, t + 2, y) {
                        let level = if a.tracked { self.clamp(l1 - 1, t + 2) } else { 0 };
                        f(St { pos: y, t: t + 2, level, mask, auto, ch, paid: false }, charged, true);
                    }
                }
            }
        }
    }

    /// The lexicographically cheapest path, ties broken by fewest conflicts with `cat`.
    /// Err(()) when the stopper fired.
    pub fn astar(&self, cat: Option<&CatView>, stop: &Stopper) -> Result<Option<Path>, ()> {
        if self.earliest == NEVER || self.earliest > self.cap {
            return Ok(None);
        }
        let Some(s0) = self.start() else { return Ok(None) };
        let mut nodes: Vec<ANode> = Vec::with_capacity(1024);
        let mut index: FxMap<u128, u32> = FxMap::default();
        let mut open: BinaryHeap<Reverse<(u64, u64, u32)>> = BinaryHeap::new();
        let (h0, c0) = self.h(&s0);
        if h0 >= UNREACHABLE || h0 > self.cap {
            return Ok(None);
        }
        nodes.push(ANode { st: s0, parent: u32::MAX, charged: false, conf: 0, closed: false });
        index.insert(s0.key(0, self.with_ch), 0);
        let key2 = |conf: u32, t: u32| ((conf as u64) << 32) | (u32::MAX - t) as u64;
        open.push(Reverse((((h0 as u64) << 32) | c0 as u64, key2(0, 0), 0)));
        let mut pops = 0u32;
        while let Some(Reverse((f, k2, i))) = open.pop() {
            let n = nodes[i as usize];
            if n.closed || (k2 >> 32) as u32 != n.conf {
                continue;
            }
            let (hl, hc) = self.h(&n.st);
            if f != (((n.st.t + hl) as u64) << 32) | (n.st.ch + hc) as u64 {
                continue; // a stale entry (the node's charges improved)
            }
            pops += 1;
            if pops % 1024 == 0 && stop.poll() {
                return Err(());
            }
            if self.finish_ok(&n.st) {
                return Ok(Some(self.path(&nodes, i)));
            }
            nodes[i as usize].closed = true;
            let st = n.st;
            self.expand(&st, |s2, charged, slow| {
                let (hl, hc) = self.h(&s2);
                if hl >= UNREACHABLE || s2.t + hl > self.cap {
                    return;
                }
                let conf = n.conf
                    + match cat {
                        Some(c) => c.moving(st.pos, s2.pos, st.t, slow) + c.at(s2.pos, s2.t),
                        None => 0,
                    };
                let kt = s2.t.min(self.collapse_after);
                let key = s2.key(kt, self.with_ch);
                let fnew = (((s2.t + hl) as u64) << 32) | (s2.ch + hc) as u64;
                match index.get(&key) {
                    Some(&j) => {
                        let m = &mut nodes[j as usize];
                        let better = (s2.t, s2.ch, conf) < (m.st.t, m.st.ch, m.conf);
                        if !better {
                            return;
                        }
                        *m = ANode { st: s2, parent: i, charged, conf, closed: false };
                        open.push(Reverse((fnew, key2(conf, s2.t), j)));
                    }
                    None => {
                        let j = nodes.len() as u32;
                        nodes.push(ANode { st: s2, parent: i, charged, conf, closed: false });
                        index.insert(key, j);
                        open.push(Reverse((fnew, key2(conf, s2.t), j)));
                    }
                }
            });
        }
        Ok(None)
    }

    fn path(&self, nodes: &[ANode], last: u32) -> Path {
        let mut chain = Vec::new();
        let mut i = last;
        while i != u32::MAX {
            chain.push(i);
            i = nodes[i as usize].parent;
        }
        chain.reverse();
        let l = nodes[last as usize].st.t as usize;
        let mut pos = vec![INTRANSIT; l + 1];
        let mut charges = Vec::new();
        for w in chain.windows(2) {
            let (a, b) = (&nodes[w[0] as usize], &nodes[w[1] as usize]);
            if b.charged {
                charges.push(a.st.t);
            }
        }
        for &i in &chain {
            let s = &nodes[i as usize].st;
            pos[s.t as usize] = s.pos;
        }
        Path { pos, charges, pen: 0, parked: false }
    }

    /// The MDD of the optimal paths of cost exactly (len, ch); None if stopped.
    pub fn mdd(&self, len: u32, ch: u32, stop: &Stopper) -> Option<Mdd> {
        let s0 = self.start()?;
        let mut layers: Vec<Vec<u32>> = vec![Vec::new(); len as usize + 1];
        let mut states: Vec<St> = vec![s0];
        let mut edges: Vec<(u32, u32, bool)> = Vec::new(); // (from, to, slow)
        let mut index: Vec<FxMap<u128, u32>> = (0..=len).map(|_| FxMap::default()).collect();
        layers[0].push(0);
        index[0].insert(s0.key(0, true), 0);
        let mut count = 0u32;
        for t in 0..len as usize {
            let layer = std::mem::take(&mut layers[t]);
            for &i in &layer {
                count += 1;
                if count % 1024 == 0 && stop.poll() {
                    return None;
                }
                let st = states[i as usize];
                let mut found: Vec<(St, bool)> = Vec::new();
                self.expand(&st, |s2, _charged, slow| {
                    if s2.t > len || s2.ch > ch {
                        return;
                    }
                    let (hl, _) = self.h(&s2);
                    if hl >= UNREACHABLE || s2.t + hl > len {
                        return;
                    }
                    found.push((s2, slow));
                });
                for (s2, slow) in found {
                    let key = s2.key(0, true);
                    let map = &mut index[s2.t as usize];
                    let j = match map.get(&key) {
                        Some(&j) => j,
                        None => {
                            let j = states.len() as u32;
                            states.push(s2);
                            map.insert(key, j);
                            layers[s2.t as usize].push(j);
                            j
                        }
                    };
                    edges.push((i, j, slow));
                }
            }
            layers[t] = layer;
        }
        let mut alive = vec![false; states.len()];
        let mut any = false;
        for &j in &layers[len as usize] {
            let s = &states[j as usize];
            if s.ch == ch && self.finish_ok(s) {
                alive[j as usize] = true;
                any = true;
            }
        }
        if !any {
            return Some(Mdd { single: vec![MULTI; len as usize + 1], levels: vec![Vec::new(); len as usize + 1] });
        }
        // edges were appended in order of their source's time: sweep them backwards
        for &(i, j, _) in edges.iter().rev() {
            if alive[j as usize] {
                alive[i as usize] = true;
            }
        }
        let mut single = vec![u32::MAX; len as usize + 1];
        let put = |t: usize, p: u32, single: &mut Vec<u32>| {
            if single[t] == u32::MAX {
                single[t] = p;
            } else if single[t] != p {
                single[t] = MULTI;
            }
        };
        let mut levels: Vec<Vec<u32>> = vec![Vec::new(); len as usize + 1];
        for (i, s) in states.iter().enumerate() {
            if alive[i] {
                put(s.t as usize, s.pos, &mut single);
                levels[s.t as usize].push(s.pos);
            }
        }
        for l in levels.iter_mut() {
            l.sort_unstable();
            l.dedup();
        }
        for &(i, j, slow) in &edges {
            if slow && alive[i as usize] && alive[j as usize] {
                put(states[i as usize].t as usize + 1, INTRANSIT, &mut single);
            }
        }
        for s in single.iter_mut() {
            if *s == u32::MAX {
                *s = MULTI;
            }
        }
        Some(Mdd { single, levels })
    }
}
