//! `gsd`: the command line and the explorer, over the `gsd` library.

mod cli;

use clap::Parser;

// Counts live heap bytes so that `--max-memory` can stop a search before the machine runs out.
#[global_allocator]
static ALLOC: gsd::limits::CountingAlloc = gsd::limits::CountingAlloc;

fn main() {
    // `gsd bounds | head` closes stdout early: end quietly instead of panicking in print.
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let msg = info
            .payload()
            .downcast_ref::<String>()
            .map(String::as_str)
            .unwrap_or("");
        if msg.contains("Broken pipe") {
            std::process::exit(0);
        }
        default_hook(info);
    }));
    let code = cli::run(cli::Cli::parse());
    std::process::exit(code);
}
