//! Algorithm 1 of the paper (`Main`, and `Main-fl` over the flattened compilation).
//!
//! The paper's outer loop takes each budget τ in turn (in cost units; with unit costs the
//! paper's design size) and plans in `M^λ_U` with the designs already found at τ excluded.
//! For l = 0 that loop is one search per design instead: the priced design task
//! ([`compile::design_task_priced`]) has no budget and gives each design action its
//! modification's cost, so its optimal plan is a cheapest design with MnGD = 0 not yet
//! excluded, and the budgets below the answer, which the paper's loop asks one task each
//! (all without a plan), are passed over inside that one search. Every design a plan
//! chooses is then checked for MxGD ≤ k by planning in `M^λ` (upper bound) for that design.
//! Both planning steps use the built-in optimal planner on the tasks the compiler builds, as
//! grounding the PDDL text it writes would give them (`compile/direct.rs`), so this is the
//! paper's pipeline end to end but for writing and reading that text back. The planner is
//! the decoupled search ([`plan::decoupled`]: each model's copy is a leaf, so each model's
//! states are stored once, not every pair of them). The design tasks go to it directly;
//! the upper-bound tasks after a small search of the usual kind: the blind search up to
//! [`SearchConfig::bounded_upper_after`] states; then, for a finite k, whether `M^λ` has a
//! plan counting at most `|F| − k − 1` agreements (then MxGD > k, and the design is out;
//! once a design of the run has failed so, a guided search asks first), and for the
//! designs that pass with k > 0, the optimum, whose MxGD is reported (for k = 0 it is 0).
//! (A guided search once went first on the design tasks too, for l = 0; once the decoupled
//! search kept closures as their exits, it cost more than it saved: see
//! docs/benchmarks.md.)
//!
//! Generalised beyond the paper: budgets count cost units, so non-unit costs work; for
//! l > 0 the loop over budgets stays, and the design task of budget τ keeps the disagreement
//! checks at cost 1: its optimal cost is the least MnGD among the remaining designs of cost
//! τ, and the inner loop stops at τ once that exceeds l.

use super::{Found, Outcome, SearchConfig, SearchError, Ticker, finish, order::CostOrder};
use crate::compile::{self, Bound, Compiled, Costs};
use crate::engine::reach::{Budget, Interrupt};
use crate::engine::{Engine, EngineError, interrupt_error};
use crate::ground::Side;
use crate::pair::{Design, Limit};
use crate::plan;
use crate::plan::decoupled::{Goal, Memo};

/// The heuristic of the design tasks (`M^λ_U`) where the decoupled search does not apply:
/// blind, as for the upper-bound tasks. h^max
/// was measured here (with l = 0 every action costs 0, so h^max is 0 or ∞ and A* is blind
/// search that prunes relaxed dead ends): on the generated IPC pairs it stores 10–20× fewer
/// states on some design tasks (37,017 instead of 770,950 on one of depot p01 seed 1) at
/// about 6× the time per state, so `main` went from 7.8 to 4.0 s on zenotravel p01 seed 1
/// but from 7.0 to 7.9 s on depot p01 seed 1, and on the paper's pairs (three per domain)
/// the median rose from 415 to 638 ms on Blocksworld and from 27 to 48 ms on Elevator.
const DESIGN_HEURISTIC: plan::Heuristic = plan::Heuristic::Blind;

/// The planner's budget for one search of `main`: at most `max_states` states, under the
/// configuration's memory limit and cancellation flag.
fn budget(cfg: &SearchConfig, max_states: usize) -> Budget<'_> {
    Budget {
        max_states,
        memory: cfg.memory,
        cancel: cfg.cancel.as_deref(),
    }
}

/// An optimal plan of `c`, and the search's effort: by decoupled search where the task
/// splits (with `memo` from earlier decoupled searches), else with `heuristic`.
fn solve(
    c: &Compiled,
    cfg: &SearchConfig,
    heuristic: plan::Heuristic,
    memo: &mut Memo,
) -> Result<plan::Search, SearchError> {
    if let Some(s) = decoupled(c, cfg, memo, Goal::Cheapest)? {
        return Ok(s);
    }
    c.search(budget(cfg, cfg.max_states), heuristic)
        .map_err(planner_error)
}

/// The decoupled search ([`Compiled::search_decoupled`]), the two copies as its leaves;
/// `None` where the task does not split so, which it always does here (the models' actions
/// cost 0 under [`Costs::Exact`]).
fn decoupled(
    c: &Compiled,
    cfg: &SearchConfig,
    memo: &mut Memo,
    goal: Goal,
) -> Result<Option<plan::Search>, SearchError> {
    c.search_decoupled(memo, budget(cfg, cfg.max_states), goal)
        .map_err(planner_error)
}

fn planner_error(i: Interrupt) -> SearchError {
    match i {
        Interrupt::Cancelled => EngineError::Cancelled.into(),
        i => SearchError::Engine(interrupt_error("by the planner on a compiled task", i)),
    }
}

/// The default of [`SearchConfig::bounded_upper_after`]: the states the optimal search of an
/// upper-bound task may store before `main` stops it and asks the bounded question
/// ([`upper_beyond`]). Below it the optimal search answers at one or two microseconds per
/// state, cheaper than the guided search's two relaxation passes per state. With 20,000, the
/// generated zenotravel p01 pair spent 474 ms in 16 optimal searches stopped at the cap,
/// each followed by a guided search that settled the design after about 50 expansions.
pub const BOUNDED_UPPER_AFTER: usize = 2_000;

/// The states the search within a bound may store before `main` leaves the question to the
/// optimal search. On the generated IPC pairs it met a cheap enough plan after storing
/// 203–767 states (zenotravel p01–p03, depot p01–p02, logistics 4-0), where the optimal
/// search passes 5 million on some; where the design passes, these states are spent for
/// nothing (about 50 µs each on the paper's Depot prob3 pairs).
const WITHIN_STATES: usize = 1_000;

/// The cost of the upper-bound task's plans that show MxGD > k: counted agreements at most
/// `|F| − k − 1`; `None` for k ≥ |F|, which every design passes.
fn beyond_cost(up: &Compiled, k: usize) -> Option<u64> {
    let count = up.fluents.checked_sub(k.saturating_add(1))?;
    Some((count as u64).saturating_mul(up.check_cost))
}

/// Whether the upper-bound task `up` has a plan cheap enough to show MxGD > k: counted
/// agreements at most `|F| − k − 1`. A guided search for such a plan
/// ([`plan::search_within`]) usually ends long before the optimal search has expanded every
/// state cheaper than the optimum, which with the models' actions at cost 0 is every state of
/// both models' phases; only a design that passes needs its exact MxGD.
fn upper_beyond(up: &Compiled, cfg: &SearchConfig, k: usize) -> Result<bool, SearchError> {
    let Some(bound) = beyond_cost(up, k) else {
        return Ok(false); // k ≥ |F|: every design passes
    };
    match up.search_within(budget(cfg, WITHIN_STATES), bound) {
        Ok(s) => Ok(s.solution.is_some()),
        // Not settled within its states: the optimal search answers.
        Err(Interrupt::StateLimit(_)) => Ok(false),
        Err(i) => Err(planner_error(i)),
    }
}

/// MxGD of the design whose upper-bound task is `up`, or `None` once it is known to exceed
/// `k` (then its exact value is not needed). The blind search first runs with at most
/// [`SearchConfig::bounded_upper_after`] states; past them, with `guided` the guided search
/// within the bound k sets ([`upper_beyond`], capped), then the decoupled search within it,
/// which for k = 0 settles MxGD, and for k > 0 the decoupled search for the optimum (the
/// blind one where the task does not split, which here it always does).
fn upper_bound(
    up: &Compiled,
    cfg: &SearchConfig,
    pair: &crate::pair::Pair,
    design: &Design,
    memo: &mut Memo,
    guided: bool,
) -> Result<Option<usize>, SearchError> {
    let answer = |s: plan::Search| match s.solution {
        Some(sol) => Ok(Some(up.bound_from_cost(sol.cost).unwrap_or(usize::MAX))),
        None => Err(SearchError::Compile(format!(
            "the upper-bound task has no plan for a design whose design task had one: {:?}",
            pair.design_names(design)
        ))),
    };
    if let Limit::AtMost(_) = cfg.max_upper
        && cfg.bounded_upper_after > 0
    {
        let small = budget(cfg, cfg.bounded_upper_after.min(cfg.max_states));
        match up.search(small, plan::DEFAULT_HEURISTIC) {
            Ok(s) => return answer(s),
            Err(Interrupt::StateLimit(_)) => {}
            Err(i) => return Err(planner_error(i)),
        }
    }
    if let Limit::AtMost(k) = cfg.max_upper
        && guided
        && upper_beyond(up, cfg, k)?
    {
        return Ok(None);
    }
    if let Limit::AtMost(k) = cfg.max_upper
        && let Some(bound) = beyond_cost(up, k)
        && let Some(s) = decoupled(up, cfg, memo, Goal::Within(bound))?
    {
        if s.solution.is_some() {
            return Ok(None);
        }
        // No plan counts at most |F| − k − 1 agreements, so MxGD ≤ k: for k = 0 that is
        // its value, and the optimum would add nothing.
        if k == 0 {
            return Ok(Some(0));
        }
    }
    answer(solve(up, cfg, plan::DEFAULT_HEURISTIC, memo)?)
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

/// What `main` carries from one compiled task to the next.
struct Run<'a> {
    pair: &'a crate::pair::Pair,
    cfg: &'a SearchConfig,
    flat: bool,
    /// Every decoupled search of the run closes the two models' copies under the designs it
    /// meets, the same in one task as in the next: one memo for all of them.
    memo: Memo,
    /// Whether a design of this run has failed MxGD ≤ k: from then on the guided search goes
    /// first on the upper-bound tasks ([`upper_beyond`]). Before, the decoupled search within
    /// the bound answers from the closures the design task left (on the paper's pairs the
    /// guided search, first, ran out of states on 84 of their 85 upper-bound tasks, at 8–32
    /// ms each, where the decoupled search answered in 1–2.4 ms); where designs fail, the
    /// guided search usually shows it first (Logistics prob1_copy2, whose every design
    /// fails: 2.2 s with it first, 4.7 s without).
    failed_upper: bool,
    /// Whether some design task had a plan (then some design gives both models one).
    solvable: bool,
}

impl Run<'_> {
    /// The design a plan of the design task `task` chooses, and that design with its
    /// bounds if its MxGD is within k.
    fn take(
        &mut self,
        task: &Compiled,
        plan: &[String],
        lower: usize,
    ) -> Result<(Design, Option<Found>), SearchError> {
        self.solvable = true;
        let design = compile::design_of_plan(task, plan);
        let up = compile::bound_task(self.pair, &design, Bound::Upper, self.flat, Costs::Exact)
            .map_err(compile_err)?;
        let upper = upper_bound(
            &up,
            self.cfg,
            self.pair,
            &design,
            &mut self.memo,
            self.failed_upper,
        )?;
        match upper {
            Some(upper) if self.cfg.max_upper.allows(upper) => {
                let found = Found {
                    design: design.clone(),
                    lower,
                    upper,
                };
                Ok((design, Some(found)))
            }
            // MxGD > k.
            _ => {
                self.failed_upper = true;
                Ok((design, None))
            }
        }
    }
}

fn compile_err(d: crate::diag::Diagnostic) -> SearchError {
    SearchError::Compile(d.to_string())
}

/// The cheapest designs with MnGD = 0 and MxGD ≤ k, from the priced design task
/// ([`compile::design_task_priced`]): its optimal plan is a cheapest design not yet
/// excluded, so each search takes the next design in order of cost, where the paper's loop
/// asks one task per budget τ, most of them (every τ below the answer) without a plan.
/// `None` once no design is left.
fn by_price(run: &mut Run, t: &mut Ticker) -> Result<Option<(u64, Vec<Found>)>, SearchError> {
    let mut found: Vec<Design> = Vec::new();
    let mut qualifying: Vec<Found> = Vec::new();
    let mut best = None;
    let mut cost = 0;
    loop {
        t.tick(cost, crate::engine::reach::vec_growth(&found, 1))?;
        let task = compile::design_task_priced(run.pair, &found, run.flat).map_err(compile_err)?;
        let searched = solve(&task, run.cfg, DESIGN_HEURISTIC, &mut run.memo)?;
        let Some(sol) = searched.solution else {
            break;
        };
        cost = sol.cost;
        if best.is_some_and(|b| cost > b) {
            break; // every cheapest design has been taken
        }
        let (design, qualifies) = run.take(&task, &sol.plan, 0)?;
        debug_assert_eq!(run.pair.design_cost(&design), cost);
        found.push(design);
        if let Some(q) = qualifies {
            qualifying.push(q);
            best = Some(cost);
            if !run.cfg.all {
                break;
            }
        }
    }
    Ok(best.map(|b| (b, qualifying)))
}

/// The paper's loop over budgets τ, for l > 0: the design task of budget τ keeps the
/// disagreement checks at cost 1, so its optimal cost is the least MnGD among the designs of
/// cost τ not yet excluded.
fn by_budget(run: &mut Run, t: &mut Ticker) -> Result<Option<(u64, Vec<Found>)>, SearchError> {
    let costs: Vec<u64> = run.pair.modifications.iter().map(|m| m.cost).collect();
    for tau in reachable_costs(&costs, t)? {
        let mut found: Vec<Design> = Vec::new();
        let mut qualifying: Vec<Found> = Vec::new();
        loop {
            t.tick(tau, crate::engine::reach::vec_growth(&found, 1))?;
            let task = compile::design_task_counting(run.pair, tau, &found, run.flat)
                .map_err(compile_err)?;
            let searched = solve(&task, run.cfg, DESIGN_HEURISTIC, &mut run.memo)?;
            let Some(sol) = searched.solution else {
                break;
            };
            let lower = sol.cost as usize;
            if !run.cfg.max_lower.allows(lower) {
                // Optimal: no design of this cost left has a small enough MnGD.
                break;
            }
            let (design, qualifies) = run.take(&task, &sol.plan, lower)?;
            found.push(design);
            if let Some(q) = qualifies {
                qualifying.push(q);
                if !run.cfg.all {
                    break;
                }
            }
        }
        if !qualifying.is_empty() {
            return Ok(Some((tau, qualifying)));
        }
    }
    Ok(None)
}

pub(crate) fn main(
    engine: &dyn Engine,
    cfg: &SearchConfig,
    flat: bool,
    t: &mut Ticker,
) -> Result<Outcome, SearchError> {
    let pair = engine.pair();
    let mut run = Run {
        pair,
        cfg,
        flat,
        // Where the engine stores every reachable state (`--exhaustive`), so do the closures.
        memo: if engine.targeted() {
            Memo::default()
        } else {
            Memo::with_targeted_after(usize::MAX)
        },
        failed_upper: false,
        solvable: false,
    };
    let answer = match cfg.max_lower {
        Limit::AtMost(0) => by_price(&mut run, t)?,
        _ => by_budget(&mut run, t)?,
    };
    if let Some((cost, qualifying)) = answer {
        return Ok(finish(engine, Some(cost), qualifying, true));
    }
    let costs: Vec<u64> = pair.modifications.iter().map(|m| m.cost).collect();
    let mut solvable = run.solvable;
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
