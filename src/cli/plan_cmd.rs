//! `gsd plan`: solve a PDDL task optimally with the built-in planner.

use super::args::SearchLimits;
use super::commands::Failure;
use clap::{Args, ValueEnum};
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
    /// Print `{"status": "solved"|"no-plan", "cost", "plan", "expanded", "states", "heuristic"}`.
    #[arg(long)]
    pub json: bool,
    /// The search: `blind` (uniform-cost; tests only the initial state for a relaxed dead end),
    /// or A* with `hmax` or `lmcut` (admissible; every state whose goal is unreachable in the
    /// delete relaxation is pruned). Every choice is optimal. The default is `blind`, measured
    /// fastest on the compiled tasks of `gsd compile`: there the heuristics are weak (the
    /// checks' negative preconditions are relaxed away), so A* expands up to 3x fewer states
    /// on the samples and as many on larger paper pairs, at 10-20x the time per state; the
    /// common dead end (a model whose goal needs an atom it lacks) is found by blind search's
    /// initial-state test.
    #[arg(long, value_enum, default_value_t = HeuristicArg::DEFAULT)]
    pub heuristic: HeuristicArg,
}

/// `--heuristic`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum HeuristicArg {
    Blind,
    Hmax,
    Lmcut,
}

impl HeuristicArg {
    pub const DEFAULT: HeuristicArg = match plan::DEFAULT_HEURISTIC {
        plan::Heuristic::Blind => HeuristicArg::Blind,
        plan::Heuristic::Hmax => HeuristicArg::Hmax,
        plan::Heuristic::Lmcut => HeuristicArg::Lmcut,
    };

    fn heuristic(self) -> plan::Heuristic {
        match self {
            HeuristicArg::Blind => plan::Heuristic::Blind,
            HeuristicArg::Hmax => plan::Heuristic::Hmax,
            HeuristicArg::Lmcut => plan::Heuristic::Lmcut,
        }
    }

    fn name(self) -> &'static str {
        match self {
            HeuristicArg::Blind => "blind",
            HeuristicArg::Hmax => "hmax",
            HeuristicArg::Lmcut => "lmcut",
        }
    }
}

pub fn run(out: &mut dyn Write, args: &PlanArgs, limits: &SearchLimits) -> Result<(), Failure> {
    let budget = Budget {
        max_states: limits.states(),
        memory: limits.memory(),
        cancel: None,
    };
    let s = match plan::solve_files(
        &args.domain,
        &args.problem,
        budget,
        args.heuristic.heuristic(),
    ) {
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
                "heuristic": args.heuristic.name(),
            }),
            None => json!({
                "status": "no-plan",
                "expanded": s.expanded,
                "states": s.states,
                "heuristic": args.heuristic.name(),
            }),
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
