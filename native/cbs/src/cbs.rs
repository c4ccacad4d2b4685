//! The high level: best-first conflict-based search on (lower bound of the sum of plan lengths,
//! then charges), exact. A node holds only its new constraints and the paths it changed; the
//! rest it shares with its ancestors. CBSH2-RTC's improvements, each behind a flag:
//! prioritising conflicts (cardinal, semi-cardinal, via MDDs of the lexicographic optimum),
//! bypassing, the WDG heuristic (2-agent sub-searches, memoised, minimum weighted vertex cover)
//! with the cardinal conflict graph's bound under it, target reasoning under `stay`, and the
//! symmetry splits of corridor.rs, rectangle.rs and segment.rs.
//!
//! Relaxed programs (relax.rs) search on (penalty, sum of plan lengths, charges). A node's
//! penalty is its agents' own (each path's) and the collisions it accepted: a conflict whose
//! group is relaxed gets a third branch that accepts it (both agents are made to keep it, and it
//! is paid for from then on). A node whose penalty reached its floor is split in two: the same
//! node *frozen*, whose plans have exactly this penalty (every agent keeps its own, nothing more
//! is accepted: its subtree is a hard search, so every technique above applies to the pairs of
//! agents that keep all their constraints and accepted nothing between them), and an open copy
//! for the plans that pay more, with the floor one higher. An open node below its floor with no
//! conflict is dropped: its plan has the penalty of the frozen node it came from, which holds it.

use crate::conflicts::{self, Conflict, Kind};
use crate::control::{StopReason, Stopper};
use crate::hash::{FxMap, FxSet};
use crate::lowlevel::{Cat, CatView, Ctx, Mdd, Search, MULTI};
use crate::problem::{AgentData, Constraint, Path, Table, INTRANSIT, NEVER};
use crate::relax::{violations, Atom, RSearch, Relax};
use std::cell::RefCell;
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::rc::Rc;

#[derive(Clone, Debug)]
pub struct Options {
    pub prioritize: bool,
    pub bypass: bool,
    pub wdg: bool,
    pub target: bool,
    pub corridor: bool,
    pub rectangle: bool,
    /// Forced segments (`segment.rs`).
    pub segment: bool,
    /// The cardinal conflict graph's bound (`Cbs::raise_by_cardinals`).
    pub cg: bool,
    /// Node limit of each WDG sub-search (its lower bound counts when it is reached).
    pub sub_nodes: u64,
    /// The largest group of agents whose joint extra cost the heuristic asks a sub-search for
    /// (below 3: pairs only); see `Cbs::groups`.
    pub group_max: usize,
    /// Node limit of each group sub-search.
    pub group_nodes: u64,
}

impl Default for Options {
    fn default() -> Options {
        Options {
            prioritize: true,
            bypass: true,
            wdg: true,
            target: true,
            corridor: true,
            rectangle: true,
            segment: true,
            cg: true,
            sub_nodes: 32,
            group_max: 4,
            group_nodes: 64,
        }
    }
}

/// Everything the searches of one call share.
pub struct Problem<'a> {
    pub ctx: Ctx<'a>,
    pub agents: Vec<AgentData>,
    pub stop: &'a Stopper,
    pub bytes: RefCell<usize>,
    pub stats: RefCell<Stats>,
    /// Static distances to a vertex (with some vertices blocked), for corridor reasoning.
    pub distances: RefCell<FxMap<(u32, u32), Rc<Vec<u32>>>>,
    /// MDDs by (agent, fingerprint of its constraint set), shared by the search and its
    /// WDG sub-searches (a sub-search's root has the node's constraint sets).
    pub mdds: RefCell<FxMap<(usize, u64, usize), Rc<Mdd>>>,
    /// A relaxed program: what it relaxes and what each violation costs.
    pub relax: Option<Relax>,
}

/// An order-independent fingerprint of a constraint set.
fn fingerprint(cons: &[Constraint]) -> u64 {
    use std::hash::{Hash, Hasher};
    cons.iter().fold(0u64, |acc, c| {
        let mut h = crate::hash::FxHasher::default();
        c.hash(&mut h);
        acc.wrapping_add(h.finish().wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1)
    })
}

impl<'a> Problem<'a> {
    pub fn new(ctx: Ctx<'a>, agents: Vec<AgentData>, stop: &'a Stopper, relax: Option<Relax>) -> Problem<'a> {
        Problem {
            ctx,
            agents,
            stop,
            bytes: RefCell::new(0),
            stats: RefCell::new(Stats::default()),
            distances: RefCell::new(Default::default()),
            mdds: RefCell::new(Default::default()),
            relax,
        }
    }

    pub fn distance_to(&self, target: u32, blocked: Option<&crate::hash::FxSet<u32>>) -> Rc<Vec<u32>> {
        let tag = blocked.map_or(u32::MAX, |b| b.iter().copied().min().unwrap_or(u32::MAX - 1));
        if let Some(d) = self.distances.borrow().get(&(target, tag)) {
            return d.clone();
        }
        let none = crate::hash::FxSet::default();
        let d = Rc::new(crate::heuristic::distances_to(self.ctx.floor, target, blocked.unwrap_or(&none), &Default::default()));
        let mut cache = self.distances.borrow_mut();
        if cache.len() > 2048 {
            cache.clear();
        }
        *self.bytes.borrow_mut() += d.len() * 4;
        cache.insert((target, tag), d.clone());
        d
    }

    /// Every violation of these paths (a relaxed program), exactly.
    pub fn violations(&self, paths: &[Rc<Path>]) -> Vec<Atom> {
        let relax = self.relax.as_ref().expect("a relaxed program");
        let refs: Vec<&Path> = paths.iter().map(|p| &**p).collect();
        violations(self.ctx.floor, &self.agents, &refs, self.ctx.stay, self.ctx.horizon, relax)
    }
}

#[derive(Default, Clone, Debug)]
pub struct Stats {
    pub low_level: u64,
    pub mdds: u64,
    pub sub_searches: u64,
    pub bypasses: u64,
    /// Pair plans from WDG sub-searches taken by a node (bypassing by pairs).
    pub adoptions: u64,
    pub cardinal: u64,
    pub semi: u64,
    pub non: u64,
    pub target_splits: u64,
    pub corridor_splits: u64,
    pub rectangle_splits: u64,
    /// Forced-segment splits (`segment.rs`).
    pub segment_splits: u64,
    /// Nodes whose h the cardinal conflict graph raised (`Cbs::raise_by_cardinals`).
    pub cardinal_raises: u64,
    /// Rectangle splits with an anchor that is not a start (an MDD singleton).
    pub anchored_rectangles: u64,
    /// Rectangle splits whose anchors an MDD level placed, and those whose far corner makes
    /// every MDD path cross its barrier (`rectangle.rs`).
    pub level_rectangles: u64,
    pub crossed_rectangles: u64,
    /// Group sub-searches (`Cbs::groups`), and how often a group took agents in.
    pub group_searches: u64,
    pub group_growths: u64,
    pub accepted: u64,
    pub frozen: u64,
}

/// A solution: its paths, cost and (relaxed programs) violations.
pub struct Found {
    pub paths: Vec<Rc<Path>>,
    pub soc: u64,
    pub ch: u64,
    pub pen: u64,
    pub atoms: Vec<Atom>,
}

pub enum Outcome {
    /// The optimum; relaxed programs: also up to `ties - 1` more with other violation sets, and
    /// the proven lower bound on the penalty (below best.pen only where the exact count found
    /// more than the search, conflicts.rs's find_relaxed: then the plan is not proven best).
    Solved { best: Found, ties: Vec<Found>, bound: u64 },
    Infeasible,
    /// Stopped (time, memory, cancel, node limit) with the proven lower bound on the sum (on
    /// the penalty, relaxed programs), and a plan of the program found on the way, if any.
    Stopped { lb: u64, paths: Option<Vec<Rc<Path>>> },
}

struct Node {
    parent: u32,
    depth: u32,
    cons: Vec<(u32, Constraint)>,
    paths: Vec<(u32, Rc<Path>)>,
    g: (u64, u64),
    h: u64,
    h_done: bool,
    conflicts: u32,
    /// Relaxed programs: the penalty (the paths' own and the accepted collisions'), the least
    /// penalty of the plans this node stands for, whether it is frozen, what it accepted.
    pen: u64,
    floor: u64,
    frozen: bool,
    acc: Vec<Atom>,
    /// Below its floor: a lower bound on the sum of plan lengths of its plans that pay the floor
    /// (`Cbs::below`).
    least: u64,
}

type Key = (u64, u64, u64, u32, u32, u32);

/// Two agents and conflict-free plans for them that cost what their paths cost now.
type PairPlan = (u32, u32, Rc<Path>, Rc<Path>);

/// A sub-search's answer: the agents' least extra cost over their paths (None: no plan), and
/// their plans where it solved them.
type Weight = (Option<u64>, Option<Vec<Rc<Path>>>);

/// The branches of a split: per branch, the constraints it adds and to whom.
type Branches = Vec<Vec<(u32, Constraint)>>;

/// What symmetry reasoning made of a conflict.
#[derive(Clone, Copy)]
enum Symmetry {
    Rectangle(crate::rectangle::Form),
    Corridor,
    Segment,
}

/// Symmetry reasoning's split of a conflict where it was asked already (None: not asked).
type Asked = Option<Option<(Symmetry, Branches)>>;

impl Node {
    /// The node takes this path for agent a (a bypass: it obeys the node's constraints, at the
    /// same cost).
    fn take(&mut self, a: u32, p: Rc<Path>) {
        match self.paths.iter_mut().find(|(b, _)| *b == a) {
            Some(slot) => slot.1 = p,
            None => self.paths.push((a, p)),
        }
    }

    /// (penalty, sum of lengths, charges): lower bounds of every plan of the subtree (below its
    /// floor, of those that pay it: the others are another node's).
    fn f(&self) -> (u64, u64, u64) {
        if self.pen < self.floor {
            return (self.floor, self.least, 0);
        }
        (self.pen, self.g.0 + self.h, if self.h > 0 { 0 } else { self.g.1 })
    }
}

struct View {
    paths: Vec<Rc<Path>>,
    cons: Vec<Vec<Constraint>>,
    owner: Vec<u32>,
    accepted: FxSet<Atom>,
    /// Pairs of agents (smaller index first) with an accepted collision between them.
    acc_pairs: FxSet<(u32, u32)>,
}

struct Branch {
    cons: Vec<(u32, Constraint)>,
    acc: Option<Atom>,
}

fn node_paths(n: &Node) -> Vec<Rc<Path>> {
    n.paths.iter().map(|(_, p)| p.clone()).collect()
}

impl Branch {
    fn of(cons: Vec<(u32, Constraint)>) -> Branch {
        Branch { cons, acc: None }
    }
}

type OpenKey = Reverse<Key>;

pub struct Cbs<'p, 'a> {
    pb: &'p Problem<'a>,
    opts: Options,
    /// local agent -> index in pb.agents
    ids: Vec<usize>,
    base: Vec<Vec<Constraint>>,
    nodes: Vec<Node>,
    open: BinaryHeap<OpenKey>,
    upper: u64,
    node_limit: u64,
    pub expanded: u64,
    pub generated: u64,
    /// Pair weights by the two agents' (agent, owner) and, where the weight is 0, the pair's plans.
    wdg_memo: FxMap<(u32, u32, u32, u32), (Option<u64>, Option<[Rc<Path>; 2]>)>,
    /// Group weights (`Cbs::groups`) by the sorted (agent, owner) of its agents.
    group_memo: FxMap<Vec<(u32, u32)>, Weight>,
    /// Set when this search is a sub-search: its node count is not the caller's.
    sub: bool,
    /// This search is the relaxed program's (a WDG sub-search of it is a hard search).
    relaxed: bool,
    /// A plan of the program known before the optimum (the root's, where collisions are relaxed).
    incumbent: Option<Vec<Rc<Path>>>,
}

enum Step {
    Solution,
    Done,
}

impl<'p, 'a> Cbs<'p, 'a> {
    pub fn new(pb: &'p Problem<'a>, ids: Vec<usize>, base: Vec<Vec<Constraint>>, opts: Options, upper: u64) -> Self {
        Cbs {
            pb,
            opts,
            ids,
            base,
            nodes: Vec::new(),
            open: BinaryHeap::new(),
            upper,
            node_limit: u64::MAX,
            expanded: 0,
            generated: 0,
            wdg_memo: FxMap::default(),
            group_memo: FxMap::default(),
            sub: false,
            relaxed: pb.relax.is_some(),
            incumbent: None,
        }
    }

    pub fn set_node_limit(&mut self, n: u64) {
        self.node_limit = n;
    }

    fn agent(&self, a: u32) -> &'p AgentData {
        &self.pb.agents[self.ids[a as usize]]
    }

    fn stay(&self) -> bool {
        self.pb.ctx.stay
    }

    fn relax(&self) -> &'p Relax {
        self.pb.relax.as_ref().expect("a relaxed program")
    }

    fn view(&self, id: u32) -> View {
        let k = self.ids.len();
        let mut paths: Vec<Option<Rc<Path>>> = vec![None; k];
        let mut cons = self.base.clone();
        let mut owner = vec![u32::MAX; k];
        let mut accepted = FxSet::default();
        let mut acc_pairs = FxSet::default();
        let mut i = id;
        loop {
            let n = &self.nodes[i as usize];
            for (a, p) in &n.paths {
                if paths[*a as usize].is_none() {
                    paths[*a as usize] = Some(p.clone());
                }
            }
            for (a, c) in &n.cons {
                cons[*a as usize].push(c.clone());
                if owner[*a as usize] == u32::MAX {
                    owner[*a as usize] = i;
                }
            }
            for atom in &n.acc {
                accepted.insert(*atom);
                acc_pairs.insert((atom.a.min(atom.b), atom.a.max(atom.b)));
            }
            if n.parent == u32::MAX {
                break;
            }
            i = n.parent;
        }
        for o in owner.iter_mut() {
            if *o == u32::MAX {
                *o = 0;
            }
        }
        let paths = paths.into_iter().map(|p| p.expect("the root plans every agent")).collect();
        View { paths, cons, owner, accepted, acc_pairs }
    }

    fn cat(&self, paths: &[Rc<Path>]) -> Cat {
        let mut cat = Cat::default();
        if self.relaxed && self.relax().goal {
            cat.times = Some(FxMap::default());
        }
        for (a, p) in paths.iter().enumerate() {
            cat.add(a as u32, p, self.stay());
        }
        cat
    }

    /// The conflicts of these paths that are not accepted.
    fn conflicts_of(&self, paths: &[Rc<Path>], accepted: &FxSet<Atom>, limit: usize) -> Vec<Conflict> {
        if !self.relaxed {
            return conflicts::find(paths, self.stay(), limit);
        }
        let goals: Vec<u32> = (0..paths.len() as u32).map(|a| self.agent(a).spec.goal).collect();
        let ctx = &self.pb.ctx;
        conflicts::find_relaxed(paths, &goals, ctx.stay, ctx.horizon, self.relax(), accepted, limit)
    }

    /// The cap on agent a's length from the upper bound on the sum, given the others' lengths.
    fn cap_for(&self, others: u64) -> u32 {
        if self.upper == u64::MAX {
            u32::MAX
        } else {
            self.upper.saturating_sub(others).min(u32::MAX as u64) as u32
        }
    }

    /// Agent a's best path under the constraints: in a relaxed program the least (own penalty,
    /// length, charges) with at most `pen_cap` penalty (None: any). An agent held to no penalty
    /// is a hard agent: the hard low level answers for it.
    fn plan(
        &self,
        a: u32,
        cons: &[Constraint],
        extra: &[Constraint],
        cap: u32,
        cat: Option<(&Cat, Option<&Path>)>,
        pen_cap: Option<u64>,
    ) -> Result<Option<Rc<Path>>, ()> {
        let agent = self.agent(a);
        let table = Table::build(agent, cons.iter().chain(extra.iter()), self.stay());
        let s = Search::new(&self.pb.ctx, agent, &table, cap);
        self.pb.stats.borrow_mut().low_level += 1;
        let view = cat.map(|(c, old)| CatView { cat: c, me: a, old });
        if self.relaxed && pen_cap != Some(0) {
            let ra = agent.relax.as_ref().expect("relaxed agents");
            let r = RSearch::new(s, ra, self.relax(), pen_cap.unwrap_or(u64::MAX));
            return Ok(r.astar(view.as_ref(), self.pb.stop)?.map(Rc::new));
        }
        Ok(s.astar(view.as_ref(), self.pb.stop)?.map(Rc::new))
    }

    fn push(&mut self, node: Node) -> u32 {
        let id = self.nodes.len() as u32;
        let (fp, fs, fc) = node.f();
        let bytes = std::mem::size_of::<Node>()
            + node.paths.iter().map(|(_, p)| p.bytes()).sum::<usize>()
            + node.cons.len() * 32
            + node.acc.len() * 24;
        *self.pb.bytes.borrow_mut() += bytes;
        self.open.push(Reverse((fp, fs, fc, node.conflicts, u32::MAX - node.depth, id)));
        self.nodes.push(node);
        self.generated += 1;
        id
    }

    /// The root: every agent's own optimum (ties towards fewer conflicts with those planned
    /// before it). `given`: paths known optimal for the base constraints (a sub-search's).
    fn root(&mut self, given: Option<Vec<Rc<Path>>>) -> Result<bool, ()> {
        let k = self.ids.len();
        let paths = match given {
            Some(p) => p,
            None => {
                let lbs: Vec<u64> = (0..k as u32)
                    .map(|a| {
                        let ag = self.agent(a);
                        ag.heur.get(ag.spec.start, ag.heur.bit(ag.spec.start), ag.spec.battery).0 as u64
                    })
                    .collect();
                let total: u64 = lbs.iter().sum();
                let mut cat = Cat::default();
                if self.relaxed && self.relax().goal {
                    cat.times = Some(FxMap::default());
                }
                let mut out = Vec::with_capacity(k);
                for a in 0..k as u32 {
                    let cap = if self.relaxed { u32::MAX } else { self.cap_for(total - lbs[a as usize]) };
                    match self.plan(a, &self.base[a as usize], &[], cap, Some((&cat, None)), None)? {
                        Some(p) => {
                            cat.add(a, &p, self.stay());
                            out.push(p);
                        }
                        None => return Ok(false),
                    }
                }
                out
            }
        };
        let g = paths.iter().fold((0, 0), |acc, p| (acc.0 + p.cost().0, acc.1 + p.cost().1));
        if g.0 > self.upper {
            return Ok(false);
        }
        let pen = paths.iter().map(|p| p.pen).sum();
        let conflicts = self.conflicts_of(&paths, &FxSet::default(), usize::MAX).len() as u32;
        if self.relaxed && self.relax().collision {
            self.incumbent = Some(paths.clone()); // every set of paths is a plan of it
        }
        let floor = if self.relaxed { self.relax().lower } else { 0 };
        let node = Node {
            parent: u32::MAX,
            depth: 0,
            cons: Vec::new(),
            paths: paths.into_iter().enumerate().map(|(a, p)| (a as u32, p)).collect(),
            g,
            h: 0,
            h_done: false,
            conflicts,
            pen,
            floor,
            frozen: false,
            acc: Vec::new(),
            least: 0,
        };
        let mut node = node;
        if node.pen < node.floor {
            node.least = self.below(&node_paths(&node), node.pen, node.floor);
        }
        self.push(node);
        Ok(true)
    }

    /// A lower bound on the sum of plan lengths of the plans with penalty `floor` among those of
    /// a node with these paths and penalty `pen` < floor. Each agent's path is its least (own
    /// penalty, length) under the node's constraints: an agent that keeps its penalty is no
    /// shorter than now, one that pays more (at least 1 more, weights are whole; from none, at
    /// least its cheapest violation) is no shorter than the shortest plan it can have at all
    /// (RelaxAgent::shortest), and what is left to pay, floor - pen, lets at most that many
    /// agents pay more; accepting a collision shortens nobody.
    fn below(&self, paths: &[Rc<Path>], pen: u64, floor: u64) -> u64 {
        let left = floor - pen;
        let total: u64 = paths.iter().map(|p| p.len() as u64).sum();
        let mut saved: Vec<u64> = paths
            .iter()
            .enumerate()
            .filter_map(|(i, p)| {
                let ra = self.agent(i as u32).relax.as_ref().expect("relaxed agents");
                let more = if p.pen == 0 { ra.pmin } else { 1 };
                (more <= left).then(|| (p.len() as u64).saturating_sub(ra.shortest as u64))
            })
            .collect();
        saved.sort_unstable_by(|a, b| b.cmp(a));
        total - saved.iter().take(left.min(saved.len() as u64) as usize).sum::<u64>()
    }

    /// The proven lower bound: on the sum (hard), on the penalty (relaxed).
    fn lower_bound(&self) -> u64 {
        self.open.peek().map_or(u64::MAX, |Reverse(k)| if self.relaxed { k.0 } else { k.1 })
    }

    fn found(&self, id: u32) -> Found {
        let v = self.view(id);
        let n = &self.nodes[id as usize];
        let atoms = if self.relaxed { self.pb.violations(&v.paths) } else { Vec::new() };
        let pen = if self.relaxed { self.relax().penalty(&atoms) } else { 0 };
        Found { paths: v.paths, soc: n.g.0, ch: n.g.1, pen, atoms }
    }

    pub fn run(&mut self, given: Option<Vec<Rc<Path>>>, progress: &mut dyn FnMut(u64, u64, f64)) -> Outcome {
        match self.root(given) {
            Ok(true) => {}
            Ok(false) => return Outcome::Infeasible,
            Err(()) => return Outcome::Stopped { lb: 0, paths: None },
        }
        let ties = if self.relaxed { self.relax().ties.max(1) } else { 1 };
        let mut best: Option<(Found, (u64, u64, u64), u64)> = None;
        let mut more: Vec<Found> = Vec::new();
        let mut last_report = self.pb.stop.seconds();
        while let Some(Reverse(key)) = self.open.pop() {
            let id = key.5;
            if let Some((_, k, _)) = &best {
                if (key.0, key.1, key.2) > *k {
                    break; // no other plan costs what the optimum does
                }
            }
            if self.pb.stop.poll() || self.expanded >= self.node_limit || *self.pb.bytes.borrow() > self.pb.stop.memory_cap {
                if !self.sub {
                    if self.expanded >= self.node_limit {
                        self.pb.stop.stop(StopReason::Nodes);
                    } else if *self.pb.bytes.borrow() > self.pb.stop.memory_cap {
                        self.pb.stop.stop(StopReason::Memory);
                    }
                }
                self.open.push(Reverse(key));
                if best.is_some() {
                    break; // the optimum is proven; fewer ties
                }
                return Outcome::Stopped { lb: self.lower_bound(), paths: self.incumbent.clone() };
            }
            let now = self.pb.stop.seconds();
            if !self.sub && now - last_report >= 0.5 {
                last_report = now;
                progress(if self.relaxed { key.0 } else { key.1 }, self.expanded, now);
            }
            match self.expand(id, key) {
                Ok(Step::Solution) => {
                    let f = self.found(id);
                    if !self.relaxed {
                        return Outcome::Solved { best: f, ties: Vec::new(), bound: 0 };
                    }
                    match &best {
                        None => {
                            let node = &self.nodes[id as usize];
                            // the exact count may find more than the search did (find_relaxed)
                            let bound = node.pen.max(node.floor);
                            let k = (bound, f.soc, f.ch);
                            best = Some((f, k, bound));
                        }
                        Some((b, k, _)) => {
                            if (f.pen, f.soc, f.ch) == *k && f.atoms != b.atoms && more.iter().all(|m| m.atoms != f.atoms) {
                                more.push(f);
                            }
                        }
                    }
                    if 1 + more.len() >= ties {
                        break;
                    }
                }
                Ok(Step::Done) => {}
                Err(()) => {
                    // stopped inside: the node is still open
                    self.open.push(Reverse(key));
                    if best.is_some() {
                        break;
                    }
                    return Outcome::Stopped { lb: self.lower_bound(), paths: self.incumbent.clone() };
                }
            }
        }
        match best {
            Some((b, _, bound)) => Outcome::Solved { best: b, ties: more, bound },
            None => Outcome::Infeasible,
        }
    }

    fn expand(&mut self, id: u32, key: Key) -> Result<Step, ()> {
        loop {
            let view = self.view(id);
            let found = self.conflicts_of(&view.paths, &view.accepted, usize::MAX);
            if self.relaxed && !self.nodes[id as usize].frozen {
                let n = &self.nodes[id as usize];
                let (pen, floor) = (n.pen, n.floor);
                if pen >= floor {
                    // the plans with exactly this penalty (frozen), and those that pay more
                    if !found.is_empty() {
                        let open = Node {
                            parent: id,
                            depth: n.depth + 1,
                            cons: Vec::new(),
                            paths: Vec::new(),
                            g: n.g,
                            h: 0,
                            h_done: false,
                            conflicts: n.conflicts,
                            pen,
                            floor: pen + 1,
                            frozen: false,
                            acc: Vec::new(),
                            least: self.below(&view.paths, pen, pen + 1),
                        };
                        self.push(open);
                    }
                    self.nodes[id as usize].frozen = true;
                    self.pb.stats.borrow_mut().frozen += 1;
                } else if found.is_empty() {
                    return Ok(Step::Done); // the frozen node it came from holds its plan
                } else {
                    self.expanded += 1;
                    let chosen = *found.iter().min_by_key(|c| c.time()).unwrap();
                    if self.split(id, &view, &chosen, false, None)? {
                        continue;
                    }
                    return Ok(Step::Done);
                }
            }
            if found.is_empty() {
                return Ok(Step::Solution);
            }
            if self.opts.wdg && !self.nodes[id as usize].h_done {
                let h = self.wdg(&view, &found)?;
                self.nodes[id as usize].h_done = true;
                let Some((h, free)) = h else {
                    return Ok(Step::Done); // some pair has no plan: the subtree is empty
                };
                let node = &mut self.nodes[id as usize];
                node.h = node.h.max(h);
                let adopted = !self.relaxed && self.adopt(id, &view, free);
                if self.set_aside(id, key) {
                    return Ok(Step::Done);
                }
                if adopted {
                    continue; // its conflicts changed
                }
            }
            let classes = self.classify(&view, &found)?;
            if self.raise_by_cardinals(id, &classes, key) {
                return Ok(Step::Done);
            }
            self.expanded += 1;
            let (chosen, asked) = self.choose(&view, &found, classes)?;
            if self.split(id, &view, &chosen, true, asked)? {
                continue;
            }
            return Ok(Step::Done);
        }
    }

    /// The children of node `id` for the chosen conflict; true: a child bypassed (the node took
    /// its path, expand it again). `strict`: the node is frozen (or the program hard), so no
    /// collision is accepted and the pairs that keep their constraints are a hard search's.
    /// `asked`: what symmetry reasoning made of the conflict, where `choose` asked it already.
    fn split(&mut self, id: u32, view: &View, chosen: &Conflict, strict: bool, asked: Asked) -> Result<bool, ()> {
        let branches = self.branches(view, chosen, strict, asked);
        let cat = self.cat(&view.paths);
        let parent = &self.nodes[id as usize];
        let (parent_g, parent_conf, parent_pen) = (parent.g, parent.conflicts, parent.pen);
        let (frozen, floor) = (parent.frozen, parent.floor);
        let mut kids: Vec<Node> = Vec::with_capacity(3);
        for br in branches {
            let mut paths = view.paths.clone();
            let mut changed: Vec<(u32, Rc<Path>)> = Vec::new();
            let mut g = parent_g;
            let mut pen = parent_pen + br.acc.map_or(0, |a| self.relax().w(a.kind));
            let mut ok = true;
            let mut agents: Vec<u32> = br.cons.iter().map(|(a, _)| *a).collect();
            agents.dedup();
            for &a in &agents {
                let extra: Vec<Constraint> = br.cons.iter().filter(|(b, _)| *b == a).map(|(_, c)| c.clone()).collect();
                let old = &view.paths[a as usize];
                if !extra.iter().any(|c| old.violates(c, self.stay())) {
                    continue;
                }
                let others = g.0 - old.cost().0;
                let cap = if self.relaxed { u32::MAX } else { self.cap_for(others) };
                let pen_cap = if self.relaxed && frozen { Some(old.pen) } else { None };
                match self.plan(a, &view.cons[a as usize], &extra, cap, Some((&cat, Some(old))), pen_cap)? {
                    Some(p) => {
                        g = (g.0 - old.cost().0 + p.cost().0, g.1 - old.cost().1 + p.cost().1);
                        pen = pen - old.pen + p.pen;
                        paths[a as usize] = p.clone();
                        changed.push((a, p));
                    }
                    None => {
                        ok = false;
                        break;
                    }
                }
            }
            if !ok || g.0 > self.upper {
                continue;
            }
            let conflicts = if let Some(atom) = br.acc {
                let mut acc = view.accepted.clone();
                acc.insert(atom);
                self.conflicts_of(&paths, &acc, usize::MAX).len() as u32
            } else {
                self.conflicts_of(&paths, &view.accepted, usize::MAX).len() as u32
            };
            if self.opts.bypass
                && br.acc.is_none()
                && g == parent_g
                && pen == parent_pen
                && conflicts < parent_conf
                && changed.len() == 1
            {
                // bypass: the parent takes the path (it obeys the parent's constraints too)
                let (a, p) = changed.pop().unwrap();
                let node = &mut self.nodes[id as usize];
                *self.pb.bytes.borrow_mut() += p.bytes();
                node.take(a, p);
                node.conflicts = conflicts;
                self.pb.stats.borrow_mut().bypasses += 1;
                return Ok(true);
            }
            let parent = &self.nodes[id as usize];
            let pf = parent.f().1;
            if br.acc.is_some() {
                self.pb.stats.borrow_mut().accepted += 1;
            }
            kids.push(Node {
                parent: id,
                depth: parent.depth + 1,
                cons: br.cons,
                paths: changed,
                g,
                h: if frozen || !self.relaxed { pf.saturating_sub(g.0) } else { 0 },
                h_done: false,
                conflicts,
                pen,
                floor,
                frozen,
                acc: br.acc.into_iter().collect(),
                least: if pen < floor { self.below(&paths, pen, floor) } else { 0 },
            });
        }
        for k in kids {
            self.push(k);
        }
        Ok(false)
    }

    fn mdd(&self, view: &View, a: u32) -> Result<Rc<Mdd>, ()> {
        let cons = &view.cons[a as usize];
        let key = (self.ids[a as usize], fingerprint(cons), cons.len());
        if let Some(m) = self.pb.mdds.borrow().get(&key) {
            return Ok(m.clone());
        }
        let agent = self.agent(a);
        let table = Table::build(agent, view.cons[a as usize].iter(), self.stay());
        let s = Search::new(&self.pb.ctx, agent, &table, u32::MAX);
        let p = &view.paths[a as usize];
        let m = Rc::new(s.mdd(p.len(), p.charges.len() as u32, self.pb.stop).ok_or(())?);
        self.pb.stats.borrow_mut().mdds += 1;
        *self.pb.bytes.borrow_mut() += m.bytes();
        self.pb.mdds.borrow_mut().insert(key, m.clone());
        Ok(m)
    }

    /// Whether every optimal path of the agent meets the conflict's place (so the branch that
    /// forbids it raises the agent's cost). Relaxed programs: only agents that keep their own
    /// constraints (their optimal paths are a hard agent's) are looked at.
    fn cardinal_for(&mut self, view: &View, c: &Conflict, first: bool) -> Result<bool, ()> {
        let who = if first { c.a } else { c.b };
        let l = view.paths[who as usize].len();
        if let Kind::Target { .. } = c.kind {
            if first {
                return Ok(true); // its plan must last beyond t
            }
        }
        if view.paths[who as usize].pen > 0 || matches!(c.kind, Kind::Parked { .. }) {
            return Ok(false);
        }
        let m = self.mdd(view, who)?;
        Ok(match c.kind {
            Kind::Vertex { v, t } | Kind::Target { v, t } => t <= l && m.only(t) == v,
            Kind::Edge { u, v, t } => {
                let (x, y) = if first { (u, v) } else { (v, u) };
                m.only(t) == x && m.only(t + 1) == y
            }
            Kind::Slow { u, v, ta, tb } => {
                let (x, y, s) = if first { (u, v, ta) } else { (v, u, tb) };
                m.only(s) == x && m.only(s + 1) == INTRANSIT && m.only(s + 2) == y
            }
            Kind::Parked { .. } => false,
        })
    }

    /// Each conflict's class: 0 cardinal, 1 semi-cardinal, 2 non-cardinal (none without
    /// `prioritize`).
    fn classify(&mut self, view: &View, found: &[Conflict]) -> Result<Vec<(u32, Conflict)>, ()> {
        if !self.opts.prioritize {
            return Ok(Vec::new());
        }
        let mut classes = Vec::with_capacity(found.len());
        for c in found {
            let class = 2 - self.cardinal_for(view, c, true)? as u32 - self.cardinal_for(view, c, false)? as u32;
            classes.push((class, *c));
        }
        Ok(classes)
    }

    /// The cardinal conflict graph's bound (CG, Felner et al. 2018), which the WDG's sub-searches
    /// (no heuristic of their own) need: a cardinal conflict between agents that cannot charge
    /// (their MDDs hold every path of their length, not only those of their charge count) costs
    /// one of them a step in every plan of the subtree, so a vertex cover of those pairs bounds
    /// the extra cost. True: the node is set aside (`set_aside`).
    fn raise_by_cardinals(&mut self, id: u32, classes: &[(u32, Conflict)], key: Key) -> bool {
        if self.relaxed || !self.opts.cg {
            return false;
        }
        let fixed = |x: u32| !self.agent(x).can_charge;
        let mut edges: Vec<(u32, u32, u64)> = classes
            .iter()
            .filter(|(k, c)| *k == 0 && fixed(c.a) && fixed(c.b))
            .map(|(_, c)| (c.a.min(c.b), c.a.max(c.b), 1))
            .collect();
        edges.sort_unstable();
        edges.dedup();
        let cover = min_vertex_cover(&edges);
        let node = &mut self.nodes[id as usize];
        if cover <= node.h {
            return false;
        }
        node.h = cover;
        self.pb.stats.borrow_mut().cardinal_raises += 1;
        self.set_aside(id, key)
    }

    /// After node `id`'s h rose (it was popped with `key`): true where it is done with for now,
    /// its f above the upper bound (dropped) or above the open list's best (back in the list).
    fn set_aside(&mut self, id: u32, key: Key) -> bool {
        let node = &self.nodes[id as usize];
        let f = node.f();
        if f.1 > self.upper {
            return true;
        }
        let worse = |top: &Key| (top.0, top.1, top.2) < (f.0, f.1, f.2);
        if (f.0, f.1, f.2) > (key.0, key.1, key.2) && self.open.peek().is_some_and(|Reverse(top)| worse(top)) {
            let k = (f.0, f.1, f.2, node.conflicts, u32::MAX - node.depth, id);
            self.open.push(Reverse(k));
            return true;
        }
        false
    }

    /// The conflict to split, and what symmetry reasoning made of it where that was asked.
    fn choose(&mut self, view: &View, found: &[Conflict], classes: Vec<(u32, Conflict)>) -> Result<(Conflict, Asked), ()> {
        if !self.opts.prioritize {
            return Ok((*found.iter().min_by_key(|c| c.time()).unwrap(), None));
        }
        // cardinal, semi-cardinal, non-cardinal; among equals EECBS's order: target, corridor,
        // rectangle, plain (a rectangle's or a corridor's split cuts more of both agents'
        // plans), then the earliest. The kind is asked only of the best class's conflicts.
        let least = classes.iter().map(|(k, _)| *k).min().unwrap();
        let target = |c: &Conflict| matches!(c.kind, Kind::Target { .. });
        let targets = classes.iter().any(|(k, c)| *k == least && target(c));
        let mut best: Option<((u32, u32, u32), Conflict, Asked)> = None;
        for &(class, ref c) in classes.iter().filter(|(k, c)| *k == least && (target(c) || !targets)) {
            let (rank, asked) = match c.kind {
                Kind::Target { .. } => (0, None),
                _ if self.relaxed => (3, None),
                _ => {
                    let sym = self.symmetric(view, c);
                    let rank = match sym {
                        Some((Symmetry::Corridor, _)) => 1,
                        Some((Symmetry::Rectangle(_) | Symmetry::Segment, _)) => 2,
                        None => 3,
                    };
                    (rank, Some(sym))
                }
            };
            let k = (class, rank, c.time());
            if best.as_ref().is_none_or(|(bk, _, _)| k < *bk) {
                best = Some((k, *c, asked));
            }
        }
        let (k, c, asked) = best.unwrap();
        let mut st = self.pb.stats.borrow_mut();
        match k.0 {
            0 => st.cardinal += 1,
            1 => st.semi += 1,
            _ => st.non += 1,
        }
        Ok((c, asked))
    }

    fn branches(&self, view: &View, c: &Conflict, strict: bool, asked: Asked) -> Vec<Branch> {
        if !self.relaxed {
            return self.hard_branches(view, c, true, asked).into_iter().map(Branch::of).collect();
        }
        let relax = self.relax();
        let (a, b) = (c.a, c.b);
        // no collision between them in any plan of the subtree: the hard search's splits hold
        let clean = !view.acc_pairs.contains(&(a.min(b), a.max(b)));
        let hard_pair = clean && (strict || !relax.collision);
        if hard_pair {
            // both keep their own constraints in every plan of the subtree where they keep
            // them now (frozen): there every technique applies
            let keep = strict && view.paths[a as usize].pen == 0 && view.paths[b as usize].pen == 0;
            return self.hard_branches(view, c, keep, asked).into_iter().map(Branch::of).collect();
        }
        let accept = !strict && relax.collision;
        let (b1, b2, b3) = match c.kind {
            Kind::Vertex { v, t } => (
                vec![(a, Constraint::AtPlan { v, t })],
                vec![(b, Constraint::AtPlan { v, t })],
                vec![(a, Constraint::MustAt { v, t }), (b, Constraint::MustAt { v, t })],
            ),
            Kind::Target { v, t } => (
                vec![(a, Constraint::NoEnd { v, by: t - 1 })],
                vec![(b, Constraint::AtPlan { v, t })],
                vec![(a, Constraint::EndAt { v, by: t - 1 }), (b, Constraint::MustAt { v, t })],
            ),
            Kind::Parked { v, t } => (
                vec![(a, Constraint::NoEnd { v, by: t - 1 })],
                vec![(b, Constraint::NoEnd { v, by: t - 1 })],
                vec![(a, Constraint::EndAt { v, by: t - 1 }), (b, Constraint::EndAt { v, by: t - 1 })],
            ),
            Kind::Edge { u, v, t } => (
                vec![(a, Constraint::EdgeStart { u, v, t })],
                vec![(b, Constraint::EdgeStart { u: v, v: u, t })],
                vec![(a, Constraint::MustEdge { u, v, t }), (b, Constraint::MustEdge { u: v, v: u, t })],
            ),
            Kind::Slow { u, v, ta, tb } => (
                vec![(a, Constraint::EdgeStart { u, v, t: ta })],
                vec![(b, Constraint::EdgeStart { u: v, v: u, t: tb })],
                vec![(a, Constraint::MustEdge { u, v, t: ta }), (b, Constraint::MustEdge { u: v, v: u, t: tb })],
            ),
        };
        let mut out = vec![Branch::of(b1), Branch::of(b2)];
        if accept {
            out.push(Branch { cons: b3, acc: Some(c.atom(relax)) });
        }
        out
    }

    /// The split symmetry reasoning gives the conflict, if any: which kind, and the branches
    /// (both agents must keep every constraint of their own).
    fn symmetric(&self, view: &View, c: &Conflict) -> Option<(Symmetry, Branches)> {
        let (a, b) = (c.a, c.b);
        let (p1, p2) = (&view.paths[a as usize], &view.paths[b as usize]);
        let floor = self.pb.ctx.floor;
        // MDDs only for plain agents (rectangle.rs, segment.rs: their state is their vertex and
        // time), asked once for both vertex-conflict techniques
        let mdds = match c.kind {
            Kind::Vertex { .. } if self.opts.rectangle || self.opts.segment => {
                [a, b].map(|x| if self.agent(x).plain { self.mdd(view, x).ok() } else { None })
            }
            _ => [None, None],
        };
        if self.opts.rectangle {
            if let Kind::Vertex { v, t } = c.kind {
                if let Some(r) = crate::rectangle::split(floor, v, t, p1, p2, [mdds[0].as_deref(), mdds[1].as_deref()]) {
                    let [c1, c2] = r.barriers;
                    let branches = vec![c1.into_iter().map(|c| (a, c)).collect(), c2.into_iter().map(|c| (b, c)).collect()];
                    return Some((Symmetry::Rectangle(r.form), branches));
                }
            }
        }
        if self.opts.corridor {
            let spot = match c.kind {
                Kind::Vertex { v, t } => Some((vec![v], t)),
                Kind::Edge { u, v, t } => Some((vec![u, v], t)),
                _ => None,
            };
            if let Some((vs, t)) = spot {
                let mut blocks: [Option<crate::corridor::Blocks>; 2] = [None, None];
                let mut arrive = |i: usize, e: u32, blocked: Option<&crate::hash::FxSet<u32>>, cap: u32| {
                    let x = [a, b][i] as usize;
                    let bl = blocks[i].get_or_insert_with(|| crate::corridor::Blocks::of(view.cons[x].iter()));
                    bl.arrival(floor, view.paths[x].pos[0], e, &self.pb.distance_to(e, blocked), cap)
                };
                for v in vs {
                    if let Some([(_, c1), (_, c2)]) = crate::corridor::split(floor, v, t, p1, p2, &mut arrive) {
                        return Some((Symmetry::Corridor, vec![vec![(a, c1)], vec![(b, c2)]]));
                    }
                }
            }
        }
        if self.opts.segment {
            if let Kind::Vertex { v, t } = c.kind {
                // the agent whose run of singletons is the longer one is the forced one
                let mut best: Option<(u32, Constraint, u32, Vec<Constraint>)> = None;
                for (m, x, y) in [(&mdds[0], a, b), (&mdds[1], b, a)] {
                    let Some(m) = m else { continue };
                    if let Some((cx, cy)) = crate::segment::split(v, t, view.paths[x as usize].len(), m) {
                        if best.as_ref().is_none_or(|(_, _, _, n)| cy.len() > n.len()) {
                            best = Some((x, cx, y, cy));
                        }
                    }
                }
                if let Some((x, cx, y, cy)) = best {
                    return Some((Symmetry::Segment, vec![vec![(x, cx)], cy.into_iter().map(|c| (y, c)).collect()]));
                }
            }
        }
        None
    }

    /// The two branches of a hard search's split (also a relaxed program's, for a pair with no
    /// collision in any plan of the subtree). `symmetry`: rectangle, corridor and segment
    /// reasoning may apply (both agents keep every constraint of their own); `asked`: as in
    /// `split`.
    fn hard_branches(&self, view: &View, c: &Conflict, symmetry: bool, asked: Asked) -> Branches {
        let (a, b) = (c.a, c.b);
        if symmetry {
            if let Some((kind, branches)) = asked.unwrap_or_else(|| self.symmetric(view, c)) {
                let mut st = self.pb.stats.borrow_mut();
                match kind {
                    Symmetry::Rectangle(form) => {
                        st.rectangle_splits += 1;
                        st.anchored_rectangles += form.anchored as u64;
                        st.level_rectangles += form.by_level as u64;
                        st.crossed_rectangles += form.crossed as u64;
                    }
                    Symmetry::Corridor => st.corridor_splits += 1,
                    Symmetry::Segment => st.segment_splits += 1,
                }
                return branches;
            }
        }
        match c.kind {
            Kind::Vertex { v, t } => vec![vec![(a, Constraint::Vertex { v, t })], vec![(b, Constraint::Vertex { v, t })]],
            Kind::Target { v, t } => {
                if self.opts.target {
                    // Target reasoning (sound for every agent under `stay`: after its plan an agent
                    // stands on its goal for good, whatever its battery, waypoints or queries):
                    // either a's plan lasts beyond t, or it ends by t and then a is on v at every
                    // time from t on, so b may never be there from t on. Relaxed programs: a may
                    // also stand where it is parked, or end its plan elsewhere: the first branch
                    // is then "a's plan does not end on v by t" (docs in relax.rs).
                    self.pb.stats.borrow_mut().target_splits += 1;
                    let first = if self.relaxed {
                        Constraint::NoEnd { v, by: t }
                    } else {
                        Constraint::LenMin { l: t + 1 }
                    };
                    vec![vec![(a, first)], vec![(a, Constraint::LenMax { l: t }), (b, Constraint::Range { v, lo: t, hi: NEVER })]]
                } else {
                    vec![vec![(a, Constraint::Vertex { v, t })], vec![(b, Constraint::Vertex { v, t })]]
                }
            }
            Kind::Parked { v, t } => vec![
                vec![(a, Constraint::NoEnd { v, by: t - 1 })],
                vec![(b, Constraint::NoEnd { v, by: t - 1 })],
            ],
            Kind::Edge { u, v, t } => vec![
                vec![(a, Constraint::EdgeStart { u, v, t })],
                vec![(b, Constraint::EdgeStart { u: v, v: u, t })],
            ],
            Kind::Slow { u, v, ta, tb } => vec![
                vec![(a, Constraint::EdgeStart { u, v, t: ta })],
                vec![(b, Constraint::EdgeStart { u: v, v: u, t: tb })],
            ],
        }
    }

    /// The WDG heuristic: for each pair of agents in conflict, the extra cost their joint optimum
    /// has over their own optima under the node's constraints (a 2-agent sub-search, memoised by
    /// the two constraint sets); then the minimum weighted vertex cover of those edges. None: a
    /// pair has no joint plan, so the node's subtree holds none. Relaxed programs (frozen nodes):
    /// only pairs that keep every constraint of their own and accepted no collision between them
    /// (a hard pair); the others count 0.
    /// Bypassing by pairs: where a pair's sub-search found plans for the two agents, free of
    /// conflicts between them, that cost each what its path costs now, the node takes them if
    /// that leaves it fewer conflicts. They obey the node's constraints (the sub-search's root
    /// had them), so the node stands for the same plans. True: it took some.
    fn adopt(&mut self, id: u32, view: &View, free: Vec<PairPlan>) -> bool {
        if !self.opts.bypass || free.is_empty() {
            return false;
        }
        let mut paths = view.paths.clone();
        let mut least = self.nodes[id as usize].conflicts;
        for (a, b, pa, pb) in free {
            let old = [paths[a as usize].clone(), paths[b as usize].clone()];
            paths[a as usize] = pa;
            paths[b as usize] = pb;
            let n = self.conflicts_of(&paths, &view.accepted, usize::MAX).len() as u32;
            if n < least {
                least = n;
            } else {
                [paths[a as usize], paths[b as usize]] = old;
            }
        }
        if least == self.nodes[id as usize].conflicts {
            return false;
        }
        let node = &mut self.nodes[id as usize];
        for (a, p) in paths.into_iter().enumerate() {
            if Rc::ptr_eq(&p, &view.paths[a]) {
                continue;
            }
            *self.pb.bytes.borrow_mut() += p.bytes();
            node.take(a as u32, p);
        }
        node.conflicts = least;
        self.pb.stats.borrow_mut().adoptions += 1;
        true
    }

    /// The WDG heuristic, and the conflict-free plans the pair sub-searches found at no extra
    /// cost (each pair's, as (a, b, a's path, b's path)).
    fn wdg(&mut self, view: &View, found: &[Conflict]) -> Result<Option<(u64, Vec<PairPlan>)>, ()> {
        let mut pairs: Vec<(u32, u32)> = found.iter().map(|c| (c.a.min(c.b), c.a.max(c.b))).collect();
        pairs.sort_unstable();
        pairs.dedup();
        let mut edges: Vec<(u32, u32, u64)> = Vec::new();
        let mut free: Vec<PairPlan> = Vec::new();
        let mut zero: FxMap<(u32, u32), [Rc<Path>; 2]> = FxMap::default();
        for &(a, b) in &pairs {
            if self.relaxed
                && (view.paths[a as usize].pen > 0 || view.paths[b as usize].pen > 0 || view.acc_pairs.contains(&(a, b)))
            {
                continue;
            }
            let key = (a, view.owner[a as usize], b, view.owner[b as usize]);
            let (w, plans) = match self.wdg_memo.get(&key) {
                Some(got) => got.clone(),
                None => {
                    let (w, plans) = self.pair_weight(view, a, b)?;
                    *self.pb.bytes.borrow_mut() += 48 + plans.as_ref().map_or(0, |[p, q]| p.bytes() + q.bytes());
                    free.extend(plans.iter().map(|[pa, pb]| (a, b, pa.clone(), pb.clone())));
                    self.wdg_memo.insert(key, (w, plans.clone()));
                    (w, plans)
                }
            };
            match w {
                None => return Ok(None),
                Some(0) => {
                    if let Some(p) = plans {
                        zero.insert((a, b), p);
                    }
                }
                Some(w) => edges.push((a, b, w)),
            }
        }
        let cover = min_vertex_cover(&edges);
        if self.sub || self.relaxed || self.opts.group_max < 3 {
            return Ok(Some((cover, free)));
        }
        Ok(self.groups(view, &pairs, &zero)?.map(|extra| (cover + extra, free)))
    }

    /// Groups (after independence detection, Standley 2010): a pair in conflict with no one
    /// else, whose joint plan (the WDG's) costs nothing extra but meets agents in no conflict of
    /// the node, takes those in, and a sub-search of the group gives its extra cost (exact, or
    /// its lower bound where the node limit stops it); it grows again while the group's plans
    /// meet more, up to `group_max` agents. That sees what no pair does: three agents each pair
    /// of which is free, the three not. The groups are disjoint from each other and from the
    /// other pairs, and every agent's path is optimal under its constraints, so their extra
    /// costs add to the pairs' vertex cover. None: a group has no plan, so the subtree holds none.
    fn groups(
        &mut self,
        view: &View,
        pairs: &[(u32, u32)],
        zero: &FxMap<(u32, u32), [Rc<Path>; 2]>,
    ) -> Result<Option<u64>, ()> {
        let k = view.paths.len();
        let mut used = vec![false; k];
        let mut seen = vec![0u32; k];
        for &(a, b) in pairs {
            for x in [a, b] {
                seen[x as usize] += 1;
                used[x as usize] = true;
            }
        }
        let mut extra = 0u64;
        for &(a, b) in pairs {
            let Some(pair) = zero.get(&(a, b)) else {
                continue;
            };
            if seen[a as usize] > 1 || seen[b as usize] > 1 {
                continue;
            }
            let (mut g, mut plans, mut best) = (vec![a, b], pair.to_vec(), 0u64);
            loop {
                let met = self.met(view, &g, &plans, &used);
                if met.is_empty() || g.len() + met.len() > self.opts.group_max {
                    break;
                }
                for x in met {
                    used[x as usize] = true;
                    g.push(x);
                }
                g.sort_unstable();
                self.pb.stats.borrow_mut().group_growths += 1;
                let key: Vec<(u32, u32)> = g.iter().map(|&x| (x, view.owner[x as usize])).collect();
                let (w, p) = match self.group_memo.get(&key) {
                    Some(got) => got.clone(),
                    None => {
                        let got = self.group_weight(view, &g)?;
                        *self.pb.bytes.borrow_mut() +=
                            64 + got.1.as_ref().map_or(0, |ps| ps.iter().map(|p| p.bytes()).sum());
                        self.group_memo.insert(key, got.clone());
                        got
                    }
                };
                let Some(w) = w else {
                    return Ok(None);
                };
                best = best.max(w);
                let Some(p) = p else { break };
                plans = p;
            }
            extra += best;
        }
        Ok(Some(extra))
    }

    /// The agents outside the group, in no group yet, that its plans `ps` (in g's order) meet.
    fn met(&self, view: &View, g: &[u32], ps: &[Rc<Path>], used: &[bool]) -> Vec<u32> {
        let mut paths = view.paths.clone();
        for (&x, p) in g.iter().zip(ps) {
            paths[x as usize] = p.clone();
        }
        let mut out: Vec<u32> = Vec::new();
        for c in self.conflicts_of(&paths, &view.accepted, usize::MAX) {
            let (ia, ib) = (g.binary_search(&c.a).is_ok(), g.binary_search(&c.b).is_ok());
            if ia != ib {
                let x = if ia { c.b } else { c.a };
                if !used[x as usize] {
                    out.push(x);
                }
            }
        }
        out.sort_unstable();
        out.dedup();
        out
    }

    /// The pair's least extra cost under their constraints (None: no plan), and its plans where
    /// that is 0 and they cost each agent what its path costs now.
    fn pair_weight(&mut self, view: &View, a: u32, b: u32) -> Result<(Option<u64>, Option<[Rc<Path>; 2]>), ()> {
        let opts = Options { wdg: false, ..self.opts.clone() };
        let (w, plans) = self.sub_search(view, &[a, b], opts, self.opts.sub_nodes)?;
        let now = |x: u32| view.paths[x as usize].cost();
        let free = plans
            .filter(|p| w == Some(0) && p[0].cost() == now(a) && p[1].cost() == now(b))
            .map(|p| [p[0].clone(), p[1].clone()]);
        Ok((w, free))
    }

    /// The group's least extra cost under their constraints (None: no plan), and its plans where
    /// the sub-search solved it.
    fn group_weight(&mut self, view: &View, g: &[u32]) -> Result<Weight, ()> {
        self.pb.stats.borrow_mut().group_searches += 1;
        let opts = Options { wdg: false, ..self.opts.clone() };
        self.sub_search(view, g, opts, self.opts.group_nodes)
    }

    /// A sub-search of these agents alone, from their paths and under their constraints: their
    /// least extra cost over those paths (None: no plan; a lower bound where the node limit
    /// stopped it) and, where it solved them, their plans.
    fn sub_search(&mut self, view: &View, g: &[u32], opts: Options, limit: u64) -> Result<Weight, ()> {
        let given: Vec<Rc<Path>> = g.iter().map(|&x| view.paths[x as usize].clone()).collect();
        let own: u64 = given.iter().map(|p| p.cost().0).sum();
        let upper = if self.upper == u64::MAX {
            u64::MAX
        } else {
            let rest: u64 = view.paths.iter().map(|p| p.cost().0).sum::<u64>() - own;
            self.upper.saturating_sub(rest)
        };
        let ids = g.iter().map(|&x| self.ids[x as usize]).collect();
        let cons = g.iter().map(|&x| view.cons[x as usize].clone()).collect();
        let mut sub = Cbs::new(self.pb, ids, cons, opts, upper);
        sub.sub = true;
        sub.relaxed = false; // agents that keep their constraints: a hard search
        sub.set_node_limit(limit);
        self.pb.stats.borrow_mut().sub_searches += 1;
        let before = *self.pb.bytes.borrow();
        let out = sub.run(Some(given), &mut |_, _, _| {});
        drop(sub);
        *self.pb.bytes.borrow_mut() = before;
        match out {
            Outcome::Solved { best, .. } => Ok((Some(best.soc - own), Some(best.paths))),
            Outcome::Infeasible => Ok((None, None)),
            Outcome::Stopped { lb, .. } => {
                if self.pb.stop.stopped() {
                    Err(())
                } else {
                    Ok((Some(lb.saturating_sub(own)), None))
                }
            }
        }
    }
}

/// Minimum weighted vertex cover in the sense of WDG: integers x_v >= 0 with x_a + x_b >= w_ab
/// for every edge, least sum; exact per connected component (branch and bound) up to 12 agents,
/// a maximal matching's weight (a lower bound) beyond.
pub fn min_vertex_cover(edges: &[(u32, u32, u64)]) -> u64 {
    if edges.is_empty() {
        return 0;
    }
    let mut nodes: Vec<u32> = edges.iter().flat_map(|e| [e.0, e.1]).collect();
    nodes.sort_unstable();
    nodes.dedup();
    let idx = |v: u32| nodes.binary_search(&v).unwrap();
    let n = nodes.len();
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(p: &mut Vec<usize>, x: usize) -> usize {
        let mut r = x;
        while p[r] != r {
            r = p[r];
        }
        let mut y = x;
        while p[y] != r {
            let nx = p[y];
            p[y] = r;
            y = nx;
        }
        r
    }
    for e in edges {
        let (a, b) = (find(&mut parent, idx(e.0)), find(&mut parent, idx(e.1)));
        parent[a] = b;
    }
    let mut comps: FxMap<usize, Vec<(usize, usize, u64)>> = FxMap::default();
    for e in edges {
        let r = find(&mut parent, idx(e.0));
        comps.entry(r).or_default().push((idx(e.0), idx(e.1), e.2));
    }
    let mut total = 0;
    for (_, es) in comps {
        let mut vs: Vec<usize> = es.iter().flat_map(|e| [e.0, e.1]).collect();
        vs.sort_unstable();
        vs.dedup();
        if vs.len() <= 12 {
            total += exact_cover(&vs, &es);
        } else {
            total += matching_bound(&es);
        }
    }
    total
}

fn matching_bound(es: &[(usize, usize, u64)]) -> u64 {
    let mut sorted = es.to_vec();
    sorted.sort_by_key(|e| Reverse(e.2));
    let mut used = FxMap::default();
    let mut sum = 0;
    for (a, b, w) in sorted {
        if used.contains_key(&a) || used.contains_key(&b) {
            continue;
        }
        used.insert(a, ());
        used.insert(b, ());
        sum += w;
    }
    sum
}

fn exact_cover(vs: &[usize], es: &[(usize, usize, u64)]) -> u64 {
    let n = vs.len();
    let pos = |v: usize| vs.binary_search(&v).unwrap();
    let mut adj: Vec<Vec<(usize, u64)>> = vec![Vec::new(); n];
    for &(a, b, w) in es {
        let (i, j) = (pos(a), pos(b));
        adj[i].push((j, w));
        adj[j].push((i, w));
    }
    let maxw: Vec<u64> = adj.iter().map(|l| l.iter().map(|e| e.1).max().unwrap_or(0)).collect();
    let mut best = matching_upper(&adj);
    let mut x = vec![0u64; n];
    fn rec(i: usize, sum: u64, x: &mut Vec<u64>, adj: &[Vec<(usize, u64)>], maxw: &[u64], best: &mut u64) {
        if sum >= *best {
            return;
        }
        if i == adj.len() {
            *best = sum;
            return;
        }
        // the least value the edges to assigned neighbours need
        let lb = adj[i].iter().filter(|e| e.0 < i).map(|e| e.1.saturating_sub(x[e.0])).max().unwrap_or(0);
        for v in lb..=maxw[i].max(lb) {
            x[i] = v;
            rec(i + 1, sum + v, x, adj, maxw, best);
        }
        x[i] = 0;
    }
    rec(0, 0, &mut x, &adj, &maxw, &mut best);
    best
}

/// A feasible cover (x_v = the largest weight at v, greedily reduced): the search's first bound.
fn matching_upper(adj: &[Vec<(usize, u64)>]) -> u64 {
    adj.iter().map(|l| l.iter().map(|e| e.1).max().unwrap_or(0)).sum::<u64>() + 1
}

/// Prioritised planning (the anytime fallback): agents one after another in `order`, each
/// avoiding the paths of those before it (and, under `stay`, their goals from their arrival on).
/// A plan when every agent finds one; not optimal.
pub fn prioritized(pb: &Problem, order: &[usize], upper: u64) -> Result<Option<Vec<Rc<Path>>>, ()> {
    let stay = pb.ctx.stay;
    let mut done: Vec<Option<Rc<Path>>> = vec![None; pb.agents.len()];
    let mut cons: Vec<Constraint> = Vec::new();
    let mut cat = Cat::default();
    let mut soc = 0u64;
    for &a in order {
        let agent = &pb.agents[a];
        let table = Table::build(agent, cons.iter(), stay);
        let cap = if upper == u64::MAX { u32::MAX } else { upper.saturating_sub(soc).min(u32::MAX as u64) as u32 };
        let s = Search::new(&pb.ctx, agent, &table, cap);
        let view = CatView { cat: &cat, me: a as u32, old: None };
        let Some(p) = s.astar(Some(&view), pb.stop)? else { return Ok(None) };
        soc += p.cost().0;
        let pos = &p.pos;
        for (t, &v) in pos.iter().enumerate() {
            if v != INTRANSIT {
                cons.push(Constraint::Vertex { v, t: t as u32 });
            }
        }
        let mut t = 0usize;
        while t + 1 < pos.len() {
            if pos[t + 1] == INTRANSIT {
                let (x, y, tt) = (pos[t], pos[t + 2], t as u32);
                for s in [tt.wrapping_sub(1), tt, tt + 1] {
                    if s != u32::MAX {
                        cons.push(Constraint::EdgeStart { u: y, v: x, t: s });
                    }
                }
                t += 2;
            } else {
                if pos[t + 1] != pos[t] {
                    cons.push(Constraint::EdgeStart { u: pos[t + 1], v: pos[t], t: t as u32 });
                }
                t += 1;
            }
        }
        if stay {
            cons.push(Constraint::Range { v: *pos.last().unwrap(), lo: p.len(), hi: NEVER });
        }
        cat.add(a as u32, &p, stay);
        done[a] = Some(Rc::new(p));
    }
    Ok(Some(done.into_iter().map(|p| p.unwrap()).collect()))
}

#[allow(dead_code)]
fn _multi() -> u32 {
    MULTI
}
