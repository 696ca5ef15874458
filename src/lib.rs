//! gsd: goal state divergence between a robot's planning model and a human's model of it.
//!
//! The library holds everything: the PDDL front end ([`pddl`]), grounding ([`ground`]), the
//! model pair and its modifications ([`pair`]), the engines that compute the bounds
//! ([`engine`]). The binary's CLI and TUI are thin layers over it. The explorer ([`tui`])
//! is behind the default-on `tui` feature: without it the library builds without ratatui,
//! crossterm and notify.

pub mod compile;
pub mod design;
pub mod diag;
pub mod engine;
pub mod ground;
pub mod limits;
pub mod pair;
pub mod pddl;
pub mod plan;
#[cfg(feature = "tui")]
pub mod tui;
