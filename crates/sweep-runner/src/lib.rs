//! fibersweep's runner: sweep files ([`sweep`]) expanded into jobs ([`job`]) run on a rayon pool
//! ([`run_sweep`]) and streamed into HDF5 ([`store`]), optionally one [`shard`] of them per cluster
//! task, merged afterwards ([`merge`]); [`cost`] estimates what a job takes; [`table`] prints a
//! results file as Table II; [`one`] runs a single fiber. The binary `fibersweep` is the command
//! line over these.

pub mod cost;
pub mod job;
pub mod journal;
pub mod merge;
pub mod one;
pub mod options;
pub mod point;
pub mod resources;
pub mod resume;
pub mod row;
pub mod run_sweep;
pub mod shard;
pub mod status;
pub mod store;
pub mod sweep;
pub mod table;
pub mod vocabulary;
