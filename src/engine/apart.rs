//! A quick proof that a design's MxGD passes a limit `k`: one final state of each model more
//! than `k` apart.
//!
//! `auto`'s inner test needs the robot's whole final-state set before the human's search can
//! stop at a final state too far from it. Where the goal leaves atoms free (most IPC goals
//! say where the packages go and nothing about the trucks), that set is every reachable
//! state that satisfies the goal, and a breadth-first search stores the whole state space to
//! find it, for each design. Yet any `s ∈ RG(M^H)` and `t ∈ RG(M^R)` with `|s Δ t| > k` prove
//! `MxGD > k`, and greedy searches find a few final states of each model after a few hundred
//! states. A greedy search that runs out of states without reaching the goal proves that
//! model has no plan, and its (empty) set of final states is cached as a search's would be.
//!
//! The probe is skipped where it would cost more than it saves ([`ExplicitEngine`]'s
//! `worth_probing`): where either model's breadth-first search stored every reachable state
//! and they were few, and where the goal pins the final states down (the targeted search
//! finds them after a few hundred states) unless a targeted search of that model gave up.

use super::divergence::{self, StateSet};
use super::reach::Budget;
use super::{
    CacheKey, EngineError, ExplicitEngine, PlanSet, bits, full_state, interrupt_error, static_base,
};
use super::{Side, TARGETED_AFTER, targeted};
use crate::pair::Design;
use crate::plan::heuristic::Relaxed;
use std::sync::Arc;
use std::sync::atomic::Ordering;

/// States each side's greedy search may store before the probe gives up.
pub const PROBE_STATES: usize = 5_000;

/// States a greedy search may store after its last final state without a new one before
/// the probe gives up.
pub const PAST_LAST_FINAL: usize = 500;

/// Final states of one model the probe compares with the other's before it gives up.
const PROBE_FINALS: usize = 32;

/// What the probe found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Probe {
    /// A final state of each model more than `k` apart: MxGD > `k`.
    Apart,
    /// A model's greedy search ran out of states without reaching its goal: that model has
    /// no plan.
    NoPlan,
    /// Neither, within the probe's caps.
    Unknown,
}

impl ExplicitEngine {
    /// Final states of each model more than `k` apart after `design`, or a model without a
    /// plan, if the engine's cache or greedy searches show either quickly.
    pub(super) fn greedy_apart(&self, design: &Design, k: u32) -> Result<Probe, EngineError> {
        if self.limits.plans != PlanSet::All {
            return Ok(Probe::Unknown);
        }
        let (hk, rk) = (self.key(Side::Human, design), self.key(Side::Robot, design));
        let (human, robot) = (self.cached(&hk)?, self.cached(&rk)?);
        if [&human, &robot]
            .iter()
            .any(|f| f.as_ref().is_some_and(|f| f.set.is_empty()))
        {
            return Ok(Probe::NoPlan);
        }
        match (human, robot) {
            // Both cached: the usual test is cheap.
            (Some(_), Some(_)) => Ok(Probe::Unknown),
            // One side's final states against the other's, found greedily.
            (Some(h), None) => self.greedy_against(Side::Robot, &rk, &h.set, k),
            (None, Some(r)) => self.greedy_against(Side::Human, &hk, &r.set, k),
            (None, None) => {
                if !self.worth_probing(Side::Robot, &rk)? {
                    return Ok(Probe::Unknown);
                }
                // The robot's first final state: the human's greedy search then looks for
                // one of its own far enough from it, which it usually finds among its
                // first few.
                let mut first = StateSet::new(bits::words_for(self.pair.grounding.table.len()));
                let exhausted = self.greedy_finals(Side::Robot, &rk, &mut |full| {
                    first.push(full);
                    false
                })?;
                if first.is_empty() {
                    return Ok(if exhausted {
                        Probe::NoPlan
                    } else {
                        Probe::Unknown
                    });
                }
                self.greedy_against(Side::Human, &hk, &first, k)
            }
        }
    }

    /// A greedy search of `side`'s model for a final state more than `k` from one of
    /// `other`'s (final states of the other model).
    fn greedy_against(
        &self,
        side: Side,
        key: &CacheKey,
        other: &StateSet,
        k: u32,
    ) -> Result<Probe, EngineError> {
        if !self.worth_probing(side, key)? {
            return Ok(Probe::Unknown);
        }
        let (mut apart, mut seen) = (false, 0);
        let exhausted = self.greedy_finals(side, key, &mut |full| {
            apart = !divergence::within(full, other, k);
            seen += 1;
            !apart && seen < PROBE_FINALS
        })?;
        Ok(if apart {
            Probe::Apart
        } else if exhausted && seen == 0 {
            Probe::NoPlan
        } else {
            Probe::Unknown
        })
    }

    /// Whether a probe of `side`'s model may save a search. Not where a breadth-first search
    /// of either model stored every reachable state and they were fewer than
    /// [`TARGETED_AFTER`]: that costs less than the probe. Not where the goal pins the final
    /// states down, unless a targeted search of that model gave up: the targeted search
    /// finds them after a few hundred states, where a probe that finds nothing (a model
    /// with no plan that the delete relaxation does not see) stores [`PROBE_STATES`].
    fn worth_probing(&self, side: Side, key: &CacheKey) -> Result<bool, EngineError> {
        let small = self.bfs_most.iter().any(|n| {
            let n = n.load(Ordering::Relaxed);
            n > 0 && n < TARGETED_AFTER
        });
        if small {
            return Ok(false);
        }
        let gave_up = self.targeted_failures[side.index()].load(Ordering::Relaxed) > 0;
        Ok(gave_up || !self.pins_final_states(side, key)?)
    }

    /// Whether the goal of `side`'s task for `key` has few enough completions for the
    /// targeted search ([`targeted::targets`]; decided once per side, on the first design
    /// asked about).
    fn pins_final_states(&self, side: Side, key: &CacheKey) -> Result<bool, EngineError> {
        if let Some(&p) = self.pinned[side.index()].get() {
            return Ok(p);
        }
        let task = self.state_task(side, key)?;
        let pinned = self.goal_targets(&task, &key.1).is_some();
        Ok(*self.pinned[side.index()].get_or_init(|| pinned))
    }

    /// A greedy search (h^add) of `side`'s task for `key` that shows each final state it
    /// stores, over F, to `keep_going` until that says stop, [`PROBE_STATES`] states are
    /// stored, or [`PAST_LAST_FINAL`] after the last final state. `true` if it ran out of
    /// states first: then it has shown every final state (it expands every state but those
    /// whose goal the delete relaxation refutes, beyond which no goal state lies), and the
    /// engine caches them as a targeted search's.
    fn greedy_finals(
        &self,
        side: Side,
        key: &CacheKey,
        keep_going: &mut dyn FnMut(&[u64]) -> bool,
    ) -> Result<bool, EngineError> {
        let g = &self.pair.grounding;
        let what = format!("of the {}'s model", side.name());
        let interrupt = |e| interrupt_error(&what, e);
        let task = Arc::new(self.state_task(side, key)?);
        let base = static_base(&g.table, &task);
        let mut full = base.clone();
        let mut show = |w: &[u64]| {
            full_state(&g.table, &base, w, &mut full);
            keep_going(&full)
        };
        let mut goals = Vec::new();
        if task.is_goal(&task.init) {
            if !show(&task.init) {
                return Ok(false);
            }
            goals.push(0);
        }
        let budget = Budget {
            max_states: PROBE_STATES,
            memory: self.limits.memory,
            cancel: self.limits.cancel.as_deref(),
        };
        let mut relaxed = Relaxed::within_budget(&task, &budget, 1, false).map_err(interrupt)?;
        let (store, end) = targeted::greedy(
            &task,
            budget,
            PROBE_STATES,
            &mut |s| relaxed.hadd_steps(s),
            &mut |id, s| {
                if !task.is_goal(s) {
                    return goals
                        .last()
                        .is_none_or(|&l| id as usize <= l as usize + PAST_LAST_FINAL);
                }
                goals.push(id);
                show(s)
            },
        )
        .map_err(interrupt)?;
        if !matches!(end, targeted::GreedyEnd::Exhausted) {
            return Ok(false);
        }
        let found = targeted::Targeted { store, goals };
        self.remember(side, key.clone(), self.targeted_final_states(task, found))?;
        Ok(true)
    }
}
