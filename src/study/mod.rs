//! The study layer: many runs of one case, described by a file or a kind.
//!
//! - [`spec`]: sweep files (a base case, fixed overrides, axes combined as a
//!   product or a zip) expanded into members in a fixed order;
//! - [`execute`]: running members (shared packings, `--jobs` in parallel with
//!   `--threads` each, shards, skip what is done, record what failed);
//! - [`table`]: the results table (JSON and CSV), shard tables and `--collect`;
//! - [`stats`]: means and Student-t 95 % intervals over replicates;
//! - [`report`]: a whole sweep's statistics, plots against Mach, paired
//!   comparisons (the claim test) and correlation matrices over seeds;
//! - [`ladder`]: `shockjet study KIND`, error against cost of one setting.
//!
//! Each member is an ordinary `shockjet run` in its own folder, so anything
//! that reads a run (compare, correlate, Python) reads a member.

pub mod execute;
pub mod ladder;
pub mod report;
pub mod spec;
pub mod stats;
pub mod table;
