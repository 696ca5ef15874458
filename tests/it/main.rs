//! The integration tests, one binary (one link, one run): each module covers one capability.
//!
//! Tests that need the shared benchmark folder (`../shared` beside the checkout: the paper's
//! pairs, the IPC problems, Fast Downward) are `#[ignore = "needs ../shared"]`, so a plain
//! `cargo test` lists them as ignored instead of reporting a skipped test as passed;
//! `.ci/run` runs them with `cargo test -- --ignored`.

// Test helpers may unwrap and panic: a failing test is meant to stop (clippy.toml allows it
// in `#[test]` functions only).
#![allow(clippy::unwrap_used, clippy::panic)]

// The binary's allocator, so that tests of the memory limit see the bytes they allocate.
#[global_allocator]
static ALLOC: gsd::limits::CountingAlloc = gsd::limits::CountingAlloc;

mod action_designs;
mod apart;
mod benchmarks;
mod common;
mod compile_loop;
mod derived;
mod design_methods;
mod differential;
mod encodings;
mod errors;
mod frontier;
mod generators;
mod hardening_input;
mod hardening_limits;
#[cfg(feature = "tui")]
mod hardening_manifest;
#[cfg(feature = "tui")]
mod hardening_tui;
mod ipc_pairs;
mod parser_fuzz;
mod plan_subsets;
mod planner;
mod samples;
mod squeeze;
mod states;
mod targeted;
#[cfg(feature = "tui")]
mod tui;
