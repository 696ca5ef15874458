//! A built-in optimal planner: A* with an admissible delete-relaxation heuristic (h^max or
//! LM-cut, [`heuristic`]), or uniform-cost search (Dijkstra, "blind"), over a ground task with
//! non-negative action costs.
//!
//! It closes the loop on the compilations of SPEC §4 ([`crate::compile`]): their optimal plan
//! cost is a bound, so the planner must be exact, and their model actions cost 0, so it must
//! handle zero-cost actions (it does: the goal test happens when a state is expanded, never
//! when it is generated; the heuristics treat zero-cost actions as zero-cost edges).
//!
//! Blind search is the engine's ([`uniform_cost`], over [`StateTask`]'s successor generator
//! and packed-state table). Ties between equally cheap states go to the newest one, which
//! makes the search depth-first on zero-cost plateaus: a task whose every plan costs 0 (the
//! design compilation) is answered as soon as one goal state is reached. A* ([`astar`]) uses
//! the same store and memory accounting, breaks ties on f by least h and then newest, and
//! prunes states whose goal is unreachable in the delete relaxation (h = ∞).

pub mod astar;
pub mod decoupled;
pub mod heuristic;

pub use heuristic::Heuristic;

use crate::diag::{Diagnostic, Diagnostics, Source};
use crate::engine::cheapest::uniform_cost;
use crate::engine::reach::{Budget, Interrupt};
use crate::engine::task::StateTask;
use crate::ground::{self, GroundModel, Grounding, Side, Universe};
use crate::pddl::{self, Domain, Problem};
use std::path::Path;
use std::sync::Arc;

/// An optimal plan.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Solution {
    /// The sum of the plan's action costs (1 per action when the task has no `:metric`).
    pub cost: u64,
    /// Ground action names, `(name obj ...)`, in order.
    pub plan: Vec<String>,
}

/// What a finished search found, with its effort.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Search {
    /// `None`: the reachable state space was exhausted without reaching the goal.
    pub solution: Option<Solution>,
    /// States expanded (goal-tested and their successors generated).
    pub expanded: usize,
    /// Distinct states stored.
    pub states: usize,
}

/// Why a task could not be solved: bad input, or a search interrupted by a limit.
#[derive(Clone, Debug)]
pub enum PlanError {
    Input(Diagnostics),
    Interrupted(Interrupt),
}

impl From<Diagnostics> for PlanError {
    fn from(d: Diagnostics) -> Self {
        PlanError::Input(d)
    }
}

impl From<Interrupt> for PlanError {
    fn from(i: Interrupt) -> Self {
        PlanError::Interrupted(i)
    }
}

impl std::fmt::Display for PlanError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PlanError::Input(d) => write!(f, "{d}"),
            PlanError::Interrupted(i) => write!(
                f,
                "{}",
                crate::engine::interrupt_error("by the planner", i.clone())
            ),
        }
    }
}

/// The heuristic `gsd plan` and Algorithm 1 (`main`, `main-fl`) use unless told otherwise.
pub const DEFAULT_HEURISTIC: Heuristic = Heuristic::Blind;

/// [`search_with`] the [`DEFAULT_HEURISTIC`].
pub fn search(task: &StateTask, model: &GroundModel, budget: Budget) -> Result<Search, Interrupt> {
    search_with(task, model, budget, DEFAULT_HEURISTIC)
}

/// An optimal search from `task.init` to its first goal state: uniform-cost for
/// [`Heuristic::Blind`] (after a relaxed-reachability test of the initial state, and
/// skipping states that fail a goal literal no action restores), A* otherwise (which tests
/// every state it generates). `model` is the ground model `task` was built from (it
/// names the actions of the plan). Stops with an [`Interrupt`] at the budget's state cap or
/// memory limit, or soon after its cancel flag is set.
pub fn search_with(
    task: &StateTask,
    model: &GroundModel,
    budget: Budget,
    heuristic: Heuristic,
) -> Result<Search, Interrupt> {
    let (goal, parent, expanded, states) = if heuristic == Heuristic::Blind {
        // The one relaxed dead-end test blind search makes: at the root, where it is cheap
        // (one fixpoint) and where the compiled tasks' dead ends mostly are (a model whose
        // goal needs an atom it lacks). Per state it only tests the goal's literals no action
        // restores: one mask, which in a design task cuts off every design found before at
        // the end of its design phase (`unseen_design` is deleted there, never added).
        if budget.cancelled() {
            return Err(Interrupt::Cancelled);
        }
        if !task.goal_relaxed_reachable() {
            return Ok(Search {
                solution: None,
                expanded: 0,
                states: 1,
            });
        }
        let mut goal = None;
        let found = uniform_cost(task, budget, u64::MAX, true, &mut |id, cost| {
            goal = Some((id, cost));
            None
        })?;
        (goal, found.parent, found.expanded, found.store.len())
    } else {
        let found = astar::astar(task, budget, heuristic)?;
        (found.goal, found.parent, found.expanded, found.store.len())
    };
    Ok(finished(model, goal, &parent, expanded, states))
}

fn finished(
    model: &GroundModel,
    goal: Option<(u32, u64)>,
    parent: &[(u32, u32)],
    expanded: usize,
    states: usize,
) -> Search {
    let solution = goal.map(|(id, cost)| Solution {
        cost,
        plan: path_to(parent, id)
            .into_iter()
            .map(|a| model.actions[a as usize].name.clone())
            .collect(),
    });
    Search {
        solution,
        expanded,
        states,
    }
}

/// A plan costing at most `bound`, not necessarily a cheapest one, or `None` when no plan
/// costs that little ([`astar::greedy_within`]).
pub fn search_within(
    task: &StateTask,
    model: &GroundModel,
    budget: Budget,
    bound: u64,
) -> Result<Search, Interrupt> {
    let found = astar::greedy_within(task, budget, bound)?;
    Ok(finished(
        model,
        found.goal,
        &found.parent,
        found.expanded,
        found.store.len(),
    ))
}

/// [`search`], keeping only the answer.
pub fn solve(
    task: &StateTask,
    model: &GroundModel,
    budget: Budget,
) -> Result<Option<Solution>, Interrupt> {
    search(task, model, budget).map(|s| s.solution)
}

/// Action indices from the root (state 0) to `id`.
fn path_to(parent: &[(u32, u32)], mut id: u32) -> Vec<u32> {
    let mut out = Vec::new();
    while id != 0 {
        let (p, a) = parent[id as usize];
        out.push(a);
        id = p;
    }
    out.reverse();
    out
}

/// Ground one planning task with the pair grounder (the task as both "models"; model 0 is
/// the one to solve).
pub fn ground_task(domain: &Domain, problem: &Problem) -> Result<Grounding, Diagnostics> {
    let models = [(domain, problem), (domain, problem)];
    let universe = Universe::build(models)?;
    ground::ground(universe, models, &[])
}

/// Search a grounded task (model 0) from its own initial state with the
/// [`DEFAULT_HEURISTIC`].
pub fn search_grounding(g: &Grounding, budget: Budget) -> Result<Search, Interrupt> {
    search_grounding_with(g, budget, DEFAULT_HEURISTIC)
}

/// Search a grounded task (model 0) from its own initial state.
pub fn search_grounding_with(
    g: &Grounding,
    budget: Budget,
    heuristic: Heuristic,
) -> Result<Search, Interrupt> {
    let model = g.model(Side::Robot);
    budget.reserve(StateTask::mask_bytes(&g.table, model), 0)?;
    let groups = crate::ground::mutex::MutexGroups::find(&g.table, &g.models);
    let codec = crate::engine::codec::Codec::for_init(&g.table, &groups, &model.init);
    let holding = groups.vars_holding_in(&g.table, &model.init);
    let task = StateTask::new(&g.table, model, &model.init)
        .without_mutex_preconditions(g.table.num_vars(), &holding)
        .with_codec(codec);
    search_with(&task, model, budget, heuristic)
}

/// Parse, ground and solve a task given as PDDL text with the [`DEFAULT_HEURISTIC`]. `names`
/// are the paths shown in diagnostics.
pub fn solve_text(
    domain: &str,
    problem: &str,
    names: (&Path, &Path),
    budget: Budget,
) -> Result<Search, PlanError> {
    solve_text_with(domain, problem, names, budget, DEFAULT_HEURISTIC)
}

/// [`solve_text`] with a chosen heuristic.
pub fn solve_text_with(
    domain: &str,
    problem: &str,
    names: (&Path, &Path),
    budget: Budget,
    heuristic: Heuristic,
) -> Result<Search, PlanError> {
    solve_sources(
        Source::new(names.0, domain),
        Source::new(names.1, problem),
        budget,
        heuristic,
    )
}

/// Read, parse, ground and solve a task from two PDDL files.
pub fn solve_files(
    domain: &Path,
    problem: &Path,
    budget: Budget,
    heuristic: Heuristic,
) -> Result<Search, PlanError> {
    let d = Source::read(domain).map_err(Diagnostics::from)?;
    let p = Source::read(problem).map_err(Diagnostics::from)?;
    solve_sources(d, p, budget, heuristic)
}

fn solve_sources(
    domain: Arc<Source>,
    problem: Arc<Source>,
    budget: Budget,
    heuristic: Heuristic,
) -> Result<Search, PlanError> {
    let (d, p) = match (pddl::parse_domain(&domain), pddl::parse_problem(&problem)) {
        (Ok(d), Ok(p)) => (d, p),
        (d, p) => {
            let mut errs = Diagnostics::default();
            for e in [d.err(), p.err()].into_iter().flatten() {
                errs.0.extend(e.0);
            }
            return Err(errs.into());
        }
    };
    if p.domain_name.name != d.name.name {
        return Err(Diagnostics::from(
            Diagnostic::at(
                &p.source,
                p.domain_name.span,
                format!(
                    "the problem is for domain `{}`, the domain file defines `{}`",
                    p.domain_name.name, d.name.name
                ),
            )
            .label("domain name differs"),
        )
        .into());
    }
    let g = ground_task(&d, &p)?;
    Ok(search_grounding_with(&g, budget, heuristic)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::limits::MemoryLimit;

    const DOMAIN: &str = "(define (domain d) (:requirements :strips)
  (:predicates (on ?x))
  (:action set :parameters (?x) :precondition () :effect (on ?x)))";
    const PROBLEM: &str = "(define (problem p) (:domain d) (:objects a b c) (:init) (:goal (and (on a) (on b) (on c))))";

    fn solve_within(memory: MemoryLimit) -> Result<Search, PlanError> {
        let budget = Budget {
            max_states: usize::MAX,
            memory,
            cancel: None,
        };
        solve_text(
            DOMAIN,
            PROBLEM,
            (Path::new("d.pddl"), Path::new("p.pddl")),
            budget,
        )
    }

    /// Without the counting allocator the live heap reads 0, so a limit below the search's
    /// first growth stops it all the same: the check is made before the growth.
    #[test]
    fn the_planner_stops_before_a_growth_past_the_memory_limit() {
        let stopped = solve_within(MemoryLimit { bytes: 64 });
        assert!(
            matches!(
                stopped,
                Err(PlanError::Interrupted(Interrupt::MemoryLimit { .. }))
            ),
            "{stopped:?}"
        );
        // With room, the same task solves: three `set` actions, cost 3.
        let solved = solve_within(MemoryLimit::UNLIMITED).map(|s| s.solution.map(|s| s.cost));
        assert!(matches!(solved, Ok(Some(3))), "{solved:?}");
    }
}
