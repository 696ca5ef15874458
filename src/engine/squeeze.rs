//! Bounds squeezed between the delete relaxation and a pair of final states, for models too
//! large to store every reachable state (docs/concepts.md §13).
//!
//! The state variables are split into *blocks*: the mutex groups that hold from both initial
//! states (at most one of their atoms true in every state either model reaches), and every
//! other visible variable on its own. A block's *value* in a state is its true atom, or
//! [`NONE`]. Two values differ on no atom when equal and otherwise on one atom per value that
//! is an atom, so a pair's distance (SPEC §2, counted in atoms of F as SPEC §8 asks) is the
//! sum over blocks plus the static atoms on which the two initial states differ.
//!
//! From the delete relaxation, the goal's literals and the actions that can empty a group,
//! each model gets a superset of the values each block takes in its final states. The
//! largest (smallest) distance over those sets, block by block, is then an upper bound on
//! MxGD (a lower bound on MnGD). Greedy searches look for a pair of final states that meets
//! the bound, and such a pair proves the bound exact: first a final state of the human's
//! model whose every block can still meet its share, then a final state of the robot's
//! model whose every block meets it. Where the relaxation over-estimates, no such pair
//! exists, the searches give up at their cap, and the caller searches every state instead.

use super::bits;
use super::lazy::lazy_greedy;
use super::potential;
use super::reach::{Budget, Interrupt};
use super::targeted::{Invariants, Planned, astar_plan, astar_plan_until};
use super::task::{StateTask, covers};
use crate::plan::heuristic::{INF, Relaxed};

/// A block's value when none of its atoms holds.
pub const NONE: u32 = u32::MAX;

/// The atoms of F on which two values of one block differ.
fn dist(x: u32, y: u32) -> u32 {
    if x == y {
        0
    } else {
        u32::from(x != NONE) + u32::from(y != NONE)
    }
}

/// A block's value in `state`: its first variable that holds (a group holds at most one).
pub(super) fn value(block: &[u32], state: &[u64]) -> u32 {
    block
        .iter()
        .copied()
        .find(|&v| bits::get(state, v as usize))
        .unwrap_or(NONE)
}

/// Per block, a superset of the values it takes in the task's final states (sorted, [`NONE`]
/// last); `None` when some block can take none, so the goal is unreachable. `reach`: the
/// atoms the task's delete relaxation reaches (the others are false in every state, and only
/// actions it reaches count). `groups` are the mutex groups (overlapping) that hold from the
/// task's initial state: they carry the goal's literals further (an atom the goal fixes rules
/// out the rest of each group it is in, and a group that cannot become empty holds the one
/// atom left to it).
fn final_values(
    task: &StateTask,
    reach: &[u64],
    blocks: &[Vec<u32>],
    groups: &[Vec<u32>],
    invariants: Option<&Invariants>,
) -> Option<Vec<Vec<u32>>> {
    let words = task.words;
    let mut fixed_true = vec![!0u64; words];
    let mut fixed_false = vec![!0u64; words];
    if task.goal.is_empty() {
        return None;
    }
    for (p, n) in &task.goal {
        for k in 0..words {
            fixed_true[k] &= p[k];
            fixed_false[k] &= n[k];
        }
    }
    // A variable some reached action can make false.
    let mut deletable = vec![0u64; words];
    for a in task.actions.iter().filter(|a| covers(reach, &a.pre_pos)) {
        for (k, d) in deletable.iter_mut().enumerate() {
            *d |= a.del[k] & !a.add[k];
        }
        for c in a.cond.iter().filter(|c| covers(reach, &c.pos)) {
            for (k, d) in deletable.iter_mut().enumerate() {
                *d |= c.del[k] & !(a.add[k] | c.add[k]);
            }
        }
    }
    let get = |w: &[u64], v: u32| bits::get(w, v as usize);
    // Whether a group can become empty: no atom of it holds initially, or a reached action
    // deletes one and surely adds none.
    let can_empty = |g: &[u32]| {
        !g.iter().any(|&v| get(&task.init, v))
            || task.actions.iter().any(|a| {
                covers(reach, &a.pre_pos)
                    && !g.iter().any(|&v| get(&a.add, v))
                    && g.iter().any(|&v| {
                        get(&a.del, v)
                            || a.cond
                                .iter()
                                .any(|c| covers(reach, &c.pos) && get(&c.del, v))
                    })
            })
    };
    let exactly_one: Vec<bool> = groups.iter().map(|g| !can_empty(g)).collect();
    // An atom every plan makes true (a landmark: without it the goal is out of the delete
    // relaxation's reach) and no reached action makes false holds in every final state.
    let mut work = 0;
    for v in bits::ones(reach) {
        if work > MAX_LANDMARK_WORK {
            break;
        }
        if get(&task.init, v as u32) || get(&deletable, v as u32) || get(&fixed_true, v as u32) {
            continue;
        }
        let never = bits::from_indices(words, [v]);
        let without = task.relaxed_reachable_without(&never, &mut work);
        if !task.goal.iter().any(|(p, _)| covers(&without, p)) {
            bits::set(&mut fixed_true, v);
        }
    }
    for k in 0..words {
        // Never reached: false in every state.
        fixed_false[k] |= !reach[k];
    }
    loop {
        let mut changed = false;
        for (g, &one) in groups.iter().zip(&exactly_one) {
            let fixed: Vec<u32> = g.iter().copied().filter(|&v| get(&fixed_true, v)).collect();
            match fixed[..] {
                [] if one => {
                    let mut open = g.iter().copied().filter(|&v| !get(&fixed_false, v));
                    match (open.next(), open.next()) {
                        (None, _) => return None,
                        (Some(v), None) => {
                            bits::set(&mut fixed_true, v as usize);
                            changed = true;
                        }
                        _ => {}
                    }
                }
                [] => {}
                [v] => {
                    for &w in g {
                        if w != v && !get(&fixed_false, w) {
                            bits::set(&mut fixed_false, w as usize);
                            changed = true;
                        }
                    }
                }
                _ => return None,
            }
        }
        if !changed {
            break;
        }
    }
    if (0..words).any(|k| fixed_true[k] & fixed_false[k] != 0) {
        return None;
    }
    // h^2, covers and the groups, where the task has them, draw more.
    if let Some(inv) = invariants
        && !inv.propagate(&mut fixed_true, &mut fixed_false)
    {
        return None;
    }
    let can_hold = |v: u32| get(reach, v) && !get(&fixed_false, v);
    let mut out = Vec::with_capacity(blocks.len());
    for block in blocks {
        let mut vals = Vec::new();
        if let [v] = block[..] {
            if can_hold(v) {
                vals.push(v);
            }
            let mask = bits::from_indices(words, [v as usize]);
            let covered = invariants.is_some_and(|i| i.covered_by(&mask, &fixed_false));
            if !covered && (!get(&task.init, v) || get(&deletable, v)) && !get(&fixed_true, v) {
                vals.push(NONE);
            }
        } else {
            let fixed: Vec<u32> = block
                .iter()
                .copied()
                .filter(|&v| get(&fixed_true, v))
                .collect();
            match fixed[..] {
                [] => {
                    vals.extend(block.iter().copied().filter(|&v| can_hold(v)));
                    let mask = bits::from_indices(words, block.iter().map(|&v| v as usize));
                    let covered = invariants.is_some_and(|i| i.covered_by(&mask, &fixed_false));
                    if !covered && can_empty(block) {
                        vals.push(NONE);
                    }
                }
                [v] if can_hold(v) => vals.push(v),
                _ => {}
            }
        }
        if vals.is_empty() {
            return None;
        }
        vals.sort_unstable();
        out.push(vals);
    }
    Some(out)
}

/// A condition on one block's value.
#[derive(Clone, Debug, PartialEq, Eq)]
enum Cond {
    /// One of these variables holds.
    Any(Vec<u32>),
    /// None of these variables holds.
    NoneOf(Vec<u32>),
}

impl Cond {
    /// The condition "the block's value is in `ok`" on a state whose value is one of
    /// `possible`: `Ok(None)` where every possible value is in `ok`, `Err(())` where `ok` is
    /// empty.
    fn of(block: &[u32], ok: &[u32], possible: &[u32]) -> Result<Option<Cond>, ()> {
        if ok.is_empty() {
            return Err(());
        }
        if possible.iter().all(|v| ok.contains(v)) {
            return Ok(None);
        }
        Ok(Some(if ok.contains(&NONE) {
            Cond::NoneOf(block.iter().copied().filter(|v| !ok.contains(v)).collect())
        } else {
            Cond::Any(ok.to_vec())
        }))
    }

    fn holds(&self, state: &[u64]) -> bool {
        match self {
            Cond::Any(vs) => vs.iter().any(|&v| bits::get(state, v as usize)),
            Cond::NoneOf(vs) => !vs.iter().any(|&v| bits::get(state, v as usize)),
        }
    }

    /// A guide's estimate of the steps to meet it: h^add of the cheapest variable, or the
    /// variables still to be made false.
    fn steps(&self, state: &[u64], cost: &[u64]) -> u64 {
        match self {
            Cond::Any(vs) => vs.iter().map(|&v| cost[v as usize]).min().unwrap_or(INF),
            Cond::NoneOf(vs) => vs.iter().filter(|&&v| bits::get(state, v as usize)).count() as u64,
        }
    }
}

/// The conditions that keep each block at the values of `possible` (per block) that `ok`
/// keeps; `None` where it keeps none of a block's.
fn conditions(
    blocks: &[Vec<u32>],
    possible: &[Vec<u32>],
    ok: impl Fn(usize, u32) -> bool,
) -> Option<Vec<Cond>> {
    let mut out = Vec::new();
    for (b, block) in blocks.iter().enumerate() {
        let kept: Vec<u32> = possible[b].iter().copied().filter(|&v| ok(b, v)).collect();
        out.extend(Cond::of(block, &kept, &possible[b]).ok()?);
    }
    Some(out)
}

/// Lazy greedy best-first search ([`lazy_greedy`]: the length of h^add's relaxed plan for
/// the goal and the cheapest variable of each `Any` condition, FF's heuristic, plus the
/// variables `NoneOf` conditions still need false; preferred actions from that plan) for a
/// final state of `task` that meets every condition, evaluating at most `max_evaluations`
/// states and storing at most [`STORED_PER_EVALUATION`] times as many. Returns the state (if
/// found) and the states stored.
fn find(
    task: &StateTask,
    relaxed: &mut Relaxed,
    conds: &[Cond],
    max_evaluations: usize,
    budget: Budget,
) -> Result<(Option<Vec<u64>>, usize), Interrupt> {
    let wanted = final_meeting(task, conds);
    if wanted(&task.init) {
        return Ok((Some(task.init.clone()), 1));
    }
    let goal = relaxed.goal_fact();
    // Per fact, the `Any` conditions it is in: the pass may end once the goal and each of
    // them has a fact out of the queue, since facts leave it cheapest first.
    let mut any_of: Vec<Vec<u32>> = vec![Vec::new(); goal + 1];
    let mut anys = 0u32;
    for c in conds {
        if let Cond::Any(vs) = c {
            for &v in vs {
                any_of[v as usize].push(anys);
            }
            anys += 1;
        }
    }
    let mut met = vec![false; anys as usize];
    let mut targets = Vec::new();
    let mut guide = |s: &[u64], preferred: &mut Vec<u32>| -> u64 {
        met.fill(false);
        targets.clear();
        targets.push(goal);
        let mut left = anys + 1;
        let cost = relaxed.hadd_steps_until(s, |f| {
            if f == goal {
                left -= 1;
            }
            for &c in any_of.get(f).into_iter().flatten() {
                if !met[c as usize] {
                    met[c as usize] = true;
                    left -= 1;
                    // The condition's cheapest variable: the first of them out of the queue.
                    targets.push(f);
                }
            }
            left == 0
        });
        // Every target reached: the relaxed plan to all of them (the `Any` conditions'
        // cheapest atoms are among its targets), plus the atoms still to be made false.
        if cost[goal] == INF {
            return INF;
        }
        let mut rest = 0;
        for c in conds {
            match (c, c.steps(s, cost)) {
                (_, INF) => return INF,
                (Cond::NoneOf(_), steps) => rest += steps,
                (Cond::Any(_), _) => {}
            }
        }
        relaxed.relaxed_plan(&targets, preferred) + rest
    };
    let mut got = None;
    let (store, _) = lazy_greedy(
        task,
        budget,
        max_evaluations.saturating_mul(STORED_PER_EVALUATION),
        max_evaluations,
        &mut guide,
        &mut |_, s| {
            if wanted(s) {
                got = Some(s.to_vec());
            }
            got.is_none()
        },
    )?;
    Ok((got, store.len()))
}

/// Actions visited by the landmark tests of one model's value sets, in all: each test is a
/// delete-relaxed reachability pass without one atom.
const MAX_LANDMARK_WORK: usize = 20_000_000;

/// States a squeeze's lazy search may store per state it may evaluate: successors are stored
/// when generated and evaluated only when expanded.
const STORED_PER_EVALUATION: usize = 10;

/// The relaxed operators and facts a squeeze's searches may visit per search, in all their
/// evaluations: the states a greedy search may evaluate, and an A* search store, are this
/// over one evaluation's size (at most [`Input::max_states`]), so a task with many actions
/// gets fewer.
const WORK_PER_SEARCH: usize = 100_000_000;

/// A pair of final states attaining a bound, with a shortest plan (ground action indices)
/// to each: index 0 the human's, 1 the robot's.
#[derive(Clone, Debug)]
pub struct WitnessPair {
    pub value: u32,
    pub states: [Vec<u64>; 2],
    pub plans: [Vec<u32>; 2],
}

/// Both bounds, proved by their witnesses, and the states each side's searches stored.
#[derive(Clone, Debug)]
pub struct Squeezed {
    pub lower: WitnessPair,
    pub upper: WitnessPair,
    pub stored: [usize; 2],
}

/// What a squeeze gets: the two models from their initial states (human first), the blocks
/// over their visible state variables, and the static atoms on which the initial states
/// differ.
pub struct Input<'a> {
    pub tasks: [&'a StateTask; 2],
    pub blocks: &'a [Vec<u32>],
    /// Per side, the mutex groups (overlapping) that hold from its initial state.
    pub groups: [&'a [Vec<u32>]; 2],
    /// Per side, the invariants of the targeted search (h^2 mutexes, covers), where the task
    /// has them.
    pub invariants: [Option<&'a Invariants>; 2],
    pub static_difference: u32,
    /// The two tasks are the same (one model, equal initial states and actions).
    pub identical: bool,
    /// Evaluations each greedy search may make (it may store [`STORED_PER_EVALUATION`] times
    /// as many states), and states each search for a shortest plan may store.
    pub max_states: usize,
}

/// Whether a state is a final state of `task` that meets every condition.
fn final_meeting<'a>(task: &'a StateTask, conds: &'a [Cond]) -> impl Fn(&[u64]) -> bool + 'a {
    move |x| task.is_goal(x) && conds.iter().all(|c| c.holds(x))
}

/// The atoms of F on which the human's state `s` and the robot's `t` differ.
fn distance(input: &Input, s: &[u64], t: &[u64]) -> u32 {
    input.static_difference
        + input
            .blocks
            .iter()
            .map(|b| dist(value(b, s), value(b, t)))
            .sum::<u32>()
}

/// Both bounds, if pairs of final states meet the relaxation's bounds; `None` where they do
/// not (or not within the caps), or for models with derived predicates (which the
/// relaxation here does not cover).
pub fn squeeze(input: &Input, budget: Budget) -> Result<Option<Squeezed>, Interrupt> {
    let [th, tr] = input.tasks;
    if !th.axioms.is_empty() || !tr.axioms.is_empty() {
        return Ok(None);
    }
    let blocks = input.blocks;
    let [gh, gr] = input.groups;
    let [ih, ir] = input.invariants;
    // Delete-relaxed reachability, once per task: both the value sets and the potentials
    // consider only the actions it reaches.
    let reach_h = th.relaxed_reachable_atoms();
    let Some(mut vh) = final_values(th, &reach_h, blocks, gh, ih) else {
        return Ok(None);
    };
    potential::prune(th, &reach_h, blocks, gh, ih, &mut vh, budget)?;
    let vr = if input.identical {
        vh.clone()
    } else {
        let reach_r = tr.relaxed_reachable_atoms();
        let Some(mut vr) = final_values(tr, &reach_r, blocks, gr, ir) else {
            return Ok(None);
        };
        potential::prune(tr, &reach_r, blocks, gr, ir, &mut vr, budget)?;
        vr
    };
    let extreme = |b: usize, upper: bool| -> u32 {
        let ds = vh[b]
            .iter()
            .flat_map(|&x| vr[b].iter().map(move |&y| dist(x, y)));
        if upper { ds.max() } else { ds.min() }.unwrap_or(0)
    };
    // One relaxation serves both sides when their tasks are the same.
    let robot = usize::from(!input.identical);
    let mut relaxed = Vec::with_capacity(2);
    for task in &input.tasks[..=robot] {
        relaxed.push(Relaxed::within_budget(task, &budget, 0, false)?);
    }
    let caps = [0, robot].map(|r| {
        input
            .max_states
            .min(WORK_PER_SEARCH / relaxed[r].size().max(1))
    });
    let mut stored = [0usize; 2];
    let mut found: Vec<Vec<u64>> = Vec::new();
    let mut pairs = Vec::new();
    for upper in [true, false] {
        let target: Vec<u32> = (0..blocks.len()).map(|b| extreme(b, upper)).collect();
        // The human's final state: each block at a value the robot's can meet.
        let Some(s_conds) = conditions(blocks, &vh, |b, x| {
            vr[b].iter().any(|&y| dist(x, y) == target[b])
        }) else {
            return Ok(None);
        };
        let s = match found.iter().find(|s| s_conds.iter().all(|c| c.holds(s))) {
            Some(s) => s.clone(),
            None => {
                let (s, n) = find(th, &mut relaxed[0], &s_conds, caps[0], budget)?;
                stored[0] += n;
                let Some(s) = s else { return Ok(None) };
                found.push(s.clone());
                s
            }
        };
        let t = if input.identical && !upper {
            // Every block's least distance is 0 (both sides have the same values): the
            // human's final state is the robot's too.
            s.clone()
        } else {
            let at_s: Vec<u32> = blocks.iter().map(|b| value(b, &s)).collect();
            let Some(t_conds) = conditions(blocks, &vr, |b, y| dist(at_s[b], y) == target[b])
            else {
                return Ok(None);
            };
            let (t, n) = find(tr, &mut relaxed[robot], &t_conds, caps[1], budget)?;
            stored[1] += n;
            let Some(t) = t else { return Ok(None) };
            t
        };
        let bound = input.static_difference + target.iter().sum::<u32>();
        let got = distance(input, &s, &t);
        // The conditions make every block meet its share; a mismatch would be a bug in the
        // value sets, and then the pair proves nothing.
        debug_assert_eq!(got, bound, "squeezed pair off its bound");
        if got != bound {
            return Ok(None);
        }
        pairs.push((upper, target, s_conds, bound, s, t));
    }
    // Shortest plans to any final states that meet the same conditions come first: the
    // first such state A* expands has a shortest plan, and A* there is often far cheaper than
    // to the one state the greedy search happened to reach (on visit-all, that state fixes
    // where the robot ends). The pair the greedy searches found proved the bound attainable;
    // where the conditions' A* passes its cap, the plans to that pair are searched instead.
    //
    // Every state planned is kept with its shortest plan, so no state is planned twice: the
    // two pairs may share the human's state, and with identical tasks the lower pair is one
    // state twice. `exact`: A* to that one state (its own goal), else to any `wanted` state.
    let mut known: Vec<(usize, Planned)> = Vec::new();
    let mut shortest = |side: usize,
                        wanted: &dyn Fn(&[u64]) -> bool,
                        exact: Option<&[u64]>|
     -> Result<Option<Planned>, Interrupt> {
        let key = if input.identical { 0 } else { side };
        if let Some((_, found)) = known.iter().find(|(k, (st, _))| *k == key && wanted(st)) {
            return Ok(Some(found.clone()));
        }
        let task = input.tasks[side];
        let found = match exact {
            Some(state) => {
                astar_plan(task, state, budget, caps[side])?.map(|p| (state.to_vec(), p))
            }
            None => astar_plan_until(task, budget, caps[side], wanted)?,
        };
        if let Some(f) = &found {
            known.push((key, f.clone()));
        }
        Ok(found)
    };
    let mut out = Vec::new();
    for (upper, target, s_conds, bound, s, t) in pairs {
        if let Some((s2, ps)) = shortest(0, &final_meeting(th, &s_conds), None)? {
            let at_s: Vec<u32> = blocks.iter().map(|b| value(b, &s2)).collect();
            let t2 = if input.identical && !upper {
                Some((s2.clone(), ps.clone()))
            } else {
                match conditions(blocks, &vr, |b, y| dist(at_s[b], y) == target[b]) {
                    Some(t_conds) => shortest(1, &final_meeting(tr, &t_conds), None)?,
                    None => None,
                }
            };
            if let Some((t2, pt)) = t2 {
                let got = distance(input, &s2, &t2);
                debug_assert_eq!(got, bound, "shortest pair off its bound");
                if got == bound {
                    out.push(WitnessPair {
                        value: bound,
                        states: [s2, t2],
                        plans: [ps, pt],
                    });
                    continue;
                }
            }
        }
        let (Some((_, ps)), Some((_, pt))) = (
            shortest(0, &|x| x == &s[..], Some(&s))?,
            shortest(1, &|x| x == &t[..], Some(&t))?,
        ) else {
            return Ok(None);
        };
        out.push(WitnessPair {
            value: bound,
            states: [s, t],
            plans: [ps, pt],
        });
    }
    let lower = out.pop();
    let upper = out.pop();
    Ok(lower.zip(upper).map(|(lower, upper)| Squeezed {
        lower,
        upper,
        stored,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_differ_by_their_atoms() {
        assert_eq!(dist(3, 3), 0);
        assert_eq!(dist(NONE, NONE), 0);
        assert_eq!(dist(3, NONE), 1);
        assert_eq!(dist(NONE, 4), 1);
        assert_eq!(dist(3, 4), 2);
    }

    #[test]
    fn a_condition_names_what_rules_out_the_other_values() {
        let block = [1, 2, 3];
        assert_eq!(Cond::of(&block, &[], &[1, 2]), Err(()));
        assert_eq!(Cond::of(&block, &[1, 2, NONE], &[1, 2]), Ok(None));
        assert_eq!(
            Cond::of(&block, &[2, 3], &[1, 2, 3, NONE]),
            Ok(Some(Cond::Any(vec![2, 3])))
        );
        assert_eq!(
            Cond::of(&block, &[1, NONE], &[1, 2, NONE]),
            Ok(Some(Cond::NoneOf(vec![2, 3])))
        );
    }
}
