//! Breadth-first reachability over packed states: one flat arena of words, a hash table of
//! state ids into it, and a parent link per state for shortest plans.

use super::PlanSet;
use super::cheapest::uniform_cost;
use super::task::StateTask;
use crate::limits::MemoryLimit;
use hashbrown::HashTable;
use std::hash::BuildHasher;
use std::sync::atomic::{AtomicBool, Ordering};

/// Why a search stopped before it finished.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Interrupt {
    /// More states than the cap (`--max-states`).
    StateLimit(usize),
    /// The next growth of the search's structures would pass the memory limit.
    MemoryLimit {
        /// Live heap bytes when it stopped.
        live: u64,
        /// States stored (or BDD nodes, for the symbolic search) when it stopped.
        states: usize,
        limit: MemoryLimit,
    },
    Cancelled,
}

/// What a search may use: states stored, memory, and a cancel flag.
#[derive(Clone, Copy, Debug)]
pub struct Budget<'a> {
    pub max_states: usize,
    pub memory: MemoryLimit,
    pub cancel: Option<&'a AtomicBool>,
}

impl<'a> Budget<'a> {
    /// A cap on states only (memory unlimited).
    pub fn states(max_states: usize, cancel: Option<&'a AtomicBool>) -> Self {
        Budget {
            max_states,
            memory: MemoryLimit::UNLIMITED,
            cancel,
        }
    }

    /// Whether the search has been cancelled.
    pub fn cancelled(&self) -> bool {
        self.cancel.is_some_and(|c| c.load(Ordering::Relaxed))
    }

    /// The check a search makes every 4,096 states it expands: the cancel flag, and the live
    /// heap against the limit (for what grows besides the tables checked at each insert).
    /// `states` is the figure reported.
    pub fn checkpoint(&self, expanded: usize, states: usize) -> Result<(), Interrupt> {
        if !expanded.is_multiple_of(4096) {
            return Ok(());
        }
        if self.cancelled() {
            return Err(Interrupt::Cancelled);
        }
        self.reserve(0, states)
    }

    /// `Err` unless `extra` more bytes stay within the memory limit; `states` is the figure
    /// reported.
    pub fn reserve(&self, extra: usize, states: usize) -> Result<(), Interrupt> {
        if self.memory.allows(extra) {
            Ok(())
        } else {
            Err(Interrupt::MemoryLimit {
                live: crate::limits::live_bytes() as u64,
                states,
                limit: self.memory,
            })
        }
    }
}

/// The bytes `v` allocates when it next grows by `extra` elements (0 if it has room): a
/// `Vec` doubles, and the old buffer is live while the new one is filled.
pub fn vec_growth<T>(v: &Vec<T>, extra: usize) -> usize {
    if v.len() + extra <= v.capacity() {
        0
    } else {
        (v.capacity() * 2).max(v.len() + extra).max(4) * std::mem::size_of::<T>()
    }
}

/// The bytes a binary heap allocates when its next push makes it grow (0 if it has room): its
/// buffer doubles, and the old one is live while the new one is filled.
pub fn heap_growth<T: Ord>(h: &std::collections::BinaryHeap<T>) -> usize {
    if h.len() < h.capacity() {
        0
    } else {
        h.capacity().max(4) * 2 * std::mem::size_of::<T>()
    }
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
    /// The bytes the next insert of a new state allocates (0 when arena and table have room).
    pub fn growth_bytes(&self) -> usize {
        let table = if self.table.len() < self.table.capacity() {
            0
        } else {
            // hashbrown doubles its buckets (8/7 of the items, rounded up to a power of two)
            // and holds a u32 and a control byte per bucket.
            ((self.table.capacity() + 1) * 2 * 8 / 7).next_power_of_two() * 5
        };
        vec_growth(&self.arena, self.words) + table
    }
    /// The bytes the store holds: the arena's buffer and the hash table's buckets (a `u32`
    /// and a control byte each, plus hashbrown's trailing group of control bytes).
    pub fn bytes(&self) -> usize {
        let cap = self.table.capacity();
        // hashbrown keeps 7/8 of its buckets usable, all but one below 8 buckets.
        let buckets = match cap {
            0 => 0,
            c if c < 8 => c + 1,
            c => c / 7 * 8,
        };
        let table = if buckets == 0 { 0 } else { buckets * 5 + 16 };
        self.arena.capacity() * std::mem::size_of::<u64>() + table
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
    pub fn explore(task: &StateTask, budget: Budget) -> Result<Reach, Interrupt> {
        let finished = Self::explore_until(task, budget, &mut |_| true)?;
        // `keep_going` never says stop, so the search ran to the end.
        finished.ok_or(Interrupt::Cancelled)
    }

    /// As [`Reach::explore`], but each goal state is shown to `keep_going` as soon as it is
    /// found; when that returns false the search stops and returns `None`.
    pub fn explore_until(
        task: &StateTask,
        budget: Budget,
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
            // What else grows (goals, successor lists) is checked here.
            budget.checkpoint(i, store.len())?;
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
                let growth = store.growth_bytes() + vec_growth(&parent, 1);
                if growth > 0 {
                    budget.reserve(growth, store.len())?;
                }
                let (_, new) = store.insert(&next);
                if new {
                    parent.push((i as u32, a.index));
                    if store.len() > budget.max_states {
                        return Err(Interrupt::StateLimit(budget.max_states));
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
        budget: Budget,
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
        let found = uniform_cost(task, budget, fixed, &mut |id, cost| {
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

    /// The bytes held: the state store and the parent links.
    pub fn bytes(&self) -> usize {
        self.store.bytes() + self.parent.capacity() * std::mem::size_of::<(u32, u32)>()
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
