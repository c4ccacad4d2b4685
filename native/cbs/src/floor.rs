//! The floor: a directed graph with normal (1 step) and slow (2 steps) edges, obstacles and
//! charging stations. It knows nothing of agents: their heuristics are cached apart
//! (`cache.rs`), so that this module and `heuristic.rs` do not include each other.

use crate::hash::FxSet;

pub struct Floor {
    pub n: usize,
    /// CSR adjacency without obstacles: out_start[v]..out_start[v+1] index `out` (dst, duration).
    pub out_start: Vec<u32>,
    pub out: Vec<(u32, u8)>,
    pub in_start: Vec<u32>,
    pub inn: Vec<(u32, u8)>,
    pub obstacle: Vec<bool>,
    pub station: Vec<bool>,
    pub max_battery: u32,
    /// (rows, cols) when the floor is a 4-neighbour grid numbered row-major (rectangle reasoning).
    pub grid: Option<(u32, u32)>,
    pub slow_any: bool,
    /// `grid` is given and every edge joins two 4-neighbours (rectangle reasoning relies on it).
    pub grid_edges: bool,
    pub degree: Vec<u8>,
    /// CSR adjacency with the edges that touch obstacles too (relaxed programs may enter them).
    pub all_start: Vec<u32>,
    pub all: Vec<(u32, u8)>,
    pub obstacles_any: bool,
}

impl Floor {
    pub fn new(
        n: usize,
        edges: &[(u32, u32, bool)],
        obstacles: &[u32],
        stations: &[u32],
        max_battery: u32,
        grid: Option<(u32, u32)>,
    ) -> Result<Floor, String> {
        if n >= (1 << 22) {
            return Err(format!("{n} vertices: the core takes at most 4,194,303"));
        }
        let mut obstacle = vec![false; n];
        for &o in obstacles {
            *obstacle.get_mut(o as usize).ok_or("obstacle out of range")? = true;
        }
        let mut station = vec![false; n];
        for &s in stations {
            *station.get_mut(s as usize).ok_or("station out of range")? = true;
        }
        let mut seen: FxSet<(u32, u32)> = FxSet::default();
        let mut fwd: Vec<Vec<(u32, u8)>> = vec![Vec::new(); n];
        let mut bwd: Vec<Vec<(u32, u8)>> = vec![Vec::new(); n];
        let mut every: Vec<Vec<(u32, u8)>> = vec![Vec::new(); n];
        let mut slow_any = false;
        for &(u, v, slow) in edges {
            if u as usize >= n || v as usize >= n {
                return Err("edge out of range".into());
            }
            if u == v || !seen.insert((u, v)) {
                continue; // a self loop is a wait
            }
            let d = if slow { 2 } else { 1 };
            slow_any |= slow;
            every[u as usize].push((v, d));
            if obstacle[u as usize] || obstacle[v as usize] {
                continue; // obstacles are never entered where they are hard
            }
            fwd[u as usize].push((v, d));
            bwd[v as usize].push((u, d));
        }
        let grid_edges = match grid {
            Some((rows, cols)) if rows as usize * cols as usize == n => edges.iter().all(|&(u, v, _)| {
                let (ur, uc, vr, vc) = (u / cols, u % cols, v / cols, v % cols);
                ur.abs_diff(vr) + uc.abs_diff(vc) == 1
            }),
            _ => false,
        };
        let (out_start, out) = csr(&fwd);
        let (in_start, inn) = csr(&bwd);
        let degree = fwd.iter().map(|e| e.len().min(255) as u8).collect();
        let (all_start, all) = csr(&every);
        let obstacles_any = obstacle.iter().any(|&o| o);
        Ok(Floor {
            n,
            out_start,
            out,
            in_start,
            inn,
            obstacle,
            station,
            max_battery,
            grid,
            slow_any,
            grid_edges,
            degree,
            all_start,
            all,
            obstacles_any,
        })
    }

    #[inline]
    pub fn succ(&self, v: u32) -> &[(u32, u8)] {
        &self.out[self.out_start[v as usize] as usize..self.out_start[v as usize + 1] as usize]
    }

    #[inline]
    pub fn pred(&self, v: u32) -> &[(u32, u8)] {
        &self.inn[self.in_start[v as usize] as usize..self.in_start[v as usize + 1] as usize]
    }

    /// Successors along every edge, obstacles included (a relaxed obstacle group).
    #[inline]
    pub fn succ_all(&self, v: u32) -> &[(u32, u8)] {
        &self.all[self.all_start[v as usize] as usize..self.all_start[v as usize + 1] as usize]
    }

    /// The duration of edge (u, v), if there is one.
    pub fn edge(&self, u: u32, v: u32) -> Option<u8> {
        self.succ(u).iter().find(|e| e.0 == v).map(|e| e.1)
    }
}

fn csr(lists: &[Vec<(u32, u8)>]) -> (Vec<u32>, Vec<(u32, u8)>) {
    let mut start = Vec::with_capacity(lists.len() + 1);
    let mut flat = Vec::new();
    for l in lists {
        start.push(flat.len() as u32);
        flat.extend_from_slice(l);
    }
    start.push(flat.len() as u32);
    (start, flat)
}
