//! Algorithm 1 of the paper (`Main`, and `Main-fl` over the flattened compilation).
//!
//! For each budget τ (in cost units; with unit costs the paper's design size), the inner
//! step plans in `M^λ_U` with the designs already found excluded; every design a plan
//! chooses is then checked for MxGD ≤ k by planning in `M^λ` (upper bound) for that design.
//! Both planning steps use the built-in optimal planner on the tasks the compiler builds, as
//! grounding the PDDL text it writes would give them (`compile/direct.rs`), so this is the
//! paper's pipeline end to end but for writing and reading that text back. One question is
//! put to the planner more narrowly than the paper does: for a finite k, whether `M^λ` has a
//! plan counting at most `|F| − k − 1` agreements (then MxGD > k, and the design is out),
//! asked of a guided search that may stop at the first such plan; the optimal search runs
//! only for the designs that pass, whose MxGD is reported.
//!
//! Generalised beyond the paper: budgets count cost units, so non-unit costs work; for
//! l > 0 the design task keeps the disagreement checks at cost 1, its optimal cost is the
//! least MnGD among the remaining designs of cost τ, and the inner loop stops at τ once that
//! exceeds l.

use super::{Found, Outcome, SearchConfig, SearchError, Ticker, finish, order::CostOrder};
use crate::compile::{self, Bound, Compiled, Costs};
use crate::engine::reach::{Budget, Interrupt};
use crate::engine::{DEFAULT_MAX_STATES, Engine, EngineError, interrupt_error};
use crate::ground::Side;
use crate::pair::{Design, Limit};
use crate::plan;

/// The heuristic of the design tasks (`M^λ_U`): blind, as for the upper-bound tasks. h^max
/// was measured here (with l = 0 every action costs 0, so h^max is 0 or ∞ and A* is blind
/// search that prunes relaxed dead ends): on the generated IPC pairs it stores 10–20× fewer
/// states on some design tasks (37,017 instead of 770,950 on one of depot p01 seed 1) at
/// about 6× the time per state, so `main` went from 7.8 to 4.0 s on zenotravel p01 seed 1
/// but from 7.0 to 7.9 s on depot p01 seed 1, and on the paper's pairs (three per domain)
/// the median rose from 415 to 638 ms on Blocksworld and from 27 to 48 ms on Elevator.
const DESIGN_HEURISTIC: plan::Heuristic = plan::Heuristic::Blind;

/// An optimal plan of `c` with `heuristic`, and the search's effort.
fn solve(
    c: &Compiled,
    cfg: &SearchConfig,
    heuristic: plan::Heuristic,
) -> Result<plan::Search, SearchError> {
    let budget = Budget {
        max_states: DEFAULT_MAX_STATES,
        memory: cfg.memory,
        cancel: cfg.cancel.as_deref(),
    };
    c.search(budget, heuristic).map_err(planner_error)
}

fn planner_error(i: Interrupt) -> SearchError {
    match i {
        Interrupt::Cancelled => EngineError::Cancelled.into(),
        i => SearchError::Engine(interrupt_error("by the planner on a compiled task", i)),
    }
}

/// The default of [`SearchConfig::bounded_upper_after`]: the states a design task's search
/// stores past which an upper-bound task is first searched within a bound ([`upper_beyond`]).
/// The upper-bound task's model phases are the same two models, so a small design task means
/// a small optimal search, where the check would cost more than it saves.
pub const BOUNDED_UPPER_AFTER: usize = 1_000;

/// The states the search within a bound may store before `main` leaves the question to the
/// optimal search. On the generated IPC pairs (depot p01, zenotravel p02) it met a cheap
/// enough plan after storing 111–245 states, where the optimal search stores up to 1.8 M; on
/// the paper's pairs the first design found usually passes, and then these states are spent
/// for nothing (with 2,000 that cost Depot's pairs about 10 ms of 20).
const WITHIN_STATES: usize = 300;

/// Whether the upper-bound task `up` has a plan cheap enough to show MxGD > k: counted
/// agreements at most `|F| − k − 1`. A guided search for such a plan
/// ([`plan::search_within`]) usually ends long before the optimal search has expanded every
/// state cheaper than the optimum, which with the models' actions at cost 0 is every state of
/// both models' phases; only a design that passes needs its exact MxGD.
fn upper_beyond(up: &Compiled, cfg: &SearchConfig, k: usize) -> Result<bool, SearchError> {
    let Some(count) = up.fluents.checked_sub(k.saturating_add(1)) else {
        return Ok(false); // k ≥ |F|: every design passes
    };
    let bound = (count as u64).saturating_mul(up.check_cost);
    let budget = Budget {
        max_states: WITHIN_STATES,
        memory: cfg.memory,
        cancel: cfg.cancel.as_deref(),
    };
    match up.search_within(budget, bound) {
        Ok(s) => Ok(s.solution.is_some()),
        // Not settled within its states: the optimal search answers.
        Err(Interrupt::StateLimit(_)) => Ok(false),
        Err(i) => Err(planner_error(i)),
    }
}

/// Every total cost some subset of the candidates has, in increasing order. With many
/// distinct costs the set of sums grows fast (up to 2^n): each step checks the memory
/// limit first.
fn reachable_costs(costs: &[u64], t: &Ticker) -> Result<Vec<u64>, SearchError> {
    let mut sums = std::collections::BTreeSet::from([0u64]);
    for &c in costs {
        // A B-tree entry is a u64 plus its share of a node; the step's vector beside it.
        if !t
            .cfg
            .memory
            .allows(sums.len() * 3 * std::mem::size_of::<u64>())
        {
            return Err(SearchError::Limit(t.memory_hit()));
        }
        let next: Vec<u64> = sums.iter().map(|s| s.saturating_add(c)).collect();
        sums.extend(next);
    }
    Ok(sums.into_iter().collect())
}

pub(crate) fn main(
    engine: &dyn Engine,
    cfg: &SearchConfig,
    flat: bool,
    t: &mut Ticker,
) -> Result<Outcome, SearchError> {
    let pair = engine.pair();
    let compile_err = |d: crate::diag::Diagnostic| SearchError::Compile(d.to_string());
    let costs: Vec<u64> = pair.modifications.iter().map(|m| m.cost).collect();
    let mut solvable = false;
    for tau in reachable_costs(&costs, t)? {
        let mut found: Vec<Design> = Vec::new();
        let mut qualifying: Vec<Found> = Vec::new();
        loop {
            t.tick(tau, crate::engine::reach::vec_growth(&found, 1))?;
            let task = match cfg.max_lower {
                Limit::AtMost(0) => compile::design_task(pair, tau, &found, flat),
                _ => compile::design_task_counting(pair, tau, &found, flat),
            }
            .map_err(compile_err)?;
            let searched = solve(&task, cfg, DESIGN_HEURISTIC)?;
            let Some(sol) = searched.solution else {
                break;
            };
            let lower = match cfg.max_lower {
                Limit::AtMost(0) => 0,
                _ => sol.cost as usize,
            };
            if !cfg.max_lower.allows(lower) {
                // Optimal: no design of this cost left has a small enough MnGD.
                break;
            }
            solvable = true;
            let design = compile::design_of_plan(&task, &sol.plan);
            found.push(design.clone());
            let up = compile::bound_task(pair, &design, Bound::Upper, flat, Costs::Exact)
                .map_err(compile_err)?;
            if let Limit::AtMost(k) = cfg.max_upper
                && searched.states >= cfg.bounded_upper_after
                && upper_beyond(&up, cfg, k)?
            {
                continue;
            }
            let Some(up_sol) = solve(&up, cfg, plan::DEFAULT_HEURISTIC)?.solution else {
                return Err(SearchError::Compile(format!(
                    "the upper-bound task has no plan for a design whose design task had one: {:?}",
                    pair.design_names(&design)
                )));
            };
            let upper = up.bound_from_cost(up_sol.cost).unwrap_or(usize::MAX);
            if cfg.max_upper.allows(upper) {
                qualifying.push(Found {
                    design,
                    lower,
                    upper,
                });
                if !cfg.all {
                    break;
                }
            }
        }
        if !qualifying.is_empty() {
            return Ok(finish(engine, Some(tau), qualifying, true));
        }
    }
    // Whether any design gives both models a plan decides the reason; the engine answers
    // that (a design with MnGD > l is invisible to the design task).
    if !solvable {
        for (d, _) in CostOrder::new(costs) {
            if !engine.final_states(Side::Human, &d)?.is_empty()
                && !engine.final_states(Side::Robot, &d)?.is_empty()
            {
                solvable = true;
                break;
            }
        }
    }
    Ok(finish(engine, None, Vec::new(), solvable))
}
