//! One solve call, independent of Python: checks, the search, the anytime fallback, the result.

use crate::cache::Heuristics;
use crate::cbs::{prioritized, Cbs, Found, Options, Outcome, Problem, Stats};
use crate::control::{StopReason, Stopper};
use crate::floor::Floor;
use crate::hash::FxSet;
use crate::lowlevel::Ctx;
use crate::problem::{AgentData, AgentSpec, Path, Rules};
use crate::relax::{Atom, Relax};
use std::rc::Rc;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

pub struct Request {
    pub agents: Vec<AgentSpec>,
    pub horizon: u32,
    pub stay: bool,
    /// (agent index, template, arguments after the agent)
    pub parts: Vec<(usize, String, Vec<i64>)>,
    pub time_limit: Option<f64>,
    pub node_limit: Option<u64>,
    pub memory_mb: Option<u64>,
    pub lower_bound: u64,
    pub upper_bound: Option<u64>,
    pub options: Options,
    /// Seconds for the prioritised-planning fallback after a stop (0: none).
    pub anytime: f64,
    /// A relaxed program (None: the hard one).
    pub relax: Option<Relax>,
}

/// One answer of a relaxed program: its paths, violations and cost.
#[derive(Debug)]
pub struct Tie {
    pub paths: Vec<Path>,
    pub atoms: Vec<Atom>,
    pub penalty: u64,
    pub soc: u64,
    pub charges: u64,
}

#[derive(Debug)]
pub struct Answer {
    pub status: &'static str,
    pub paths: Option<Vec<Path>>,
    pub soc: Option<u64>,
    pub charges: Option<u64>,
    pub lower_bound: u64,
    pub upper_bound: Option<u64>,
    pub nodes: u64,
    pub generated: u64,
    pub seconds: f64,
    pub stop: Option<&'static str>,
    pub found_by: Option<&'static str>,
    pub message: Option<String>,
    pub stats: Stats,
    /// Relaxed programs: the plan's violations and penalty, and the other optimal answers
    /// with other violations.
    pub atoms: Vec<Atom>,
    pub penalty: Option<u64>,
    pub ties: Vec<Tie>,
}

impl Answer {
    fn bare(status: &'static str, message: Option<String>, lb: u64) -> Answer {
        Answer {
            status,
            paths: None,
            soc: None,
            charges: None,
            lower_bound: lb,
            upper_bound: None,
            nodes: 0,
            generated: 0,
            seconds: 0.0,
            stop: None,
            found_by: None,
            message,
            stats: Stats::default(),
            atoms: Vec::new(),
            penalty: None,
            ties: Vec::new(),
        }
    }

    fn set(&mut self, f: Found) {
        self.paths = Some(f.paths.iter().map(|p| (**p).clone()).collect());
        self.soc = Some(f.soc);
        self.charges = Some(f.ch);
        self.atoms = f.atoms;
        self.penalty = Some(f.pen);
    }
}

pub fn validate(floor: &Floor, req: &Request) -> Result<(), String> {
    let n = floor.n as u32;
    if req.horizon >= (1 << 20) {
        return Err("the horizon is at most 1,048,575".into());
    }
    for (i, a) in req.agents.iter().enumerate() {
        if a.start >= n || a.goal >= n || a.waypoints.iter().any(|&w| w >= n) {
            return Err(format!("agent {i}: a vertex out of range"));
        }
    }
    for (a, t, args) in &req.parts {
        if *a >= req.agents.len() {
            return Err(format!("query part {t}: no agent {a}"));
        }
        let vertex_args: &[usize] = match t.as_str() {
            "qw1" | "qw2" | "qw3" | "qw4" | "qc1" | "qc3" | "qp2" | "qp3" | "visit" | "at" => &[0],
            "qp4" | "qp5" | "traverse" => &[0, 1],
            _ => &[],
        };
        for &i in vertex_args {
            if args.get(i).is_some_and(|&v| v < 0 || v >= n as i64) {
                return Err(format!("query part {t}: vertex {} out of range", args[i]));
            }
        }
        if t == "follow" && args.iter().any(|&v| v < 0 || v >= n as i64) {
            return Err("query part follow: a vertex out of range".into());
        }
    }
    Ok(())
}

pub fn solve(
    floor: &Floor,
    cache: &Heuristics,
    req: &Request,
    cancel: Arc<AtomicBool>,
    progress: &mut dyn FnMut(u64, u64, f64),
) -> Result<Answer, String> {
    validate(floor, req)?;
    let memory_cap = req.memory_mb.map_or(usize::MAX, |m| (m as usize).saturating_mul(1 << 20));
    let stop = Stopper::new(cancel, req.time_limit, memory_cap);
    let k = req.agents.len();
    let mut rules: Vec<Rules> = (0..k).map(|_| Rules { max_len: u32::MAX, ..Rules::default() }).collect();
    let mut upper = req.upper_bound.unwrap_or(u64::MAX);
    for (a, t, args) in &req.parts {
        if t == "limit_soc" {
            if let Some(&s) = args.first() {
                upper = upper.min(s.max(0) as u64);
            }
            continue;
        }
        rules[*a].add(t, args, req.horizon)?;
    }
    let lb_given = req.lower_bound;
    let finish = |mut ans: Answer| {
        ans.seconds = stop.seconds();
        ans.upper_bound = ans.upper_bound.or(req.upper_bound);
        ans
    };
    for (i, r) in rules.iter().enumerate() {
        if let Some(why) = &r.infeasible {
            return Ok(finish(Answer::bare("infeasible", Some(format!("agent {i}: {why}")), lb_given)));
        }
    }
    let shares = req.relax.as_ref().is_some_and(|r| r.goal || r.collision);
    if req.stay && !shares {
        let mut goals = FxSet::default();
        for a in &req.agents {
            if !goals.insert(a.goal) {
                return Ok(finish(Answer::bare(
                    "infeasible",
                    Some("two agents share a goal under the stay rule".into()),
                    lb_given,
                )));
            }
        }
    }
    if upper != u64::MAX && lb_given > upper {
        return Ok(finish(Answer::bare("infeasible", Some("the lower bound exceeds the upper bound".into()), lb_given)));
    }
    if let Some(r) = &req.relax {
        if r.rank.len() != k {
            return Err("relaxed: one rank per agent".into());
        }
    }
    let agents: Vec<AgentData> = req
        .agents
        .iter()
        .zip(rules)
        .map(|(spec, r)| {
            let a = AgentData::new(floor, cache, spec.clone(), r, req.horizon);
            match &req.relax {
                Some(relax) => a.relaxed(floor, cache, relax),
                None => a,
            }
        })
        .collect();
    let relaxed = req.relax.is_some();
    let pb = Problem::new(Ctx { floor, horizon: req.horizon, stay: req.stay }, agents, &stop, req.relax.clone());
    let base = vec![Vec::new(); k];
    let mut cbs = Cbs::new(&pb, (0..k).collect(), base, req.options.clone(), upper);
    if let Some(n) = req.node_limit {
        cbs.set_node_limit(n);
    }
    let out = cbs.run(None, progress);
    let mut ans = Answer::bare("unknown", None, lb_given);
    ans.nodes = cbs.expanded;
    ans.generated = cbs.generated;
    drop(cbs);
    match out {
        Outcome::Solved { best, ties, bound } => {
            let exact = !relaxed || bound >= best.pen;
            ans.status = if exact { "optimal" } else { "feasible" };
            let (soc, pen) = (best.soc, best.pen);
            ans.set(best);
            if relaxed {
                // the bounds are on the penalty; unproven: the search's (relax.rs)
                ans.lower_bound = if exact { pen } else { bound };
                ans.upper_bound = Some(pen);
                if !exact {
                    ans.message = Some("an agent stands on its goal where another ended its plan: not proven".into());
                }
            } else {
                ans.lower_bound = soc;
                ans.upper_bound = Some(soc);
            }
            ans.ties = ties
                .into_iter()
                .map(|f| Tie {
                    paths: f.paths.iter().map(|p| (**p).clone()).collect(),
                    atoms: f.atoms,
                    penalty: f.pen,
                    soc: f.soc,
                    charges: f.ch,
                })
                .collect();
        }
        Outcome::Infeasible => {
            ans.status = "infeasible";
        }
        Outcome::Stopped { lb, paths } => {
            ans.lower_bound = lb.max(lb_given);
            ans.stop = Some(stop.reason.get().unwrap_or(StopReason::Time).name());
            if relaxed {
                if let Some(paths) = paths {
                    let atoms = pb.violations(&paths);
                    let pen = pb.relax.as_ref().unwrap().penalty(&atoms);
                    let soc = paths.iter().map(|p| p.cost().0).sum();
                    let ch = paths.iter().map(|p| p.cost().1).sum();
                    ans.status = "feasible";
                    ans.found_by = Some("root");
                    ans.set(Found { paths, soc, ch, pen, atoms });
                    ans.upper_bound = Some(pen);
                }
                ans.stats = pb.stats.borrow().clone();
                return Ok(finish(ans));
            }
            if req.anytime > 0.0 {
                let fresh = Stopper::new(Arc::new(AtomicBool::new(false)), Some(req.anytime), memory_cap);
                let pb2 = Problem::new(Ctx { floor, horizon: req.horizon, stay: req.stay }, pb.agents, &fresh, None);
                let order: Vec<usize> = (0..k).collect();
                if let Ok(Some(paths)) = prioritized(&pb2, &order, upper) {
                    let soc: u64 = paths.iter().map(|p| p.cost().0).sum();
                    let ch: u64 = paths.iter().map(|p| p.cost().1).sum();
                    ans.status = "feasible";
                    ans.found_by = Some("prioritized");
                    ans.paths = Some(paths.iter().map(|p: &Rc<Path>| (**p).clone()).collect());
                    ans.soc = Some(soc);
                    ans.charges = Some(ch);
                    ans.upper_bound = Some(soc);
                }
                ans.stats = pb2.stats.borrow().clone();
                return Ok(finish(ans));
            }
        }
    }
    ans.stats = pb.stats.borrow().clone();
    Ok(finish(ans))
}
