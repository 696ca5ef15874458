//! `gsd compile`.

use super::commands::Failure;
use clap::Args;

#[derive(Args, Debug)]
pub struct CompileArgs {}

pub fn run(_args: &CompileArgs) -> Result<(), Failure> {
    Err(gsd::diag::Diagnostic::plain("`gsd compile` is not built yet").into())
}
