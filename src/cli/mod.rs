//! The command line: thin commands over the library.

mod args;
mod commands;

pub use args::Cli;
pub use commands::run;

/// Exit codes: 0 computed (whatever the status), 2 bad input, 3 a resource limit hit.
pub const EXIT_BAD_INPUT: i32 = 2;
pub const EXIT_LIMIT: i32 = 3;
