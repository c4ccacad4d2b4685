//! What the search is asked: agents, the goal rule, the horizon, and each agent's query
//! constraints (encodings/queries.lp's templates, by name), turned into the rules the low level
//! checks. Constraints from the high level (vertex, edge-start, range, length) are `Constraint`s;
//! the low level reads both through one `Table` per agent and node.

use crate::cache::Heuristics;
use crate::floor::Floor;
use crate::hash::{uv, uvt, vt, FxMap, FxSet};
use crate::heuristic::{Heuristic, HeuristicKey};
use crate::relax::{Relax, RelaxAgent};
use std::sync::Arc;

pub const INTRANSIT: u32 = u32::MAX;
pub const NEVER: u32 = u32::MAX;
/// The far end of a wait in `must_traverse` (no vertex): wait(x) is traverse(x, WAITS), so that
/// traverse(x, x), which no edge serves, stays impossible.
pub const WAITS: u32 = u32::MAX - 2;

#[derive(Clone, Debug)]
pub struct AgentSpec {
    pub start: u32,
    pub goal: u32,
    pub waypoints: Vec<u32>,
    pub battery: u32,
}

/// The high level's constraints on one agent.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Constraint {
    /// Not on v at t (under `stay` also not standing there after its plan ended).
    Vertex { v: u32, t: u32 },
    /// Not on v at any time lo..=hi (hi = NEVER: from lo on).
    Range { v: u32, lo: u32, hi: u32 },
    /// Does not start traversing edge (u, v) at t (normal or slow: an edge has one mode).
    EdgeStart { u: u32, v: u32, t: u32 },
    /// Its plan length is at least l.
    LenMin { l: u32 },
    /// Its plan length is at most l.
    LenMax { l: u32 },
    // The relaxed programs' splits (relax.rs): a collision may be accepted, so the branches
    // speak of the plan and of where a plan ends, apart.
    /// Not on v at t within its plan (standing there after its plan ended is not this).
    AtPlan { v: u32, t: u32 },
    /// Its plan does not end on v at any time up to `by`.
    NoEnd { v: u32, by: u32 },
    /// Its plan ends on v, at a time up to `by`.
    EndAt { v: u32, by: u32 },
    /// On v at t, within its plan.
    MustAt { v: u32, t: u32 },
    /// Starts traversing edge (u, v) at t.
    MustEdge { u: u32, v: u32, t: u32 },
}

/// One agent's query constraints (SEMANTICS.md section 3) in the form the low level checks.
#[derive(Default, Clone, Debug)]
pub struct Rules {
    pub no_vertex: FxSet<u32>,       // qp2
    pub not_at: FxSet<u64>,          // qp3 (x, s): only while its plan lasts
    pub no_edge: FxSet<u64>,         // qp4
    pub no_edge_at: FxSet<u64>,      // qp5 (x, y, s)
    pub no_wait: FxSet<u32>,         // qw1
    pub no_wait_at: FxSet<u64>,      // qw2 (x, s)
    pub windows: Vec<(u32, u32, u32)>, // qw3, qw4: not on x at every time s..=e
    pub no_charge: FxSet<u32>,       // qc1
    pub no_charge_time: FxSet<u32>,  // qc2
    pub no_charge_at: FxSet<u64>,    // qc3 (x, s)
    pub max_charges: Option<u32>,    // qc4 (m): at most m - 1
    pub max_len: u32,                // qp1 (l - 1), limit (l)
    pub min_len: u32,                // `at` constraints: the plan lasts until s
    pub must_at: FxMap<u32, u32>,    // at(x, s): on x at s
    pub must_traverse: Vec<(u32, u32)>, // traverse(x, y), wait(x) as (x, WAITS): at some time
    pub visits: Vec<u32>,            // visit(x): at some time (folded into the waypoints)
    pub infeasible: Option<String>,
}

impl Rules {
    pub fn is_plain(&self) -> bool {
        self.no_vertex.is_empty()
            && self.not_at.is_empty()
            && self.no_edge.is_empty()
            && self.no_edge_at.is_empty()
            && self.no_wait.is_empty()
            && self.no_wait_at.is_empty()
            && self.windows.is_empty()
            && self.no_charge.is_empty()
            && self.no_charge_time.is_empty()
            && self.no_charge_at.is_empty()
            && self.max_charges.is_none()
            && self.must_at.is_empty()
            && self.must_traverse.is_empty()
            && self.visits.is_empty()
    }

    /// Adds one query part; `args` are the template's arguments after the agent.
    /// The agent is at `v` at step `s` (an `at`, a step of a `follow`): a step pinned to two
    /// places, by two constraints or one path, leaves no plan.
    fn pin(&mut self, s: u32, v: u32) {
        if self.must_at.get(&s).is_some_and(|&w| w != v) {
            self.infeasible = Some(format!("at two places at {s}"));
        }
        self.must_at.insert(s, v);
        self.min_len = self.min_len.max(s);
    }

    pub fn add(&mut self, template: &str, args: &[i64], horizon: u32) -> Result<(), String> {
        let need = |k: usize| -> Result<(), String> {
            if args.len() == k {
                Ok(())
            } else {
                Err(format!("{template} takes {k} arguments after the agent, not {}", args.len()))
            }
        };
        let vx = |i: usize| -> u32 { args[i] as u32 };
        // A time beyond any plan: no plan is there then (the horizon bounds every plan).
        let tm = |i: usize| -> Option<u32> {
            if args[i] < 0 || args[i] > horizon as i64 {
                None
            } else {
                Some(args[i] as u32)
            }
        };
        match template {
            "qw1" => {
                need(1)?;
                self.no_wait.insert(vx(0));
            }
            "qw2" => {
                need(2)?;
                if let Some(s) = tm(1) {
                    self.no_wait_at.insert(vt(vx(0), s));
                }
            }
            "qw3" => {
                // not at x at all of s..s+n (times clipped to 0..horizon, as time/1 does); an
                // empty range makes the constraint's body true: no plan at all
                need(3)?;
                let (s, n) = (args[1], args[2]);
                let e = (s + n).min(horizon as i64);
                let s0 = s.max(0);
                if s0 > e {
                    self.infeasible = Some(format!("qw3({}, {s}, {n}) covers no time: its body holds", args[0]));
                } else {
                    self.windows.push((vx(0), s0 as u32, e as u32));
                }
            }
            "qw4" => {
                // fewer than n waits at x at s..s+n-1: n waits there are all of them, so
                // this is "not at x at every time s..s+n"; n <= 0 rejects every plan
                need(3)?;
                let (s, n) = (args[1], args[2]);
                if n <= 0 {
                    self.infeasible = Some(format!("qw4 with n = {n}: every plan waits at least {n} times"));
                } else if s >= 0 && s + n <= horizon as i64 {
                    self.windows.push((vx(0), s as u32, (s + n) as u32));
                } else if s < 0 && s + n > 0 {
                    // times before 0 cannot hold waits: n waits in fewer slots never happen
                }
            }
            "qc1" => {
                need(1)?;
                self.no_charge.insert(vx(0));
            }
            "qc2" => {
                need(1)?;
                if let Some(s) = tm(0) {
                    self.no_charge_time.insert(s);
                }
            }
            "qc3" => {
                need(2)?;
                if let Some(s) = tm(1) {
                    self.no_charge_at.insert(vt(vx(0), s));
                }
            }
            "qc4" => {
                need(1)?;
                let m = args[0];
                if m <= 0 {
                    self.infeasible = Some(format!("qc4 with m = {m}: every plan charges at least {m} times"));
                } else {
                    let cap = (m - 1).min(u32::MAX as i64 - 1) as u32;
                    self.max_charges = Some(self.max_charges.map_or(cap, |c| c.min(cap)));
                }
            }
            "qp1" => {
                need(1)?;
                let l = args[0];
                if l <= 0 {
                    self.infeasible = Some(format!("qp1 with l = {l}: no plan is shorter"));
                } else {
                    self.max_len = self.max_len.min((l - 1).min(u32::MAX as i64) as u32);
                }
            }
            "limit" => {
                need(1)?;
                let l = args[0];
                if l < 0 {
                    self.infeasible = Some(format!("limit {l}: no plan is that short"));
                } else {
                    self.max_len = self.max_len.min(l.min(u32::MAX as i64) as u32);
                }
            }
            "qp2" => {
                need(1)?;
                self.no_vertex.insert(vx(0));
            }
            "qp3" => {
                need(2)?;
                if let Some(s) = tm(1) {
                    self.not_at.insert(vt(vx(0), s));
                }
            }
            "qp4" => {
                need(2)?;
                self.no_edge.insert(uv(vx(0), vx(1)));
            }
            "qp5" => {
                need(3)?;
                if let Some(s) = tm(2) {
                    self.no_edge_at.insert(uvt(vx(0), vx(1), s));
                }
            }
            // Beyond the paper (SEMANTICS.md section 6): positive constraints.
            "visit" => {
                need(1)?;
                self.visits.push(vx(0));
            }
            "at" => {
                need(2)?;
                match tm(1) {
                    Some(s) => self.pin(s, vx(0)),
                    None => self.infeasible = Some(format!("at(.., {}) is beyond the horizon", args[1])),
                }
            }
            "follow" => {
                for (i, &x) in args.iter().enumerate() {
                    if i as u32 > horizon {
                        self.infeasible = Some("the path to follow is longer than the horizon".into());
                        break;
                    }
                    self.pin(i as u32, x as u32);
                }
            }
            "traverse" => {
                need(2)?;
                self.must_traverse.push((vx(0), vx(1)));
            }
            "wait" => {
                need(1)?;
                self.must_traverse.push((vx(0), WAITS));
            }
            _ => return Err(format!("unknown query template {template:?}")),
        }
        Ok(())
    }
}

/// One agent as the searches see it: its spec, rules and heuristic.
pub struct AgentData {
    pub spec: AgentSpec,
    pub rules: Rules,
    pub heur: Arc<Heuristic>,
    /// Its battery can run out within the horizon: levels are tracked and it may charge.
    pub tracked: bool,
    /// It may charge somewhere (tracked, a station, qc4 allows it).
    pub can_charge: bool,
    /// Query constraints, waypoints or a draining battery: reasoning that assumes a plain
    /// agent (corridor, rectangle) is not applied to it.
    pub plain: bool,
    /// A relaxed program: what it may break alone, and at what cost.
    pub relax: Option<RelaxAgent>,
}

impl AgentData {
    pub fn new(floor: &Floor, cache: &Heuristics, spec: AgentSpec, rules: Rules, horizon: u32) -> AgentData {
        let tracked = spec.battery <= horizon;
        let mut waypoints = spec.waypoints.clone();
        waypoints.extend(rules.visits.iter().copied());
        waypoints.sort_unstable();
        waypoints.dedup();
        let mut no_vertex: Vec<u32> = rules.no_vertex.iter().copied().collect();
        no_vertex.sort_unstable();
        let mut no_edge: Vec<u64> = rules.no_edge.iter().copied().collect();
        no_edge.sort_unstable();
        let mut off: Vec<u32> = rules.no_charge.iter().copied().collect();
        off.sort_unstable();
        let no_charges = rules.max_charges == Some(0);
        let key = HeuristicKey {
            goal: spec.goal,
            waypoints,
            tracked,
            no_vertex,
            no_edge,
            stations_off: if tracked { off } else { Vec::new() },
            no_charges: tracked && no_charges,
        };
        let heur = cache.get(floor, key);
        let can_charge = tracked && !no_charges && floor.station.iter().any(|&s| s);
        let plain = !tracked && spec.waypoints.is_empty() && rules.is_plain();
        AgentData { spec, rules, heur, tracked, can_charge, plain, relax: None }
    }

    /// Its relaxations in a relaxed program.
    pub fn relaxed(mut self, floor: &Floor, cache: &Heuristics, relax: &Relax) -> AgentData {
        self.relax = Some(RelaxAgent::new(floor, cache, &self, relax));
        self
    }
}

/// The constraints one low-level search obeys: the high level's and the agent's query rules
/// that are indexed by time, merged.
pub struct Table {
    pub vertex: FxSet<u64>,
    pub ranges: FxMap<u32, Vec<(u32, u32)>>,
    pub edge: FxSet<u64>,
    pub len_min: u32,
    pub len_max: u32,
    /// Under `stay`: the last time the goal is forbidden to it (it may finish only after).
    pub goal_last: Option<u32>,
    /// The latest time any constraint names (beyond it, time matters only through the horizon).
    pub last_time: u32,
    /// Per vertex, the last time a Vertex or Range constraint forbids it (NEVER: from some time
    /// on): an agent that ends its plan there and stays (its goal under `stay`, or parked) may
    /// end only after it.
    pub forbidden_last: FxMap<u32, u32>,
    /// AtPlan constraints: (v, t) keys.
    pub vertex_plan: FxSet<u64>,
    /// NoEnd: per vertex, the latest time its plan may not end there.
    pub no_end: FxMap<u32, u32>,
    /// EndAt: the vertex and the latest time its plan must end there.
    pub end_at: Option<(u32, u32)>,
    /// MustAt and the query rules' must_at: t -> the vertex it is on.
    pub must_at: FxMap<u32, u32>,
    /// MustEdge: t -> the edge it starts.
    pub must_edge: FxMap<u32, (u32, u32)>,
    /// Two positive constraints that cannot both hold.
    pub impossible: bool,
}

impl Table {
    pub fn build<'c>(agent: &AgentData, cons: impl Iterator<Item = &'c Constraint>, stay: bool) -> Table {
        let r = &agent.rules;
        let mut t = Table {
            vertex: r.not_at.clone(),
            ranges: FxMap::default(),
            edge: r.no_edge_at.clone(),
            len_min: r.min_len,
            len_max: r.max_len,
            goal_last: None,
            last_time: 0,
            forbidden_last: FxMap::default(),
            vertex_plan: FxSet::default(),
            no_end: FxMap::default(),
            end_at: None,
            must_at: FxMap::default(),
            must_edge: FxMap::default(),
            impossible: false,
        };
        let goal = agent.spec.goal;
        let mut last = 0u32;
        for &k in r.not_at.iter() {
            last = last.max((k & 0xfffff) as u32);
        }
        for &k in r.no_edge_at.iter() {
            last = last.max((k & 0xfffff) as u32);
        }
        for &(_, _, e) in &r.windows {
            last = last.max(e);
        }
        for &s in r.must_at.keys() {
            last = last.max(s);
        }
        for &k in r.no_wait_at.iter() {
            last = last.max((k & 0xfffff) as u32);
        }
        for &s in r.no_charge_time.iter() {
            last = last.max(s);
        }
        for &k in r.no_charge_at.iter() {
            last = last.max((k & 0xfffff) as u32);
        }
        let forbid = |t: &mut Table, v: u32, until: u32| {
            let e = t.forbidden_last.entry(v).or_insert(until);
            *e = (*e).max(until);
        };
        for c in cons {
            match *c {
                Constraint::Vertex { v, t: tt } => {
                    t.vertex.insert(vt(v, tt));
                    last = last.max(tt);
                    forbid(&mut t, v, tt);
                    if stay && v == goal {
                        t.goal_last = Some(t.goal_last.map_or(tt, |g| g.max(tt)));
                    }
                }
                Constraint::Range { v, lo, hi } => {
                    t.ranges.entry(v).or_default().push((lo, hi));
                    last = last.max(if hi == NEVER { lo } else { hi });
                    forbid(&mut t, v, hi);
                    if stay && v == goal {
                        t.goal_last = Some(t.goal_last.map_or(hi, |g| g.max(hi)));
                    }
                }
                Constraint::EdgeStart { u, v, t: tt } => {
                    t.edge.insert(uvt(u, v, tt));
                    last = last.max(tt);
                }
                Constraint::LenMin { l } => t.len_min = t.len_min.max(l),
                Constraint::LenMax { l } => t.len_max = t.len_max.min(l),
                Constraint::AtPlan { v, t: tt } => {
                    t.vertex_plan.insert(vt(v, tt));
                    last = last.max(tt);
                }
                Constraint::NoEnd { v, by } => {
                    let e = t.no_end.entry(v).or_insert(by);
                    *e = (*e).max(by);
                    last = last.max(by.saturating_add(1).min(NEVER - 1));
                }
                Constraint::EndAt { v, by } => {
                    match t.end_at {
                        Some((w, _)) if w != v => t.impossible = true,
                        Some((_, b)) => t.end_at = Some((v, b.min(by))),
                        None => t.end_at = Some((v, by)),
                    }
                    t.len_max = t.len_max.min(by);
                }
                Constraint::MustAt { v, t: tt } => {
                    if t.must_at.get(&tt).is_some_and(|&w| w != v) {
                        t.impossible = true;
                    }
                    t.must_at.insert(tt, v);
                    t.len_min = t.len_min.max(tt);
                    last = last.max(tt);
                }
                Constraint::MustEdge { u, v, t: tt } => {
                    if t.must_edge.get(&tt).is_some_and(|&e| e != (u, v)) {
                        t.impossible = true;
                    }
                    if t.must_at.get(&tt).is_some_and(|&w| w != u) {
                        t.impossible = true;
                    }
                    t.must_edge.insert(tt, (u, v));
                    t.must_at.insert(tt, u);
                    t.len_min = t.len_min.max(tt + 1);
                    last = last.max(tt + 2);
                }
            }
        }
        for (&s, &x) in r.must_at.iter() {
            if t.must_at.get(&s).is_some_and(|&w| w != x) {
                t.impossible = true;
            }
        }
        t.last_time = last.max(t.len_min);
        t
    }

    /// The earliest time a plan that ends on its goal may end: the length constraints, under
    /// `stay` after the last time the goal is forbidden, after its NoEnd constraints there.
    pub fn earliest_goal(&self, goal: u32) -> u32 {
        let mut e = self.earliest_finish();
        if let Some(&by) = self.no_end.get(&goal) {
            e = e.max(by.saturating_add(1));
        }
        e
    }

    /// Whether a plan may end on v at time l as far as the constraints say (`stays`: the
    /// agent stands there after its plan, parked or on its goal under `stay`).
    #[inline]
    pub fn end_ok(&self, v: u32, l: u32, stays: bool) -> bool {
        if stays && self.forbidden_last.get(&v).is_some_and(|&f| f >= l) {
            return false;
        }
        if self.no_end.get(&v).is_some_and(|&by| l <= by) {
            return false;
        }
        match self.end_at {
            Some((w, by)) => w == v && l <= by,
            None => true,
        }
    }

    #[inline]
    pub fn vertex_ok(&self, v: u32, t: u32) -> bool {
        if !self.vertex.is_empty() && self.vertex.contains(&vt(v, t)) {
            return false;
        }
        if !self.vertex_plan.is_empty() && self.vertex_plan.contains(&vt(v, t)) {
            return false;
        }
        if !self.ranges.is_empty() {
            if let Some(rs) = self.ranges.get(&v) {
                if rs.iter().any(|&(lo, hi)| lo <= t && t <= hi) {
                    return false;
                }
            }
        }
        true
    }

    /// The earliest time the agent may finish (stand on its goal for the last time).
    pub fn earliest_finish(&self) -> u32 {
        match self.goal_last {
            Some(NEVER) => NEVER,
            Some(g) => self.len_min.max(g + 1),
            None => self.len_min,
        }
    }
}

/// A path: positions at 0..=L (INTRANSIT in the middle of a slow edge), the charge times, and
/// its cost (L, charges).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Path {
    pub pos: Vec<u32>,
    pub charges: Vec<u32>,
    /// Relaxed programs: the penalty of the agent's own violations (goal, waypoints, obstacles,
    /// battery); 0 in a hard program.
    pub pen: u64,
    /// It ends off its goal (goal relaxed) and stays parked there until the horizon.
    pub parked: bool,
}

impl Path {
    #[inline]
    pub fn len(&self) -> u32 {
        (self.pos.len() - 1) as u32
    }
    #[inline]
    pub fn cost(&self) -> (u64, u64) {
        (self.len() as u64, self.charges.len() as u64)
    }
    /// Where the agent is at t: its path, then under `stay` its goal forever (parked: where it
    /// stopped); None once it left.
    #[inline]
    pub fn at(&self, t: u32, stay: bool) -> Option<u32> {
        if (t as usize) < self.pos.len() {
            Some(self.pos[t as usize])
        } else if stay || self.parked {
            Some(*self.pos.last().unwrap())
        } else {
            None
        }
    }
    pub fn bytes(&self) -> usize {
        self.pos.len() * 4 + self.charges.len() * 4 + 64
    }

    /// Whether this path breaks constraint c (so the agent must be replanned).
    pub fn violates(&self, c: &Constraint, stay: bool) -> bool {
        let l = self.len();
        match *c {
            Constraint::Vertex { v, t } => self.at(t, stay) == Some(v),
            Constraint::Range { v, lo, hi } => {
                let stays = stay || self.parked;
                if stays && *self.pos.last().unwrap() == v && hi >= l.max(lo) {
                    return true;
                }
                lo <= l && (lo..=hi.min(l)).any(|t| self.pos[t as usize] == v)
            }
            Constraint::EdgeStart { u, v, t } => {
                let t = t as usize;
                if t + 1 > l as usize || self.pos[t] != u {
                    return false;
                }
                self.pos[t + 1] == v || (self.pos[t + 1] == INTRANSIT && self.pos.get(t + 2) == Some(&v))
            }
            Constraint::LenMin { l: m } => l < m,
            Constraint::LenMax { l: m } => l > m,
            Constraint::AtPlan { v, t } => t <= l && self.pos[t as usize] == v,
            Constraint::NoEnd { v, by } => *self.pos.last().unwrap() == v && l <= by,
            Constraint::EndAt { v, by } => *self.pos.last().unwrap() != v || l > by,
            Constraint::MustAt { v, t } => t > l || self.pos[t as usize] != v,
            Constraint::MustEdge { u, v, t } => !self.traverses(u, v, t),
        }
    }

    /// Whether it starts traversing (u, v) at t (a normal move, or a slow edge).
    pub fn traverses(&self, u: u32, v: u32, t: u32) -> bool {
        let t = t as usize;
        if t + 1 >= self.pos.len() || self.pos[t] != u {
            return false;
        }
        self.pos[t + 1] == v || (self.pos[t + 1] == INTRANSIT && self.pos.get(t + 2) == Some(&v))
    }
}
