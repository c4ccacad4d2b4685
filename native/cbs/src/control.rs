//! Stopping a search from outside: a time limit for the whole call, a cancel flag another thread
//! sets (the Python CancelToken), and memory and node caps. Every search polls one `Stopper`.

use std::cell::Cell;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    Time,
    Cancelled,
    Memory,
    Nodes,
}

impl StopReason {
    pub fn name(self) -> &'static str {
        match self {
            StopReason::Time => "time",
            StopReason::Cancelled => "cancelled",
            StopReason::Memory => "memory",
            StopReason::Nodes => "nodes",
        }
    }
}

pub struct Stopper {
    pub cancel: Arc<AtomicBool>,
    pub start: Instant,
    pub deadline: Option<Instant>,
    pub memory_cap: usize,
    pub reason: Cell<Option<StopReason>>,
    tick: Cell<u32>,
}

impl Stopper {
    pub fn new(cancel: Arc<AtomicBool>, time_limit: Option<f64>, memory_cap: usize) -> Stopper {
        let start = Instant::now();
        let deadline = time_limit.map(|s| start + std::time::Duration::from_secs_f64(s.max(0.0)));
        Stopper { cancel, start, deadline, memory_cap, reason: Cell::new(None), tick: Cell::new(0) }
    }

    /// Whether the search must stop now (cheap: the clock is read every 64th call).
    #[inline]
    pub fn poll(&self) -> bool {
        if self.reason.get().is_some() {
            return true;
        }
        if self.cancel.load(Ordering::Relaxed) {
            self.reason.set(Some(StopReason::Cancelled));
            return true;
        }
        let k = self.tick.get().wrapping_add(1);
        self.tick.set(k);
        if k % 64 == 0 {
            if let Some(d) = self.deadline {
                if Instant::now() >= d {
                    self.reason.set(Some(StopReason::Time));
                    return true;
                }
            }
        }
        false
    }

    pub fn stop(&self, r: StopReason) {
        if self.reason.get().is_none() {
            self.reason.set(Some(r));
        }
    }

    pub fn stopped(&self) -> bool {
        self.reason.get().is_some()
    }

    pub fn seconds(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }
}
