//! `gsd plan`.

use super::commands::Failure;
use clap::Args;

#[derive(Args, Debug)]
pub struct PlanArgs {}

pub fn run(_args: &PlanArgs) -> Result<(), Failure> {
    Err(gsd::diag::Diagnostic::plain("`gsd plan` is not built yet").into())
}
