//! Relaxed programs (Π_w, encodings/mmapf.lp with relax(G)): constraint groups become
//! violations that cost a weight each, and the search minimises (penalty, sum of plan lengths,
//! charges). This module holds what is the agents' own: the violations an agent commits alone
//! (its goal, its waypoints, obstacles, its battery), the low level that minimises them first
//! (`RSearch`), and the exact count of every violation of a plan (`violations`).
//!
//! The semantics (mmapf.lp): an agent whose goal is relaxed may end its plan anywhere it stands;
//! off its goal it pays violate_goal and stays parked there until the horizon (it neither drains
//! its battery nor counts as plan/3 then). A relaxed waypoint not visited by its plan's end pays
//! once; each time step of the plan on an obstacle pays; a relaxed battery runs down to 0 and
//! stays empty until it charges, paying at each active time it becomes empty (or at 0 when it
//! starts empty and moves). Collisions (collision.rs's kinds, `AtomKind::Collision` to `Slow2`)
//! are pairs: the high level (cbs.rs) accepts them as a third branch.
//!
//! The low level's heuristic is lexicographic: (0, the hard cost-to-go) where the agent can
//! still finish without a further violation (the hard heuristic, which ignores obstacles, sees
//! every waypoint and keeps the battery; the untracked one once the battery has run out and
//! been paid for; from an obstacle cell, one step off it), else (the least weight it can pay,
//! 0, 0). Both are admissible and consistent: a step that pays nothing keeps the agent in the
//! graph the hard heuristic measures, and any further violation costs at least that weight.

use crate::cache::Heuristics;
use crate::control::Stopper;
use crate::floor::Floor;
use crate::hash::{uv, uvt, vt, FxMap, FxSet};
use crate::heuristic::{Heuristic, HeuristicKey, UNREACHABLE};
use crate::lowlevel::{CatView, Search, St};
use crate::problem::{AgentData, Path, INTRANSIT, NEVER, WAITS};
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::sync::Arc;

/// An atom's absent field (INTRANSIT, u32::MAX, is a position).
pub const NONE: u32 = u32::MAX - 2;

/// The violate_* atoms, in constraints.py's order (the default weights' order).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum AtomKind {
    Collision = 0,
    Swap = 1,
    Slow1 = 2,
    Slow2 = 3,
    Goal = 4,
    Waypoint = 5,
    Obstacle = 6,
    Battery = 7,
}

/// The names constraints.py gives them (weight/3's keys).
pub const KIND_NAMES: [&str; 8] =
    ["collision", "swap", "slow_collision1", "slow_collision2", "goal", "waypoint", "obstacle", "min_battery"];

impl AtomKind {
    pub fn name(self) -> &'static str {
        KIND_NAMES[self as usize]
    }
}

/// One violate_* atom, its arguments in the encoding's order: collision(a, b, t, x), swap and
/// the slow kinds (a, b, t, x, y), goal(a, x) and waypoint(a, x), obstacle and min_battery
/// (a, t, x); absent fields are NONE. Pairs are written as clingo orders them (`Relax::rank`):
/// A1 < A2 for collision, swap and slow_collision2 (x, y then A1's edge), the later starter
/// first for slow_collision1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Atom {
    pub kind: AtomKind,
    pub a: u32,
    pub b: u32,
    pub t: u32,
    pub x: u32,
    pub y: u32,
}

/// What a relaxed program relaxes and what each violation costs (all at one priority).
#[derive(Clone, Debug)]
pub struct Relax {
    pub collision: bool,
    pub goal: bool,
    pub waypoint: bool,
    pub obstacle: bool,
    pub battery: bool,
    /// Weight per AtomKind.
    pub weight: [u64; 8],
    /// A proven lower bound on the penalty (the hard program has no plan: the least weight).
    pub lower: u64,
    /// Up to this many optimal answers with distinct violation sets.
    pub ties: usize,
    /// Per agent, its place in clingo's term order (numbers by value before constants).
    pub rank: Vec<u32>,
}

impl Relax {
    #[inline]
    pub fn w(&self, k: AtomKind) -> u64 {
        self.weight[k as usize]
    }

    /// A vertex collision of a and b at x at t.
    pub fn collision(&self, a: u32, b: u32, t: u32, x: u32) -> Atom {
        let (a, b) = if self.rank[a as usize] < self.rank[b as usize] { (a, b) } else { (b, a) };
        Atom { kind: AtomKind::Collision, a, b, t, x, y: NONE }
    }

    /// a moves x -> y and b moves y -> x, both starting at t (normal: swap; slow: slow2).
    pub fn crossing(&self, kind: AtomKind, a: u32, b: u32, t: u32, x: u32, y: u32) -> Atom {
        if self.rank[a as usize] < self.rank[b as usize] {
            Atom { kind, a, b, t, x, y }
        } else {
            Atom { kind, a: b, b: a, t, x: y, y: x }
        }
    }

    pub fn penalty(&self, atoms: &[Atom]) -> u64 {
        atoms.iter().map(|a| self.w(a.kind)).sum()
    }
}

/// An agent's own relaxations in a relaxed program.
pub struct RelaxAgent {
    /// Its waypoints (bits of its heuristic's mask) that are relaxed: not visiting one pays.
    pub soft: u32,
    /// The bits it must see (query `visit` rules, or every waypoint where they are hard).
    pub hard_bits: u32,
    /// Its relaxed waypoints, for the count of violations.
    pub soft_list: Vec<u32>,
    /// The untracked heuristic (the battery ignored): once its battery ran out and was paid for,
    /// and from an obstacle cell.
    pub free: Arc<Heuristic>,
    /// The least weight of a violation it can commit alone (u64::MAX: none).
    pub pmin: u64,
    /// A lower bound on the length of any plan it may have, whatever it breaks of its own (0
    /// where its goal is relaxed; else its distance to its goal, across obstacles where they
    /// are relaxed): how much shorter breaking more of its own can make it.
    pub shortest: u32,
    pub goal: bool,
    pub obstacle: bool,
    pub battery: bool,
}

impl RelaxAgent {
    pub fn new(floor: &Floor, cache: &Heuristics, a: &AgentData, relax: &Relax) -> RelaxAgent {
        let heur = &a.heur;
        let mut soft = 0u32;
        let mut soft_list = Vec::new();
        for (i, &w) in heur.waypoints.iter().enumerate() {
            if relax.waypoint && a.spec.waypoints.contains(&w) && !a.rules.visits.contains(&w) {
                soft |= 1 << i;
                soft_list.push(w);
            }
        }
        let obstacle = relax.obstacle && floor.obstacles_any;
        let battery = relax.battery && a.tracked;
        let free = if a.tracked {
            let mut no_vertex: Vec<u32> = a.rules.no_vertex.iter().copied().collect();
            no_vertex.sort_unstable();
            let mut no_edge: Vec<u64> = a.rules.no_edge.iter().copied().collect();
            no_edge.sort_unstable();
            cache.get(
                floor,
                HeuristicKey {
                    goal: a.spec.goal,
                    waypoints: heur.waypoints.clone(),
                    tracked: false,
                    no_vertex,
                    no_edge,
                    stations_off: Vec::new(),
                    no_charges: false,
                },
            )
        } else {
            heur.clone()
        };
        let mut pmin = u64::MAX;
        for (on, k) in [
            (relax.goal, AtomKind::Goal),
            (soft != 0, AtomKind::Waypoint),
            (obstacle, AtomKind::Obstacle),
            (battery, AtomKind::Battery),
        ] {
            if on {
                pmin = pmin.min(relax.w(k));
            }
        }
        let shortest = if relax.goal {
            a.rules.min_len
        } else {
            distance(floor, a.spec.start, a.spec.goal, obstacle).max(a.rules.min_len)
        };
        RelaxAgent {
            soft,
            hard_bits: heur.full & !soft,
            soft_list,
            free,
            pmin,
            shortest,
            goal: relax.goal,
            obstacle,
            battery,
        }
    }
}

/// Steps from s to g (slow edges 2), across obstacles if `across`; UNREACHABLE if none.
fn distance(floor: &Floor, s: u32, g: u32, across: bool) -> u32 {
    let mut dist = vec![UNREACHABLE; floor.n];
    let mut buckets: Vec<Vec<u32>> = vec![vec![s]];
    dist[s as usize] = 0;
    let mut d = 0usize;
    while d < buckets.len() {
        let bucket = std::mem::take(&mut buckets[d]);
        for x in bucket {
            if dist[x as usize] != d as u32 {
                continue;
            }
            if x == g {
                return d as u32;
            }
            let edges = if across { floor.succ_all(x) } else { floor.succ(x) };
            for &(y, dur) in edges {
                let nd = d + dur as usize;
                if (nd as u32) < dist[y as usize] {
                    dist[y as usize] = nd as u32;
                    if buckets.len() <= nd {
                        buckets.resize(nd + 1, Vec::new());
                    }
                    buckets[nd].push(y);
                }
            }
        }
        d += 1;
    }
    UNREACHABLE
}

#[derive(Clone, Copy)]
struct RNode {
    st: St,
    pen: u64,
    parent: u32,
    charged: bool,
    conf: u32,
    closed: bool,
    terminal: bool,
    f: (u64, u64),
}

/// One agent's relaxed search under one constraint table: the least (own penalty, length,
/// charges), at most `pen_cap` penalty, ties broken by fewest conflicts with the other agents.
pub struct RSearch<'a> {
    pub s: Search<'a>,
    pub ra: &'a RelaxAgent,
    pub relax: &'a Relax,
    pub pen_cap: u64,
    earliest_goal: u32,
}

impl<'a> RSearch<'a> {
    pub fn new(s: Search<'a>, ra: &'a RelaxAgent, relax: &'a Relax, pen_cap: u64) -> RSearch<'a> {
        let earliest_goal = s.table.earliest_goal(s.agent.spec.goal);
        RSearch { s, ra, relax, pen_cap, earliest_goal }
    }

    #[inline]
    fn obs(&self, v: u32) -> u64 {
        if self.ra.obstacle && self.s.ctx.floor.obstacle[v as usize] {
            self.relax.w(AtomKind::Obstacle)
        } else {
            0
        }
    }

    /// The lexicographic lower bound on what is still to pay: (penalty, steps, charges).
    #[inline]
    fn h(&self, st: &St) -> Option<(u64, u32, u32)> {
        let floor = self.s.ctx.floor;
        let a = self.s.agent;
        let (l, c) = if self.ra.obstacle && floor.obstacle[st.pos as usize] {
            // one step off the obstacle, then without a further violation (battery ignored)
            let mut best = UNREACHABLE;
            for &(y, d) in floor.succ_all(st.pos) {
                if !floor.obstacle[y as usize] {
                    let (l, _) = self.ra.free.get(y, st.mask | self.ra.free.bit(y), 0);
                    best = best.min(l.saturating_add(d as u32));
                }
            }
            (best, 0)
        } else if a.tracked && st.level == 0 && st.paid {
            self.ra.free.get(st.pos, st.mask, 0)
        } else {
            a.heur.get(st.pos, st.mask, st.level)
        };
        if l < UNREACHABLE && self.earliest_goal != NEVER {
            let l = l.max(self.earliest_goal.saturating_sub(st.t));
            if st.t as u64 + l as u64 <= self.s.cap as u64 {
                return Some((0, l, c));
            }
        }
        if self.ra.pmin == u64::MAX {
            None
        } else {
            Some((self.ra.pmin, 0, 0))
        }
    }

    /// The penalty of ending the plan at `st` (None: it may not end there).
    #[inline]
    fn finish(&self, st: &St) -> Option<u64> {
        let s = &self.s;
        let t = s.table;
        if st.t < t.len_min || st.t > s.cap || t.impossible {
            return None;
        }
        if s.tr_full != 0 && st.auto & s.tr_full != s.tr_full {
            return None;
        }
        if st.mask & self.ra.hard_bits != self.ra.hard_bits {
            return None;
        }
        let at_goal = st.pos == s.agent.spec.goal;
        if !at_goal && !self.ra.goal {
            return None;
        }
        if at_goal && st.t < self.earliest_goal {
            return None;
        }
        if !t.end_ok(st.pos, st.t, !at_goal || s.ctx.stay) {
            return None;
        }
        let mut pen = if at_goal { 0 } else { self.relax.w(AtomKind::Goal) };
        let missed = (self.ra.soft & !st.mask).count_ones() as u64;
        pen += missed * self.relax.w(AtomKind::Waypoint);
        Some(pen)
    }

    /// Every successor of st: (state, charged at st.t, slow edge, penalty of the step).
    #[inline]
    fn expand(&self, st: &St, mut f: impl FnMut(St, bool, bool, u64)) {
        let s = &self.s;
        let a = s.agent;
        let r = &a.rules;
        if st.t >= s.cap {
            return;
        }
        let mut base = 0;
        if a.tracked && st.level == 0 {
            if !self.ra.battery {
                return; // an empty battery ends the plan here
            }
            if !st.paid {
                base = self.relax.w(AtomKind::Battery); // it ran out at st.t and goes on
            }
        }
        let floor = s.ctx.floor;
        let (x, t) = (st.pos, st.t);
        let here = a.can_charge
            && floor.station[x as usize]
            && !r.no_charge.contains(&x)
            && !r.no_charge_time.contains(&t)
            && !r.no_charge_at.contains(&vt(x, t))
            && r.max_charges.is_none_or(|m| st.ch < m);
        let options: &[bool] = if here { &[false, true] } else { &[false] };
        let table = s.table;
        let forced = if table.must_edge.is_empty() { None } else { table.must_edge.get(&t).copied() };
        let wait_ok = forced.is_none()
            && (r.no_wait.is_empty() || !r.no_wait.contains(&x))
            && (r.no_wait_at.is_empty() || !r.no_wait_at.contains(&vt(x, t)));
        let edges = if self.ra.obstacle { floor.succ_all(x) } else { floor.succ(x) };
        for &charged in options {
            let l1 = if !a.tracked {
                0
            } else if charged {
                floor.max_battery
            } else {
                st.level.saturating_sub(1)
            };
            let paid1 = a.tracked && l1 == 0 && st.level == 0;
            let ch = st.ch + charged as u32;
            if wait_ok {
                let auto0 = if s.tr_full == 0 { st.auto } else { s.traversed(st.auto, x, WAITS) };
                if let Some(auto) = s.enter(auto0, t + 1, x) {
                    let s2 = St { pos: x, t: t + 1, level: s.clamp(l1, t + 1), mask: st.mask, auto, ch, paid: paid1 };
                    f(s2, charged, false, base + self.obs(x));
                }
            }
            for &(y, dur) in edges {
                if forced.is_some_and(|e| e != (x, y)) {
                    continue;
                }
                if !r.no_edge.is_empty() && r.no_edge.contains(&uv(x, y)) {
                    continue;
                }
                if !table.edge.is_empty() && table.edge.contains(&uvt(x, y, t)) {
                    continue;
                }
                let auto0 = if s.tr_full == 0 { st.auto } else { s.traversed(st.auto, x, y) };
                let mask = st.mask | a.heur.bit(y);
                if dur == 1 {
                    if let Some(auto) = s.enter(auto0, t + 1, y) {
                        let s2 = St { pos: y, t: t + 1, level: s.clamp(l1, t + 1), mask, auto, ch, paid: paid1 };
                        f(s2, charged, false, base + self.obs(y));
                    }
                    continue;
                }
                if t + 2 > s.cap || (a.tracked && l1 < 1 && !self.ra.battery) {
                    continue;
                }
                let Some(mid) = s.enter(auto0, t + 1, INTRANSIT) else { continue };
                let Some(auto) = s.enter(mid, t + 2, y) else { continue };
                let mut pen = base + self.obs(y);
                let (level2, paid2) = if !a.tracked {
                    (0, false)
                } else if l1 == 0 {
                    if st.level >= 1 {
                        pen += self.relax.w(AtomKind::Battery); // empty in transit, an active time
                    }
                    (0, true)
                } else {
                    (l1 - 1, false)
                };
                let s2 = St { pos: y, t: t + 2, level: s.clamp(level2, t + 2), mask, auto, ch, paid: paid2 };
                f(s2, charged, true, pen);
            }
        }
    }

    /// The cheapest path (penalty, length, charges), ties broken by fewest conflicts with `cat`;
    /// Err(()) when the stopper fired.
    pub fn astar(&self, cat: Option<&CatView>, stop: &Stopper) -> Result<Option<Path>, ()> {
        if self.s.table.impossible {
            return Ok(None);
        }
        let Some(s0) = self.s.start() else { return Ok(None) };
        if self.s.ctx.floor.obstacle[s0.pos as usize] && !self.ra.obstacle {
            return Ok(None);
        }
        let pen0 = self.obs(s0.pos);
        let Some(h0) = self.h(&s0) else { return Ok(None) };
        if pen0 + h0.0 > self.pen_cap {
            return Ok(None);
        }
        let mut nodes: Vec<RNode> = Vec::with_capacity(1024);
        let mut index: FxMap<u128, u32> = FxMap::default();
        let mut open: BinaryHeap<Reverse<(u64, u64, u64, u32)>> = BinaryHeap::new();
        let fl = |t: u32, ch: u32, h: (u64, u32, u32)| ((t as u64 + h.1 as u64) << 32) | (ch as u64 + h.2 as u64);
        let key2 = |conf: u32, t: u32| ((conf as u64) << 32) | (u32::MAX - t) as u64;
        let f0 = (pen0 + h0.0, fl(0, 0, h0));
        nodes.push(RNode { st: s0, pen: pen0, parent: u32::MAX, charged: false, conf: 0, closed: false, terminal: false, f: f0 });
        index.insert(s0.key(0, self.s.with_ch), 0);
        open.push(Reverse((f0.0, f0.1, key2(0, 0), 0)));
        let collapse = self.s.collapse_after;
        let mut pops = 0u32;
        while let Some(Reverse((fp, fs, k2, i))) = open.pop() {
            let n = nodes[i as usize];
            if n.closed || n.f != (fp, fs) || (k2 >> 32) as u32 != n.conf {
                continue;
            }
            if n.terminal {
                return Ok(Some(self.path(&nodes, i)));
            }
            pops += 1;
            if pops % 1024 == 0 && stop.poll() {
                return Err(());
            }
            nodes[i as usize].closed = true;
            let st = n.st;
            if let Some(tp) = self.finish(&st) {
                let total = n.pen + tp;
                if total <= self.pen_cap {
                    let mut conf = n.conf;
                    if let Some(c) = cat {
                        if st.pos != self.s.agent.spec.goal || self.s.ctx.stay {
                            conf += c.after(st.pos, st.t);
                        }
                    }
                    let f = (total, ((st.t as u64) << 32) | st.ch as u64);
                    let j = nodes.len() as u32;
                    nodes.push(RNode { st, pen: total, parent: i, charged: false, conf, closed: false, terminal: true, f });
                    open.push(Reverse((f.0, f.1, key2(conf, st.t), j)));
                }
            }
            self.expand(&st, |s2, charged, slow, dp| {
                let Some(h) = self.h(&s2) else { return };
                let pen = n.pen + dp;
                if pen + h.0 > self.pen_cap || s2.t as u64 + h.1 as u64 > self.s.cap as u64 {
                    return;
                }
                let conf = n.conf
                    + match cat {
                        Some(c) => c.moving(st.pos, s2.pos, st.t, slow) + c.at(s2.pos, s2.t),
                        None => 0,
                    };
                let f = (pen + h.0, fl(s2.t, s2.ch, h));
                let fresh = RNode { st: s2, pen, parent: i, charged, conf, closed: false, terminal: false, f };
                let kt = s2.t.min(collapse);
                let key = s2.key(kt, self.s.with_ch);
                let slot = match index.get(&key) {
                    None => None,
                    Some(&j) => {
                        let m = &nodes[j as usize];
                        if pen <= m.pen && s2.t <= m.st.t {
                            if (pen, s2.t, s2.ch, conf) >= (m.pen, m.st.t, m.st.ch, m.conf) {
                                return;
                            }
                            Some(j)
                        } else if m.pen <= pen && m.st.t <= s2.t {
                            return; // the one kept is as cheap and has as much time left
                        } else {
                            // neither dominates (less penalty, less time left): keep it apart,
                            // under its own time
                            let exact = s2.key(s2.t, self.s.with_ch);
                            match index.get(&exact) {
                                Some(&j2) => {
                                    let m2 = &nodes[j2 as usize];
                                    if (pen, s2.ch, conf) >= (m2.pen, m2.st.ch, m2.conf) {
                                        return;
                                    }
                                    Some(j2)
                                }
                                None => {
                                    let j2 = nodes.len() as u32;
                                    nodes.push(fresh);
                                    index.insert(exact, j2);
                                    open.push(Reverse((f.0, f.1, key2(conf, s2.t), j2)));
                                    return;
                                }
                            }
                        }
                    }
                };
                match slot {
                    Some(j) => {
                        nodes[j as usize] = fresh;
                        open.push(Reverse((f.0, f.1, key2(conf, s2.t), j)));
                    }
                    None => {
                        let j = nodes.len() as u32;
                        nodes.push(fresh);
                        index.insert(key, j);
                        open.push(Reverse((f.0, f.1, key2(conf, s2.t), j)));
                    }
                }
            });
        }
        Ok(None)
    }

    fn path(&self, nodes: &[RNode], last: u32) -> Path {
        let mut chain = Vec::new();
        let mut i = nodes[last as usize].parent; // the terminal entry repeats its state
        while i != u32::MAX {
            chain.push(i);
            i = nodes[i as usize].parent;
        }
        chain.reverse();
        let end = &nodes[last as usize];
        let l = end.st.t as usize;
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
        let parked = end.st.pos != self.s.agent.spec.goal;
        Path { pos, charges, pen: end.pen, parked }
    }
}

/// Every violation of the plan, exactly as the encoding derives them (stays last until the
/// longest plan ends, parking until the horizon), sorted.
pub fn violations(
    floor: &Floor,
    agents: &[AgentData],
    paths: &[&Path],
    stay: bool,
    horizon: u32,
    relax: &Relax,
) -> Vec<Atom> {
    let mut out = Vec::new();
    let makespan = paths.iter().map(|p| p.len()).max().unwrap_or(0);
    for (i, (a, p)) in agents.iter().zip(paths).enumerate() {
        let i = i as u32;
        let l = p.len();
        let last = *p.pos.last().unwrap();
        if relax.obstacle {
            for (t, &x) in p.pos.iter().enumerate() {
                if x != INTRANSIT && floor.obstacle[x as usize] {
                    out.push(Atom { kind: AtomKind::Obstacle, a: i, b: NONE, t: t as u32, x, y: NONE });
                }
            }
        }
        if relax.goal && last != a.spec.goal {
            out.push(Atom { kind: AtomKind::Goal, a: i, b: NONE, t: NONE, x: a.spec.goal, y: NONE });
        }
        if relax.waypoint {
            let mut seen = FxSet::default();
            for &w in &a.spec.waypoints {
                if seen.insert(w) && !p.pos.contains(&w) {
                    out.push(Atom { kind: AtomKind::Waypoint, a: i, b: NONE, t: NONE, x: w, y: NONE });
                }
            }
        }
        if relax.battery && a.tracked {
            let mut level = a.spec.battery;
            if level == 0 && l > 0 {
                out.push(Atom { kind: AtomKind::Battery, a: i, b: NONE, t: 0, x: p.pos[0], y: NONE });
            }
            for t in 0..l {
                let next = if p.charges.contains(&t) { floor.max_battery } else { level.saturating_sub(1) };
                if next == 0 && level >= 1 && t + 1 < l {
                    out.push(Atom { kind: AtomKind::Battery, a: i, b: NONE, t: t + 1, x: p.pos[t as usize + 1], y: NONE });
                }
                level = next;
            }
        }
    }
    if relax.collision {
        let mut occ: FxMap<u64, Vec<u32>> = FxMap::default();
        let mut normal: FxMap<u64, Vec<u32>> = FxMap::default();
        let mut slow: FxMap<u64, Vec<u32>> = FxMap::default();
        for (i, (a, p)) in agents.iter().zip(paths).enumerate() {
            let i = i as u32;
            let l = p.len();
            for (t, &x) in p.pos.iter().enumerate() {
                if x != INTRANSIT {
                    occ.entry(vt(x, t as u32)).or_default().push(i);
                }
            }
            let last = *p.pos.last().unwrap();
            let until = if last != a.spec.goal { horizon } else if stay { makespan } else { l };
            for t in l + 1..=until {
                occ.entry(vt(last, t)).or_default().push(i);
            }
            let pos = &p.pos;
            let mut t = 0usize;
            while t + 1 < pos.len() {
                if pos[t + 1] == INTRANSIT {
                    slow.entry(uvt(pos[t], pos[t + 2], t as u32)).or_default().push(i);
                    t += 2;
                } else {
                    if pos[t + 1] != pos[t] {
                        normal.entry(uvt(pos[t], pos[t + 1], t as u32)).or_default().push(i);
                    }
                    t += 1;
                }
            }
        }
        for (&k, who) in &occ {
            let (x, t) = ((k >> 20) as u32, (k & 0xfffff) as u32);
            for (j, &a) in who.iter().enumerate() {
                for &b in &who[j + 1..] {
                    out.push(relax.collision(a, b, t, x));
                }
            }
        }
        for (&k, who) in &normal {
            let (x, y, t) = ((k >> 42) as u32, ((k >> 20) & 0x3fffff) as u32, (k & 0xfffff) as u32);
            if let Some(back) = normal.get(&uvt(y, x, t)) {
                for &a in who {
                    for &b in back {
                        if relax.rank[a as usize] < relax.rank[b as usize] {
                            out.push(relax.crossing(AtomKind::Swap, a, b, t, x, y));
                        }
                    }
                }
            }
        }
        for (&k, who) in &slow {
            let (x, y, t) = ((k >> 42) as u32, ((k >> 20) & 0x3fffff) as u32, (k & 0xfffff) as u32);
            if let Some(back) = slow.get(&uvt(y, x, t)) {
                for &a in who {
                    for &b in back {
                        if relax.rank[a as usize] < relax.rank[b as usize] {
                            out.push(relax.crossing(AtomKind::Slow2, a, b, t, x, y));
                        }
                    }
                }
            }
            if t >= 1 {
                if let Some(before) = slow.get(&uvt(y, x, t - 1)) {
                    for &a in who {
                        for &b in before {
                            if a != b {
                                out.push(Atom { kind: AtomKind::Slow1, a, b, t, x, y });
                            }
                        }
                    }
                }
            }
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}
