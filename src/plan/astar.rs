//! A* over packed states with an admissible heuristic, built like the engine's uniform-cost
//! search ([`crate::engine::cheapest::uniform_cost`]): the same state store, the same memory
//! accounting before every growth, the same goal test at expansion (exact with zero-cost
//! actions).
//!
//! LM-cut is admissible but not consistent, so a closed state reached again more cheaply is
//! reopened; with that, the first goal state expanded is optimal for any admissible heuristic.
//! A state whose heuristic value is ∞ (its goal is unreachable in the delete relaxation) is
//! stored, so that it is recognised when met again, and never expanded.

use super::heuristic::{Heuristic, INF, Relaxed};
use crate::engine::reach::{Budget, Interrupt, StateStore, heap_growth, vec_growth};
use crate::engine::task::StateTask;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// What an A* search stored and found.
pub struct Found {
    pub store: StateStore,
    /// `(parent state, action index in the ground model)`; the root's parent is itself.
    pub parent: Vec<(u32, u32)>,
    /// States expanded (goal-tested and their successors generated); a reopened state counts
    /// each time.
    pub expanded: usize,
    /// The first goal state expanded and its cost.
    pub goal: Option<(u32, u64)>,
}

/// Open-list entry: least f first, then least h, then newest (depth-first on plateaus).
type Entry = (Reverse<u64>, Reverse<u64>, u32);

/// The states a search stored, with the cheapest known path to each and its heuristic value.
struct Tables {
    store: StateStore,
    parent: Vec<(u32, u32)>,
    cost: Vec<u64>,
    hval: Vec<u64>,
    closed: Vec<bool>,
}

impl Tables {
    fn new(task: &StateTask, h0: u64) -> Tables {
        let mut store = StateStore::new(task.codec.clone());
        store.insert(&task.init);
        Tables {
            store,
            parent: vec![(0u32, u32::MAX)],
            cost: vec![0],
            hval: vec![h0],
            closed: vec![false],
        }
    }

    /// `next`, reached from `from` by the ground action `index` at cost `g`: its id and
    /// heuristic value when it is new or reached more cheaply than before (reopened: only an
    /// inconsistent heuristic, or a search that is not A*, needs that), so that it goes on
    /// the open list; `None` otherwise. `open_growth` is the open list's next growth in
    /// bytes: per new state the store, four parallel vectors and an entry there.
    #[allow(clippy::too_many_arguments)]
    fn reach(
        &mut self,
        budget: &Budget,
        open_growth: usize,
        next: &[u64],
        from: u32,
        index: u32,
        g: u64,
        eval: &mut dyn FnMut(&[u64]) -> u64,
    ) -> Result<Option<(u32, u64)>, Interrupt> {
        let growth = self.store.growth_bytes()
            + vec_growth(&self.parent, 1)
            + vec_growth(&self.cost, 1)
            + vec_growth(&self.hval, 1)
            + vec_growth(&self.closed, 1)
            + open_growth;
        if growth > 0 {
            budget.reserve(growth, self.store.len())?;
        }
        let (nid, new) = self.store.insert(next);
        let n = nid as usize;
        if new {
            if self.store.len() > budget.max_states {
                return Err(Interrupt::StateLimit(budget.max_states));
            }
            let h = eval(next);
            self.cost.push(g);
            self.parent.push((from, index));
            self.hval.push(h);
            self.closed.push(false);
            Ok(Some((nid, h)))
        } else if g >= self.cost[n] {
            Ok(None)
        } else {
            self.cost[n] = g;
            self.parent[n] = (from, index);
            self.closed[n] = false;
            Ok(Some((nid, self.hval[n])))
        }
    }

    fn found(self, expanded: usize, goal: Option<(u32, u64)>) -> Found {
        Found {
            store: self.store,
            parent: self.parent,
            expanded,
            goal,
        }
    }
}

/// The delete relaxation of `task` where `used` (and the task has no derived-predicate
/// rules, which it does not know), its bytes checked against the budget first; with
/// complement facts for the negative conditions where `negations` says so
/// ([`Relaxed::with_negations`]).
fn relaxation(
    task: &StateTask,
    budget: &Budget,
    used: bool,
    negations: bool,
) -> Result<Option<Relaxed>, Interrupt> {
    if !used || !task.axioms.is_empty() {
        return Ok(None);
    }
    Relaxed::within_budget(task, budget, 0, negations).map(Some)
}

pub fn astar(task: &StateTask, budget: Budget, which: Heuristic) -> Result<Found, Interrupt> {
    astar_until(task, budget, which, &|s| task.is_goal(s))
}

/// A* to the first expanded state that is `wanted`, guided by the heuristic of `task`'s goal.
/// Every wanted state must satisfy that goal (a stronger goal: the heuristic stays
/// admissible for it), so the path found is a cheapest path to any wanted state, and so also
/// a cheapest path to the state it ends in.
pub fn astar_until(
    task: &StateTask,
    budget: Budget,
    which: Heuristic,
    wanted: &dyn Fn(&[u64]) -> bool,
) -> Result<Found, Interrupt> {
    // With derived-predicate rules, A* runs blind.
    let mut relaxed = relaxation(task, &budget, which != Heuristic::Blind, false)?;
    let mut eval = |s: &[u64]| match relaxed.as_mut() {
        Some(r) => r.eval(which, s),
        None => 0,
    };
    let h0 = eval(&task.init);
    let mut t = Tables::new(task, h0);
    let mut open: BinaryHeap<Entry> = BinaryHeap::new();
    if h0 != INF {
        open.push((Reverse(h0), Reverse(h0), 0));
    }
    let (mut cur, mut next) = (vec![0u64; task.words], vec![0u64; task.words]);
    let mut applicable = Vec::new();
    let mut expanded = 0usize;
    let mut goal = None;
    while let Some((_, _, id)) = open.pop() {
        let i = id as usize;
        if t.closed[i] {
            continue; // a stale entry: expanded since at this cost or less
        }
        let g = t.cost[i];
        t.closed[i] = true;
        budget.checkpoint(expanded, t.store.len())?;
        expanded += 1;
        t.store.get_into(id, &mut cur);
        if wanted(&cur) {
            goal = Some((id, g));
            break;
        }
        task.applicable_actions(&cur, &mut applicable);
        for &ai in &applicable {
            let a = &task.actions[ai as usize];
            task.successor(a, &cur, &mut next);
            let ng = g.saturating_add(a.cost);
            let reached = t.reach(
                &budget,
                heap_growth(&open),
                &next,
                id,
                a.index,
                ng,
                &mut eval,
            )?;
            match reached {
                Some((nid, h)) if h != INF => {
                    open.push((Reverse(ng.saturating_add(h)), Reverse(h), nid));
                }
                _ => {} // known as cheaply, or a relaxed dead end
            }
        }
    }
    Ok(t.found(expanded, goal))
}

/// Open-list entry of [`greedy_within`]: least h first, then least cost, then newest.
type GreedyEntry = (Reverse<u64>, Reverse<u64>, u32);

/// A plan costing at most `bound`, if there is one: greedy best-first search on FF's
/// heuristic (goal-directed, not admissible, so it says nothing of the cheapest cost), both
/// relaxations with complement facts ([`Relaxed::with_negations`]). It does not keep a state
/// whose cost plus its h^max passes `bound` (h^max is admissible, so no plan within `bound`
/// passes through it) nor a relaxed dead end, and it reopens a state reached more cheaply, so
/// that when it ends without a goal every other state within `bound` has been expanded and
/// no plan costs `bound` or less. `goal` in the result is the first goal state expanded and
/// its cost. This answers "is the cheapest cost at most `bound`?" without the cheapest
/// cost: where the answer is yes, a guided search usually meets such a plan long before A*
/// has expanded every state cheaper than the optimum. With every action free and `bound` 0
/// it is a complete search for any plan, which is then a cheapest one.
///
/// FF, not h^add: the checks of the compiled tasks are a chain (each needs the one before),
/// and h^add counts the chain again for every check; on an upper-bound task of zenotravel p03
/// it valued the start at 23,518 steps, FF at 77.
pub fn greedy_within(task: &StateTask, budget: Budget, bound: u64) -> Result<Found, Interrupt> {
    let mut relaxed = relaxation(task, &budget, true, true)?;
    // Per state (by id), h^max: an admissible bound on the cost still to pay, so a state
    // whose cost plus it passes `bound` leads to no plan within it. Where the rest of every
    // plan is forced (the checks of an upper-bound task once both models have stopped), the
    // complement facts make it exact, and the search leaves that pair of final states after
    // one state instead of walking every check.
    // With every action free, h^max is 0 or ∞, and FF's ∞ already prunes the same states.
    let costly = task.actions.iter().any(|a| a.cost > 0);
    let lower: std::cell::RefCell<Vec<u64>> = Default::default();
    let mut helpful = Vec::new();
    let mut eval = |s: &[u64]| match relaxed.as_mut() {
        Some(r) => {
            let h = r.ff(s, &mut helpful);
            let l = if costly && h != INF { r.hmax(s) } else { 0 };
            lower.borrow_mut().push(l);
            h
        }
        None => {
            lower.borrow_mut().push(0);
            0
        }
    };
    let h0 = eval(&task.init);
    let mut t = Tables::new(task, h0);
    let mut open: BinaryHeap<GreedyEntry> = BinaryHeap::new();
    if h0 != INF {
        open.push((Reverse(h0), Reverse(0), 0));
    }
    let (mut cur, mut next) = (vec![0u64; task.words], vec![0u64; task.words]);
    let mut applicable = Vec::new();
    let mut expanded = 0usize;
    let mut goal = None;
    while let Some((_, Reverse(g), id)) = open.pop() {
        let i = id as usize;
        if t.closed[i] || g > t.cost[i] {
            continue; // a stale entry: reached more cheaply since, or expanded
        }
        t.closed[i] = true;
        budget.checkpoint(expanded, t.store.len())?;
        expanded += 1;
        t.store.get_into(id, &mut cur);
        if task.is_goal(&cur) {
            goal = Some((id, g));
            break;
        }
        task.applicable_actions(&cur, &mut applicable);
        for &ai in &applicable {
            let a = &task.actions[ai as usize];
            let ng = g.saturating_add(a.cost);
            if ng > bound {
                continue;
            }
            task.successor(a, &cur, &mut next);
            let reached = t.reach(
                &budget,
                heap_growth(&open),
                &next,
                id,
                a.index,
                ng,
                &mut eval,
            )?;
            match reached {
                Some((nid, h))
                    if h != INF && ng.saturating_add(lower.borrow()[nid as usize]) <= bound =>
                {
                    open.push((Reverse(h), Reverse(ng), nid))
                }
                _ => {}
            }
        }
    }
    Ok(t.found(expanded, goal))
}
