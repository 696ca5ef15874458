//! Admissible delete-relaxation heuristics over a [`StateTask`]: h^max and LM-cut
//! (Helmert & Domshlak 2009).
//!
//! The relaxation drops delete effects and negative preconditions and negative goal literals
//! (dropping conditions only adds relaxed plans, so the heuristics stay admissible). Each
//! action becomes one relaxed operator for its unconditional adds (precondition: the action's
//! positive precondition) and one per conditional effect (precondition: the action's positive
//! precondition ∪ the effect's positive condition). A fresh fact `TRUE` (in every state) is a
//! precondition of every operator, so none has an empty precondition; a fresh fact `GOAL` is
//! added by one zero-cost operator per goal disjunct.
//!
//! The operators of one action share one cost slot. In LM-cut a cut's cost is subtracted once
//! per *action* in the cut, never once per operator: the actions of a cut are a disjunctive
//! action landmark of the real relaxed task (a relaxed plan of the real task becomes one of
//! the split task by applying the operators of each action's firing effects), so the
//! per-action costs form a cost partitioning and the sum stays admissible even when several
//! conditional effects of one action land in the same cut. (Charging each operator its full
//! cost would not be admissible: an action with two conditional effects that the goal needs
//! would be counted twice.)
//!
//! That sharing can make the sum of the cuts fall below h^max (one cut's cost, charged to
//! an action, also makes the action's later effects free); the LM-cut value returned is the
//! larger of the two, so LM-cut still dominates h^max.
//!
//! Zero-cost actions are zero-cost edges. LM-cut stops as soon as h^max of the goal is 0; each
//! round subtracts a cut's least positive cost, which sets at least one action's remaining
//! cost to 0, so there are at most as many rounds as actions of positive cost. After the
//! first round, h^max is updated incrementally, as Fast Downward's LM-cut does: costs only
//! fall, so only facts downstream of an operator whose cost fell are visited again.

use crate::engine::reach::{Budget, Interrupt};
use crate::engine::task::StateTask;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// A cost that cannot be reached.
pub const INF: u64 = u64::MAX;

/// Which heuristic guides the search.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Heuristic {
    /// None: uniform-cost search (h = 0); only the initial state is tested for a relaxed
    /// dead end.
    #[default]
    Blind,
    /// h^max; a state with h^max = ∞ is a relaxed dead end and is pruned.
    Hmax,
    /// LM-cut, which dominates h^max; relaxed dead ends are pruned the same way.
    Lmcut,
}

/// A relaxed operator while [`Relaxed::new`] builds the tables.
struct Op {
    pre: Vec<u32>,
    add: Vec<u32>,
    /// Cost slot: the index of the action in the task, or the goal slot (cost 0).
    slot: u32,
}

/// Rows of indices in one buffer (compressed sparse rows): row `i` is
/// `items[at[i]..at[i + 1]]`. The passes walk operators' preconditions and adds and facts'
/// operators in random order; one buffer instead of a vector per row saves a pointer chase
/// and a cache miss on each.
struct Rows {
    at: Vec<u32>,
    items: Vec<u32>,
}

impl Rows {
    fn new<'a>(rows: impl Iterator<Item = &'a [u32]>) -> Rows {
        let mut at = vec![0u32];
        let mut items = Vec::new();
        for r in rows {
            items.extend_from_slice(r);
            at.push(items.len() as u32);
        }
        Rows { at, items }
    }

    #[inline]
    fn row(&self, i: usize) -> &[u32] {
        &self.items[self.at[i] as usize..self.at[i + 1] as usize]
    }
}

/// The delete relaxation of one task, with scratch space for evaluating it.
pub struct Relaxed {
    /// State variables (`words * 64`); fact `vars` is `TRUE`, `vars + 1` is `GOAL`.
    vars: usize,
    /// With [`Relaxed::with_negations`]: the state variables that have a complement fact,
    /// "variable `negated[j]` is false", fact `vars + 2 + j`; empty otherwise.
    negated: Vec<u32>,
    /// The facts the last pass started from at cost 0.
    initial: Vec<u32>,
    /// Per operator: its preconditions, its adds and its cost slot (the index of the action
    /// in the task, or the goal slot, of cost 0).
    pre: Rows,
    add: Rows,
    slot: Vec<u32>,
    /// Per operator, how many preconditions it has: each pass's starting `unsat`.
    pre_count: Vec<u32>,
    base_cost: Vec<u64>,
    /// Per fact, the operators it is a precondition of and those that add it.
    pre_of: Rows,
    add_of: Rows,
    // Scratch, reused between evaluations.
    fact_cost: Vec<u64>,
    done: Vec<bool>,
    unsat: Vec<u32>,
    /// The precondition choice function, an argmax of h^max: the precondition reached last,
    /// or another as costly one where the goal zone's marking broke a tie.
    pcf: Vec<u32>,
    /// Per operator, h^max of its `pcf` fact when chosen (the operator's h^max before cost).
    supp_cost: Vec<u64>,
    /// Per cost slot, the operators charged to it (an action's conditional effects share its
    /// slot, so cutting one makes all of them cheaper).
    ops_of_slot: Vec<Vec<u32>>,
    queue: FactQueue,
    cost: Vec<u64>,
    goal_zone: Vec<bool>,
    /// Per operator, the last goal zone (numbered by `zone`) one of its adds is in: the cut
    /// search's test, which would otherwise read every add of every operator it reaches.
    adds_zone: Vec<u32>,
    zone: u32,
    /// The goal zone's depth-first marking: a fact and the next of its adders to follow.
    frames: Vec<(u32, u32)>,
    before_goal: Vec<bool>,
    stack: Vec<u32>,
    cut_slots: Vec<u32>,
    slot_in_cut: Vec<bool>,
    /// Per operator, the summed cost of its preconditions reached so far (h^add).
    op_sum: Vec<u64>,
    /// Per fact, the operator that gave it its cost in the last h^add pass (read only for
    /// facts of finite, non-zero cost).
    hadd_supporter: Vec<u32>,
    /// Per operator, whether [`Relaxed::relaxed_plan`] has been there, and those it has.
    op_seen: Vec<bool>,
    seen_ops: Vec<u32>,
    /// The cost slots of the relaxed plan [`Relaxed::relaxed_plan`] walks.
    plan_slots: Vec<u32>,
    /// Every action costs at most [`MAX_BUCKET_COST`].
    small_costs: bool,
}

/// The facts reached, cheapest first: a bucket per cost where costs are small integers (the
/// compiled tasks' actions cost 0 or 1; h^add counts steps), else a binary heap. Within one
/// cost, the bucket gives the newest fact first, the heap the smallest.
///
/// Costs from [`MAX_BUCKETS`] up go to the heap even in bucket mode: h^add sums the steps of
/// every precondition, so its costs can grow far past the number of facts, and a bucket per
/// cost would then be walked (and cleared) on every evaluation. Only the buckets a pass used
/// are cleared.
#[derive(Default)]
struct FactQueue {
    small: bool,
    buckets: Vec<Vec<u32>>,
    /// The bucket popped from: no cheaper bucket holds a fact.
    at: usize,
    /// One past the costliest bucket pushed to since the last reset.
    top: usize,
    heap: BinaryHeap<Reverse<(u64, u32)>>,
}

/// Buckets at most; costlier facts wait in the heap.
const MAX_BUCKETS: u64 = 1024;

impl FactQueue {
    fn reset(&mut self, small: bool) {
        self.small = small;
        for b in &mut self.buckets[..self.top] {
            b.clear();
        }
        self.at = 0;
        self.top = 0;
        self.heap.clear();
    }

    /// `cost` is never below the cost last popped.
    fn push(&mut self, cost: u64, fact: u32) {
        if self.small && cost < MAX_BUCKETS {
            let b = cost as usize;
            if b >= self.buckets.len() {
                self.buckets.resize_with(b + 1, Vec::new);
            }
            self.buckets[b].push(fact);
            self.top = self.top.max(b + 1);
        } else {
            self.heap.push(Reverse((cost, fact)));
        }
    }

    fn pop(&mut self) -> Option<(u64, u32)> {
        // Every bucket's cost is below every cost in the heap.
        while self.at < self.top {
            if let Some(f) = self.buckets[self.at].pop() {
                return Some((self.at as u64, f));
            }
            self.at += 1;
        }
        self.heap.pop().map(|Reverse(e)| e)
    }
}

/// The largest action cost for which h^max keeps its queue in buckets.
const MAX_BUCKET_COST: u64 = 64;

fn bits_of(mask: &[u64]) -> impl Iterator<Item = u32> + '_ {
    mask.iter().enumerate().flat_map(|(w, &word)| {
        let mut x = word;
        std::iter::from_fn(move || {
            if x == 0 {
                return None;
            }
            let b = x.trailing_zeros();
            x &= x - 1;
            Some(w as u32 * 64 + b)
        })
    })
}

impl Relaxed {
    /// The bytes [`Relaxed::new`] or [`Relaxed::with_negations`] allocates for `task`,
    /// roughly (an upper estimate: every variable counted with a complement, every negative
    /// condition and delete as a fact of an operator).
    pub fn estimate_bytes(task: &StateTask) -> usize {
        let vars = 2 * task.words * 64 + 2;
        let ops: usize =
            task.actions.iter().map(|a| 1 + a.cond.len()).sum::<usize>() + task.goal.len();
        // Per op: the struct, at most `vars` precondition and add entries (4 bytes each,
        // counted as the bits set, which is at most `vars`), and scratch; per fact: scratch.
        let bits: usize = task
            .actions
            .iter()
            .map(|a| {
                let n = |m: &[u64]| m.iter().map(|w| w.count_ones() as usize).sum::<usize>();
                (1 + a.cond.len()) * (n(&a.pre_pos) + n(&a.pre_neg))
                    + n(&a.add)
                    + n(&a.del)
                    + a.cond
                        .iter()
                        .map(|c| n(&c.pos) + n(&c.neg) + n(&c.add) + n(&c.del))
                        .sum::<usize>()
            })
            .sum();
        ops * (std::mem::size_of::<Op>() + 4 * 8 + 16 + 9)
            + bits * 4 * 3
            + vars * (8 + 2 + 2 * std::mem::size_of::<Vec<u32>>() + 8 + 4)
    }

    /// [`Relaxed::with_negations`] where `negations` says so, else [`Relaxed::new`], once
    /// its bytes ([`Relaxed::estimate_bytes`]) fit `budget`; `stored` is the states figure
    /// a limit reached reports.
    pub fn within_budget(
        task: &StateTask,
        budget: &Budget,
        stored: usize,
        negations: bool,
    ) -> Result<Relaxed, Interrupt> {
        budget.reserve(Relaxed::estimate_bytes(task), stored)?;
        Ok(Relaxed::build(task, negations))
    }

    /// The delete relaxation that drops negative conditions (see the module's doc).
    pub fn new(task: &StateTask) -> Relaxed {
        Relaxed::build(task, false)
    }

    /// The delete relaxation of the task in which every variable that some precondition,
    /// effect condition or goal requires false has a second, positive fact for "false": true
    /// in a state where the variable is clear, added by every effect that deletes the
    /// variable. That task is the same task written without negative conditions, so its
    /// relaxation is still a relaxation and the heuristics stay admissible; they now see a
    /// negative condition that no action can make hold (as heuristics over Fast Downward's
    /// finite-domain variables do, where "false" is one of a binary variable's values).
    pub fn with_negations(task: &StateTask) -> Relaxed {
        Relaxed::build(task, true)
    }

    fn build(task: &StateTask, negations: bool) -> Relaxed {
        let vars = task.words * 64;
        let (truth, goal) = (vars as u32, vars as u32 + 1);
        // The variables some condition requires false, and each one's complement fact.
        let mut negated_mask = vec![0u64; task.words];
        if negations {
            let mut or = |m: &[u64]| {
                for (w, x) in negated_mask.iter_mut().zip(m) {
                    *w |= x;
                }
            };
            for a in &task.actions {
                or(&a.pre_neg);
                for c in &a.cond {
                    or(&c.neg);
                }
            }
            for (_, neg) in &task.goal {
                or(neg);
            }
        }
        let negated: Vec<u32> = bits_of(&negated_mask).collect();
        let mut complement = vec![u32::MAX; vars];
        for (j, &v) in negated.iter().enumerate() {
            complement[v as usize] = vars as u32 + 2 + j as u32;
        }
        let complements = |m: &[u64]| -> Vec<u32> {
            bits_of(m)
                .map(|v| complement[v as usize])
                .filter(|&f| f != u32::MAX)
                .collect()
        };
        let n_actions = task.actions.len();
        let goal_slot = n_actions as u32;
        let mut ops = Vec::new();
        let mut base_cost: Vec<u64> = task.actions.iter().map(|a| a.cost).collect();
        base_cost.push(0);
        for (i, a) in task.actions.iter().enumerate() {
            let pre: Vec<u32> = std::iter::once(truth)
                .chain(bits_of(&a.pre_pos))
                .chain(complements(&a.pre_neg))
                .collect();
            let add: Vec<u32> = bits_of(&a.add).chain(complements(&a.del)).collect();
            if !add.is_empty() {
                ops.push(Op {
                    pre: pre.clone(),
                    add,
                    slot: i as u32,
                });
            }
            for c in &a.cond {
                let add: Vec<u32> = bits_of(&c.add).chain(complements(&c.del)).collect();
                if add.is_empty() {
                    continue;
                }
                let both: Vec<u64> = a.pre_pos.iter().zip(&c.pos).map(|(p, q)| p | q).collect();
                let either: Vec<u64> = a.pre_neg.iter().zip(&c.neg).map(|(p, q)| p | q).collect();
                ops.push(Op {
                    pre: std::iter::once(truth)
                        .chain(bits_of(&both))
                        .chain(complements(&either))
                        .collect(),
                    add,
                    slot: i as u32,
                });
            }
        }
        for (pos, neg) in &task.goal {
            ops.push(Op {
                pre: std::iter::once(truth)
                    .chain(bits_of(pos))
                    .chain(complements(neg))
                    .collect(),
                add: vec![goal],
                slot: goal_slot,
            });
        }
        let facts = vars + 2 + negated.len();
        let mut pre_of = vec![Vec::new(); facts];
        let mut add_of = vec![Vec::new(); facts];
        for (o, op) in ops.iter().enumerate() {
            for &p in &op.pre {
                pre_of[p as usize].push(o as u32);
            }
            for &e in &op.add {
                add_of[e as usize].push(o as u32);
            }
        }
        let n_ops = ops.len();
        let mut ops_of_slot = vec![Vec::new(); n_actions + 1];
        for (o, op) in ops.iter().enumerate() {
            ops_of_slot[op.slot as usize].push(o as u32);
        }
        let small_costs = base_cost.iter().all(|&c| c <= MAX_BUCKET_COST);
        Relaxed {
            vars,
            negated,
            initial: Vec::new(),
            pre: Rows::new(ops.iter().map(|op| &op.pre[..])),
            add: Rows::new(ops.iter().map(|op| &op.add[..])),
            slot: ops.iter().map(|op| op.slot).collect(),
            pre_count: ops.iter().map(|op| op.pre.len() as u32).collect(),
            base_cost,
            pre_of: Rows::new(pre_of.iter().map(|r| &r[..])),
            add_of: Rows::new(add_of.iter().map(|r| &r[..])),
            fact_cost: vec![INF; facts],
            done: vec![false; facts],
            unsat: vec![0; n_ops],
            pcf: vec![u32::MAX; n_ops],
            supp_cost: vec![INF; n_ops],
            ops_of_slot,
            queue: FactQueue::default(),
            cost: Vec::new(),
            goal_zone: vec![false; facts],
            adds_zone: vec![0; n_ops],
            zone: 0,
            frames: Vec::new(),
            before_goal: vec![false; facts],
            stack: Vec::new(),
            cut_slots: Vec::new(),
            slot_in_cut: vec![false; n_actions + 1],
            op_sum: vec![0; n_ops],
            hadd_supporter: vec![u32::MAX; facts],
            op_seen: vec![false; n_ops],
            seen_ops: Vec::new(),
            plan_slots: Vec::new(),
            small_costs,
        }
    }

    fn goal(&self) -> usize {
        self.vars + 1
    }

    /// Every fact unreached and every operator waiting for all of its preconditions, then
    /// the facts of `any` (the variables set there), the complement facts of the variables
    /// clear in `all`, and `TRUE` queued at cost 0 (`small`: the queue in buckets). For one
    /// state both are the state; for a set of states, `any` is their union and `all` their
    /// intersection, and every value is then a lower bound for each of them.
    fn start_pass(&mut self, any: &[u64], all: &[u64], small: bool) {
        self.fact_cost.fill(INF);
        self.done.fill(false);
        self.unsat.copy_from_slice(&self.pre_count);
        self.queue.reset(small);
        self.initial.clear();
        let truth = self.vars as u32;
        self.initial
            .extend(bits_of(any).chain(std::iter::once(truth)));
        for (j, &v) in self.negated.iter().enumerate() {
            if all[v as usize / 64] >> (v % 64) & 1 == 0 {
                self.initial.push((self.vars + 2 + j) as u32);
            }
        }
        for &f in &self.initial {
            self.fact_cost[f as usize] = 0;
            self.queue.push(0, f);
        }
    }

    /// h^max of every fact from `state` under `self.cost` (per slot); fills `fact_cost` and
    /// `pcf` (`u32::MAX` for an operator never reached). Returns h^max of `GOAL`.
    /// With `stop_at_goal`, the pass stops once `GOAL` leaves the queue: the facts still queued
    /// keep upper bounds, and [`Relaxed::hmax_run`] can finish them.
    fn hmax_pass(&mut self, any: &[u64], all: &[u64], stop_at_goal: bool) -> u64 {
        self.pcf.fill(u32::MAX);
        self.start_pass(any, all, self.small_costs);
        self.hmax_run(stop_at_goal)
    }

    /// The queue of an h^max pass run until empty, or until `GOAL` leaves it.
    fn hmax_run(&mut self, stop_at_goal: bool) -> u64 {
        let goal = self.goal();
        while let Some((c, f)) = self.queue.pop() {
            let fi = f as usize;
            if self.done[fi] || self.fact_cost[fi] != c {
                continue;
            }
            self.done[fi] = true;
            if fi == goal {
                // Nothing depends on GOAL.
                if stop_at_goal {
                    break;
                }
                continue;
            }
            for &o in self.pre_of.row(fi) {
                let oi = o as usize;
                self.unsat[oi] -= 1;
                if self.unsat[oi] != 0 {
                    continue;
                }
                // Facts leave the queue in order of cost: `f` is a costliest precondition.
                self.pcf[oi] = f;
                self.supp_cost[oi] = c;
                let nc = c.saturating_add(self.cost[self.slot[oi] as usize]);
                for &e in self.add.row(oi) {
                    let ei = e as usize;
                    if nc < self.fact_cost[ei] {
                        self.fact_cost[ei] = nc;
                        self.queue.push(nc, e);
                    }
                }
            }
        }
        self.fact_cost[goal]
    }

    /// h^max again after the cost slots in `cut_slots` became cheaper, from the last pass's
    /// values (Fast Downward's incremental exploration in LM-cut): costs only fall, so only the
    /// facts downstream of a cheaper operator can change. Same fact costs as a full
    /// [`Relaxed::hmax_pass`]; `pcf` is updated where an operator's costliest precondition
    /// got cheaper. Returns h^max of `GOAL`.
    fn hmax_incremental(&mut self) -> u64 {
        self.queue.reset(self.small_costs);
        for &slot in &self.cut_slots {
            let cost = self.cost[slot as usize];
            for &o in &self.ops_of_slot[slot as usize] {
                let oi = o as usize;
                if self.pcf[oi] == u32::MAX {
                    continue;
                }
                let nc = self.supp_cost[oi].saturating_add(cost);
                for &e in self.add.row(oi) {
                    if nc < self.fact_cost[e as usize] {
                        self.fact_cost[e as usize] = nc;
                        self.queue.push(nc, e);
                    }
                }
            }
        }
        while let Some((c, f)) = self.queue.pop() {
            if self.fact_cost[f as usize] != c {
                continue;
            }
            for &o in self.pre_of.row(f as usize) {
                let oi = o as usize;
                if self.pcf[oi] != f || self.supp_cost[oi] <= c {
                    continue;
                }
                // Its costliest precondition got cheaper: choose again.
                let (mut best, mut best_cost) = (f, c);
                for &p in self.pre.row(oi) {
                    let pc = self.fact_cost[p as usize];
                    if pc > best_cost {
                        (best, best_cost) = (p, pc);
                    }
                }
                let old = self.supp_cost[oi];
                self.pcf[oi] = best;
                self.supp_cost[oi] = best_cost;
                if best_cost < old {
                    let nc = best_cost.saturating_add(self.cost[self.slot[oi] as usize]);
                    for &e in self.add.row(oi) {
                        if nc < self.fact_cost[e as usize] {
                            self.fact_cost[e as usize] = nc;
                            self.queue.push(nc, e);
                        }
                    }
                }
            }
        }
        self.fact_cost[self.goal()]
    }

    /// h^add of `state` with every action counted as one step (`INF` for a relaxed dead
    /// end): the summed depth of the goal's facts in the relaxed planning graph. Not
    /// admissible; a guide for greedy search, not for A*.
    pub fn hadd_steps(&mut self, state: &[u64]) -> u64 {
        let goal = self.goal();
        self.hadd_steps_pass(state, |f| f == goal)
    }

    /// h^add in steps of the facts from `state`: index `v` for state variable `v`, and
    /// [`Relaxed::goal_fact`] for the goal. Facts leave the queue cheapest first, and each is
    /// shown to `stop` as it does; the pass ends when that returns true, and then only the
    /// facts shown have their final cost (the others have an upper bound, or `INF`). A guide
    /// for greedy searches with goals of their own.
    pub fn hadd_steps_until(&mut self, state: &[u64], stop: impl FnMut(usize) -> bool) -> &[u64] {
        self.hadd_steps_pass(state, stop);
        &self.fact_cost
    }

    /// FF's heuristic of `state` (`INF` for a relaxed dead end): the length of the relaxed
    /// plan that h^add's supporters give for the goal ([`Relaxed::relaxed_plan`]); its
    /// helpful actions in `helpful`. Not admissible.
    pub fn ff(&mut self, state: &[u64], helpful: &mut Vec<u32>) -> u64 {
        let goal = self.goal();
        if self.hadd_steps_pass(state, |f| f == goal) == INF {
            helpful.clear();
            return INF;
        }
        self.relaxed_plan(&[goal], helpful)
    }

    /// The index of the goal's fact in [`Relaxed::hadd_steps_until`]'s costs.
    pub fn goal_fact(&self) -> usize {
        self.goal()
    }

    /// Relaxed operators and facts: what one evaluation visits at most.
    pub fn size(&self) -> usize {
        self.slot.len() + self.fact_cost.len()
    }

    fn hadd_steps_pass(&mut self, state: &[u64], mut stop: impl FnMut(usize) -> bool) -> u64 {
        self.op_sum.fill(0);
        // Steps are small integers: buckets.
        self.start_pass(state, state, true);
        let goal = self.goal();
        let goal_slot = self.base_cost.len() as u32 - 1;
        while let Some((c, f)) = self.queue.pop() {
            let fi = f as usize;
            if self.done[fi] || self.fact_cost[fi] != c {
                continue;
            }
            self.done[fi] = true;
            if stop(fi) {
                break;
            }
            for &o in self.pre_of.row(fi) {
                let oi = o as usize;
                self.op_sum[oi] = self.op_sum[oi].saturating_add(c);
                self.unsat[oi] -= 1;
                if self.unsat[oi] != 0 {
                    continue;
                }
                let nc = self.op_sum[oi].saturating_add(u64::from(self.slot[oi] != goal_slot));
                for &e in self.add.row(oi) {
                    let ei = e as usize;
                    if nc < self.fact_cost[ei] {
                        self.fact_cost[ei] = nc;
                        self.hadd_supporter[ei] = o;
                        self.queue.push(nc, e);
                    }
                }
            }
        }
        self.fact_cost[goal]
    }

    /// After [`Relaxed::hadd_steps_until`] from a state: the relaxed plan that h^add's
    /// supporters give for `targets` (facts the pass gave a finite cost; others are skipped).
    /// Returns its length in actions, each counted once: FF's heuristic (Hoffmann & Nebel
    /// 2001), which unlike h^add does not count an action again for each fact that needs it.
    /// Fills `out` with its actions (task indices, each once) whose preconditions all hold
    /// in that state: FF's helpful actions, the preferred operators of a greedy search.
    pub fn relaxed_plan(&mut self, targets: &[usize], out: &mut Vec<u32>) -> u64 {
        out.clear();
        self.plan_slots.clear();
        let goal_slot = self.base_cost.len() as u32 - 1;
        // `stack` is LM-cut's scratch, free between evaluations. A fact met again has its
        // supporter seen already, so marking operators alone keeps the walk linear.
        self.stack.clear();
        self.stack.extend(targets.iter().map(|&f| f as u32));
        while let Some(f) = self.stack.pop() {
            let fi = f as usize;
            if !self.done[fi] || self.fact_cost[fi] == 0 {
                continue;
            }
            let o = self.hadd_supporter[fi];
            let oi = o as usize;
            if self.op_seen[oi] {
                continue;
            }
            self.op_seen[oi] = true;
            self.seen_ops.push(o);
            if self.slot[oi] != goal_slot {
                self.plan_slots.push(self.slot[oi]);
            }
            if self.op_sum[oi] == 0 {
                if self.slot[oi] != goal_slot {
                    out.push(self.slot[oi]);
                }
            } else {
                self.stack.extend_from_slice(self.pre.row(oi));
            }
        }
        for o in self.seen_ops.drain(..) {
            self.op_seen[o as usize] = false;
        }
        out.sort_unstable();
        out.dedup();
        // An action's conditional effects are operators of their own, sharing its slot.
        self.plan_slots.sort_unstable();
        self.plan_slots.dedup();
        self.plan_slots.len() as u64
    }

    /// h^max of `state` (`INF` for a relaxed dead end).
    pub fn hmax(&mut self, state: &[u64]) -> u64 {
        self.cost.clone_from(&self.base_cost);
        self.hmax_pass(state, state, true)
    }

    /// The goal zone: the facts from which GOAL is reached along zero-cost edges of the
    /// justification graph (an operator's supporter → each of its adds), marked depth first
    /// from GOAL as Helmert & Domshlak's recursive definition reads.
    ///
    /// Before following a zero-cost operator to its supporter, ties are broken as Fast
    /// Downward's LM-cut does by default (Fickert 2020, "Beating LM-cut with LM-cut"): among
    /// the preconditions as costly as the supporter, the first that is already in the zone or
    /// that no zero-cost operator adds (it is on the zone's border) becomes the supporter.
    /// The zone then stops there, and the cut is found in front of it. Any costliest
    /// precondition is a valid supporter, so h^max and the incremental passes are unchanged.
    /// On visit-all grids this is the difference between cutting one cell per round and
    /// letting one cut pay for several cells: 8 instead of 4 on a 3×3 grid.
    fn mark_goal_zone(&mut self) {
        self.goal_zone.fill(false);
        self.zone = match self.zone.checked_add(1) {
            Some(z) => z,
            None => {
                self.adds_zone.fill(0);
                1
            }
        };
        self.frames.clear();
        let goal = self.goal() as u32;
        self.goal_zone[goal as usize] = true;
        self.frames.push((goal, 0));
        while let Some(&mut (f, ref mut next)) = self.frames.last_mut() {
            let Some(&o) = self.add_of.row(f as usize).get(*next as usize) else {
                self.frames.pop();
                continue;
            };
            *next += 1;
            let oi = o as usize;
            // Every adder of every zone fact passes here.
            self.adds_zone[oi] = self.zone;
            if self.pcf[oi] == u32::MAX || self.cost[self.slot[oi] as usize] != 0 {
                continue;
            }
            self.break_supporter_ties(oi);
            let p = self.pcf[oi];
            if !self.goal_zone[p as usize] {
                self.goal_zone[p as usize] = true;
                self.frames.push((p, 0));
            }
        }
    }

    /// Operator `oi`'s supporter, among its costliest preconditions: the first already in the
    /// goal zone or added by no zero-cost operator, if any (see [`Relaxed::mark_goal_zone`]).
    fn break_supporter_ties(&mut self, oi: usize) {
        let supp = self.supp_cost[oi];
        for &q in self.pre.row(oi) {
            let qi = q as usize;
            if self.fact_cost[qi] != supp {
                continue;
            }
            let border = || {
                self.add_of
                    .row(qi)
                    .iter()
                    .all(|&a| self.cost[self.slot[a as usize] as usize] != 0)
            };
            if self.goal_zone[qi] || border() {
                self.pcf[oi] = q;
                return;
            }
        }
    }

    /// LM-cut of `state` (`INF` for a relaxed dead end).
    pub fn lmcut(&mut self, state: &[u64]) -> u64 {
        self.lmcut_of_set(state, state)
    }

    /// LM-cut from the facts of a set of states ([`Relaxed::start_pass`]: `any` their
    /// union, `all` their intersection): at most the LM-cut of each of them.
    pub fn lmcut_of_set(&mut self, any: &[u64], all: &[u64]) -> u64 {
        self.cost.clone_from(&self.base_cost);
        let first = self.hmax_pass(any, all, true);
        if first == INF || first == 0 {
            return first;
        }
        // The cuts' incremental passes start from every fact's h^max: finish the pass.
        self.hmax_run(false);
        let mut h = 0u64;
        let mut hg = first;
        while hg != 0 {
            self.mark_goal_zone();
            // The facts reached from the state through operators that add no goal-zone fact,
            // and the cut: the operators reached that add one. A relaxed plan without a cut
            // operator makes only such facts true (each of its operators has its costliest
            // precondition among them, so it is not in the cut and adds only such facts), so
            // it never reaches GOAL: the cut is a landmark. Helmert & Domshlak also reach
            // the other effects of a cut operator; Fast Downward does not, and neither does
            // this: smaller cuts, so usually higher values.
            self.before_goal.fill(false);
            self.stack.clear();
            // Every fact the pass started from, complement facts included: an operator
            // whose costliest precondition is one of them is reached from the state too.
            for k in 0..self.initial.len() {
                let f = self.initial[k];
                if !self.goal_zone[f as usize] && !self.before_goal[f as usize] {
                    self.before_goal[f as usize] = true;
                    self.stack.push(f);
                }
            }
            self.cut_slots.clear();
            let mut least = INF;
            while let Some(f) = self.stack.pop() {
                for &o in self.pre_of.row(f as usize) {
                    let oi = o as usize;
                    if self.pcf[oi] != f {
                        continue;
                    }
                    if self.adds_zone[oi] == self.zone {
                        // In the cut. Its other effects are not reached through it (as in
                        // Fast Downward): a smaller cut, still a landmark.
                        let s = self.slot[oi] as usize;
                        least = least.min(self.cost[s]);
                        if !self.slot_in_cut[s] {
                            self.slot_in_cut[s] = true;
                            self.cut_slots.push(self.slot[oi]);
                        }
                    } else {
                        for &e in self.add.row(oi) {
                            if !self.before_goal[e as usize] {
                                self.before_goal[e as usize] = true;
                                self.stack.push(e);
                            }
                        }
                    }
                }
            }
            for &s in &self.cut_slots {
                self.slot_in_cut[s as usize] = false;
            }
            if least == 0 || least == INF {
                // Cannot happen (a cut's operators have positive cost, and the cut is not
                // empty while h^max > 0); stop rather than loop.
                break;
            }
            h = h.saturating_add(least);
            for &s in &self.cut_slots {
                self.cost[s as usize] -= least;
            }
            hg = self.hmax_incremental();
            #[cfg(debug_assertions)]
            self.check_incremental(any, all);
        }
        // Without conditional effects the cuts sum to at least h^max. With them, a cut's cost
        // also comes off the action's other effects, which can leave less than h^max (an
        // action whose second application fires an effect the first enabled); both values
        // are admissible, so their maximum is.
        h.max(first)
    }

    /// Debug builds: the incremental pass left every fact's h^max as a full pass computes it,
    /// and each reached operator's `pcf` a costliest precondition. The full pass runs on the
    /// side, so the cuts that follow are those a release build finds.
    #[cfg(debug_assertions)]
    fn check_incremental(&mut self, any: &[u64], all: &[u64]) {
        let (costs, pcf, supp) = (
            self.fact_cost.clone(),
            self.pcf.clone(),
            self.supp_cost.clone(),
        );
        self.hmax_pass(any, all, false);
        assert_eq!(
            costs, self.fact_cost,
            "incremental h^max differs from a full pass"
        );
        for o in 0..self.slot.len() {
            if pcf[o] != u32::MAX {
                let most = self.pre.row(o).iter().map(|&p| costs[p as usize]).max();
                assert_eq!(most, Some(supp[o]), "operator {o}'s supporter");
                assert_eq!(
                    costs[pcf[o] as usize], supp[o],
                    "operator {o}'s supporter cost"
                );
            }
        }
        (self.fact_cost, self.pcf, self.supp_cost) = (costs, pcf, supp);
    }

    /// The heuristic value of `state` (0 for [`Heuristic::Blind`]).
    pub fn eval(&mut self, which: Heuristic, state: &[u64]) -> u64 {
        match which {
            Heuristic::Blind => 0,
            Heuristic::Hmax => self.hmax(state),
            Heuristic::Lmcut => self.lmcut(state),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Bucket mode with costs on both sides of [`MAX_BUCKETS`], pushed as a pass pushes them
    /// (never below the cost last popped): every fact comes out, cheapest first, and a reset
    /// leaves nothing behind.
    #[test]
    fn the_queue_pops_cheapest_first_across_buckets_and_heap() {
        let mut q = FactQueue::default();
        q.reset(true);
        let mut pushed = Vec::new();
        for (i, c) in [0, 3, MAX_BUCKETS + 5, 3, MAX_BUCKETS - 1, 7 * MAX_BUCKETS]
            .into_iter()
            .enumerate()
        {
            q.push(c, i as u32);
            pushed.push((c, i as u32));
        }
        let mut popped = Vec::new();
        while let Some((c, f)) = q.pop() {
            if f == 1 {
                // Pushed after a pop, at the cost just popped and above the heap's least.
                q.push(MAX_BUCKETS + 2, 9);
                pushed.push((MAX_BUCKETS + 2, 9));
            }
            popped.push((c, f));
        }
        let costs: Vec<u64> = popped.iter().map(|p| p.0).collect();
        assert!(costs.windows(2).all(|w| w[0] <= w[1]), "{popped:?}");
        popped.sort_unstable();
        pushed.sort_unstable();
        assert_eq!(popped, pushed);
        q.push(2, 4);
        q.reset(true);
        assert_eq!(q.pop(), None);
    }
}
