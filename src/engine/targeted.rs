//! Final states by a goal-directed search, for goals that pin their final states down.
//!
//! A breadth-first search stores every reachable state to find the few that satisfy the
//! goal. Many goals leave only a handful of states that can satisfy them: the paper's goals
//! name every block's place, every package's and every vehicle's location, and with the
//! task's invariants (mutex groups, h² mutexes, and covers: sets of which every reachable
//! state holds at least one atom) one state is left. Those states are the goal's *completions*; the final states
//! are the completions that are reachable. A greedy best-first search guided by h^add
//! reaches them after a few hundred states where breadth-first search stores hundreds of
//! thousands.
//!
//! The answer is exact, not a guess: the search stops early only once it has reached every
//! completion, and otherwise runs until nothing is left to expand (states whose goal the
//! delete relaxation refutes are stored but not expanded: no goal state lies beyond them).
//! Either way the goal states it stored are every reachable goal state. A search that passes
//! its state cap gives up, and the caller falls back to breadth-first search.
//!
//! Shortest plans to the final states are searched for when a plan is first asked for
//! ([`shortest_plans`]).

use super::bits;
use super::reach::{BreadthFirst, Budget, Interrupt, StateStore, heap_growth};
use super::task::{StateTask, covers};
use crate::ground::FluentTable;
use crate::plan::astar::astar_until;
use crate::plan::heuristic::Heuristic;
use crate::plan::heuristic::{INF, Relaxed};
use std::cmp::Reverse;
use std::collections::{BTreeSet, BinaryHeap, HashMap};

/// The most completions a goal may have for the targeted search to be tried.
pub const MAX_COMPLETIONS: usize = 64;

/// States A* may store on its way to a final state before breadth-first search takes over.
const ASTAR_MAX_STATES: usize = 20_000;

/// Branches the enumeration of completions may take before it gives up: this many at
/// least, and [`BRANCHES_PER_COMPLETION`] per completion its cap allows.
const MIN_BRANCHES: usize = 10_000;

/// Branches the enumeration of completions may take per completion its cap allows. On the
/// design tasks of the generated logistics 4-0 pair (seed 1), exits with 224 to 21,168
/// completions took 3.5 to 11.4 branches per completion; with 10,000 branches in all, the
/// enumeration gave up from the exits of 2,352 completions on (10,935 branches; traced
/// 2026-12-25).
const BRANCHES_PER_COMPLETION: usize = 16;

/// Sets of state variables of which no reachable state holds two atoms (mutex groups), or
/// of which every reachable state holds at least one (covers), or both.
pub struct Invariants {
    sets: Vec<Invariant>,
    /// Per variable, the variables no reachable state holds together with it (h^2); an
    /// atom h^2 finds unreachable is false everywhere (`unreachable`).
    mutex: Vec<Vec<u64>>,
    unreachable: Vec<u64>,
    /// The actions h^2 does not rule out.
    live: Vec<bool>,
    words: usize,
    num_vars: usize,
}

struct Invariant {
    mask: Vec<u64>,
    /// No reachable state holds more of its atoms than this.
    at_most: Option<u32>,
    at_least_one: bool,
}

/// Steps a cover may grow by while it is looked for, candidates checked per atom, and actions
/// tested in all: bounds on the search's work.
const MAX_COVER_STEPS: usize = 4;
const MAX_COVER_CANDIDATES: usize = 5_000;
const MAX_COVER_ACTION_TESTS: usize = 4_000_000;

/// How many undecided atoms a goal may leave for covers to be looked for.
const MAX_COVER_SEEDS: usize = 256;

fn meets(a: &[u64], b: &[u64]) -> bool {
    a.iter().zip(b).any(|(x, y)| x & y != 0)
}

fn held(state: &[u64], mask: &[u64]) -> u32 {
    state
        .iter()
        .zip(mask)
        .map(|(x, m)| (x & m).count_ones())
        .sum()
}

impl Invariants {
    /// `groups` (over the task's variables) must be balanced for its actions, as
    /// [`crate::ground::mutex`]'s are: an action that adds one of a group's atoms requires one
    /// that it deletes (or the one it adds), so no action raises how many of them hold. So no
    /// reachable state holds more of a group's atoms than the initial state does, or than
    /// one where it holds none: a group the initial state holds two of (a design can make
    /// one) still bounds the states. A set is a cover when the initial state holds one of its
    /// atoms and every action that deletes one surely adds one or requires one it keeps.
    /// `None` for tasks with conditional effects or derived predicates, which these
    /// invariants do not look into, and for tasks too large for h^2.
    pub fn new(task: &StateTask, num_vars: usize, groups: &[Vec<u32>]) -> Option<Invariants> {
        if !task.axioms.is_empty() || task.actions.iter().any(|a| !a.cond.is_empty()) {
            return None;
        }
        let words = task.words;
        let h2 = H2::new(task, num_vars)?;
        let sets = groups
            .iter()
            .map(|g| {
                let mask = bits::from_indices(words, g.iter().map(|&v| v as usize));
                let at_least_one = is_cover(task, &h2.live, &mask);
                let at_most = Some(held(&task.init, &mask).max(1));
                Invariant {
                    mask,
                    at_most,
                    at_least_one,
                }
            })
            .collect();
        Some(Invariants {
            sets,
            mutex: h2.mutex,
            unreachable: h2.unreachable,
            live: h2.live,
            words,
            num_vars,
        })
    }

    /// Looks for a cover holding each atom the goal leaves undecided (after what the other
    /// invariants imply), as Fast Downward's invariant synthesis grows a candidate: from the
    /// atom, add what the first action that breaks the candidate adds, an atom or a family of
    /// atoms ([`Families`]), up to [`MAX_COVER_STEPS`] times.
    pub fn add_covers(&mut self, task: &StateTask, table: &FluentTable) {
        self.add_covers_keyed(task, &atom_keys(table));
    }

    /// [`Invariants::add_covers`] for a task with no atom table of its own: `keys` gives
    /// each variable's predicate and arguments ([`atom_keys`]).
    pub fn add_covers_keyed(&mut self, task: &StateTask, keys: &[AtomKey]) {
        let mut seeds = BTreeSet::new();
        for (pos, neg) in &task.goal {
            let (mut t, mut f) = (pos.clone(), neg.clone());
            if !self.propagate(&mut t, &mut f) {
                continue;
            }
            let decided: Vec<u64> = t.iter().zip(&f).map(|(x, y)| x | y).collect();
            seeds.extend((0..self.num_vars).filter(|&v| !bits::get(&decided, v)));
            if seeds.len() > MAX_COVER_SEEDS {
                return;
            }
        }
        if seeds.is_empty() {
            return;
        }
        let families = Families::new(keys, self.words);
        let mut found: BTreeSet<Vec<u64>> = BTreeSet::new();
        let mut tests = MAX_COVER_ACTION_TESTS;
        let live_actions = self.live.iter().filter(|&&l| l).count().max(1);
        for v in seeds {
            let start = bits::from_indices(self.words, [v]);
            // Each candidate tests at most every live action.
            let mut work = MAX_COVER_CANDIDATES.min(tests / live_actions);
            if work == 0 {
                break;
            }
            tests -= work * live_actions;
            let mut best = None;
            let grow = Grow {
                task,
                live: &self.live,
                families: &families,
            };
            grow.cover(start, MAX_COVER_STEPS, &mut work, &mut best);
            tests += work * live_actions;
            found.extend(best);
        }
        self.sets.extend(found.into_iter().map(|mask| Invariant {
            mask,
            at_most: None,
            at_least_one: true,
        }));
    }

    /// Every state over the variables that satisfies one of `task`'s goal disjuncts and
    /// breaks no invariant, or `None` if there are more than `cap` (or too many to tell: past
    /// [`MIN_BRANCHES`] and [`BRANCHES_PER_COMPLETION`] times `cap` branches). Every 4,096
    /// branches `budget`'s cancel flag and memory limit are checked: with a cap of 262,144
    /// (a closure's exits, [`crate::plan::decoupled`]) the enumeration may take millions of
    /// branches and hold tens of megabytes of completions.
    pub fn completions(
        &self,
        task: &StateTask,
        cap: usize,
        budget: &Budget,
    ) -> Result<Option<Vec<Vec<u64>>>, Interrupt> {
        let mut found = BTreeSet::new();
        let mut branches = 0usize;
        let max_branches = MIN_BRANCHES.max(BRANCHES_PER_COMPLETION.saturating_mul(cap));
        for (pos, neg) in &task.goal {
            let mut stack = vec![(pos.clone(), neg.clone())];
            while let Some((mut t, mut f)) = stack.pop() {
                branches += 1;
                if branches > max_branches {
                    return Ok(None);
                }
                budget.checkpoint(branches, 0)?;
                if !self.propagate(&mut t, &mut f) {
                    continue;
                }
                match self.branch(&t, &f) {
                    Branch::Done => {
                        found.insert(t);
                        if found.len() > cap {
                            return Ok(None);
                        }
                    }
                    Branch::OneOf(vars) => {
                        for v in vars {
                            let mut t2 = t.clone();
                            bits::set(&mut t2, v);
                            stack.push((t2, f.clone()));
                        }
                    }
                    Branch::Either(v) => {
                        let mut t2 = t.clone();
                        bits::set(&mut t2, v);
                        stack.push((t2, f.clone()));
                        bits::set(&mut f, v);
                        stack.push((t, f));
                    }
                }
            }
        }
        Ok(Some(found.into_iter().collect()))
    }

    /// The variables no reachable state holds together with `v` (h^2), where known.
    pub fn mutex_with(&self, v: usize) -> Option<&[u64]> {
        self.mutex.get(v).map(Vec::as_slice)
    }

    /// Whether h^2 leaves the task's action `i` applicable in some reachable state.
    pub fn live(&self, i: usize) -> bool {
        self.live.get(i).copied().unwrap_or(true)
    }

    /// Whether every reachable state holds an atom of `mask` or of `f` (false atoms, as in
    /// a final state): some cover lies within them.
    pub fn covered_by(&self, mask: &[u64], f: &[u64]) -> bool {
        self.sets.iter().any(|s| {
            s.at_least_one
                && (0..self.words).all(|k| s.mask[k] & !(mask[k] | f[k]) == 0)
                && meets(&s.mask, mask)
        })
    }

    /// Draws what the invariants imply from the true atoms `t` and false atoms `f`; `false`
    /// if they contradict each other or an invariant.
    pub fn propagate(&self, t: &mut [u64], f: &mut [u64]) -> bool {
        for (x, u) in f.iter_mut().zip(&self.unreachable) {
            *x |= u;
        }
        loop {
            let mut changed = false;
            for v in bits::ones(t) {
                if let Some(m) = self.mutex.get(v) {
                    for (x, y) in f.iter_mut().zip(m) {
                        if *y & !*x != 0 {
                            *x |= y;
                            changed = true;
                        }
                    }
                }
            }
            for s in &self.sets {
                let n = held(t, &s.mask);
                if s.at_most.is_some_and(|m| n > m) {
                    return false;
                }
                if s.at_most == Some(n) {
                    for k in 0..self.words {
                        let open = s.mask[k] & !t[k] & !f[k];
                        if open != 0 {
                            f[k] |= open;
                            changed = true;
                        }
                    }
                }
                if s.at_least_one && n == 0 {
                    let open: Vec<u64> = (0..self.words).map(|k| s.mask[k] & !f[k]).collect();
                    match bits::count(&open) {
                        0 => return false,
                        1 => {
                            for k in 0..self.words {
                                t[k] |= open[k];
                            }
                            changed = true;
                        }
                        _ => {}
                    }
                }
            }
            if meets(t, f) {
                return false;
            }
            if !changed {
                return true;
            }
        }
    }

    /// What to decide next: a cover with no true atom yet, else an undecided variable.
    fn branch(&self, t: &[u64], f: &[u64]) -> Branch {
        for s in &self.sets {
            if s.at_least_one && !meets(t, &s.mask) {
                let open: Vec<u64> = (0..self.words).map(|k| s.mask[k] & !f[k]).collect();
                return Branch::OneOf(bits::ones(&open).collect());
            }
        }
        let decided: Vec<u64> = t.iter().zip(f).map(|(x, y)| x | y).collect();
        match (0..self.num_vars).find(|&v| !bits::get(&decided, v)) {
            Some(v) => Branch::Either(v),
            None => Branch::Done,
        }
    }
}

/// The first action that can take every atom of `mask` away: it deletes one, adds none, and
/// requires none that it keeps.
fn breaker<'a>(
    task: &'a StateTask,
    live: &[bool],
    mask: &[u64],
) -> Option<&'a super::task::MaskAction> {
    task.actions
        .iter()
        .zip(live)
        .filter(|(_, l)| **l)
        .map(|(a, _)| a)
        .find(|a| {
            let (mut deletes, mut adds, mut keeps) = (false, false, false);
            for (k, m) in mask.iter().enumerate() {
                deletes |= a.del[k] & m != 0;
                adds |= a.add[k] & m != 0;
                keeps |= a.pre_pos[k] & !a.del[k] & m != 0;
            }
            deletes && !adds && !keeps
        })
}

/// Whether every reachable state holds an atom of `mask`: the initial state does, and no
/// action breaks it ([`breaker`]).
fn is_cover(task: &StateTask, live: &[bool], mask: &[u64]) -> bool {
    held(&task.init, mask) > 0 && breaker(task, live, mask).is_none()
}

/// The search for covers.
struct Grow<'a> {
    task: &'a StateTask,
    live: &'a [bool],
    families: &'a Families,
}

impl Grow<'_> {
    /// The smallest cover holding `mask`'s atoms that `steps` growth steps find: each step
    /// adds, for one atom the first action that breaks the candidate adds, the atom alone or
    /// one of its families. `work` counts the candidates checked; at 0 the search stops.
    fn cover(&self, mask: Vec<u64>, steps: usize, work: &mut usize, best: &mut Option<Vec<u64>>) {
        let size = bits::count(&mask);
        if *work == 0 || best.as_ref().is_some_and(|b| bits::count(b) <= size) {
            return;
        }
        *work -= 1;
        let Some(a) = breaker(self.task, self.live, &mask) else {
            if held(&self.task.init, &mask) > 0 {
                *best = Some(mask);
            }
            return;
        };
        if steps == 0 {
            return;
        }
        for q in bits::ones(&a.add) {
            let alone = bits::from_indices(self.families.words, [q]);
            for grow in std::iter::once(&alone).chain(self.families.of(q)) {
                let bigger: Vec<u64> = mask.iter().zip(grow).map(|(m, g)| m | g).collect();
                self.cover(bigger, steps - 1, work, best);
            }
        }
    }
}

/// The pairs of atoms no reachable state holds together, by h^2 (Haslum and Geffner 2000):
/// the fixpoint of the atoms and pairs an action can make true from reachable pairs.
struct H2 {
    mutex: Vec<Vec<u64>>,
    unreachable: Vec<u64>,
    live: Vec<bool>,
}

/// The most `variables² × actions` h^2 is computed for (a bound on its time).
const MAX_H2_WORK: usize = 10_000_000;

impl H2 {
    fn new(task: &StateTask, num_vars: usize) -> Option<H2> {
        let w = task.words;
        if num_vars * num_vars / 64 * task.actions.len().max(1) > MAX_H2_WORK {
            return None;
        }
        let mut single = task.init.clone();
        // `pair[x]`: the atoms reachable together with x (x itself once x is reachable).
        let mut pair: Vec<Vec<u64>> = (0..num_vars)
            .map(|x| {
                if bits::get(&task.init, x) {
                    task.init.clone()
                } else {
                    vec![0; w]
                }
            })
            .collect();
        let mut live = vec![false; task.actions.len()];
        loop {
            let mut changed = false;
            for (i, a) in task.actions.iter().enumerate() {
                if !covers(&single, &a.pre_pos)
                    || !bits::ones(&a.pre_pos).all(|p| covers(&pair[p], &a.pre_pos))
                {
                    continue;
                }
                live[i] = true;
                let adds: Vec<usize> = bits::ones(&a.add).collect();
                for &p in &adds {
                    if !bits::get(&single, p) {
                        bits::set(&mut single, p);
                        changed = true;
                    }
                    for &q in &adds {
                        if !bits::get(&pair[p], q) {
                            bits::set(&mut pair[p], q);
                            changed = true;
                        }
                    }
                }
                // An atom the action keeps, reachable with its whole precondition, is
                // reachable with each atom it adds.
                for x in 0..num_vars {
                    if !bits::get(&single, x)
                        || bits::get(&a.del, x)
                        || bits::get(&a.add, x)
                        || !covers(&pair[x], &a.pre_pos)
                    {
                        continue;
                    }
                    for &p in &adds {
                        if !bits::get(&pair[x], p) {
                            bits::set(&mut pair[x], p);
                            bits::set(&mut pair[p], x);
                            changed = true;
                        }
                    }
                }
            }
            if !changed {
                break;
            }
        }
        let vars = bits::from_indices(w, 0..num_vars);
        let mutex = pair
            .iter()
            .map(|row| {
                row.iter()
                    .zip(&vars)
                    .zip(&single)
                    .map(|((r, v), s)| !r & v & s)
                    .collect()
            })
            .collect();
        let unreachable = vars.iter().zip(&single).map(|(v, s)| v & !s).collect();
        Some(H2 {
            mutex,
            unreachable,
            live,
        })
    }
}

/// Whether some action h² does not rule out can lead to the full state `c` from another
/// state ([`super::task::MaskAction::may_lead_to`]). A completion with none, other than the
/// initial state, is unreachable.
fn has_predecessor(task: &StateTask, live: &[bool], c: &[u64]) -> bool {
    task.actions
        .iter()
        .zip(live)
        .any(|(a, &l)| l && a.may_lead_to(c))
}

/// Per state variable, its atom's families: for each argument, the variables whose atoms
/// have the same predicate and the same other arguments (`(on ?x d)` for `(on a d)`).
struct Families {
    words: usize,
    of_var: Vec<Vec<usize>>,
    masks: Vec<Vec<u64>>,
}

/// A variable's atom as [`Families`] reads it: its predicate and its arguments.
pub type AtomKey = (u32, Vec<u32>);

/// Each state variable's [`AtomKey`], in variable order.
pub fn atom_keys(table: &FluentTable) -> Vec<AtomKey> {
    table
        .atom_of_var
        .iter()
        .map(|&atom| {
            let ga = &table.atoms[atom as usize];
            (ga.predicate, ga.args.clone())
        })
        .collect()
}

impl Families {
    fn new(keys: &[AtomKey], words: usize) -> Families {
        let mut index: HashMap<(u32, usize, Vec<u32>), usize> = HashMap::new();
        let mut members: Vec<Vec<usize>> = Vec::new();
        let mut of_var = vec![Vec::new(); keys.len()];
        for (v, (predicate, args)) in keys.iter().enumerate() {
            for c in 0..args.len() {
                let mut rest = args.clone();
                rest.remove(c);
                let next = members.len();
                let id = *index.entry((*predicate, c, rest)).or_insert(next);
                if id == next {
                    members.push(Vec::new());
                }
                members[id].push(v);
                of_var[v].push(id);
            }
        }
        let masks = members
            .into_iter()
            .map(|m| bits::from_indices(words, m))
            .collect();
        Families {
            words,
            of_var,
            masks,
        }
    }

    fn of(&self, v: usize) -> impl Iterator<Item = &Vec<u64>> {
        self.of_var[v].iter().map(|&i| &self.masks[i])
    }
}

enum Branch {
    Done,
    OneOf(Vec<usize>),
    Either(usize),
}

/// The goal's completions that some action can lead to: every reachable goal state is one of
/// them. `None` with too many completions. (Tasks with derived predicates or conditional
/// effects have no [`Invariants`].)
pub fn targets(
    task: &StateTask,
    table: &FluentTable,
    invariants: &mut Invariants,
) -> Option<Vec<Vec<u64>>> {
    // At most [`MAX_COMPLETIONS`]: [`MIN_BRANCHES`] branches, too few to need a budget.
    let unlimited = Budget::states(usize::MAX, None);
    targets_keyed(
        task,
        &atom_keys(table),
        invariants,
        MAX_COMPLETIONS,
        &unlimited,
    )
    .ok()
    .flatten()
}

/// [`targets`] for a task with no atom table of its own ([`Invariants::add_covers_keyed`]),
/// with up to `max_completions`, within `budget` ([`Invariants::completions`]).
pub fn targets_keyed(
    task: &StateTask,
    keys: &[AtomKey],
    invariants: &mut Invariants,
    max_completions: usize,
    budget: &Budget,
) -> Result<Option<Vec<Vec<u64>>>, Interrupt> {
    invariants.add_covers_keyed(task, keys);
    let Some(all) = invariants.completions(task, max_completions, budget)? else {
        return Ok(None);
    };
    Ok(Some(
        all.into_iter()
            .filter(|c| *c == task.init || has_predecessor(task, &invariants.live, c))
            .collect(),
    ))
}

/// What a targeted search stored: the goal states among them are every reachable goal state.
pub struct Targeted {
    pub store: StateStore,
    /// Ids of the goal states stored, in the order found.
    pub goals: Vec<u32>,
}

/// How a targeted search ended.
pub enum Outcome {
    /// Every reachable goal state is among the states stored.
    Found(Targeted),
    /// `keep_going` said stop at a goal state.
    Stopped,
    /// Past its cap on states.
    GaveUp,
}

/// How [`greedy`] ended.
pub enum GreedyEnd {
    /// `visit` said stop.
    Stopped,
    /// More than its cap on states stored.
    Capped,
    /// Nothing left to expand.
    Exhausted,
}

/// Greedy best-first search from `task`'s initial state, guided by `guide` (`INF`: not
/// expanded). Eager: a state is evaluated when first stored; ties go to the older state. Each
/// new state but the initial one is shown to `visit` with its id when stored, and the search
/// stops when that returns false, or past `max_states` states.
pub fn greedy(
    task: &StateTask,
    budget: Budget,
    max_states: usize,
    guide: &mut dyn FnMut(&[u64]) -> u64,
    visit: &mut dyn FnMut(u32, &[u64]) -> bool,
) -> Result<(StateStore, GreedyEnd), Interrupt> {
    let mut store = StateStore::new(task.codec.clone());
    store.insert(&task.init);
    let mut open: BinaryHeap<(Reverse<u64>, Reverse<u32>)> = BinaryHeap::new();
    let h0 = guide(&task.init);
    if h0 != INF {
        open.push((Reverse(h0), Reverse(0)));
    }
    let (mut cur, mut next) = (vec![0u64; task.words], vec![0u64; task.words]);
    let mut applicable = Vec::new();
    let mut expanded = 0usize;
    while let Some((_, Reverse(id))) = open.pop() {
        budget.checkpoint(expanded, store.len())?;
        expanded += 1;
        store.get_into(id, &mut cur);
        task.applicable_actions(&cur, &mut applicable);
        for &ai in &applicable {
            task.successor(&task.actions[ai as usize], &cur, &mut next);
            let growth = store.growth_bytes() + heap_growth(&open);
            if growth > 0 {
                budget.reserve(growth, store.len())?;
            }
            let (nid, new) = store.insert(&next);
            if !new {
                continue;
            }
            if !visit(nid, &next) {
                return Ok((store, GreedyEnd::Stopped));
            }
            if store.len() > max_states {
                return Ok((store, GreedyEnd::Capped));
            }
            let h = guide(&next);
            if h != INF {
                open.push((Reverse(h), Reverse(nid)));
            }
        }
    }
    Ok((store, GreedyEnd::Exhausted))
}

/// Greedy best-first search with h^add from `task`'s initial state until it has stored
/// `targets` goal states (every completion of the goal, [`targets`]; `None`: never) or has
/// nothing left to expand; [`Outcome::GaveUp`] if it stores more than `max_states` states
/// first, or, with `stall` set and fewer than half the targets found, more than twice the
/// states it had stored when it stored its latest goal state plus `stall`: it has stopped
/// finding goal states, so the completions it has not found are most likely unreachable,
/// and the caller's breadth-first search settles that more cheaply. (Goal states come in
/// bursts: in one of `main`'s closures on the generated logistics 6-9 pair, the 1,152nd of
/// 1,232 came at 5,485 states stored, the 1,216th at 14,044; in one on depot p02, where the
/// invariants leave 15,228 completions and the model reaches 990, the 512th came at 24,149
/// and the 576th at 246,765.) Each goal state is shown to `keep_going` when stored; when
/// that returns false the search stops.
pub fn search(
    task: &StateTask,
    targets: Option<usize>,
    max_states: usize,
    stall: Option<usize>,
    budget: Budget,
    keep_going: &mut dyn FnMut(&[u64]) -> bool,
) -> Result<Outcome, Interrupt> {
    let mut goals: Vec<u32> = Vec::new();
    if task.is_goal(&task.init) {
        if !keep_going(&task.init) {
            return Ok(Outcome::Stopped);
        }
        goals.push(0);
    }
    if Some(goals.len()) == targets {
        let mut store = StateStore::new(task.codec.clone());
        store.insert(&task.init);
        return Ok(Outcome::Found(Targeted { store, goals }));
    }
    let mut relaxed = Relaxed::within_budget(task, &budget, 1, false)?;
    let mut stopped = false;
    let mut stalled = false;
    let (store, end) = greedy(
        task,
        budget,
        max_states,
        &mut |s| relaxed.hadd_steps(s),
        &mut |id, s| {
            if !task.is_goal(s) {
                if let Some(slack) = stall
                    && targets.is_some_and(|n| 2 * goals.len() < n)
                    && id as usize > 2 * goals.last().map_or(0, |&g| g as usize) + slack
                {
                    stalled = true;
                    return false;
                }
                return true;
            }
            if !keep_going(s) {
                stopped = true;
                return false;
            }
            goals.push(id);
            Some(goals.len()) != targets
        },
    )?;
    Ok(match end {
        GreedyEnd::Stopped if stopped => Outcome::Stopped,
        GreedyEnd::Stopped if stalled => Outcome::GaveUp,
        GreedyEnd::Capped => Outcome::GaveUp,
        _ => Outcome::Found(Targeted { store, goals }),
    })
}

/// Ground action indices of a shortest plan (fewest actions) from `task`'s initial state to
/// each of `targets` (reachable goal states over the variables). One target: A* with LM-cut
/// on a copy of the task whose goal is the target and whose actions cost 1 each (LM-cut is
/// admissible, so the plan is as short as breadth-first search's), up to
/// [`ASTAR_MAX_STATES`] states. Several, or past that: one breadth-first search until it
/// has expanded every target, whose expansions are much cheaper.
pub fn shortest_plans(
    task: &StateTask,
    targets: &[Vec<u64>],
    budget: Budget,
) -> Result<Vec<Vec<u32>>, Interrupt> {
    if let [target] = targets
        && let Some(plan) = astar_plan(task, target, budget, ASTAR_MAX_STATES)?
    {
        return Ok(vec![plan]);
    }
    let mut left: BTreeSet<&[u64]> = targets.iter().map(Vec::as_slice).collect();
    let mut bfs = BreadthFirst::new(task, false);
    bfs.run(
        task,
        budget,
        &mut |s| {
            left.remove(s);
            !left.is_empty()
        },
        usize::MAX,
    )?;
    let reach = bfs.finish();
    Ok(targets
        .iter()
        .map(|t| match reach.store.find(t) {
            Some(id) => reach.path_to(task, id),
            // Cannot happen for a state a search from the same initial state stored.
            None => Vec::new(),
        })
        .collect())
}

/// A* with LM-cut to `target` with unit costs; `None` past `cap` states.
pub fn astar_plan(
    task: &StateTask,
    target: &[u64],
    budget: Budget,
    cap: usize,
) -> Result<Option<Vec<u32>>, Interrupt> {
    let mut to_target = task.clone();
    // Bits past the variables are 0 in every state, so "not set" holds for them.
    to_target.goal = vec![(target.to_vec(), target.iter().map(|x| !x).collect())];
    Ok(astar_plan_until(&to_target, budget, cap, &|s| s == target)?.map(|(_, plan)| plan))
}

/// A state and a shortest plan (ground action indices) from the initial state to it.
pub type Planned = (Vec<u64>, Vec<u32>);

/// A* with LM-cut (of `task`'s goal) and unit costs, to the first state expanded that is
/// `wanted` (each wanted state satisfies the goal): that state and a shortest plan to it;
/// `None` past `cap` states, or where no wanted state is reachable.
pub fn astar_plan_until(
    task: &StateTask,
    budget: Budget,
    cap: usize,
    wanted: &dyn Fn(&[u64]) -> bool,
) -> Result<Option<Planned>, Interrupt> {
    let mut unit = task.clone();
    for a in &mut unit.actions {
        a.cost = 1;
    }
    let capped = Budget {
        max_states: budget.max_states.min(cap),
        ..budget
    };
    let found = match astar_until(&unit, capped, Heuristic::Lmcut, wanted) {
        Err(Interrupt::StateLimit(_)) => return Ok(None),
        r => r?,
    };
    let Some((end, _)) = found.goal else {
        return Ok(None);
    };
    let mut plan = Vec::new();
    let mut id = end;
    while id != 0 {
        let (p, a) = found.parent[id as usize];
        plan.push(a);
        id = p;
    }
    plan.reverse();
    let mut state = vec![0u64; task.words];
    found.store.get_into(end, &mut state);
    Ok(Some((state, plan)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diag::Source;
    use std::path::Path;

    fn task(domain: &str, problem: &str) -> (crate::ground::Grounding, StateTask) {
        let d = crate::pddl::parse_domain(&Source::new(Path::new("d.pddl"), domain));
        let p = crate::pddl::parse_problem(&Source::new(Path::new("p.pddl"), problem));
        let g =
            crate::plan::ground_task(&d.expect("domain"), &p.expect("problem")).expect("grounds");
        let model = g.model(crate::ground::Side::Robot);
        let t = StateTask::new(&g.table, model, &model.init);
        (g, t)
    }

    fn targets_of(domain: &str, problem: &str) -> Vec<Vec<u64>> {
        let (g, t) = task(domain, problem);
        let groups = crate::ground::mutex::MutexGroups::find(&g.table, &g.models);
        let init = &g.model(crate::ground::Side::Robot).init;
        let vars = groups.vars_holding_in(&g.table, init);
        let mut inv = Invariants::new(&t, g.table.num_vars(), &vars).expect("small");
        targets(&t, &g.table, &mut inv).expect("few completions")
    }

    /// A group the initial state holds two atoms of (a design can make such a state) bounds
    /// the states by two, not one: the goal's completions are the package at l3 alone or
    /// with one other place, and they are exactly the goal states breadth-first search
    /// reaches (with the group taken as at most one, only the first would be a target).
    #[test]
    fn a_group_held_twice_bounds_the_completions_by_two() {
        let domain = "(define (domain mv) (:predicates (at ?p ?l) (pkg ?p) (loc ?l))
            (:action move :parameters (?p ?a ?b)
             :precondition (and (pkg ?p) (loc ?b) (at ?p ?a))
             :effect (and (not (at ?p ?a)) (at ?p ?b))))";
        let problem = "(define (problem p) (:domain mv) (:objects pk l1 l2 l3)
            (:init (pkg pk) (loc l1) (loc l2) (loc l3) (at pk l1) (at pk l2))
            (:goal (at pk l3)))";
        let (g, t) = task(domain, problem);
        let groups = crate::ground::mutex::MutexGroups::find(&g.table, &g.models);
        let vars = groups.vars(&g.table);
        assert!(
            vars.iter().any(|v| v.len() >= 3),
            "the package's places form a group: {vars:?}"
        );
        let mut inv = Invariants::new(&t, g.table.num_vars(), &vars).expect("small");
        let got: BTreeSet<Vec<u64>> = targets(&t, &g.table, &mut inv)
            .expect("few completions")
            .into_iter()
            .collect();
        let mut seen: BTreeSet<Vec<u64>> = BTreeSet::from([t.init.clone()]);
        let mut queue = vec![t.init.clone()];
        let (mut applicable, mut next) = (Vec::new(), vec![0u64; t.words]);
        while let Some(s) = queue.pop() {
            t.applicable_actions(&s, &mut applicable);
            for &a in &applicable {
                t.successor(&t.actions[a as usize], &s, &mut next);
                if seen.insert(next.clone()) {
                    queue.push(next.clone());
                }
            }
        }
        let goals: BTreeSet<Vec<u64>> = seen.into_iter().filter(|s| t.is_goal(s)).collect();
        assert_eq!(goals.len(), 3);
        assert_eq!(got, goals);
    }

    /// A set no action empties is no cover unless the initial state holds one of its atoms:
    /// `(lit)` is never deleted but starts false, so both `(done)` states stay targets.
    #[test]
    fn a_set_the_initial_state_does_not_hold_is_no_cover() {
        let domain = "(define (domain lamp) (:predicates (lit) (done) (ready))
            (:action light :precondition (ready) :effect (lit))
            (:action finish :precondition (ready) :effect (done)))";
        let problem = "(define (problem p) (:domain lamp) (:init (ready)) (:goal (done)))";
        assert_eq!(targets_of(domain, problem).len(), 2);
    }

    /// A Blocksworld goal that names every block's place leaves one target: covers put
    /// something on or above each block, h² keeps `(clear b)` from `(on a b)`, and the state
    /// where the blocks form a cycle has no predecessor.
    #[test]
    fn a_tower_goal_leaves_one_target() {
        let domain = include_str!("../../tests/data/blocksworld.pddl");
        let problem = "(define (problem p) (:domain bw) (:objects a b c)
            (:init (ontable a) (ontable b) (ontable c) (clear a) (clear b) (clear c) (handempty))
            (:goal (and (on a b) (on b c))))";
        assert_eq!(targets_of(domain, problem).len(), 1);
    }

    /// A walk back and forth along a line of 301 places from its first, where `goal` holds.
    fn line(goal: &str) -> StateTask {
        let domain = "(define (domain line) (:predicates (at ?p) (next ?a ?b) (ok))
            (:action step :parameters (?a ?b) :precondition (and (next ?a ?b) (at ?a))
             :effect (and (not (at ?a)) (at ?b))))";
        let places: Vec<String> = (0..=300).map(|i| format!("p{i}")).collect();
        let next: String = (0..300)
            .map(|i| format!("(next p{i} p{}) (next p{} p{i})", i + 1, i + 1))
            .collect();
        let problem = format!(
            "(define (problem l) (:domain line) (:objects {}) (:init (ok) (at p0) {next})
             (:goal {goal}))",
            places.join(" ")
        );
        task(domain, &problem).1
    }

    /// The stall rule: a search told of three targets that finds one at once and then none
    /// gives up after twice its states at that goal plus the slack, where without the rule,
    /// or with half its targets found, it walks the whole line; one that keeps finding goal
    /// states is never stopped by it.
    #[test]
    fn a_search_that_stops_finding_goal_states_gives_up() {
        let budget = Budget::states(usize::MAX, None);
        let lone = line("(at p0)");
        let mut seen = 0;
        let outcome = search(&lone, Some(3), 1_000, Some(10), budget, &mut |_| {
            seen += 1;
            true
        });
        assert!(matches!(outcome, Ok(Outcome::GaveUp)));
        assert_eq!(seen, 1);
        for (targets, stall) in [(3, None), (2, Some(10))] {
            match search(&lone, Some(targets), 1_000, stall, budget, &mut |_| true) {
                Ok(Outcome::Found(t)) => assert_eq!((t.store.len(), t.goals.len()), (301, 1)),
                _ => panic!("{targets} targets, stall {stall:?}: the walk ends at the line's end"),
            }
        }
        match search(
            &line("(ok)"),
            Some(301),
            1_000,
            Some(10),
            budget,
            &mut |_| true,
        ) {
            Ok(Outcome::Found(t)) => assert_eq!(t.goals.len(), 301),
            _ => panic!("a search finding a goal state at every step is not stalled"),
        }
    }
}
