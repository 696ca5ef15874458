//! `gsd`: the command line and the explorer, over the `gsd` library.

mod cli;

use clap::Parser;
use std::process::ExitCode;

// Counts live heap bytes so that `--max-memory` can stop a search before the machine runs out.
#[global_allocator]
static ALLOC: gsd::limits::CountingAlloc = gsd::limits::CountingAlloc;

fn main() -> ExitCode {
    cli::run(cli::Cli::parse())
}
