//! Potentials that rule out final values the delete relaxation lets through.
//!
//! The relaxation's value sets ([`super::squeeze`]) miss counting arguments: every passenger
//! delivered means every lift empty, every package delivered means every truck at full
//! capacity. Such an argument is a *potential*: integer weights `w` on the atoms such that no
//! action lowers `P(s) = Σ w_a·s(a)` in any state it applies to. Then every reachable state
//! has `P ≥ P(init)`, so a set of values of a block is impossible in a final state when the
//! largest `P` over the final values, with that block within the set, is below `P(init)`.
//!
//! A linear program (microlp) looks for such weights. Its answer is never trusted as it
//! stands: the weights are scaled to integers and the proof is checked again in exact
//! integer arithmetic over every action, and values are removed only where that check
//! passes. So a wrong or inexact LP answer can cost a removal, never an exact bound.
//!
//! What an action does to an atom's truth is known where its precondition says what the atom
//! was before (the atom itself, its negation, another atom of one of its mutex groups, or an
//! atom h^2 finds mutex with it); elsewhere the change is one of two values, and the
//! potential must not drop for either. Actions h^2 finds inapplicable are left out.
//!
//! An LP over every action of an IPC task can take a second (21,136 distinct rows on
//! transport-sat11), so each block is first tested with weights only on its own atoms and on
//! the atoms only its own actions change (a package in this truck), which keeps the LP to
//! that block's actions: the other atoms weigh 0, which no action's change can make
//! negative.

use super::bits;
use super::reach::{Budget, Interrupt};
use super::squeeze::{self, NONE};
use super::targeted::Invariants;
use super::task::{MaskAction, StateTask, covers};
use microlp::{ComparisonOp, LinearExpr, OptimizationDirection, Problem, Variable};
use std::collections::{HashMap, HashSet};
use std::time::{Duration, Instant};

/// Rows up to which a test that fails on a block's own rows is tried again on all rows.
const FULL_ROWS: usize = 2_000;

/// What one action does to one atom.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Debug)]
enum Change {
    /// Always made true (it was false).
    Up,
    /// Always made false (it was true).
    Down,
    /// Made true; it may have been true already.
    MaybeUp,
    /// Made false; it may have been false already.
    MaybeDown,
}

/// The lowest change in `P` one action can make, given `w`: the proof's per-action test.
fn least_change(row: &[(u32, Change)], w: impl Fn(u32) -> i64) -> i64 {
    row.iter()
        .map(|&(a, c)| match c {
            Change::Up => w(a),
            Change::Down => -w(a),
            Change::MaybeUp => w(a).min(0),
            Change::MaybeDown => (-w(a)).min(0),
        })
        .sum()
}

/// The LPs are the price: per task, the tests stop once the task's rows plus atoms, counted
/// once per test whatever its LPs' supports, pass [`MAX_WORK`], and a task with more than
/// [`MAX_ROWS`] distinct action rows or [`MAX_ATOMS`] atoms gets none. Where values stay
/// loose, the squeeze falls back to a full search as before.
const MAX_WORK: usize = 4_000_000;
const MAX_ROWS: usize = 50_000;
const MAX_ATOMS: usize = 20_000;
/// Safety nets in time, per LP and per task: an interrupted LP removes nothing, and the
/// tests stop. So a slower machine may remove fewer values, never give another bound.
const LP_SECONDS: u64 = 1;
const PRUNE_SECONDS: u64 = 3;

/// The actions' changes on the blocks' atoms, and the atoms' places.
struct Rows {
    rows: Vec<Vec<(u32, Change)>>,
    /// The blocks' atoms, in the order of the LP's weight variables.
    atoms: Vec<u32>,
    /// Per task variable, its place in `atoms`.
    place: Vec<Option<usize>>,
    /// Per place, the rows that change its atom.
    rows_of: Vec<Vec<usize>>,
    /// Per atom, the atoms the rows that change only it and one other move it to (a truck's
    /// drive): what [`Rows::tied`] walks.
    moves: HashMap<u32, Vec<u32>>,
}

/// The atoms a potential may weigh (the others weigh 0) and the rows that change them: an
/// LP over all of a task's rows can take seconds, and most counting arguments are local.
struct Support {
    on: Vec<bool>,
    rows: Vec<usize>,
}

impl Rows {
    /// `None` where the task is out of this proof's reach (conditional effects, axioms) or
    /// over the size caps.
    fn new(
        task: &StateTask,
        reach: &[u64],
        blocks: &[Vec<u32>],
        groups: &[Vec<u32>],
        invariants: Option<&Invariants>,
    ) -> Option<Rows> {
        if !task.axioms.is_empty() {
            return None;
        }
        let n = task.words * 64;
        let mut place = vec![None; n];
        let mut atoms = Vec::new();
        for &v in blocks.iter().flatten() {
            place[v as usize] = Some(atoms.len());
            atoms.push(v);
        }
        if atoms.len() > MAX_ATOMS {
            return None;
        }
        let mut groups_of: Vec<Vec<u32>> = vec![Vec::new(); n];
        for (g, group) in groups.iter().enumerate() {
            for &v in group {
                groups_of[v as usize].push(g as u32);
            }
        }
        let mut rows = Vec::new();
        let mut known_false = vec![0u64; task.words];
        let applicable = |(i, a): &(usize, &MaskAction)| {
            covers(reach, &a.pre_pos) && invariants.is_none_or(|inv| inv.live(*i))
        };
        for (_, a) in task.actions.iter().enumerate().filter(applicable) {
            if !a.cond.is_empty() {
                return None;
            }
            known_false.copy_from_slice(&a.pre_neg);
            for p in bits::ones(&a.pre_pos) {
                if let Some(m) = invariants.and_then(|inv| inv.mutex_with(p)) {
                    for (x, y) in known_false.iter_mut().zip(m) {
                        *x |= y;
                    }
                }
                for &g in &groups_of[p] {
                    for &v in &groups[g as usize] {
                        if v as usize != p {
                            bits::set(&mut known_false, v as usize);
                        }
                    }
                }
            }
            let mut row = Vec::new();
            for k in 0..task.words {
                let touched = (a.add[k] | a.del[k]) & !(a.pre_pos[k] & a.add[k]);
                for i in bits::ones(&[touched]) {
                    let v = k * 64 + i;
                    if place[v].is_none() {
                        continue;
                    }
                    let before_true = bits::get(&a.pre_pos, v);
                    let before_false = bits::get(&known_false, v);
                    let change = if bits::get(&a.add, v) {
                        if before_false {
                            Change::Up
                        } else {
                            Change::MaybeUp
                        }
                    } else if before_true {
                        Change::Down
                    } else if before_false {
                        continue;
                    } else {
                        Change::MaybeDown
                    };
                    row.push((v as u32, change));
                }
            }
            if !row.is_empty() {
                rows.push(row);
            }
        }
        // Actions that differ only in atoms outside the blocks give the same row.
        rows.sort_unstable();
        rows.dedup();
        if rows.len() > MAX_ROWS {
            return None;
        }
        let mut rows_of = vec![Vec::new(); atoms.len()];
        for (r, row) in rows.iter().enumerate() {
            for &(v, _) in row {
                if let Some(p) = place[v as usize] {
                    rows_of[p].push(r);
                }
            }
        }
        let mut moves: HashMap<u32, Vec<u32>> = HashMap::new();
        for row in &rows {
            match row[..] {
                [(u, Change::Down), (v, Change::Up)] | [(v, Change::Up), (u, Change::Down)] => {
                    moves.entry(u).or_default().push(v)
                }
                _ => {}
            }
        }
        Some(Rows {
            rows,
            atoms,
            place,
            rows_of,
            moves,
        })
    }

    fn full(&self) -> Support {
        Support {
            on: vec![true; self.atoms.len()],
            rows: (0..self.rows.len()).collect(),
        }
    }

    /// The block's atoms, and each atom that only the block's rows change (a passenger
    /// aboard this lift, a package in this truck): the rows are those of the block.
    fn around(&self, block: &[u32]) -> Support {
        let mut in_rows = vec![false; self.rows.len()];
        let mut on = vec![false; self.atoms.len()];
        for p in block.iter().filter_map(|&v| self.place[v as usize]) {
            on[p] = true;
            for &r in &self.rows_of[p] {
                in_rows[r] = true;
            }
        }
        let rows: Vec<usize> = (0..self.rows.len()).filter(|&r| in_rows[r]).collect();
        for &r in &rows {
            for &(v, _) in &self.rows[r] {
                if let Some(p) = self.place[v as usize]
                    && !on[p]
                    && self.rows_of[p].iter().all(|&q| in_rows[q])
                {
                    on[p] = true;
                }
            }
        }
        Support { on, rows }
    }

    /// Whether the atoms among `values` are tied: each reaches every other through actions
    /// that only move the block from one atom to another (a truck's drive). A potential
    /// then weighs them all the same, so no LP can tell them apart.
    fn tied(&self, values: &[u32]) -> bool {
        let atoms: Vec<u32> = values.iter().copied().filter(|&v| v != NONE).collect();
        if atoms.len() < 2 {
            return false;
        }
        let reached_from = |start: u32| {
            let mut seen = HashSet::from([start]);
            let mut stack = vec![start];
            while let Some(x) = stack.pop() {
                for &y in self.moves.get(&x).into_iter().flatten() {
                    if seen.insert(y) {
                        stack.push(y);
                    }
                }
            }
            seen
        };
        // Every atom reaches the first, and the first reaches every atom.
        let from_first = reached_from(atoms[0]);
        atoms.iter().all(|a| from_first.contains(a))
            && atoms[1..]
                .iter()
                .all(|&a| reached_from(a).contains(&atoms[0]))
    }
}

/// Removes from `values` (per block, [`super::squeeze`]'s supersets of the values each
/// block takes in a final state; [`NONE`] for none of its atoms) each value that a checked
/// potential proves no final state of `task` holds. `reach`: the atoms `task`'s delete
/// relaxation reaches (only actions it reaches count). `blocks` split the visible atoms, each
/// with at most one atom true in every state `task` reaches; `groups` are mutex groups that
/// hold in every such state, and `invariants` (h^2 mutexes) too, where given. Returns the
/// number of values removed.
///
/// Per block, first one LP for every value but the initial one (a counter that must come
/// back, as a lift's load or a truck's free capacity, goes in one test), then, where that
/// fails, one per value.
pub fn prune(
    task: &StateTask,
    reach: &[u64],
    blocks: &[Vec<u32>],
    groups: &[Vec<u32>],
    invariants: Option<&Invariants>,
    values: &mut [Vec<u32>],
    budget: Budget,
) -> Result<usize, Interrupt> {
    let Some(rows) = Rows::new(task, reach, blocks, groups, invariants) else {
        return Ok(0);
    };
    let full = rows.full();
    let per_test = rows.rows.len() + rows.atoms.len();
    let started = Instant::now();
    let mut work = 0;
    let mut removed = 0;
    // Whether another test may run: `Ok(false)` once the work or the time is spent.
    let mut spend = || -> Result<bool, Interrupt> {
        if budget.cancelled() {
            return Err(Interrupt::Cancelled);
        }
        if work + per_test > MAX_WORK || started.elapsed() > Duration::from_secs(PRUNE_SECONDS) {
            return Ok(false);
        }
        work += per_test;
        Ok(true)
    };
    for b in 0..blocks.len() {
        if values[b].len() < 2 || rows.tied(&values[b]) {
            continue;
        }
        // The block's own rows first; all rows too where there are few.
        let around = rows.around(&blocks[b]);
        let proved = |only: &[Vec<u32>]| {
            impossible(task, &rows, &around, only)
                || (rows.rows.len() <= FULL_ROWS && impossible(task, &rows, &full, only))
        };
        let initial = squeeze::value(&blocks[b], &task.init);
        if values[b].contains(&initial) {
            if !spend()? {
                return Ok(removed);
            }
            let mut only = values.to_vec();
            only[b].retain(|&v| v != initial);
            if proved(&only) {
                removed += values[b].len() - 1;
                values[b] = vec![initial];
                continue;
            }
        }
        let mut i = 0;
        // A block's last value stays: without it the goal is unreachable, which the full
        // search then finds for itself. Once two atoms of a block survive their tests, the
        // block differs by two atoms between some pair of them, the most a block can; the
        // bound gains nothing from testing the rest.
        while i < values[b].len() && values[b].len() > 1 && kept_atoms(&values[b][..i]) < 2 {
            if !spend()? {
                return Ok(removed);
            }
            let mut only = values.to_vec();
            only[b] = vec![values[b][i]];
            if proved(&only) {
                values[b].remove(i);
                removed += 1;
            } else {
                i += 1;
            }
        }
    }
    Ok(removed)
}

fn kept_atoms(values: &[u32]) -> usize {
    values.iter().filter(|&&v| v != NONE).count()
}

/// Whether a potential, found by the LP and checked exactly, proves that no final state has
/// every block within `allowed`.
fn impossible(task: &StateTask, rows: &Rows, support: &Support, allowed: &[Vec<u32>]) -> bool {
    let Some(w) = solve(task, rows, support, allowed) else {
        return false;
    };
    // The LP's weights are rationals with small denominators where it finds a potential;
    // find one that makes them integers, then check the proof in integers.
    (1..=64i64).any(|k| {
        let scaled: Vec<f64> = w.iter().map(|&x| x * k as f64).collect();
        if scaled.iter().any(|s| (s - s.round()).abs() > 1e-6) {
            return false;
        }
        let ints: Vec<i64> = scaled.iter().map(|s| s.round() as i64).collect();
        proves(task, rows, allowed, &ints)
    })
}

/// The exact check: no action lowers the potential, and every final state allowed has a
/// potential below the initial state's.
fn proves(task: &StateTask, rows: &Rows, allowed: &[Vec<u32>], w: &[i64]) -> bool {
    let weight = |v: u32| rows.place[v as usize].map_or(0, |p| w[p]);
    if rows.rows.iter().any(|r| least_change(r, weight) < 0) {
        return false;
    }
    let initial: i64 = rows
        .atoms
        .iter()
        .filter(|&&v| bits::get(&task.init, v as usize))
        .map(|&v| weight(v))
        .sum();
    let mut highest = 0i64;
    for vals in allowed {
        let best = vals
            .iter()
            .map(|&v| if v == NONE { 0 } else { weight(v) })
            .max();
        match best {
            Some(m) => highest += m,
            None => return false,
        }
    }
    highest < initial
}

/// The LP: weights in [-1, 1] maximizing `P(init)` less the highest `P` over the allowed
/// final values, with no action lowering `P`. `Some(weights)` where the optimum is positive.
fn solve(
    task: &StateTask,
    rows: &Rows,
    support: &Support,
    allowed: &[Vec<u32>],
) -> Option<Vec<f64>> {
    let mut lp = Problem::new(OptimizationDirection::Maximize);
    lp.set_time_limit(Duration::from_secs(LP_SECONDS));
    let w: Vec<Option<Variable>> = rows
        .atoms
        .iter()
        .zip(&support.on)
        .map(|(&v, &on)| {
            let init = if bits::get(&task.init, v as usize) {
                1.0
            } else {
                0.0
            };
            on.then(|| lp.add_var(init, (-1.0, 1.0)))
        })
        .collect();
    let weight = |v: u32| rows.place[v as usize].and_then(|p| w[p]);
    // min(0, w) and min(0, -w), where a row needs them.
    let mut low_up: Vec<Option<Variable>> = vec![None; w.len()];
    let mut low_down: Vec<Option<Variable>> = vec![None; w.len()];
    for &(v, c) in support.rows.iter().flat_map(|&r| &rows.rows[r]) {
        let (Some(p), Some(wv)) = (rows.place[v as usize], weight(v)) else {
            continue;
        };
        let (slot, sign) = match c {
            Change::MaybeUp => (&mut low_up[p], 1.0),
            Change::MaybeDown => (&mut low_down[p], -1.0),
            _ => continue,
        };
        if slot.is_none() {
            let m = lp.add_var(0.0, (-1.0, 0.0));
            // m ≤ sign·w
            let mut e = LinearExpr::empty();
            e.add(m, 1.0);
            e.add(wv, -sign);
            lp.add_constraint(e, ComparisonOp::Le, 0.0);
            *slot = Some(m);
        }
    }
    for &r in &support.rows {
        let mut e = LinearExpr::empty();
        for &(v, c) in &rows.rows[r] {
            let (Some(p), Some(wv)) = (rows.place[v as usize], weight(v)) else {
                continue;
            };
            match c {
                Change::Up => e.add(wv, 1.0),
                Change::Down => e.add(wv, -1.0),
                Change::MaybeUp => e.add(low_up[p]?, 1.0),
                Change::MaybeDown => e.add(low_down[p]?, 1.0),
            }
        }
        lp.add_constraint(e, ComparisonOp::Ge, 0.0);
    }
    for vals in allowed {
        // A value outside the support weighs 0, as "none" does.
        let floor = if vals.iter().any(|&v| v == NONE || weight(v).is_none()) {
            0.0
        } else {
            -1.0
        };
        let u = lp.add_var(-1.0, (floor, 1.0));
        for wv in vals
            .iter()
            .filter(|&&v| v != NONE)
            .filter_map(|&v| weight(v))
        {
            let mut e = LinearExpr::empty();
            e.add(u, 1.0);
            e.add(wv, -1.0);
            lp.add_constraint(e, ComparisonOp::Ge, 0.0);
        }
    }
    let outcome = lp.solve().ok()?;
    let solution = outcome.solution()?;
    if solution.objective() <= 1e-7 {
        return None;
    }
    Some(
        w.iter()
            .map(|v| v.map_or(0.0, |v| solution.var_value(v)))
            .collect(),
    )
}
