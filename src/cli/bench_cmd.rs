//! `gsd bench`.

use super::commands::Failure;
use clap::Args;

#[derive(Args, Debug)]
pub struct BenchArgs {}

pub fn run(_args: &BenchArgs) -> Result<(), Failure> {
    Err(gsd::diag::Diagnostic::plain("`gsd bench` is not built yet").into())
}
