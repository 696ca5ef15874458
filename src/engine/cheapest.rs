//! Uniform-cost search (Dijkstra) over packed states with non-negative action costs: the
//! built-in planner's search and the engine's search for final states of cheap plans.

use super::reach::{Budget, Interrupt, StateStore, heap_growth, vec_growth};
use super::task::{StateTask, goal_stuck};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Every state a uniform-cost search stored, with the parent of its cheapest known path.
pub struct Cheapest {
    pub store: StateStore,
    /// `(parent state, action index in the ground model)`; the root's parent is itself.
    pub parent: Vec<(u32, u32)>,
    /// States expanded (goal-tested and their successors generated).
    pub expanded: usize,
}

/// One open-list entry: cheapest first, then newest first (`Reverse` on the cost only),
/// which makes the search depth-first on zero-cost plateaus.
type Entry = (Reverse<u64>, u32);

/// Uniform-cost search from `task.init`. A state is expanded once, at its cheapest cost, and
/// goal-tested when expanded, never when generated (so zero-cost actions are exact). Nothing
/// costing more than `bound` is stored or expanded. `at_goal(state, cost)` is called for each
/// goal state expanded and returns the bound from then on, or `None` to stop. Stops with
/// [`Interrupt::StateLimit`] once more than `budget.max_states` states are stored, with
/// [`Interrupt::MemoryLimit`] before a growth that would pass `budget.memory`, and with
/// [`Interrupt::Cancelled`] soon after `budget.cancel` is set. With `prune`, a successor that
/// fails a goal literal no action can restore ([`StateTask::stuck_goal_literals`]) is not
/// stored: a planner wants that, a search that counts the reachable states does not.
pub fn uniform_cost(
    task: &StateTask,
    budget: Budget,
    mut bound: u64,
    prune: bool,
    at_goal: &mut dyn FnMut(u32, u64) -> Option<u64>,
) -> Result<Cheapest, Interrupt> {
    let stuck = if prune {
        task.stuck_goal_literals()
    } else {
        Vec::new()
    };
    // A disjunct with no such literal is never failed for good: then no state is pruned, and
    // the successors need no test.
    let prune = prune
        && stuck
            .iter()
            .all(|(p, n)| p.iter().chain(n).any(|&w| w != 0));
    let pruned = |s: &[u64]| prune && goal_stuck(&stuck, s);
    let mut store = StateStore::new(task.codec.clone());
    store.insert(&task.init);
    let mut parent = vec![(0u32, u32::MAX)];
    let mut cost = vec![0u64];
    let mut closed = vec![false];
    let mut open: BinaryHeap<Entry> = BinaryHeap::from([(Reverse(0), 0)]);
    let (mut cur, mut next) = (vec![0u64; task.words], vec![0u64; task.words]);
    let mut applicable = Vec::new();
    let mut expanded = 0usize;
    while let Some((Reverse(g), id)) = open.pop() {
        let i = id as usize;
        if closed[i] || g > cost[i] {
            continue; // a stale entry: the state was reached more cheaply since
        }
        if g > bound {
            break;
        }
        closed[i] = true;
        budget.checkpoint(expanded, store.len())?;
        expanded += 1;
        store.get_into(id, &mut cur);
        if task.is_goal(&cur) {
            match at_goal(id, g) {
                Some(b) => bound = b,
                None => break,
            }
        }
        task.applicable_actions(&cur, &mut applicable);
        for &ai in &applicable {
            let a = &task.actions[ai as usize];
            task.successor(a, &cur, &mut next);
            let ng = g.saturating_add(a.cost);
            if ng > bound || pruned(&next) {
                continue;
            }
            // Per new state: the store, three parallel vectors, and an open-list entry.
            let growth = store.growth_bytes()
                + vec_growth(&parent, 1)
                + vec_growth(&cost, 1)
                + vec_growth(&closed, 1)
                + heap_growth(&open);
            if growth > 0 {
                budget.reserve(growth, store.len())?;
            }
            let (nid, new) = store.insert(&next);
            let n = nid as usize;
            if new {
                if store.len() > budget.max_states {
                    return Err(Interrupt::StateLimit(budget.max_states));
                }
                cost.push(ng);
                parent.push((id, a.index));
                closed.push(false);
            } else if closed[n] || ng >= cost[n] {
                continue;
            } else {
                cost[n] = ng;
                parent[n] = (id, a.index);
            }
            open.push((Reverse(ng), nid));
        }
    }
    Ok(Cheapest {
        store,
        parent,
        expanded,
    })
}
