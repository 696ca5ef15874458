//! Breadth-first reachability over packed states: one flat arena of words, a hash table of
//! state ids into it, and a parent link per state for shortest plans.

use super::PlanSet;
use super::cheapest::uniform_cost;
use super::task::StateTask;
use hashbrown::HashTable;
use std::hash::BuildHasher;
use std::sync::atomic::{AtomicBool, Ordering};

/// Why a search stopped before it finished.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Interrupt {
    StateLimit(usize),
    Cancelled,
}

/// Packed states, deduplicated.
pub struct StateStore {
    pub words: usize,
    arena: Vec<u64>,
    table: HashTable<u32>,
    hasher: hashbrown::DefaultHashBuilder,
}

impl StateStore {
    pub fn new(words: usize) -> Self {
        StateStore {
            words,
            arena: Vec::new(),
            table: HashTable::new(),
            hasher: Default::default(),
        }
    }
    pub fn len(&self) -> usize {
        self.arena.len() / self.words
    }
    pub fn is_empty(&self) -> bool {
        self.arena.is_empty()
    }
    pub fn get(&self, id: u32) -> &[u64] {
        let s = id as usize * self.words;
        &self.arena[s..s + self.words]
    }
    /// The id of `state`, and whether it is new.
    pub fn insert(&mut self, state: &[u64]) -> (u32, bool) {
        let h = self.hasher.hash_one(state);
        let (arena, words) = (&self.arena, self.words);
        // States are a word or two: an inline loop beats a call to memcmp.
        let same = |id: u32| {
            let base = id as usize * words;
            (0..words).all(|i| arena[base + i] == state[i])
        };
        if let Some(&id) = self.table.find(h, |&id| same(id)) {
            return (id, false);
        }
        let id = (self.arena.len() / self.words) as u32;
        self.arena.extend_from_slice(state);
        let (arena, hasher) = (&self.arena, &self.hasher);
        self.table.insert_unique(h, id, |&i| {
            hasher.hash_one(&arena[i as usize * words..(i as usize + 1) * words])
        });
        (id, true)
    }
    pub fn find(&self, state: &[u64]) -> Option<u32> {
        let h = self.hasher.hash_one(state);
        self.table.find(h, |&id| self.get(id) == state).copied()
    }
}

/// Every state reachable from a task's initial state.
pub struct Reach {
    pub store: StateStore,
    /// `(parent state, action index in the ground model)`; the root's parent is itself.
    pub parent: Vec<(u32, u32)>,
    /// Ids of the states that satisfy the goal, in breadth-first order.
    pub goals: Vec<u32>,
}

impl Reach {
    pub fn explore(
        task: &StateTask,
        max_states: usize,
        cancel: Option<&AtomicBool>,
    ) -> Result<Reach, Interrupt> {
        let finished = Self::explore_until(task, max_states, cancel, &mut |_| true)?;
        Ok(finished.expect("the search only stops early when told to"))
    }

    /// As [`Reach::explore`], but each goal state is shown to `keep_going` as soon as it is
    /// found; when that returns false the search stops and returns `None`.
    pub fn explore_until(
        task: &StateTask,
        max_states: usize,
        cancel: Option<&AtomicBool>,
        keep_going: &mut dyn FnMut(&[u64]) -> bool,
    ) -> Result<Option<Reach>, Interrupt> {
        let mut store = StateStore::new(task.words);
        let mut parent = Vec::new();
        let mut goals = Vec::new();
        store.insert(&task.init);
        parent.push((0u32, u32::MAX));
        if !task.goal_relaxed_reachable() {
            return Ok(Some(Reach {
                store,
                parent,
                goals,
            }));
        }
        let mut next = vec![0u64; task.words];
        let mut cur = vec![0u64; task.words];
        let mut applicable = Vec::new();
        let mut i = 0usize;
        while i < store.len() {
            if i.is_multiple_of(4096) && cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
                return Err(Interrupt::Cancelled);
            }
            cur.copy_from_slice(store.get(i as u32));
            if task.is_goal(&cur) {
                goals.push(i as u32);
                if !keep_going(&cur) {
                    return Ok(None);
                }
            }
            task.applicable_actions(&cur, &mut applicable);
            for &ai in &applicable {
                let a = &task.actions[ai as usize];
                StateTask::apply(a, &cur, &mut next);
                let (_, new) = store.insert(&next);
                if new {
                    parent.push((i as u32, a.index));
                    if store.len() > max_states {
                        return Err(Interrupt::StateLimit(max_states));
                    }
                }
            }
            i += 1;
        }
        Ok(Some(Reach {
            store,
            parent,
            goals,
        }))
    }

    /// The goal states that `plans` keeps, by the cost of their cheapest plan, cheapest
    /// first; parent links give cheapest plans. The cost bound prunes the search: nothing
    /// costing more is expanded. `PlanSet::All` is no cost bound: use [`Reach::explore`].
    pub fn explore_cheapest(
        task: &StateTask,
        plans: PlanSet,
        max_states: usize,
        cancel: Option<&AtomicBool>,
    ) -> Result<Reach, Interrupt> {
        let mut goals = Vec::new();
        let fixed = match plans {
            PlanSet::CostAtMost(c) => c,
            _ => u64::MAX,
        };
        if !task.goal_relaxed_reachable() {
            let mut store = StateStore::new(task.words);
            store.insert(&task.init);
            return Ok(Reach {
                store,
                parent: vec![(0, u32::MAX)],
                goals,
            });
        }
        // The first goal expanded is an optimal one: its cost fixes a relative bound.
        let mut optimum = None;
        let found = uniform_cost(task, max_states, cancel, fixed, &mut |id, cost| {
            let o = *optimum.get_or_insert(cost);
            goals.push(id);
            Some(match plans {
                PlanSet::Optimal => o,
                PlanSet::Slack(s) => o.saturating_add(s),
                _ => fixed,
            })
        })?;
        Ok(Reach {
            store: found.store,
            parent: found.parent,
            goals,
        })
    }

    /// Actions (indices into the ground model) of a shortest path from the root to `id`.
    pub fn path_to(&self, mut id: u32) -> Vec<u32> {
        let mut out = Vec::new();
        while id != 0 {
            let (p, a) = self.parent[id as usize];
            out.push(a);
            id = p;
        }
        out.reverse();
        out
    }
}
