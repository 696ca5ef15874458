//! Decoupled search (Gnad and Hoffmann's star-topology decoupling) for tasks whose state
//! bits split into a *center* and *leaves* that meet only through it.
//!
//! A leaf action changes one leaf and nothing else, reads only the center and that leaf,
//! and costs 0. Every other action is a center action: it may read any bits and change the
//! center and any leaves, but a conditional effect whose condition reads a leaf reads no
//! other leaf and changes only that one. Then, for a fixed path of
//! center actions, the leaves evolve independently: the global states the path reaches are
//! the center state times, per leaf, the set of leaf states its free leaf actions reach. A
//! *decoupled state* is that center state and one set per leaf; the search runs over
//! decoupled states (A*, or depth first within a bound: [`Goal`]), and a plan's cost is the
//! cost of its center path, because leaf actions are free.
//!
//! The compiled tasks of SPEC §4 have this shape with the robot's and the human's copies as
//! the two leaves (their actions cost 0 under [`crate::compile::Costs::Exact`]), and the
//! phases, the checks and the design as the center. A blind search stores every pair of the
//! two models' states; here each model's states are stored once per design, and the checks
//! split the two sets.
//!
//! A leaf's set keeps only the states that can leave it: where every center action
//! applicable at the center state (and every goal disjunct that holds there) reads the
//! leaf, the states meeting none of their leaf parts lead nowhere and are dropped
//! ([`Split::exits`]), and past [`EXIT_TARGETED_AFTER`] states the closure is searched toward
//! those exits instead of in full ([`exit_closure`]).
//!
//! What is returned is the center plan (design, flips and checks): the leaf actions between
//! them are not reconstructed.

use crate::engine::bits;
use crate::engine::reach::{BreadthFirst, Budget, Interrupt, StateStore, Step};
use crate::engine::targeted::{self, AtomKey, Invariants};
use crate::engine::task::{MaskAction, MaskEffect, StateTask};
use crate::plan::heuristic::{INF, Relaxed};
use hashbrown::HashMap;
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::hash::BuildHasher;
use std::rc::Rc;

/// What a decoupled search found.
#[derive(Clone, Debug)]
pub struct Found {
    /// The optimal cost and the center actions of a cheapest plan (indices into the task's
    /// actions), or `None` where no plan exists.
    pub plan: Option<(u64, Vec<u32>)>,
    /// Decoupled states expanded.
    pub expanded: usize,
    /// Decoupled states stored plus the leaf states of every distinct leaf set.
    pub states: usize,
}

/// One leaf: its bits, and its actions in its own bits, split into their center conditions
/// and the rest ([`Leaf::specialize`]).
#[derive(Clone, Debug)]
struct Leaf {
    mask: Vec<u64>,
    /// The task's bit of each of the leaf's own bits, ascending.
    bits: Vec<u32>,
    /// The same as runs `(task bit, own bit, length)` of consecutive bits, none crossing a
    /// word on either side: a copy is one shift and mask per run (the copies' atoms come in
    /// blocks, one per predicate).
    runs: Vec<(u32, u32, u32)>,
    /// Words of a leaf state in its own bits.
    words: usize,
    /// The center bits some leaf action reads: where they agree, the same actions are
    /// enabled.
    reads: Vec<u64>,
    /// Per action, what it does in the leaf's own bits, for [`Leaf::specialize`].
    own_actions: Vec<OwnAction>,
    /// Per own bit, its atom's predicate and arguments, where the task's atoms are known
    /// ([`Split::with_atom_keys`]): what the targeted search's covers are grown from. Empty
    /// where they are not.
    keys: Vec<AtomKey>,
    /// Mutex groups over the leaf's own bits, balanced for its actions (each holds from a
    /// root that holds at most one of its atoms).
    groups: Vec<Vec<u32>>,
}

/// A leaf action split into its center conditions and what it does in the leaf's own bits
/// (precondition, adds and deletes, `4 × words` words), and the same per conditional effect.
#[derive(Clone, Debug)]
struct OwnAction {
    center: Cond,
    own: Vec<u64>,
    cond: Vec<(Cond, Vec<u64>)>,
}

impl Leaf {
    fn gather(&self, full: &[u64], out: &mut [u64]) {
        out.fill(0);
        for &(src, dst, len) in &self.runs {
            let field = (full[src as usize / 64] >> (src % 64)) & low_bits(len);
            out[dst as usize / 64] |= field << (dst % 64);
        }
    }

    /// Writes the leaf state `own` into `full`, whose leaf bits must be clear.
    fn scatter(&self, own: &[u64], full: &mut [u64]) {
        for &(src, dst, len) in &self.runs {
            let field = (own[dst as usize / 64] >> (dst % 64)) & low_bits(len);
            full[src as usize / 64] |= field << (src % 64);
        }
    }

    /// The leaf part of a condition, in the leaf's own bits.
    fn own(&self, full: &[u64]) -> Vec<u64> {
        let mut out = vec![0u64; self.words];
        self.gather(full, &mut out);
        out
    }

    /// The leaf's own-bit parts of `masks`, one after the other.
    fn own_all(&self, masks: [&[u64]; 4]) -> Vec<u64> {
        masks.iter().flat_map(|m| self.own(m)).collect()
    }

    /// The leaf's actions at `center`, in its own bits: those enabled there, each with the
    /// conditional effects the center lets fire, and their description, which is all a
    /// closure depends on but its roots (the bit and word counts, then per action its
    /// precondition and effects and those of its conditional effects). Two leaves with the
    /// same description have the same closure of the same roots, whatever task they come
    /// from and whatever atoms their bits stand for. The description is empty where no action
    /// is enabled.
    fn specialize(&self, center: &[u64]) -> (Vec<u64>, Vec<MaskAction>) {
        let w = self.words;
        let mask = |m: &[u64], k: usize| m[k * w..(k + 1) * w].to_vec();
        let mut desc = Vec::new();
        let mut actions = Vec::new();
        for a in &self.own_actions {
            if !bits::holds(center, &a.center.0, &a.center.1) {
                continue;
            }
            let fire: Vec<&Vec<u64>> = a
                .cond
                .iter()
                .filter(|((p, n), _)| bits::holds(center, p, n))
                .map(|(_, own)| own)
                .collect();
            desc.extend_from_slice(&a.own);
            desc.push(fire.len() as u64);
            for own in &fire {
                desc.extend_from_slice(own);
            }
            actions.push(MaskAction {
                index: actions.len() as u32,
                cost: 0,
                pre_pos: mask(&a.own, 0),
                pre_neg: mask(&a.own, 1),
                add: mask(&a.own, 2),
                del: mask(&a.own, 3),
                cond: fire
                    .iter()
                    .map(|own| MaskEffect {
                        pos: mask(own, 0),
                        neg: mask(own, 1),
                        add: mask(own, 2),
                        del: mask(own, 3),
                    })
                    .collect(),
            });
        }
        if !desc.is_empty() {
            desc.splice(0..0, [self.bits.len() as u64, w as u64]);
        }
        (desc, actions)
    }
}

/// A leaf's actions at some center state, in the leaf's own bits ([`Leaf::specialize`]),
/// as a task of their own for the engine's breadth-first search: one bit per leaf bit (at
/// least one, so that a leaf whose atoms are all static still has a word per state), and a
/// goal that only a state with none of them holds, so that the search records next to no
/// goal states and the delete relaxation does not refute it.
fn leaf_task(bits: usize, words: usize, actions: Vec<MaskAction>) -> StateTask {
    let goal = vec![(vec![0; words], vec![u64::MAX; words])];
    StateTask::from_actions(bits.max(1), actions, goal)
}

/// The `len` low bits set (`len` ≤ 64).
fn low_bits(len: u32) -> u64 {
    if len >= 64 {
        u64::MAX
    } else {
        (1u64 << len) - 1
    }
}

/// [`Leaf::runs`] of `bits`.
fn runs_of(bits: &[u32]) -> Vec<(u32, u32, u32)> {
    let mut runs: Vec<(u32, u32, u32)> = Vec::new();
    for (k, &b) in bits.iter().enumerate() {
        let k = k as u32;
        match runs.last_mut() {
            Some((src, _, len))
                if *src + *len == b && !b.is_multiple_of(64) && !k.is_multiple_of(64) =>
            {
                *len += 1
            }
            _ => runs.push((b, k, 1)),
        }
    }
    runs
}

/// A condition as positive and negative bit masks.
type Cond = (Vec<u64>, Vec<u64>);

/// A leaf's part in a center action: its precondition there (own bits), and whether the
/// action's effects touch the leaf.
type LeafPart = (Vec<u64>, Vec<u64>, bool);

/// A center action, with its precondition split by part.
#[derive(Clone, Debug)]
struct CenterAction {
    index: u32,
    pre_pos: Vec<u64>,
    pre_neg: Vec<u64>,
    /// Per leaf: its part of the precondition (own bits), and whether the action's effects
    /// touch it. `None`: neither.
    leaf: Vec<Option<LeafPart>>,
}

/// The task split by a factoring.
#[derive(Clone, Debug)]
pub struct Split {
    center: Vec<u64>,
    leaves: Vec<Leaf>,
    actions: Vec<CenterAction>,
    /// Per goal disjunct: its center part and, per leaf, its leaf part (own bits).
    goal: Vec<(Vec<u64>, Vec<u64>, Vec<Cond>)>,
}

fn and(a: &[u64], b: &[u64]) -> Vec<u64> {
    a.iter().zip(b).map(|(x, y)| x & y).collect()
}

fn or_into(a: &mut [u64], b: &[u64]) {
    for (x, y) in a.iter_mut().zip(b) {
        *x |= y;
    }
}

fn meets(a: &[u64], b: &[u64]) -> bool {
    a.iter().zip(b).any(|(x, y)| x & y != 0)
}

fn within(a: &[u64], b: &[u64]) -> bool {
    a.iter().zip(b).all(|(x, y)| x & !y == 0)
}

impl Split {
    /// The same split, told each task variable's predicate and arguments (`keys`, in
    /// variable order) and mutex groups over the task's variables that every action
    /// changing a leaf keeps balanced (`groups`), so that a leaf's closure toward its exits
    /// may be searched for by the targeted search ([`exit_closure`]). A group not inside
    /// one leaf is ignored.
    pub fn with_atom_keys(mut self, keys: &[AtomKey], groups: &[Vec<u32>]) -> Split {
        for leaf in &mut self.leaves {
            let known = leaf.bits.iter().all(|&b| (b as usize) < keys.len());
            leaf.keys = if known {
                leaf.bits
                    .iter()
                    .map(|&b| keys[b as usize].clone())
                    .collect()
            } else {
                Vec::new()
            };
            let own = |v: &u32| leaf.bits.binary_search(v).ok().map(|k| k as u32);
            leaf.groups = groups
                .iter()
                .filter_map(|g| g.iter().map(own).collect::<Option<Vec<u32>>>())
                .filter(|g| g.len() > 1)
                .collect();
        }
        self
    }

    /// The conditions on leaf `j` (own bits) under which its states matter at `center`: the
    /// leaf parts of every center action applicable there, and of every goal disjunct whose
    /// center part holds there. Every successor of a decoupled state at `center` comes from
    /// such an action, which keeps only the leaf states meeting its part, so the states
    /// meeting none of them lead nowhere. `None` where some applicable center action does
    /// not read the leaf, or reads nothing of it (it passes the whole set on), or where
    /// nothing is applicable.
    fn exits(&self, j: usize, center: &[u64]) -> Option<Vec<Cond>> {
        let trivial = |p: &[u64], n: &[u64]| p.iter().chain(n).all(|&x| x == 0);
        let mut out: Vec<Cond> = Vec::new();
        for ca in &self.actions {
            if !bits::holds(center, &ca.pre_pos, &ca.pre_neg) {
                continue;
            }
            let (p, n, _) = ca.leaf[j].as_ref()?;
            if trivial(p, n) {
                return None;
            }
            out.push((p.clone(), n.clone()));
        }
        for (cp, cn, parts) in &self.goal {
            if !bits::holds(center, cp, cn) {
                continue;
            }
            let (p, n) = &parts[j];
            if trivial(p, n) {
                return None;
            }
            out.push((p.clone(), n.clone()));
        }
        out.sort();
        out.dedup();
        (!out.is_empty()).then_some(out)
    }

    /// `task` split into the center and `leaves` (disjoint bit masks over the task's
    /// words); `None` where the task does not have the shape the module's doc describes
    /// (or has derived predicates).
    pub fn new(task: &StateTask, leaves: &[Vec<u64>]) -> Option<Split> {
        if !task.axioms.is_empty() || leaves.is_empty() {
            return None;
        }
        let w = task.words;
        let mut center = vec![u64::MAX; w];
        for m in leaves {
            if m.len() != w || meets(m, &center.iter().map(|x| !x).collect::<Vec<_>>()) {
                return None; // overlapping leaves
            }
            for (c, x) in center.iter_mut().zip(m) {
                *c &= !x;
            }
        }
        let touched = |bits: &[u64]| -> Vec<usize> {
            (0..leaves.len())
                .filter(|&j| meets(bits, &leaves[j]))
                .collect()
        };
        let mut leaf_actions: Vec<Vec<MaskAction>> = vec![Vec::new(); leaves.len()];
        let mut actions = Vec::new();
        for (i, a) in task.actions.iter().enumerate() {
            let mut eff = a.add.clone();
            or_into(&mut eff, &a.del);
            let mut reads = a.pre_pos.clone();
            or_into(&mut reads, &a.pre_neg);
            for c in &a.cond {
                or_into(&mut eff, &c.add);
                or_into(&mut eff, &c.del);
                or_into(&mut reads, &c.pos);
                or_into(&mut reads, &c.neg);
            }
            let changed = touched(&eff);
            if !meets(&eff, &center) {
                match changed[..] {
                    [] => continue, // changes nothing
                    [j] => {
                        let mut allowed = center.clone();
                        or_into(&mut allowed, &leaves[j]);
                        if !within(&reads, &allowed) || a.cost != 0 {
                            return None;
                        }
                        leaf_actions[j].push(a.clone());
                        continue;
                    }
                    _ => {}
                }
            }
            // A conditional effect that reads a leaf may change only that leaf: each leaf
            // state then decides it alone.
            for c in &a.cond {
                let mut ce = c.add.clone();
                or_into(&mut ce, &c.del);
                let mut cc = c.pos.clone();
                or_into(&mut cc, &c.neg);
                match touched(&cc)[..] {
                    [] => {}
                    [j] if within(&ce, &leaves[j]) => {}
                    _ => return None,
                }
            }
            actions.push((i, changed));
        }
        let mut split_leaves: Vec<Leaf> = leaves
            .iter()
            .zip(leaf_actions)
            .map(|(m, acts)| {
                let bits: Vec<u32> = bits::ones(m).map(|b| b as u32).collect();
                let mut reads = vec![0u64; w];
                for a in &acts {
                    let conds = a.cond.iter().flat_map(|c| [&c.pos, &c.neg]);
                    for m in [&a.pre_pos, &a.pre_neg].into_iter().chain(conds) {
                        or_into(&mut reads, &and(m, &center));
                    }
                }
                let mut leaf = Leaf {
                    reads,
                    runs: runs_of(&bits),
                    mask: m.clone(),
                    words: bits.len().div_ceil(64).max(1),
                    bits,
                    own_actions: Vec::new(),
                    keys: Vec::new(),
                    groups: Vec::new(),
                };
                let on = |m: &[u64]| and(m, &center);
                leaf.own_actions = acts
                    .iter()
                    .map(|a| OwnAction {
                        center: (on(&a.pre_pos), on(&a.pre_neg)),
                        own: leaf.own_all([&a.pre_pos, &a.pre_neg, &a.add, &a.del]),
                        cond: a
                            .cond
                            .iter()
                            .map(|c| {
                                let own = leaf.own_all([&c.pos, &c.neg, &c.add, &c.del]);
                                ((on(&c.pos), on(&c.neg)), own)
                            })
                            .collect(),
                    })
                    .collect();
                leaf
            })
            .collect();
        let actions = actions
            .into_iter()
            .map(|(i, changed)| {
                let a = &task.actions[i];
                let leaf = split_leaves
                    .iter()
                    .enumerate()
                    .map(|(j, l)| {
                        let (p, n) = (and(&a.pre_pos, &l.mask), and(&a.pre_neg, &l.mask));
                        let touches = changed.contains(&j);
                        (touches || p.iter().chain(&n).any(|&x| x != 0))
                            .then(|| (l.own(&p), l.own(&n), touches))
                    })
                    .collect();
                CenterAction {
                    index: i as u32,
                    pre_pos: and(&a.pre_pos, &center),
                    pre_neg: and(&a.pre_neg, &center),
                    leaf,
                }
            })
            .collect();
        let goal = task
            .goal
            .iter()
            .map(|(p, n)| {
                let parts = split_leaves
                    .iter()
                    .map(|l| (l.own(&and(p, &l.mask)), l.own(&and(n, &l.mask))))
                    .collect();
                (and(p, &center), and(n, &center), parts)
            })
            .collect();
        split_leaves.shrink_to_fit();
        Some(Split {
            center,
            leaves: split_leaves,
            actions,
            goal,
        })
    }
}

/// A set of leaf states, each in the leaf's own words, sorted, flat.
type LeafSet = Rc<Vec<u64>>;

fn states_of(set: &[u64], words: usize) -> std::slice::ChunksExact<'_, u64> {
    set.chunks_exact(words)
}

/// The leaf sets met so far, each stored once.
#[derive(Default)]
struct Interned {
    sets: Vec<LeafSet>,
    /// Per set, the union and the intersection of its states (own words).
    any_all: Vec<(Vec<u64>, Vec<u64>)>,
    by_hash: HashMap<u64, Vec<u32>>,
    hasher: hashbrown::DefaultHashBuilder,
    /// Leaf states in all sets.
    states: usize,
    /// Words in all sets.
    words: usize,
}

impl Interned {
    /// The id of `set`, a sorted set of states of `words` words each; sets of leaves of
    /// different widths are told apart by their width.
    fn intern(&mut self, set: Vec<u64>, words: usize) -> u32 {
        let key = self.hasher.hash_one((&set, words));
        let ids = self.by_hash.entry(key).or_default();
        let same =
            |id: u32| *self.sets[id as usize] == set && self.any_all[id as usize].0.len() == words;
        if let Some(&id) = ids.iter().find(|&&id| same(id)) {
            return id;
        }
        let id = self.sets.len() as u32;
        ids.push(id);
        self.states += set.len() / words;
        self.words += set.len() + 2 * words;
        let mut any = vec![0u64; words];
        let mut all = vec![u64::MAX; words];
        for st in states_of(&set, words) {
            for k in 0..words {
                any[k] |= st[k];
                all[k] &= st[k];
            }
        }
        self.any_all.push((any, all));
        self.sets.push(Rc::new(set));
        id
    }
}

/// The leaf states `task` ([`leaf_task`]) reaches from `roots` (own words, flat), sorted:
/// the engine's breadth-first search ([`BreadthFirst`], which may hand successor generation
/// to a second thread), from all the roots at once.
fn closure(
    task: &StateTask,
    roots: &[u64],
    budget: &Budget,
    stored: usize,
) -> Result<Vec<u64>, Interrupt> {
    let words = task.words;
    let own = closure_budget(budget, stored);
    let mut bfs = BreadthFirst::from_roots(task, roots);
    // Reported as the whole search's figures, not the closure's.
    bfs.run(task, own, &mut |_| true, usize::MAX)
        .map_err(|e| closure_interrupt(e, budget, stored))?;
    let store = bfs.finish().store;
    // Sorted, so that equal sets are equal vectors: two copies of the states live together
    // for a moment ([`sorted_unique`]; wider states an order of `u32` besides).
    budget.reserve(store.len() * (16 * words + 4), stored + store.len())?;
    let mut flat = vec![0u64; store.len() * words];
    for (id, out) in flat.chunks_exact_mut(words).enumerate() {
        store.get_into(id as u32, out);
    }
    drop(store);
    Ok(sorted_unique(flat, words))
}

/// States a closure toward exits stores breadth first before the targeted search is tried
/// ([`exit_closure`]), a tenth of the engine's [`crate::engine::TARGETED_AFTER`]: on the
/// paper's pairs, `main`'s medians with 2,000 against 20,000, same binary, two rounds each
/// (2026-12-25): Blocksworld 15.6, 14.0 against 20.4, 24.3 ms; Logistics 10.0, 9.2 against
/// 23.1, 26.2; Zenotravel 5.8, 6.6 against 10.4, 13.3; Depot, whose targeted searches give
/// up, 87.8, 80.2 against 73.7, 69.4.
pub const EXIT_TARGETED_AFTER: usize = 2_000;

/// Roots a closure toward exits may have for the targeted search to be tried, one search
/// per root.
const EXIT_TARGETED_ROOTS: usize = 4;

/// The most completions a closure's exits may have for its targeted search to be tried:
/// more than the engine's [`targeted::MAX_COMPLETIONS`]. A design task's goal often leaves
/// the human's vehicles free, so its copy's exits have thousands of completions (224 to
/// 21,168 on the generated logistics 4-0 pair, 112,896 on one closure of zenotravel p05),
/// where the full closure stores millions of states.
const EXIT_MAX_COMPLETIONS: usize = 262_144;

/// States the targeted search of a closure may store per completion it has to find, where
/// that is more than its cap: each found completion is a goal state stored, with the states
/// on its way. Where it stops finding exit states it gives up long before this many (the
/// stall rule of [`targeted::search`], with the cap as its slack).
const EXIT_STATES_PER_TARGET: usize = 20;

/// The states of the closure of `roots` under `task` ([`leaf_task`]) that meet one of
/// `exits`, sorted: breadth-first up to `targeted_after` states, then, where the leaf's atoms
/// are known (`keys`), a targeted search from each root toward the exits as its goal
/// ([`targeted::search`]), which stops once it has stored every completion of the exits the
/// invariants leave. Otherwise the breadth-first search goes on ([`exits_breadth_first`]).
/// The states are those a full closure would give, filtered: only fewer are stored on the
/// way.
fn exit_closure(
    task: &StateTask,
    exits: &[Cond],
    leaf: &Leaf,
    roots: &[u64],
    targeted_after: usize,
    budget: &Budget,
    stored: usize,
) -> Result<Vec<u64>, Interrupt> {
    let own = closure_budget(budget, stored);
    let mut bfs = BreadthFirst::from_roots(task, roots);
    let step = bfs
        .run(task, own, &mut |_| true, targeted_after)
        .map_err(|e| closure_interrupt(e, budget, stored))?;
    if step != Step::Paused {
        return Ok(exit_states(bfs, exits, task.words));
    }
    // The task with the exits as its goal, for the searches past the pause: built only
    // there, since most closures end before it.
    let toward = StateTask {
        goal: exits.to_vec(),
        ..task.clone()
    };
    let mut completions = None;
    if !leaf.keys.is_empty() && roots.len() / task.words <= EXIT_TARGETED_ROOTS {
        let cap = if targeted_after == 0 {
            crate::engine::TARGETED_AFTER
        } else {
            (targeted_after / 20).max(1_000)
        };
        match exit_targeted(&toward, leaf, roots, cap, own)? {
            Toward::Found(found) => return Ok(sorted_unique(found, task.words)),
            Toward::GaveUp { completions: c } => completions = c,
        }
    }
    exits_breadth_first(bfs, &toward, completions, own)
        .map_err(|e| closure_interrupt(e, budget, stored))
}

/// The exit states of the closure that `bfs` has begun (over the same actions as `toward`,
/// a leaf task whose goal is the exits), sorted: it runs on to the end, or, given how many
/// `completions` the exits have, until it has expanded that many exit states, since every
/// reachable exit state is a completion.
fn exits_breadth_first(
    mut bfs: BreadthFirst,
    toward: &StateTask,
    completions: Option<usize>,
    budget: Budget,
) -> Result<Vec<u64>, Interrupt> {
    let mut left = completions.map(|n| n.saturating_sub(bfs.expanded_where(|s| toward.is_goal(s))));
    if left != Some(0) {
        let mut keep_going = |_: &[u64]| match left.as_mut() {
            Some(n) => {
                *n = n.saturating_sub(1);
                *n > 0
            }
            None => true,
        };
        bfs.run(toward, budget, &mut keep_going, usize::MAX)?;
    }
    Ok(exit_states(bfs, &toward.goal, toward.words))
}

/// The states `bfs` stored that meet one of `exits`, sorted.
fn exit_states(bfs: BreadthFirst, exits: &[Cond], words: usize) -> Vec<u64> {
    let store = bfs.finish().store;
    let mut flat = Vec::new();
    let mut s = vec![0u64; words];
    for id in 0..store.len() {
        store.get_into(id as u32, &mut s);
        if exits.iter().any(|(p, n)| bits::holds(&s, p, n)) {
            flat.extend_from_slice(&s);
        }
    }
    drop(store);
    sorted_unique(flat, words)
}

/// How the targeted search of a closure ([`exit_targeted`]) ended.
enum Toward {
    /// Every exit state reachable from the roots, flat.
    Found(Vec<u64>),
    /// It could not be tried or gave up. `completions`: where every root's were found, how
    /// many distinct states they are together, at least as many as the reachable exit
    /// states.
    GaveUp { completions: Option<usize> },
}

/// The exit states reachable from each root ([`exit_closure`]; `task`'s goal is the exits),
/// by one targeted search per root.
fn exit_targeted(
    task: &StateTask,
    leaf: &Leaf,
    roots: &[u64],
    cap: usize,
    budget: Budget,
) -> Result<Toward, Interrupt> {
    let words = task.words;
    let mut searches = Vec::new();
    let mut all = std::collections::BTreeSet::new();
    for root in roots.chunks_exact(words) {
        let mut t = task.clone();
        t.init = root.to_vec();
        // A group the root holds two atoms of bounds the states by that count.
        let Some(mut inv) = Invariants::new(&t, leaf.keys.len(), &leaf.groups) else {
            return Ok(Toward::GaveUp { completions: None });
        };
        let Some(targets) =
            targeted::targets_keyed(&t, &leaf.keys, &mut inv, EXIT_MAX_COMPLETIONS, &budget)?
        else {
            return Ok(Toward::GaveUp { completions: None });
        };
        let n = targets.len();
        all.extend(targets);
        searches.push((t, n));
    }
    let completions = Some(all.len());
    drop(all);
    let mut found = Vec::new();
    let mut s = vec![0u64; words];
    for (t, n) in searches {
        let most = cap.max(EXIT_STATES_PER_TARGET.saturating_mul(n));
        match targeted::search(&t, Some(n), most, Some(cap), budget, &mut |_| true)? {
            targeted::Outcome::Found(tg) => {
                for &id in &tg.goals {
                    tg.store.get_into(id, &mut s);
                    found.extend_from_slice(&s);
                }
            }
            targeted::Outcome::Stopped | targeted::Outcome::GaveUp => {
                return Ok(Toward::GaveUp { completions });
            }
        }
    }
    Ok(Toward::Found(found))
}

/// The budget of a closure within a search that has stored `stored` states.
fn closure_budget<'a>(budget: &Budget<'a>, stored: usize) -> Budget<'a> {
    Budget {
        max_states: budget.max_states.saturating_sub(stored),
        ..*budget
    }
}

/// A closure's interrupt as the whole search reports it.
fn closure_interrupt(e: Interrupt, budget: &Budget, stored: usize) -> Interrupt {
    match e {
        Interrupt::StateLimit(_) => Interrupt::StateLimit(budget.max_states),
        Interrupt::MemoryLimit {
            live,
            states,
            limit,
        } => Interrupt::MemoryLimit {
            live,
            states: stored + states,
            limit,
        },
        e => e,
    }
}

/// `flat` (states of `words` words each) sorted, each state once. States of up to four words
/// are sorted as arrays, moved as they are compared: sorting indices into them instead reads
/// two states at random for every comparison, which for closures of millions of states is a
/// cache miss each.
fn sorted_unique(flat: Vec<u64>, words: usize) -> Vec<u64> {
    fn as_arrays<const W: usize>(flat: Vec<u64>) -> Vec<u64> {
        let mut v: Vec<[u64; W]> = flat
            .chunks_exact(W)
            .map(|c| {
                let mut a = [0u64; W];
                a.copy_from_slice(c);
                a
            })
            .collect();
        drop(flat);
        v.sort_unstable();
        v.dedup();
        v.into_iter().flatten().collect()
    }
    match words {
        1 => as_arrays::<1>(flat),
        2 => as_arrays::<2>(flat),
        3 => as_arrays::<3>(flat),
        4 => as_arrays::<4>(flat),
        _ => {
            let mut order: Vec<u32> = (0..(flat.len() / words) as u32).collect();
            let at = |k: u32| &flat[k as usize * words..(k as usize + 1) * words];
            order.sort_unstable_by(|&a, &b| at(a).cmp(at(b)));
            order.dedup_by(|a, b| at(*a) == at(*b));
            order.iter().flat_map(|&k| at(k).iter().copied()).collect()
        }
    }
}

/// Whether `set` (sorted states of `words` words each) holds `state`.
fn contains(set: &[u64], words: usize, state: &[u64]) -> bool {
    let (mut lo, mut hi) = (0, set.len() / words);
    while lo < hi {
        let mid = (lo + hi) / 2;
        match set[mid * words..(mid + 1) * words].cmp(state) {
            std::cmp::Ordering::Less => lo = mid + 1,
            std::cmp::Ordering::Greater => hi = mid,
            std::cmp::Ordering::Equal => return true,
        }
    }
    false
}

/// Whether every state of `targets` is reachable from `roots` (both own words, flat) by
/// `task`'s actions: a greedy best-first search toward each target in turn, the state with
/// the fewest bits unlike the target's first, storing at most `cap` states. `false` where
/// one stops at the cap, which says nothing about reachability.
fn reaches(
    task: &StateTask,
    roots: &[u64],
    targets: &[u64],
    cap: usize,
    budget: &Budget,
    stored: usize,
) -> Result<bool, Interrupt> {
    let w = task.words;
    // A stored state costs at most its words in the store's arena, its slots in the
    // store's table and a heap entry: within this.
    budget.reserve(cap * (16 * w + 48), stored)?;
    let mut applicable = Vec::new();
    let mut st = vec![0u64; w];
    let mut next = vec![0u64; w];
    'targets: for target in targets.chunks_exact(w) {
        let far = |st: &[u64]| -> u32 {
            st.iter()
                .zip(target)
                .map(|(a, b)| (a ^ b).count_ones())
                .sum()
        };
        let mut seen = StateStore::new(task.codec.clone());
        let mut open: BinaryHeap<(Reverse<u32>, u32)> = BinaryHeap::new();
        for r in roots.chunks_exact(w) {
            if r == target {
                continue 'targets;
            }
            if let (id, true) = seen.insert(r) {
                open.push((Reverse(far(r)), id));
            }
        }
        let mut expanded = 0usize;
        while let Some((_, id)) = open.pop() {
            budget.checkpoint(expanded, stored)?;
            expanded += 1;
            seen.get_into(id, &mut st);
            task.applicable_actions(&st, &mut applicable);
            for &a in &applicable {
                task.successor(&task.actions[a as usize], &st, &mut next);
                if next == target {
                    continue 'targets;
                }
                if seen.len() >= cap {
                    return Ok(false);
                }
                if let (id, true) = seen.insert(&next) {
                    open.push((Reverse(far(&next)), id));
                }
            }
        }
        return Ok(false);
    }
    Ok(true)
}

/// The states [`reaches`] may store toward one earlier closure's roots, a share of that
/// closure's size: past it the closure is searched again in full.
const PATH_BACK_SHARE: usize = 16;

/// The leaf sets and closures of earlier searches, kept for the next ones, of the same task
/// or of others: `main` asks an upper-bound task within a bound, then for its optimum, and
/// plans in one design task after another, and all of them close each model's copy under
/// the same designs. A closure is keyed by what it depends on and nothing else
/// ([`Leaf::specialize`] and the roots), so a memo serves every task.
pub struct Memo {
    interned: Interned,
    /// The leaf descriptions met so far, each stored once, and the actions of each. A
    /// description with exits ([`Split::exits`]) has an id of its own, its closures being
    /// only their exit states: `exits` holds them per id (empty for a whole closure).
    descriptions: HashMap<Vec<u64>, u32>,
    with_exits: HashMap<(u32, Vec<Cond>), u32>,
    actions: Vec<Rc<StateTask>>,
    exits: Vec<Rc<Vec<Cond>>>,
    /// Closures of few roots, by description and roots.
    cache: HashMap<(u32, Vec<u64>), u32>,
    /// Per description, the roots and the set of each closure of few roots, oldest first: a
    /// closure of other roots inside one of them is that closure too if its roots reach the
    /// earlier roots back ([`reaches`]).
    closures: HashMap<u32, Vec<(Vec<u64>, u32)>>,
    /// States a closure toward exits stores breadth first before a targeted search is
    /// tried ([`exit_closure`]).
    targeted_after: usize,
    /// Mutex groups found over the copies of earlier tasks, by atom name, for the tasks
    /// grounded over the same copy atoms (`compile::copy_groups`).
    named_groups: HashMap<Vec<Box<str>>, Vec<Vec<Box<str>>>>,
}

impl Default for Memo {
    fn default() -> Memo {
        Memo::with_targeted_after(EXIT_TARGETED_AFTER)
    }
}

impl Memo {
    /// An empty memo whose closures toward exits try the targeted search past
    /// `targeted_after` states (0: at once; `usize::MAX`: never).
    pub fn with_targeted_after(targeted_after: usize) -> Memo {
        Memo {
            interned: Interned::default(),
            descriptions: HashMap::new(),
            with_exits: HashMap::new(),
            actions: Vec::new(),
            exits: Vec::new(),
            cache: HashMap::new(),
            closures: HashMap::new(),
            targeted_after,
            named_groups: HashMap::new(),
        }
    }

    /// The groups kept for a task whose copy variables' atom names are `over` (sorted).
    pub fn named_groups(&self, over: &[Box<str>]) -> Option<&[Vec<Box<str>>]> {
        self.named_groups.get(over).map(Vec::as_slice)
    }

    /// Keeps `groups` (by atom name) for the next task whose copy variables' atom names are
    /// `over`.
    pub fn keep_named_groups(&mut self, over: Vec<Box<str>>, groups: Vec<Vec<Box<str>>>) {
        self.named_groups.insert(over, groups);
    }

    /// The bytes the memo holds, about.
    fn bytes(&self) -> usize {
        // A closure of few roots is kept twice: in the cache, and by its description.
        let cached: usize = self.cache.keys().map(|(_, r)| 16 * r.len() + 96).sum();
        // A description, its actions and their successor generator: about three copies.
        let described: usize = self.descriptions.keys().map(|d| 24 * d.len() + 200).sum();
        // A boxed name: its pointer and length, and its text.
        let names = |n: &[Box<str>]| n.iter().map(|x| 16 + x.len()).sum::<usize>();
        let named: usize = (self.named_groups.iter())
            .map(|(over, g)| names(over) + g.iter().map(|x| 24 + names(x)).sum::<usize>())
            .sum();
        8 * self.interned.words + 64 * self.interned.sets.len() + cached + described + named
    }
}

/// The share of the memory limit a [`Memo`] may keep from one search to the next; past it,
/// the next search starts with an empty one.
const MEMO_SHARE: u64 = 4;

/// A decoupled state: the center's bits and one interned set per leaf.
#[derive(Clone, PartialEq, Eq, Hash)]
struct Node {
    center: Vec<u64>,
    sets: Vec<u32>,
}

/// A decoupled state as the search keeps it.
struct Entry {
    node: Node,
    /// The cheapest cost it was reached at so far.
    cost: u64,
    /// The state it was reached from that cheaply, and the center action from there
    /// (`u32::MAX` at the root).
    parent: u32,
    action: u32,
    value: u64,
}

/// What a decoupled search looks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Goal {
    /// A cheapest plan: A* (least f first).
    Cheapest,
    /// Any plan costing at most this: depth first, dropping every decoupled state whose
    /// cost and value pass the bound, so that it either finds such a plan or shows there is
    /// none.
    Within(u64),
}

/// A search over the decoupled states of `split` (built from `task`) for what `goal` asks:
/// a plan's cost and its center actions. With `relaxed` (a relaxation of `task`), a
/// decoupled state's value is LM-cut from the union of its global states' facts
/// ([`Relaxed::lmcut_of_set`]), which is at most the cost left from any of them; without,
/// every value is 0 (uniform-cost search for [`Goal::Cheapest`]).
pub fn search(
    task: &StateTask,
    split: &Split,
    mut relaxed: Option<&mut Relaxed>,
    memo: &mut Memo,
    goal: Goal,
    budget: Budget,
) -> Result<Found, Interrupt> {
    let bound = match goal {
        Goal::Cheapest => u64::MAX,
        Goal::Within(b) => b,
    };
    // The open list's order, newest first on ties: (f, h) for A*; depth first within a
    // bound, h serving only to drop states. In an upper-bound task every partial plan of
    // the checks can be completed, so once a disagreement is taken the first dive ends in
    // a plan. Greedy on h expanded up to 1,206 states there (the generated depot p01
    // pair): a disagreement splits both copies' sets, so the checks after it look dearer
    // than after an agreement, and it took agreements until the bound cut them off. Least
    // cost first expanded every plan of disagreements alone first (52,778 states).
    type Key = (Reverse<u64>, Reverse<u64>);
    let key = |g: u64, h: u64| -> Key {
        match goal {
            Goal::Cheapest => (Reverse(g.saturating_add(h)), Reverse(h)),
            Goal::Within(_) => (Reverse(0), Reverse(0)),
        }
    };
    let w = task.words;
    let nl = split.leaves.len();
    if memo.bytes() as u64 > budget.memory.bytes / MEMO_SHARE {
        *memo = Memo::with_targeted_after(memo.targeted_after);
    }
    let Memo {
        interned,
        descriptions,
        with_exits,
        actions,
        exits,
        cache,
        closures,
        targeted_after,
        named_groups: _,
    } = memo;
    let targeted_after = *targeted_after;
    // States counted as this search's: those it added to the memo.
    let before = interned.states;
    let stored = |interned: &Interned, nodes: usize| nodes + (interned.states - before);
    // Per leaf and enabled center bits, the description's id, `None` where no leaf action
    // is enabled (the closure is the roots).
    let enabled = |leaf: &Leaf, center: &[u64]| and(center, &leaf.reads);
    let mut described: HashMap<(usize, Vec<u64>), Option<u32>> = HashMap::new();
    // Per leaf and center state, the id of the description with the leaf's exits there.
    let mut exited: HashMap<(usize, Vec<u64>), u32> = HashMap::new();
    // Closures of few roots under the same description: the robot's copy is closed once for
    // every design, whose center states differ only in the design's bits, and once for
    // every design task that chooses the same design.
    let mut close = |j: usize,
                     center: &[u64],
                     roots: Vec<u64>,
                     interned: &mut Interned,
                     nodes: usize|
     -> Result<u32, Interrupt> {
        let leaf = &split.leaves[j];
        let desc = *described
            .entry((j, enabled(leaf, center)))
            .or_insert_with(|| {
                let (d, acts) = leaf.specialize(center);
                if d.is_empty() {
                    return None;
                }
                let next = actions.len() as u32;
                let id = *descriptions.entry(d).or_insert(next);
                if id == next {
                    actions.push(Rc::new(leaf_task(leaf.bits.len(), leaf.words, acts)));
                    exits.push(Rc::new(Vec::new()));
                }
                Some(id)
            });
        let Some(mut desc) = desc else {
            // The roots come sorted and without repeats, as a closure's states.
            return Ok(interned.intern(roots, leaf.words));
        };
        if let Some(&id) = exited.get(&(j, center.to_vec())) {
            desc = id;
        } else if let Some(ex) = split.exits(j, center) {
            let next = actions.len() as u32;
            let id = *with_exits.entry((desc, ex.clone())).or_insert(next);
            if id == next {
                actions.push(actions[desc as usize].clone());
                exits.push(Rc::new(ex));
            }
            exited.insert((j, center.to_vec()), id);
            desc = id;
        } else {
            exited.insert((j, center.to_vec()), desc);
        }
        let small = roots.len() <= 16 * leaf.words;
        if small && let Some(&id) = cache.get(&(desc, roots.clone())) {
            return Ok(id);
        }
        let task = actions[desc as usize].clone();
        let task = &*task;
        let ex = exits[desc as usize].clone();
        // In the reversible models of the benchmarks, designs that keep the initial state
        // inside an earlier design's closure mostly have that closure again.
        if small {
            // The smallest: the closure is inside each of them.
            let earlier = closures.get(&desc).and_then(|c| {
                c.iter()
                    .filter(|(_, id)| {
                        let set = &interned.sets[*id as usize];
                        roots
                            .chunks_exact(leaf.words)
                            .all(|r| contains(set, leaf.words, r))
                    })
                    .min_by_key(|(_, id)| interned.sets[*id as usize].len())
            });
            if let Some((back, id)) = earlier {
                let cap = interned.sets[*id as usize].len() / leaf.words / PATH_BACK_SHARE;
                if reaches(task, &roots, back, cap, &budget, stored(interned, nodes))? {
                    let id = *id;
                    cache.insert((desc, roots), id);
                    return Ok(id);
                }
            }
        }
        let set = if ex.is_empty() {
            closure(task, &roots, &budget, stored(interned, nodes))?
        } else {
            let at = stored(interned, nodes);
            exit_closure(task, &ex, leaf, &roots, targeted_after, &budget, at)?
        };
        let id = interned.intern(set, leaf.words);
        if small {
            cache.insert((desc, roots.clone()), id);
            closures.entry(desc).or_default().push((roots, id));
        }
        Ok(id)
    };

    let center0 = and(&task.init, &split.center);
    let mut sets0 = Vec::with_capacity(nl);
    for (j, leaf) in split.leaves.iter().enumerate() {
        let roots = leaf.own(&task.init);
        sets0.push(close(j, &center0, roots, interned, 1)?);
    }
    // The value of a decoupled state: LM-cut from its union and intersection.
    let (mut any, mut all) = (vec![0u64; w], vec![0u64; w]);
    let mut value = |node: &Node, interned: &Interned| -> u64 {
        let Some(r) = relaxed.as_deref_mut() else {
            return 0;
        };
        any.copy_from_slice(&node.center);
        all.copy_from_slice(&node.center);
        for (j, leaf) in split.leaves.iter().enumerate() {
            let (a, b) = &interned.any_all[node.sets[j] as usize];
            leaf.scatter(a, &mut any);
            leaf.scatter(b, &mut all);
        }
        r.lmcut_of_set(&any, &all)
    };
    let root = Node {
        center: center0,
        sets: sets0,
    };
    let h0 = value(&root, interned);
    let mut nodes = vec![Entry {
        node: root,
        cost: 0,
        parent: 0,
        action: u32::MAX,
        value: h0,
    }];
    let mut index: HashMap<Node, u32> = HashMap::new();
    index.insert(nodes[0].node.clone(), 0);
    let mut closed = vec![false];
    let mut open: BinaryHeap<(Key, u32)> = BinaryHeap::new();
    if h0 != INF && h0 <= bound {
        open.push((key(0, h0), 0));
    }
    let mut expanded = 0usize;
    let mut full = vec![0u64; w];
    let mut next = vec![0u64; w];
    while let Some((_, id)) = open.pop() {
        let i = id as usize;
        if closed[i] {
            continue;
        }
        let g = nodes[i].cost;
        closed[i] = true;
        // Every expansion: one can close both copies and scan sets of a million states.
        budget.check(stored(interned, nodes.len()))?;
        expanded += 1;
        let node = nodes[i].node.clone();
        let sets: Vec<LeafSet> = (0..nl)
            .map(|j| interned.sets[node.sets[j] as usize].clone())
            .collect();
        let has = |j: usize, p: &[u64], n: &[u64]| {
            states_of(&sets[j], split.leaves[j].words).any(|s| bits::holds(s, p, n))
        };
        let reached = split.goal.iter().any(|(p, n, parts)| {
            bits::holds(&node.center, p, n)
                && parts.iter().enumerate().all(|(j, (lp, ln))| has(j, lp, ln))
        });
        if reached {
            let mut plan = Vec::new();
            let mut at = i;
            while nodes[at].action != u32::MAX {
                plan.push(nodes[at].action);
                at = nodes[at].parent as usize;
            }
            plan.reverse();
            return Ok(Found {
                plan: Some((g, plan)),
                expanded,
                states: stored(interned, nodes.len()),
            });
        }
        for ca in &split.actions {
            if !bits::holds(&node.center, &ca.pre_pos, &ca.pre_neg) {
                continue;
            }
            budget.check(stored(interned, nodes.len()))?;
            let a = &task.actions[ca.index as usize];
            // The center after the action: its center effects read only the center.
            full.copy_from_slice(&node.center);
            StateTask::apply(a, &full, &mut next);
            let center = and(&next, &split.center);
            let mut roots: Vec<Option<Vec<u64>>> = Vec::with_capacity(nl);
            let mut dead = false;
            for (j, part) in ca.leaf.iter().enumerate() {
                let Some((p, n, touches)) = part else {
                    roots.push(None);
                    continue;
                };
                let leaf = &split.leaves[j];
                // The states that meet the precondition, flat, then sorted (two copies at
                // most, beside the set).
                budget.reserve(sets[j].len() * 16 + 64, stored(interned, nodes.len()))?;
                let mut out: Vec<u64> = Vec::new();
                let mut own = vec![0u64; leaf.words];
                for (k, s) in states_of(&sets[j], leaf.words).enumerate() {
                    if k % 65_536 == 65_535 {
                        budget.check(stored(interned, nodes.len()))?;
                    }
                    if !bits::holds(s, p, n) {
                        continue;
                    }
                    if *touches {
                        full.copy_from_slice(&node.center);
                        leaf.scatter(s, &mut full);
                        StateTask::apply(a, &full, &mut next);
                        leaf.gather(&next, &mut own);
                        out.extend_from_slice(&own);
                    } else {
                        out.extend_from_slice(s);
                    }
                }
                if out.is_empty() {
                    dead = true;
                    break;
                }
                // A set is sorted and each of its states is there once, so the states
                // kept as they are stay so.
                if *touches {
                    out = sorted_unique(out, leaf.words);
                }
                roots.push(Some(out));
            }
            if dead {
                continue;
            }
            let mut next_sets = Vec::with_capacity(nl);
            for (j, r) in roots.into_iter().enumerate() {
                let leaf = &split.leaves[j];
                let id = match r {
                    None if enabled(leaf, &center) == enabled(leaf, &node.center) => node.sets[j],
                    None => close(j, &center, sets[j].to_vec(), interned, nodes.len())?,
                    Some(r) => close(j, &center, r, interned, nodes.len())?,
                };
                next_sets.push(id);
            }
            let child = Node {
                center,
                sets: next_sets,
            };
            let ng = g.saturating_add(a.cost);
            match index.get(&child) {
                Some(&c) if nodes[c as usize].cost <= ng => {}
                Some(&c) => {
                    // Reached more cheaply: LM-cut is not consistent, so reopen it.
                    let c = c as usize;
                    nodes[c].cost = ng;
                    nodes[c].parent = id;
                    nodes[c].action = ca.index;
                    closed[c] = false;
                    let h = nodes[c].value;
                    if h != INF && ng.saturating_add(h) <= bound {
                        open.push((key(ng, h), c as u32));
                    }
                }
                None => {
                    let c = nodes.len() as u32;
                    budget.reserve(
                        2 * (std::mem::size_of::<Node>() + 8 * (w + nl)) + 48,
                        stored(interned, nodes.len()),
                    )?;
                    let h = value(&child, interned);
                    index.insert(child.clone(), c);
                    nodes.push(Entry {
                        node: child,
                        cost: ng,
                        parent: id,
                        action: ca.index,
                        value: h,
                    });
                    closed.push(false);
                    if h != INF && ng.saturating_add(h) <= bound {
                        open.push((key(ng, h), c));
                    }
                }
            }
        }
    }
    Ok(Found {
        plan: None,
        expanded,
        states: stored(interned, nodes.len()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn action(pre: u64, add: u64) -> MaskAction {
        MaskAction {
            index: 0,
            cost: 0,
            pre_pos: vec![pre],
            pre_neg: vec![0],
            add: vec![add],
            del: vec![0],
            cond: Vec::new(),
        }
    }

    fn mv(from: u64, to: u64) -> MaskAction {
        MaskAction {
            del: vec![from],
            ..action(from, to)
        }
    }

    /// One bit of four set at a time: 0 → 1 → 2 → 0 in a cycle, and 0 → 3, from which
    /// nothing leads back. A path back is found where there is one, within the cap; none
    /// from 3; and the cap stops a search that would need more states.
    #[test]
    fn a_path_back_is_found_where_one_exists() {
        let leaf = leaf_task(4, 1, vec![mv(1, 2), mv(2, 4), mv(4, 1), mv(1, 8)]);
        let budget = Budget::states(100, None);
        let reach = |from: u64, to: &[u64], cap: usize| {
            reaches(&leaf, &[from], to, cap, &budget, 0).expect("within its budget")
        };
        assert!(reach(2, &[1], 100));
        assert!(reach(2, &[4, 1, 8], 100));
        assert!(reach(1, &[1], 0));
        assert!(!reach(8, &[1], 100));
        assert!(reach(2, &[8], 100));
        // 2 → 4 → 1: two states stored on the way (2 and 4) before 1 is met.
        assert!(reach(2, &[1], 2));
        assert!(!reach(2, &[1], 1));
        assert!(!reach(4, &[2], 1));
    }

    /// Against sorting each state as a vector of its own: every width, with repeats.
    #[test]
    fn states_are_sorted_and_unique_at_every_width() {
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        for words in 1..=6 {
            let mut flat = Vec::new();
            for _ in 0..200 {
                // Small values, so that states repeat and compare on later words.
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                flat.push(x % 3);
            }
            let n = flat.len() / words * words;
            flat.truncate(n);
            let mut want: Vec<Vec<u64>> = flat.chunks_exact(words).map(<[u64]>::to_vec).collect();
            want.sort_unstable();
            want.dedup();
            assert_eq!(sorted_unique(flat, words), want.concat(), "{words} words");
        }
    }

    #[test]
    fn contains_finds_exactly_the_states_of_a_sorted_set() {
        let one = [1u64, 5, 9];
        for x in 0..12 {
            assert_eq!(contains(&one, 1, &[x]), one.contains(&x), "{x}");
        }
        let two = [0u64, 7, 1, 0, 1, 3, 4, 4];
        let all: Vec<&[u64]> = two.chunks_exact(2).collect();
        for a in 0..6 {
            for b in 0..8 {
                assert_eq!(
                    contains(&two, 2, &[a, b]),
                    all.contains(&&[a, b][..]),
                    "{a} {b}"
                );
            }
        }
    }

    /// A closure from several roots is every state reachable from any of them, each once,
    /// sorted: bit 0 leads to bit 1 and bit 2 to bit 3, so {0} and {2} reach {0, 1} and
    /// {2, 3}, and the state {0, 2} is not among them. The state limit counts the states
    /// stored before the closure.
    #[test]
    fn a_closure_of_several_roots_is_the_union_of_their_closures() {
        let leaf = leaf_task(4, 1, vec![action(0b0001, 0b0010), action(0b0100, 0b1000)]);
        let budget = Budget::states(100, None);
        let set = closure(&leaf, &[0b0001, 0b0100], &budget, 0).expect("within its budget");
        assert_eq!(set, vec![0b0001, 0b0011, 0b0100, 0b1100]);
        let one = closure(&leaf, &[0b0101], &budget, 0).expect("within its budget");
        assert_eq!(one, vec![0b0101, 0b0111, 0b1101, 0b1111]);
        assert!(matches!(
            closure(&leaf, &[0b0101], &Budget::states(3, None), 0),
            Err(Interrupt::StateLimit(3))
        ));
        // Two states stored before: the four of the closure pass a limit of five, which is
        // the limit reported.
        assert!(closure(&leaf, &[0b0101], &Budget::states(6, None), 2).is_ok());
        assert!(matches!(
            closure(&leaf, &[0b0101], &Budget::states(5, None), 2),
            Err(Interrupt::StateLimit(5))
        ));
    }

    /// Twelve bits, each set and cleared freely; the exits want bits 0 and 1, which leaves
    /// 1,024 completions, all reachable. The targeted search must be tried past the engine's
    /// 64 completions and be given states enough for 1,024 goal states, past its cap of
    /// 1,000; what it finds must be the breadth-first closure's exit states.
    #[test]
    fn a_closure_with_a_thousand_exit_states_is_searched_toward_them() {
        let full = targeted_finds_the_closures_exits(12);
        assert_eq!(full.len(), 1024);
        assert!(full.iter().all(|s| s & 0b11 == 0b11));
    }

    /// `n` free bits and exits that want bits 0 and 1, from the root with none: the exit
    /// states of the full breadth-first closure, after checking that [`exit_targeted`]
    /// (with a cap of 1,000 states) is tried, does not give up, and finds the same states.
    fn targeted_finds_the_closures_exits(n: u32) -> Vec<u64> {
        let (task, leaf) = free_bits(n);
        let exits: Vec<Cond> = vec![(vec![0b11], vec![0])];
        let budget = Budget::states(1_000_000, None);
        let full = exit_closure(&task, &exits, &leaf, &[0], usize::MAX, &budget, 0).unwrap();
        let Toward::Found(found) =
            exit_targeted(&toward(&task, exits), &leaf, &[0], 1_000, budget).unwrap()
        else {
            panic!("the targeted search gave up or was not tried");
        };
        assert_eq!(sorted_unique(found, 1), full);
        full
    }

    /// `task` with `exits` as its goal, as a closure toward them gets it.
    fn toward(task: &StateTask, exits: Vec<Cond>) -> StateTask {
        StateTask {
            goal: exits,
            ..task.clone()
        }
    }

    /// A leaf of `n` bits, each set and cleared freely, with its atoms known.
    fn free_bits(n: u32) -> (StateTask, Leaf) {
        let mut actions = Vec::new();
        for b in 0..n {
            actions.push(action(0, 1 << b));
            actions.push(MaskAction {
                del: vec![1 << b],
                ..action(1 << b, 0)
            });
        }
        let leaf = Leaf {
            mask: vec![(1 << n) - 1],
            bits: (0..n).collect(),
            runs: vec![(0, 0, n)],
            words: 1,
            reads: vec![0],
            own_actions: Vec::new(),
            keys: (0..n).map(|b| (b, Vec::new())).collect(),
            groups: Vec::new(),
        };
        (leaf_task(n as usize, 1, actions), leaf)
    }

    /// Sixteen free bits; the exits want bits 0 and 1, which leaves 16,384 completions.
    /// Enumerating them takes about twice as many branches, past the 10,000 the enumeration
    /// once had in all, and they are more than the 4,096 completions the targeted search
    /// was once tried with: it must be tried, and find the breadth-first closure's exits.
    #[test]
    fn exits_with_sixteen_thousand_completions_are_searched_toward() {
        assert_eq!(targeted_finds_the_closures_exits(16).len(), 16_384);
    }

    /// Sixteen free bits; the exits' 16,384 completions take about twice as many branches to
    /// enumerate. A cancelled closure must stop in the enumeration (it checks every 4,096
    /// branches) rather than finish it first; not cancelled, it finds all 16,384.
    #[test]
    fn a_cancelled_closure_stops_while_it_counts_completions() {
        let (task, leaf) = free_bits(16);
        let t = toward(&task, vec![(vec![0b11], vec![0])]);
        let inv = Invariants::new(&t, leaf.keys.len(), &leaf.groups).unwrap();
        let cancel = std::sync::atomic::AtomicBool::new(true);
        let cancelled = Budget::states(usize::MAX, Some(&cancel));
        assert!(matches!(
            inv.completions(&t, EXIT_MAX_COMPLETIONS, &cancelled),
            Err(Interrupt::Cancelled)
        ));
        let free = Budget::states(usize::MAX, None);
        let all = inv.completions(&t, EXIT_MAX_COMPLETIONS, &free).unwrap();
        assert_eq!(all.map(|c| c.len()), Some(16_384));
    }

    /// Twelve free bits, from five roots: more than the targeted search takes, so once the
    /// breadth-first search pauses (after 10 states here) it must go on to the end. (Until
    /// 2026-12-25 it did not: the closure was the states stored at the pause.)
    #[test]
    fn a_closure_of_many_roots_goes_on_past_its_pause() {
        let (task, leaf) = free_bits(12);
        let exits: Vec<Cond> = vec![(vec![0b11], vec![0])];
        let roots = [0, 1 << 4, 1 << 5, 1 << 6, 1 << 7];
        assert!(roots.len() > EXIT_TARGETED_ROOTS);
        let budget = Budget::states(1_000_000, None);
        let full = exit_closure(&task, &exits, &leaf, &roots, usize::MAX, &budget, 0).unwrap();
        assert_eq!(full.len(), 1024);
        let paused = exit_closure(&task, &exits, &leaf, &roots, 10, &budget, 0).unwrap();
        assert_eq!(paused, full);
    }

    /// Twelve free bits; the exits want bits 0–9 clear, so they have four completions (bits
    /// 10 and 11 free), all within two steps of the root. Told so, the breadth-first search
    /// stops once it has expanded four exit states, a few hundred states in, well within a
    /// cap of 400 that the whole closure (4,096 states) passes; it keeps those four.
    #[test]
    fn the_breadth_first_search_stops_at_the_last_completion() {
        let (task, _) = free_bits(12);
        let task = toward(&task, vec![(vec![0], vec![(1 << 10) - 1])]);
        let budget = Budget::states(400, None);
        let bfs = BreadthFirst::from_roots(&task, &[0]);
        let exits = exits_breadth_first(bfs, &task, Some(4), budget).unwrap();
        assert_eq!(exits, vec![0, 1 << 10, 1 << 11, 3 << 10]);
        let bfs = BreadthFirst::from_roots(&task, &[0]);
        assert!(matches!(
            exits_breadth_first(bfs, &task, None, budget),
            Err(Interrupt::StateLimit(_))
        ));
    }

    /// A random star-shaped task over 12 bits: bits 0–3 the center, 4–7 and 8–11 the two
    /// leaves. Leaf actions are free, read the center and their own leaf and change only
    /// their leaf; center actions cost 1–3, read any bits and change the center and, some of
    /// them, a leaf; the goal has one or two disjuncts over any bits. So several center
    /// actions read a leaf at once, and goal disjuncts do too: the exits have several parts.
    fn random_star(seed: u64) -> (StateTask, Vec<Vec<u64>>) {
        let mut x = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
        let mut next = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        let (center, leaves) = (0x00fu64, [0x0f0u64, 0xf00u64]);
        let sparse = |mask: u64, next: &mut dyn FnMut() -> u64| next() & next() & mask;
        let mut actions = Vec::new();
        for &leaf in &leaves {
            for _ in 0..5 {
                let pre_pos = sparse(center | leaf, &mut next);
                let pre_neg = sparse(leaf, &mut next) & !pre_pos;
                let add = next() & leaf & !(next() & next());
                let del = sparse(leaf, &mut next) | (pre_pos & leaf & next());
                actions.push(MaskAction {
                    index: actions.len() as u32,
                    cost: 0,
                    pre_pos: vec![pre_pos],
                    pre_neg: vec![pre_neg],
                    add: vec![add],
                    del: vec![del & !add],
                    cond: Vec::new(),
                });
            }
        }
        for _ in 0..6 {
            let pre_pos = sparse(0xfff, &mut next);
            let pre_neg = sparse(0xfff, &mut next) & !pre_pos;
            let touched = if next() % 3 == 0 {
                leaves[(next() % 2) as usize]
            } else {
                0
            };
            let add = sparse(center | touched, &mut next) | (next() & center & !pre_pos);
            let del = sparse(center | touched, &mut next) & !add;
            actions.push(MaskAction {
                index: actions.len() as u32,
                cost: 1 + next() % 3,
                pre_pos: vec![pre_pos],
                pre_neg: vec![pre_neg],
                add: vec![add],
                del: vec![del],
                cond: Vec::new(),
            });
        }
        let goal = (0..1 + next() % 2)
            .map(|_| {
                let pos = sparse(0xfff, &mut next);
                (vec![pos], vec![sparse(0xfff, &mut next) & !pos])
            })
            .collect();
        let mut task = StateTask::from_actions(12, actions, goal);
        task.init = vec![next() & 0xfff];
        (task, leaves.iter().map(|&m| vec![m]).collect())
    }

    /// The cheapest plan's cost by Dijkstra over whole states: what the decoupled search
    /// must find, computed without it.
    fn cheapest(task: &StateTask) -> Option<u64> {
        let mut best: HashMap<u64, u64> = HashMap::from_iter([(task.init[0], 0)]);
        let mut open = BinaryHeap::from([(Reverse(0u64), task.init[0])]);
        let mut out = [0u64];
        while let Some((Reverse(g), s)) = open.pop() {
            if best[&s] < g {
                continue; // reached more cheaply since
            }
            if task.goal.iter().any(|(p, n)| bits::holds(&[s], p, n)) {
                return Some(g);
            }
            for a in task
                .actions
                .iter()
                .filter(|a| StateTask::applicable(a, &[s]))
            {
                StateTask::apply(a, &[s], &mut out);
                let ng = g + a.cost;
                if best.get(&out[0]).is_none_or(|&b| ng < b) {
                    best.insert(out[0], ng);
                    open.push((Reverse(ng), out[0]));
                }
            }
        }
        None
    }

    /// On random star-shaped tasks, the decoupled search (whose leaf sets keep only their
    /// exits, with and without LM-cut over the sets, and with the targeted search toward
    /// the exits tried at once) finds the cheapest cost Dijkstra finds, and within that
    /// cost a plan, within one less none.
    #[test]
    fn leaf_sets_kept_as_their_exits_keep_the_optimal_cost() {
        let budget = Budget::states(1_000_000, None);
        let keys: Vec<AtomKey> = (0..12).map(|b| (b, Vec::new())).collect();
        let (mut split_tasks, mut several_exits) = (0, 0);
        for seed in 1..=400u64 {
            let (task, leaves) = random_star(seed);
            let Some(split) = Split::new(&task, &leaves) else {
                continue;
            };
            split_tasks += 1;
            let split = split.with_atom_keys(&keys, &[]);
            let center = and(&task.init, &split.center);
            if (0..2).any(|j| split.exits(j, &center).is_some_and(|e| e.len() > 1)) {
                several_exits += 1;
            }
            let expected = cheapest(&task);
            for (targeted_after, heuristic) in [(EXIT_TARGETED_AFTER, false), (0, true), (0, false)]
            {
                let mut relaxed = Relaxed::within_budget(&task, &budget, 0, true).unwrap();
                let relaxed = heuristic.then_some(&mut relaxed);
                let mut memo = Memo::with_targeted_after(targeted_after);
                let found =
                    search(&task, &split, relaxed, &mut memo, Goal::Cheapest, budget).unwrap();
                let cost = found.plan.map(|(c, _)| c);
                assert_eq!(cost, expected, "seed {seed}, heuristic {heuristic}");
                if let Some(best) = expected {
                    let within = |bound| {
                        let mut memo = Memo::with_targeted_after(targeted_after);
                        search(&task, &split, None, &mut memo, Goal::Within(bound), budget)
                            .unwrap()
                            .plan
                            .map(|(c, _)| c)
                    };
                    assert!(within(best).is_some_and(|c| c <= best), "seed {seed}");
                    if best > 0 {
                        assert_eq!(within(best - 1), None, "seed {seed}");
                    }
                }
            }
        }
        // The generator must give the case this test is for.
        assert!(split_tasks >= 200, "{split_tasks} of 400 tasks split");
        assert!(
            several_exits >= 20,
            "{several_exits} tasks with several exits at the start"
        );
    }
}
