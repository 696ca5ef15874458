//! Breadth-first reachability over packed states ([`StateStore`]). States are stored in
//! breadth-first order, so the layer boundaries give each state's depth; a shortest plan to
//! a state is rebuilt backwards from them (regression through each action, a scan of the
//! layer above for conditional effects) instead of a parent link per state. The per-atom
//! reference encoding keeps the parent links, and the tests check that both give the same
//! plans.

use super::PlanSet;
use super::cheapest::uniform_cost;
pub use super::store::StateStore;
use super::task::StateTask;
use crate::limits::MemoryLimit;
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
        self.check(states)
    }

    /// The checkpoint's check, made now: for searches whose every step is long enough that
    /// 4,096 of them would keep a cancelled search running for seconds.
    pub fn check(&self, states: usize) -> Result<(), Interrupt> {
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

/// Every state reachable from a task's initial state.
pub struct Reach {
    pub store: StateStore,
    /// `(parent state, action index in the ground model)` per state, the root's parent
    /// itself; kept only when asked for.
    parent: Option<Vec<(u32, u32)>>,
    /// The first state id of each breadth-first layer (layer 0 is the root), then the
    /// number of states. Empty for a cost-ordered search, which keeps its parent links.
    layers: Vec<u32>,
    /// Ids of the states that satisfy the goal, in the order they were expanded.
    pub goals: Vec<u32>,
}

/// Free bits a regression enumerates per action before it scans the layer instead.
const MAX_REGRESSION_BITS: u32 = 12;

impl Reach {
    pub fn explore(task: &StateTask, budget: Budget) -> Result<Reach, Interrupt> {
        let finished = Self::explore_until(task, budget, false, &mut |_| true)?;
        // `keep_going` never says stop, so the search ran to the end.
        finished.ok_or(Interrupt::Cancelled)
    }

    /// As [`Reach::explore`], but each goal state is shown to `keep_going` as soon as it is
    /// found; when that returns false the search stops and returns `None`. With
    /// `keep_parents`, a parent link per state (8 bytes) is stored.
    pub fn explore_until(
        task: &StateTask,
        budget: Budget,
        keep_parents: bool,
        keep_going: &mut dyn FnMut(&[u64]) -> bool,
    ) -> Result<Option<Reach>, Interrupt> {
        let mut bfs = BreadthFirst::new(task, keep_parents);
        Ok(match bfs.run(task, budget, keep_going, usize::MAX)? {
            Step::Stopped => None,
            _ => Some(bfs.finish()),
        })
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
            let mut store = StateStore::new(task.codec.clone());
            store.insert(&task.init);
            return Ok(Reach {
                store,
                parent: Some(vec![(0, u32::MAX)]),
                layers: Vec::new(),
                goals,
            });
        }
        // The first goal expanded is an optimal one: its cost fixes a relative bound.
        let mut optimum = None;
        let found = uniform_cost(task, budget, fixed, false, &mut |id, cost| {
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
            parent: Some(found.parent),
            layers: Vec::new(),
            goals,
        })
    }

    /// The bytes held: the state store and the parent links.
    pub fn bytes(&self) -> usize {
        self.store.bytes()
            + self
                .parent
                .as_ref()
                .map_or(0, |p| p.capacity() * std::mem::size_of::<(u32, u32)>())
            + self.layers.capacity() * 4
    }

    /// Actions (indices into the ground model) of a shortest path from the root to `id`
    /// (cheapest, for a cost-ordered search). `task` is the task searched.
    pub fn path_to(&self, task: &StateTask, mut id: u32) -> Vec<u32> {
        let mut out = Vec::new();
        while id != 0 {
            let (p, a) = match &self.parent {
                Some(parent) => parent[id as usize],
                None => self.parent_of(task, id),
            };
            out.push(a);
            id = p;
        }
        out.reverse();
        out
    }

    /// The parent a breadth-first search with parent links records for `id` (depth ≥ 1):
    /// the first state of the layer above with `id` as a successor, and the first of its
    /// applicable actions that leads there.
    fn parent_of(&self, task: &StateTask, id: u32) -> (u32, u32) {
        let d = self.layers.partition_point(|&s| s <= id) - 1;
        let (lo, hi) = (self.layers[d - 1], self.layers[d]);
        let target = self.store.get(id);
        let first = if task.axioms.is_empty() && task.actions.iter().all(|a| a.cond.is_empty()) {
            self.regress(task, &target, lo..hi)
        } else {
            None
        };
        let mut cur = vec![0u64; task.words];
        let mut next = vec![0u64; task.words];
        let mut applicable = Vec::new();
        // The regression names the parent; a scan finds it where regression does not apply.
        let scan = match first {
            Some(p) => p..p + 1,
            None => lo..hi,
        };
        for p in scan {
            self.store.get_into(p, &mut cur);
            task.applicable_actions(&cur, &mut applicable);
            for &ai in &applicable {
                let a = &task.actions[ai as usize];
                task.successor(a, &cur, &mut next);
                if next == target {
                    return (p, a.index);
                }
            }
        }
        // Unreachable for a state of layer d; the root keeps the walk finite.
        (0, u32::MAX)
    }

    /// The smallest id in `layer` of a state some action (without conditional effects) leads
    /// from to `target`, or `None` if there is none or an action leaves too much unknown.
    fn regress(
        &self,
        task: &StateTask,
        target: &[u64],
        layer: std::ops::Range<u32>,
    ) -> Option<u32> {
        let mut best: Option<u32> = None;
        let mut s = vec![0u64; task.words];
        let mut free: Vec<(usize, u32)> = Vec::new();
        for a in &task.actions {
            let w = target.len();
            if !a.may_lead_to(target) {
                continue;
            }
            free.clear();
            for k in 0..w {
                let mut f = (a.add[k] | a.del[k]) & !(a.pre_pos[k] | a.pre_neg[k]);
                while f != 0 {
                    free.push((k, f.trailing_zeros()));
                    f &= f - 1;
                }
            }
            if free.len() as u32 > MAX_REGRESSION_BITS {
                return None;
            }
            for k in 0..w {
                s[k] = (target[k] & !(a.add[k] | a.del[k])) | a.pre_pos[k];
            }
            let base = s.clone();
            for m in 0u32..1 << free.len() {
                s.copy_from_slice(&base);
                for (j, &(k, b)) in free.iter().enumerate() {
                    if m >> j & 1 == 1 {
                        s[k] |= 1 << b;
                    }
                }
                if !task.codec.respects(&s) {
                    continue;
                }
                if let Some(p) = self.store.find(&s)
                    && layer.contains(&p)
                    && best.is_none_or(|b| p < b)
                {
                    best = Some(p);
                }
            }
        }
        best
    }
}

/// How a run of [`BreadthFirst`] ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Step {
    /// Every reachable state is stored.
    Done,
    /// `keep_going` said stop at a goal state.
    Stopped,
    /// More states stored than the run's pause point: [`BreadthFirst::run`] goes on from
    /// where it paused.
    Paused,
}

/// The packed successors of one state (`cur`, packed `packed_cur`) by each of `applicable`,
/// appended to `out`: from the packed state by masks where the action allows, else applied
/// unpacked and packed.
fn packed_successors(
    task: &StateTask,
    cur: &[u64],
    packed_cur: &[u64],
    applicable: &[u32],
    next: &mut [u64],
    out: &mut Vec<u64>,
) {
    let pw = task.codec.packed_words;
    let start = out.len();
    out.resize(start + applicable.len() * pw, 0);
    for (k, &ai) in applicable.iter().enumerate() {
        let o = &mut out[start + k * pw..start + (k + 1) * pw];
        match task.packed.get(ai as usize) {
            Some((clear, set)) => {
                for j in 0..pw {
                    o[j] = (packed_cur[j] & !clear[j]) | set[j];
                }
            }
            None => {
                task.successor(&task.actions[ai as usize], cur, next);
                debug_assert!(task.codec.respects(next), "a mutex group broken");
                task.codec.pack(next, o);
            }
        }
        #[cfg(debug_assertions)]
        {
            task.successor(&task.actions[ai as usize], cur, next);
            let mut check = vec![0u64; pw];
            task.codec.pack(next, &mut check);
            debug_assert_eq!(o, &check[..], "packed successor");
        }
    }
}

/// Breadth-first searches running now, in any thread.
static RUNNING: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// States a breadth-first search stores before it hands successor generation to a second
/// thread ([`BreadthFirst::run`]): below it, the thread costs more than it saves.
pub const PARALLEL_AFTER: usize = 50_000;

/// States per job of the second thread. Up to four jobs' successors are held at once; with
/// 2,048 they were about 1 MB of a million-state search's 17 MB (logistics 4-0), and 512 was
/// as fast on depot p03 and zenotravel p07.
const JOB_STATES: usize = 512;

/// A slice of the states to expand, packed, for the second thread.
#[derive(Default)]
struct Job {
    start: usize,
    states: Vec<u64>,
}

/// A job's successors: per state, whether it is a goal state and how many successors it has;
/// the successors packed, one after the other, and their hashes.
#[derive(Default)]
struct Expanded {
    job: Job,
    goal: Vec<bool>,
    counts: Vec<u32>,
    succ: Vec<u64>,
    hashes: Vec<u64>,
}

fn expand_job(task: &StateTask, job: Job, mut out: Expanded) -> Expanded {
    let pw = task.codec.packed_words;
    let mut cur = vec![0u64; task.words];
    let mut next = vec![0u64; task.words];
    let mut applicable = Vec::new();
    out.goal.clear();
    out.counts.clear();
    out.succ.clear();
    out.hashes.clear();
    for p in job.states.chunks_exact(pw) {
        task.codec.unpack(p, &mut cur);
        out.goal.push(task.is_goal(&cur));
        task.applicable_actions(&cur, &mut applicable);
        let from = out.succ.len();
        packed_successors(task, &cur, p, &applicable, &mut next, &mut out.succ);
        out.hashes
            .extend(out.succ[from..].chunks_exact(pw).map(StateStore::hash));
        out.counts.push(applicable.len() as u32);
    }
    out.job = job;
    out
}

/// The job of the stored states from `sent` on (at most [`JOB_STATES`]), packed, with a spare
/// result's buffers to fill; `sent` moves past it.
fn next_job(store: &StateStore, sent: &mut usize, spare: &mut Vec<Expanded>) -> (Job, Expanded) {
    let pw = store.codec().packed_words;
    let (from, to) = (*sent, (*sent + JOB_STATES).min(store.len()));
    let mut out = spare.pop().unwrap_or_default();
    let mut states = std::mem::take(&mut out.job.states);
    states.clear();
    states.resize((to - from) * pw, 0);
    for (k, id) in (from..to).enumerate() {
        store.packed_into(id as u32, &mut states[k * pw..(k + 1) * pw]);
    }
    *sent = to;
    (
        Job {
            start: from,
            states,
        },
        out,
    )
}

/// A breadth-first search that can pause and go on: the engine pauses it to try a targeted
/// search, and resumes it, with nothing searched twice, if that gives up.
pub struct BreadthFirst {
    store: StateStore,
    parent: Option<Vec<(u32, u32)>>,
    layers: Vec<u32>,
    goals: Vec<u32>,
    /// The next state to expand.
    next: usize,
    /// Whether the delete relaxation refutes the goal (nothing to search).
    refuted: bool,
}

impl BreadthFirst {
    pub fn new(task: &StateTask, keep_parents: bool) -> BreadthFirst {
        let mut store = StateStore::new(task.codec.clone());
        store.insert(&task.init);
        BreadthFirst {
            store,
            parent: keep_parents.then(|| vec![(0u32, u32::MAX)]),
            layers: vec![0u32, 1],
            goals: Vec::new(),
            next: 0,
            refuted: !task.goal_relaxed_reachable(),
        }
    }

    /// A search from every state of `roots` (`task.words` each, laid end to end) at once:
    /// they are its first layer, and no parent links are kept. Nothing is refuted by the
    /// delete relaxation, which would start from the task's own initial state, not a root.
    pub fn from_roots(task: &StateTask, roots: &[u64]) -> BreadthFirst {
        let mut store = StateStore::new(task.codec.clone());
        for r in roots.chunks_exact(task.words) {
            store.insert(r);
        }
        BreadthFirst {
            layers: vec![0u32, store.len() as u32],
            store,
            parent: None,
            goals: Vec::new(),
            next: 0,
            refuted: false,
        }
    }

    /// How many of the states expanded so far `pred` holds of.
    pub fn expanded_where(&self, pred: impl Fn(&[u64]) -> bool) -> usize {
        let mut s = vec![0u64; self.store.codec().words];
        (0..self.next)
            .filter(|&id| {
                self.store.get_into(id as u32, &mut s);
                pred(&s)
            })
            .count()
    }

    /// States stored so far.
    pub fn len(&self) -> usize {
        self.store.len()
    }

    pub fn is_empty(&self) -> bool {
        self.store.is_empty()
    }

    /// Expands states until every reachable one is stored, `keep_going` says stop at a goal
    /// state (shown to it when expanded), or more than `pause_at` states are stored.
    pub fn run(
        &mut self,
        task: &StateTask,
        budget: Budget,
        keep_going: &mut dyn FnMut(&[u64]) -> bool,
        pause_at: usize,
    ) -> Result<Step, Interrupt> {
        struct Running;
        impl Drop for Running {
            fn drop(&mut self) {
                RUNNING.fetch_sub(1, Ordering::Relaxed);
            }
        }
        RUNNING.fetch_add(1, Ordering::Relaxed);
        let _running = Running;
        // Asked once: the answer comes from the system (cgroup files on Linux), which costs
        // more than a small search.
        static CORES: std::sync::OnceLock<usize> = std::sync::OnceLock::new();
        let cores =
            *CORES.get_or_init(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
        let two_threads = self.parent.is_none() && cores > 1;
        self.run_with(
            task,
            budget,
            keep_going,
            pause_at,
            two_threads.then_some(cores),
        )
    }

    /// [`BreadthFirst::run`], handing successor generation to a second thread past
    /// [`PARALLEL_AFTER`] states where `cores` is given and fewer searches than that run (a
    /// core for the second thread only where no other search holds it: the two models'
    /// searches run side by side when they differ).
    fn run_with(
        &mut self,
        task: &StateTask,
        budget: Budget,
        keep_going: &mut dyn FnMut(&[u64]) -> bool,
        pause_at: usize,
        cores: Option<usize>,
    ) -> Result<Step, Interrupt> {
        if self.refuted {
            return Ok(Step::Done);
        }
        let mut cur = vec![0u64; task.words];
        let mut next = vec![0u64; task.words];
        let mut packed_cur = vec![0u64; task.codec.packed_words];
        let mut succ: Vec<u64> = Vec::new();
        let mut ids = Vec::new();
        let mut applicable = Vec::new();
        while self.next < self.store.len() {
            let i = self.next;
            if self.store.len() > pause_at {
                return Ok(Step::Paused);
            }
            if self.store.len() > PARALLEL_AFTER
                && cores.is_some_and(|c| RUNNING.load(Ordering::Relaxed) < c)
            {
                return self.run_two_threads(task, budget, keep_going, pause_at);
            }
            self.before_expanding(i, budget)?;
            self.store.get_into(i as u32, &mut cur);
            if task.is_goal(&cur) {
                self.goals.push(i as u32);
                if !keep_going(&cur) {
                    return Ok(Step::Stopped);
                }
            }
            task.applicable_actions(&cur, &mut applicable);
            self.store.packed_into(i as u32, &mut packed_cur);
            succ.clear();
            packed_successors(task, &cur, &packed_cur, &applicable, &mut next, &mut succ);
            let growth = self.store.growth_bytes_for(applicable.len())
                + self
                    .parent
                    .as_ref()
                    .map_or(0, |p| vec_growth(p, applicable.len()));
            if growth > 0 {
                budget.reserve(growth, self.store.len())?;
            }
            self.store.insert_packed_batch(&succ, &mut ids);
            if let Some(p) = &mut self.parent {
                for (&ai, &(_, new)) in applicable.iter().zip(&ids) {
                    if new {
                        p.push((i as u32, task.actions[ai as usize].index));
                    }
                }
            }
            if self.store.len() > budget.max_states {
                return Err(Interrupt::StateLimit(budget.max_states));
            }
            self.next = i + 1;
        }
        Ok(Step::Done)
    }

    /// What comes before state `id` is expanded, with one thread or two: the budget's
    /// checkpoint (what else grows, goals and successor lists, is checked here), and a layer
    /// closed when its first state's turn comes (layer d is complete when its first state is
    /// expanded).
    fn before_expanding(&mut self, id: usize, budget: Budget) -> Result<(), Interrupt> {
        budget.checkpoint(id, self.store.len())?;
        if id > 0 && id as u32 == self.layers[self.layers.len() - 1] {
            self.layers.push(self.store.len() as u32);
        }
        Ok(())
    }

    /// [`BreadthFirst::run`] with a second thread: it expands the states (goal test,
    /// applicable actions, packed successors and their hashes) a job ahead, while this one
    /// inserts the successors of the job before, in the same order as one thread would, so
    /// the states, their ids and the layers are the same.
    fn run_two_threads(
        &mut self,
        task: &StateTask,
        budget: Budget,
        keep_going: &mut dyn FnMut(&[u64]) -> bool,
        pause_at: usize,
    ) -> Result<Step, Interrupt> {
        use std::sync::mpsc::sync_channel;
        let pw = task.codec.packed_words;
        std::thread::scope(|scope| {
            let (to_worker, jobs) = sync_channel::<(Job, Expanded)>(1);
            let (to_main, done) = sync_channel::<Expanded>(1);
            let worker = std::thread::Builder::new()
                .name("gsd-expand".into())
                .spawn_scoped(scope, move || {
                    for (job, out) in jobs {
                        if to_main.send(expand_job(task, job, out)).is_err() {
                            break;
                        }
                    }
                });
            if worker.is_err() {
                // No second thread: one does it all.
                drop(to_worker);
                return self.run_with(task, budget, keep_going, pause_at, None);
            }
            let mut spare: Vec<Expanded> = Vec::new();
            let mut sent = self.next;
            let mut in_flight = 0usize;
            // The jobs sent or expanded here, in order: `None` for the worker's (its results
            // come back in order), the result for one expanded here.
            let mut order: std::collections::VecDeque<Option<Expanded>> = Default::default();
            let mut ids = Vec::new();
            let mut cur = vec![0u64; task.words];
            loop {
                // Keep the worker a job ahead: send what is stored and not yet sent.
                while in_flight < 2 && sent < self.store.len() {
                    if to_worker
                        .send(next_job(&self.store, &mut sent, &mut spare))
                        .is_err()
                    {
                        return Err(Interrupt::Cancelled);
                    }
                    in_flight += 1;
                    order.push_back(None);
                }
                let ex = match order.pop_front() {
                    None => return Ok(Step::Done),
                    Some(Some(ex)) => ex,
                    Some(None) => match done.try_recv() {
                        Ok(ex) => {
                            in_flight -= 1;
                            ex
                        }
                        Err(std::sync::mpsc::TryRecvError::Empty)
                            if sent < self.store.len() && order.len() < 2 =>
                        {
                            // The worker is still busy (expansion is the costly part here):
                            // expand the next job on this thread meanwhile.
                            order.push_front(None);
                            let (job, out) = next_job(&self.store, &mut sent, &mut spare);
                            order.push_back(Some(expand_job(task, job, out)));
                            continue;
                        }
                        Err(_) => {
                            let Ok(ex) = done.recv() else {
                                return Err(Interrupt::Cancelled);
                            };
                            in_flight -= 1;
                            ex
                        }
                    },
                };
                debug_assert_eq!(ex.job.start, self.next);
                let mut at = 0usize;
                for (j, (&goal, &count)) in ex.goal.iter().zip(&ex.counts).enumerate() {
                    let id = ex.job.start + j;
                    if self.store.len() > pause_at {
                        return Ok(Step::Paused);
                    }
                    self.before_expanding(id, budget)?;
                    if goal {
                        self.goals.push(id as u32);
                        task.codec
                            .unpack(&ex.job.states[j * pw..(j + 1) * pw], &mut cur);
                        if !keep_going(&cur) {
                            return Ok(Step::Stopped);
                        }
                    }
                    let n = count as usize;
                    let growth = self.store.growth_bytes_for(n);
                    if growth > 0 {
                        budget.reserve(growth, self.store.len())?;
                    }
                    self.store.insert_packed_hashed_batch(
                        &ex.succ[at * pw..(at + n) * pw],
                        &ex.hashes[at..at + n],
                        &mut ids,
                    );
                    at += n;
                    if self.store.len() > budget.max_states {
                        return Err(Interrupt::StateLimit(budget.max_states));
                    }
                    self.next = id + 1;
                }
                spare.push(ex);
            }
        })
    }

    /// The states stored, as a [`Reach`] (layers closed if the search ran to the end).
    pub fn finish(self) -> Reach {
        let mut layers = self.layers;
        if !self.refuted
            && self.next >= self.store.len()
            && layers[layers.len() - 1] as usize != self.store.len()
        {
            layers.push(self.store.len() as u32);
        }
        Reach {
            store: self.store,
            parent: self.parent,
            layers,
            goals: self.goals,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diag::Source;
    use crate::engine::codec::Codec;
    use std::path::Path;

    /// Seventeen switches, each on or off: 2^17 = 131,072 reachable states, past
    /// [`PARALLEL_AFTER`], with a goal that 2^14 of them satisfy.
    fn switches() -> StateTask {
        let names: Vec<String> = (0..17).map(|i| format!("s{i}")).collect();
        let domain = "(define (domain sw) (:predicates (on ?s) (off ?s))
            (:action up :parameters (?s) :precondition (off ?s) :effect (and (on ?s) (not (off ?s))))
            (:action down :parameters (?s) :precondition (on ?s) :effect (and (off ?s) (not (on ?s)))))";
        let problem = format!(
            "(define (problem p) (:domain sw) (:objects {}) (:init {}) (:goal (and (on s0) (on s5) (off s9))))",
            names.join(" "),
            names
                .iter()
                .map(|n| format!("(off {n})"))
                .collect::<Vec<_>>()
                .join(" ")
        );
        let d = crate::pddl::parse_domain(&Source::new(Path::new("d.pddl"), domain));
        let p = crate::pddl::parse_problem(&Source::new(Path::new("p.pddl"), &problem));
        let g =
            crate::plan::ground_task(&d.expect("domain"), &p.expect("problem")).expect("grounds");
        let model = g.model(crate::ground::Side::Robot);
        let groups = crate::ground::mutex::MutexGroups::find(&g.table, &g.models);
        StateTask::new(&g.table, model, &model.init).with_codec(Codec::for_init(
            &g.table,
            &groups,
            &model.init,
        ))
    }

    fn contents(r: &BreadthFirst) -> (Vec<Vec<u64>>, Vec<u32>, Vec<u32>) {
        let states = (0..r.store.len() as u32).map(|i| r.store.get(i)).collect();
        (states, r.layers.clone(), r.goals.clone())
    }

    /// The second thread changes nothing: the same states under the same ids, the same
    /// layers and goal states, whole or paused and resumed in the middle of a layer.
    #[test]
    fn two_threads_store_what_one_stores() {
        let task = switches();
        let budget = Budget::states(usize::MAX, None);
        let mut one = BreadthFirst::new(&task, false);
        let step = one.run_with(&task, budget, &mut |_| true, usize::MAX, None);
        assert_eq!(step, Ok(Step::Done));
        assert_eq!(one.len(), 1 << 17);
        assert_eq!(one.goals.len(), 1 << 14);
        let mut two = BreadthFirst::new(&task, false);
        let step = two.run_with(&task, budget, &mut |_| true, usize::MAX, Some(usize::MAX));
        assert_eq!(step, Ok(Step::Done));
        assert_eq!(contents(&two), contents(&one));
        let mut paused = BreadthFirst::new(&task, false);
        let step = paused.run_with(&task, budget, &mut |_| true, 70_001, Some(usize::MAX));
        assert_eq!(step, Ok(Step::Paused));
        let step = paused.run_with(&task, budget, &mut |_| true, usize::MAX, Some(usize::MAX));
        assert_eq!(step, Ok(Step::Done));
        assert_eq!(contents(&paused), contents(&one));
        // Stopped at the 100th goal state, as one thread stops.
        let stop_at = |r: &mut BreadthFirst, threads: Option<usize>| {
            let mut seen = 0;
            let step = r.run_with(
                &task,
                budget,
                &mut |_| {
                    seen += 1;
                    seen < 100 + 8_000
                },
                usize::MAX,
                threads,
            );
            (step, r.len(), r.goals.clone())
        };
        let (a, b) = (
            stop_at(&mut BreadthFirst::new(&task, false), None),
            stop_at(&mut BreadthFirst::new(&task, false), Some(usize::MAX)),
        );
        assert_eq!(a.0, Ok(Step::Stopped));
        assert_eq!(a, b);
    }
}
