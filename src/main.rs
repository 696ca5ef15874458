//! `gsd`: the command line and the explorer, over the `gsd` library.

mod cli;

use clap::Parser;

fn main() {
    let code = cli::run(cli::Cli::parse());
    std::process::exit(code);
}
