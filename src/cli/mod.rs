//! The command line: thin commands over the library.

mod args;
pub mod bench_cmd;
mod bench_ipc;
mod bench_toggles;
mod commands;
pub mod compile_cmd;
pub mod design_cmd;
mod frontier_cmd;
mod frontier_plot;
pub mod plan_cmd;

pub use args::Cli;
pub use commands::run;

/// Exit codes: 0 computed (whatever the status), 1 the output could not be written, 2 bad
/// input, 3 a resource limit hit.
pub const EXIT_IO: u8 = 1;
pub const EXIT_BAD_INPUT: u8 = 2;
pub const EXIT_LIMIT: u8 = 3;
