//! goalbabble's criterion benchmarks live in `benches/` (`cargo bench -p goalbabble-bench`);
//! this crate has no code of its own.
