//! mmapf_cbs: the exact conflict-based search core of mmapf-ql (see native/cbs/README.md).

pub mod cache;
pub mod cbs;
pub mod conflicts;
pub mod control;
pub mod corridor;
pub mod floor;
pub mod hash;
pub mod heuristic;
pub mod lowlevel;
pub mod problem;
pub mod relax;
pub mod rectangle;
pub mod segment;
pub mod solve;

#[cfg(feature = "python")]
mod python;
