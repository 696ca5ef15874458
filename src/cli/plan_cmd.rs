//! `gsd plan`: solve a PDDL task optimally with the built-in planner.

use super::args::SearchLimits;
use super::commands::Failure;
use clap::Args;
use gsd::engine::reach::Budget;
use gsd::plan::{self, PlanError};
use serde_json::json;
use std::io::Write;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct PlanArgs {
    /// The domain file.
    pub domain: PathBuf,
    /// The problem file.
    pub problem: PathBuf,
    /// Print `{"status": "solved"|"no-plan", "cost", "plan", "expanded", "states"}`.
    #[arg(long)]
    pub json: bool,
}

pub fn run(out: &mut dyn Write, args: &PlanArgs, limits: &SearchLimits) -> Result<(), Failure> {
    let budget = Budget {
        max_states: limits.states(),
        memory: limits.memory(),
        cancel: None,
    };
    let s = match plan::solve_files(&args.domain, &args.problem, budget) {
        Ok(s) => s,
        Err(PlanError::Input(d)) => return Err(Failure::Input(d)),
        Err(PlanError::Interrupted(i)) => {
            return Err(gsd::engine::interrupt_error("by the planner", i).into());
        }
    };
    if args.json {
        let v = match &s.solution {
            Some(sol) => json!({
                "status": "solved",
                "cost": sol.cost,
                "plan": sol.plan,
                "expanded": s.expanded,
                "states": s.states,
            }),
            None => json!({"status": "no-plan", "expanded": s.expanded, "states": s.states}),
        };
        writeln!(out, "{v}")?;
        return Ok(());
    }
    match &s.solution {
        Some(sol) => {
            for step in &sol.plan {
                writeln!(out, "{step}")?;
            }
            writeln!(
                out,
                "cost {} ({} actions, optimal; {} states expanded)",
                sol.cost,
                sol.plan.len(),
                s.expanded
            )?;
        }
        None => writeln!(
            out,
            "no plan (the whole reachable space, {} states, was searched)",
            s.states
        )?,
    }
    Ok(())
}
