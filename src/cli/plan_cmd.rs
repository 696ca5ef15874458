//! `gsd plan`: solve a PDDL task optimally with the built-in planner.

use super::commands::Failure;
use clap::Args;
use gsd::plan::{self, PlanError};
use serde_json::json;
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
    /// Cap on the states the search stores (exit 3 when reached).
    #[arg(long, default_value_t = gsd::engine::DEFAULT_MAX_STATES)]
    pub max_states: usize,
}

pub fn run(args: &PlanArgs) -> Result<(), Failure> {
    let s = match plan::solve_files(&args.domain, &args.problem, args.max_states) {
        Ok(s) => s,
        Err(PlanError::Input(d)) => return Err(Failure::Input(d)),
        Err(e @ PlanError::Interrupted(_)) => return Err(Failure::Limit(e.to_string())),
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
        println!("{v}");
        return Ok(());
    }
    match &s.solution {
        Some(sol) => {
            for step in &sol.plan {
                println!("{step}");
            }
            println!(
                "cost {} ({} actions, optimal; {} states expanded)",
                sol.cost,
                sol.plan.len(),
                s.expanded
            );
        }
        None => println!(
            "no plan (the whole reachable space, {} states, was searched)",
            s.states
        ),
    }
    Ok(())
}
