//! Lazy greedy best-first search with preferred operators: Fast Downward's
//! `lazy_greedy([h], preferred=[h])` (Richter & Helmert 2009, "Preferred operators and
//! deferred evaluation in satisficing planning").
//!
//! The guide is evaluated when a state is expanded, not when it is generated: a successor
//! waits under its parent's value, so a state with a hundred successors costs one evaluation
//! where an eager search pays a hundred. The guide also names its *preferred* actions (FF's
//! helpful actions: those that start its relaxed plan). A successor reached by one of them
//! waits in a second queue as well, and the search alternates between the two queues,
//! giving the preferred one [`BOOST`] turns in a row each time the best value so far drops.
//! On large tasks this reaches goal states that an eager search with the same guide does not
//! reach within the same number of evaluations.
//!
//! States are stored (and shown to `visit`) when generated, so duplicates are dropped at once
//! and a goal is seen as soon as it is reached.

use super::reach::{Budget, Interrupt, StateStore, heap_growth, vec_growth};
use super::targeted::GreedyEnd;
use super::task::StateTask;
use crate::plan::heuristic::INF;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Turns the preferred queue gains each time the search makes progress (Fast Downward's
/// default for `lazy_greedy`).
pub const BOOST: i64 = 1000;

type Open = BinaryHeap<(Reverse<u64>, Reverse<u32>)>;

/// Lazy greedy best-first search from `task`'s initial state. `guide` gives a state's value
/// (`INF`: a dead end, not expanded) and fills its second argument with the state's preferred
/// actions (task indices, sorted). Each new state but the initial one is shown to `visit`
/// with its id when stored, and the search stops when that returns false, past `max_states`
/// states stored, or past `max_evaluations` evaluations of the guide.
pub fn lazy_greedy(
    task: &StateTask,
    budget: Budget,
    max_states: usize,
    max_evaluations: usize,
    guide: &mut dyn FnMut(&[u64], &mut Vec<u32>) -> u64,
    visit: &mut dyn FnMut(u32, &[u64]) -> bool,
) -> Result<(StateStore, GreedyEnd), Interrupt> {
    let mut store = StateStore::new(task.codec.clone());
    store.insert(&task.init);
    // Index 0: every successor; 1: those reached by a preferred action.
    let mut open: [Open; 2] = [BinaryHeap::new(), BinaryHeap::new()];
    open[0].push((Reverse(0), Reverse(0)));
    // A queue's turn comes when its priority is the lower (ties: the preferred one).
    let mut priority = [0i64; 2];
    let mut closed: Vec<bool> = vec![false];
    let mut best = INF;
    let (mut cur, mut next) = (vec![0u64; task.words], vec![0u64; task.words]);
    let mut applicable = Vec::new();
    let mut preferred = Vec::new();
    let mut evaluations = 0usize;
    loop {
        let q = match (open[0].is_empty(), open[1].is_empty()) {
            (true, true) => return Ok((store, GreedyEnd::Exhausted)),
            (false, true) => 0,
            (true, false) => 1,
            (false, false) => usize::from(priority[1] <= priority[0]),
        };
        priority[q] += 1;
        let Some((_, Reverse(id))) = open[q].pop() else {
            continue;
        };
        if closed[id as usize] {
            continue;
        }
        closed[id as usize] = true;
        budget.checkpoint(evaluations, store.len())?;
        if evaluations >= max_evaluations {
            return Ok((store, GreedyEnd::Capped));
        }
        evaluations += 1;
        store.get_into(id, &mut cur);
        let h = guide(&cur, &mut preferred);
        if h == INF {
            continue;
        }
        if h < best {
            best = h;
            priority[1] -= BOOST;
        }
        task.applicable_actions(&cur, &mut applicable);
        for &ai in &applicable {
            task.successor(&task.actions[ai as usize], &cur, &mut next);
            let growth = store.growth_bytes()
                + heap_growth(&open[0])
                + heap_growth(&open[1])
                + vec_growth(&closed, 1);
            if growth > 0 {
                budget.reserve(growth, store.len())?;
            }
            let (nid, new) = store.insert(&next);
            if !new {
                continue;
            }
            closed.push(false);
            if !visit(nid, &next) {
                return Ok((store, GreedyEnd::Stopped));
            }
            if store.len() > max_states {
                return Ok((store, GreedyEnd::Capped));
            }
            open[0].push((Reverse(h), Reverse(nid)));
            if preferred.binary_search(&ai).is_ok() {
                open[1].push((Reverse(h), Reverse(nid)));
            }
        }
    }
}
