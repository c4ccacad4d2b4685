//! The Python bindings: `Floor` (a floor and its heuristic cache), `CancelToken`, and
//! `Floor.solve`, which releases the GIL while it searches.

use crate::cache::Heuristics;
use crate::cbs::Options;
use crate::problem::{AgentSpec, Path, INTRANSIT};
use crate::relax::{Atom, Relax, KIND_NAMES, NONE};
use crate::solve::{solve, Request};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// A flag another thread sets to stop a running solve (it is polled, so the stop is prompt).
#[pyclass(frozen, module = "mmapf_cbs")]
struct CancelToken {
    flag: Arc<AtomicBool>,
}

#[pymethods]
impl CancelToken {
    #[new]
    fn new() -> Self {
        CancelToken { flag: Arc::new(AtomicBool::new(false)) }
    }
    fn cancel(&self) {
        self.flag.store(true, Ordering::SeqCst);
    }
    fn reset(&self) {
        self.flag.store(false, Ordering::SeqCst);
    }
    #[getter]
    fn cancelled(&self) -> bool {
        self.flag.load(Ordering::SeqCst)
    }
}

/// A floor: vertices 0..n, edges (u, v, slow), obstacles, stations, the maximum battery.
#[pyclass(frozen, module = "mmapf_cbs", name = "Floor")]
struct PyFloor {
    inner: Arc<crate::floor::Floor>,
    heuristics: Arc<Heuristics>,
}

fn position(v: u32) -> i64 {
    if v == INTRANSIT {
        -1
    } else {
        v as i64
    }
}

/// An atom as (constraint, agents, time, location, to): None where it has none, -1 intransit.
type AtomTuple = (&'static str, Vec<u32>, Option<u32>, Option<i64>, Option<i64>);

fn atom_tuple(a: &Atom) -> AtomTuple {
    let agents = if a.b == NONE { vec![a.a] } else { vec![a.a, a.b] };
    let opt = |x: u32| if x == NONE { None } else { Some(x) };
    (a.kind.name(), agents, opt(a.t), opt(a.x).map(position), opt(a.y).map(position))
}

fn put_paths(d: &Bound<'_, PyDict>, ps: &[Path]) -> PyResult<()> {
    let paths: Vec<Vec<i64>> = ps.iter().map(|p| p.pos.iter().map(|&v| position(v)).collect()).collect();
    let charges: Vec<Vec<u32>> = ps.iter().map(|p| p.charges.clone()).collect();
    d.set_item("paths", paths)?;
    d.set_item("charges", charges)?;
    Ok(())
}

type AgentTuple = (u32, u32, Vec<u32>, u32);

#[pymethods]
impl PyFloor {
    #[new]
    #[pyo3(signature = (n, edges, obstacles, stations, max_battery, grid=None))]
    fn new(
        n: usize,
        edges: Vec<(u32, u32, bool)>,
        obstacles: Vec<u32>,
        stations: Vec<u32>,
        max_battery: u32,
        grid: Option<(u32, u32)>,
    ) -> PyResult<Self> {
        let f = crate::floor::Floor::new(n, &edges, &obstacles, &stations, max_battery, grid)
            .map_err(PyValueError::new_err)?;
        Ok(PyFloor { inner: Arc::new(f), heuristics: Arc::new(Heuristics::default()) })
    }

    #[getter]
    fn vertices(&self) -> usize {
        self.inner.n
    }

    #[getter]
    fn cached_heuristics(&self) -> usize {
        self.heuristics.len()
    }

    /// Solve; returns a dict (status, paths, charges, soc, charges_total, lower_bound,
    /// upper_bound, nodes, generated, seconds, stop, found_by, message, stats).
    #[pyo3(signature = (agents, horizon, stay, parts, *, time_limit=None, node_limit=None, memory_mb=None,
                        lower_bound=0, upper_bound=None, cancel=None, progress=None, options=None, anytime=0.0,
                        relaxed=None, weights=None, ties=1, penalty_lower_bound=0, rank=None))]
    #[allow(clippy::too_many_arguments)]
    fn solve<'py>(
        &self,
        py: Python<'py>,
        agents: Vec<AgentTuple>,
        horizon: u32,
        stay: bool,
        parts: Vec<(usize, String, Vec<i64>)>,
        time_limit: Option<f64>,
        node_limit: Option<u64>,
        memory_mb: Option<u64>,
        lower_bound: u64,
        upper_bound: Option<u64>,
        cancel: Option<PyRef<'py, CancelToken>>,
        progress: Option<Py<PyAny>>,
        options: Option<HashMap<String, i64>>,
        anytime: f64,
        relaxed: Option<Vec<String>>,
        weights: Option<HashMap<String, u64>>,
        ties: usize,
        penalty_lower_bound: u64,
        rank: Option<Vec<u32>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let k = agents.len();
        let relax = match relaxed {
            None => None,
            Some(groups) => {
                let mut r = Relax {
                    collision: false,
                    goal: false,
                    waypoint: false,
                    obstacle: false,
                    battery: false,
                    weight: [1; 8],
                    lower: penalty_lower_bound,
                    ties: ties.max(1),
                    rank: rank.unwrap_or_else(|| (0..k as u32).collect()),
                };
                for g in groups {
                    match g.as_str() {
                        "collision" => r.collision = true,
                        "goal" => r.goal = true,
                        "waypoint" => r.waypoint = true,
                        "obstacle" => r.obstacle = true,
                        "battery" => r.battery = true,
                        _ => return Err(PyValueError::new_err(format!("unknown constraint group {g:?}"))),
                    }
                }
                for (name, w) in weights.unwrap_or_default() {
                    let Some(i) = KIND_NAMES.iter().position(|&n| n == name) else {
                        return Err(PyValueError::new_err(format!("unknown constraint {name:?}")));
                    };
                    if w == 0 {
                        return Err(PyValueError::new_err("a weight is at least 1"));
                    }
                    r.weight[i] = w;
                }
                Some(r)
            }
        };
        let mut opts = Options::default();
        for (k, v) in options.unwrap_or_default() {
            match k.as_str() {
                "prioritize" => opts.prioritize = v != 0,
                "bypass" => opts.bypass = v != 0,
                "wdg" => opts.wdg = v != 0,
                "target" => opts.target = v != 0,
                "corridor" => opts.corridor = v != 0,
                "rectangle" => opts.rectangle = v != 0,
                "segment" => opts.segment = v != 0,
                "cg" => opts.cg = v != 0,
                "sub_nodes" => opts.sub_nodes = v.max(1) as u64,
                "group_max" => opts.group_max = v.max(0) as usize,
                "group_nodes" => opts.group_nodes = v.max(1) as u64,
                _ => return Err(PyValueError::new_err(format!("unknown option {k:?}"))),
            }
        }
        let req = Request {
            agents: agents
                .into_iter()
                .map(|(start, goal, waypoints, battery)| AgentSpec { start, goal, waypoints, battery })
                .collect(),
            horizon,
            stay,
            parts,
            time_limit,
            node_limit,
            memory_mb,
            lower_bound,
            upper_bound,
            options: opts,
            anytime,
            relax,
        };
        let flag = cancel.map_or_else(|| Arc::new(AtomicBool::new(false)), |c| c.flag.clone());
        let floor = self.inner.clone();
        let cache = self.heuristics.clone();
        let flag2 = flag.clone();
        let ans = py.detach(move || {
            let mut report = |lb: u64, nodes: u64, secs: f64| {
                if let Some(cb) = &progress {
                    let failed = Python::attach(|py| cb.call1(py, (lb, nodes, secs)).is_err());
                    if failed {
                        flag2.store(true, Ordering::SeqCst); // a callback that raises cancels
                    }
                }
            };
            solve(&floor, &cache, &req, flag2.clone(), &mut report)
        });
        let ans = ans.map_err(PyValueError::new_err)?;
        let d = PyDict::new(py);
        d.set_item("status", ans.status)?;
        match &ans.paths {
            Some(ps) => put_paths(&d, ps)?,
            None => {
                d.set_item("paths", py.None())?;
                d.set_item("charges", py.None())?;
            }
        }
        d.set_item("soc", ans.soc)?;
        d.set_item("charges_total", ans.charges)?;
        d.set_item("lower_bound", ans.lower_bound)?;
        d.set_item("upper_bound", ans.upper_bound)?;
        d.set_item("nodes", ans.nodes)?;
        d.set_item("generated", ans.generated)?;
        d.set_item("seconds", ans.seconds)?;
        d.set_item("stop", ans.stop)?;
        d.set_item("found_by", ans.found_by)?;
        d.set_item("message", ans.message)?;
        let s = &ans.stats;
        let stats = PyDict::new(py);
        stats.set_item("low_level", s.low_level)?;
        stats.set_item("mdds", s.mdds)?;
        stats.set_item("sub_searches", s.sub_searches)?;
        stats.set_item("bypasses", s.bypasses)?;
        stats.set_item("cardinal", s.cardinal)?;
        stats.set_item("semi_cardinal", s.semi)?;
        stats.set_item("non_cardinal", s.non)?;
        stats.set_item("target_splits", s.target_splits)?;
        stats.set_item("corridor_splits", s.corridor_splits)?;
        stats.set_item("rectangle_splits", s.rectangle_splits)?;
        stats.set_item("segment_splits", s.segment_splits)?;
        stats.set_item("anchored_rectangles", s.anchored_rectangles)?;
        stats.set_item("level_rectangles", s.level_rectangles)?;
        stats.set_item("crossed_rectangles", s.crossed_rectangles)?;
        stats.set_item("cardinal_raises", s.cardinal_raises)?;
        stats.set_item("group_searches", s.group_searches)?;
        stats.set_item("group_growths", s.group_growths)?;
        stats.set_item("adoptions", s.adoptions)?;
        stats.set_item("accepted", s.accepted)?;
        stats.set_item("frozen", s.frozen)?;
        d.set_item("stats", stats)?;
        d.set_item("penalty", ans.penalty)?;
        d.set_item("violations", ans.atoms.iter().map(atom_tuple).collect::<Vec<_>>())?;
        let mut ties = Vec::new();
        for t in &ans.ties {
            let e = PyDict::new(py);
            put_paths(&e, &t.paths)?;
            e.set_item("violations", t.atoms.iter().map(atom_tuple).collect::<Vec<_>>())?;
            e.set_item("penalty", t.penalty)?;
            e.set_item("soc", t.soc)?;
            e.set_item("charges_total", t.charges)?;
            ties.push(e);
        }
        d.set_item("ties", ties)?;
        let _ = flag;
        Ok(d)
    }
}

#[pymodule]
fn mmapf_cbs(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyFloor>()?;
    m.add_class::<CancelToken>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
