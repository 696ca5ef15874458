//! A ground model specialised to one initial state: static atoms folded away, actions as
//! bit masks over the state variables. This is the successor generator's input.

use super::bits::{self, words_for};
use super::codec::{Codec, PackedActions};
use super::successors::SuccessorGenerator;
use crate::ground::{AtomId, FluentTable, GroundModel};
use std::sync::Arc;

/// The state variables of `atoms` as a bit mask (static atoms left out).
pub fn var_mask(table: &FluentTable, atoms: &[AtomId]) -> Vec<u64> {
    bits::from_indices(
        words_for(table.num_vars()),
        atoms
            .iter()
            .filter_map(|&a| table.var_of[a as usize].map(|v| v as usize)),
    )
}

#[derive(Clone, Debug)]
pub struct MaskEffect {
    pub pos: Vec<u64>,
    pub neg: Vec<u64>,
    pub add: Vec<u64>,
    pub del: Vec<u64>,
}

#[derive(Clone, Debug)]
pub struct MaskAction {
    /// Index into the ground model's actions.
    pub index: u32,
    pub cost: u64,
    pub pre_pos: Vec<u64>,
    pub pre_neg: Vec<u64>,
    pub add: Vec<u64>,
    pub del: Vec<u64>,
    pub cond: Vec<MaskEffect>,
}

impl MaskAction {
    /// Whether some state leads to `target` by this action's unconditional effects: `target`
    /// holds its adds and lacks the deletes it does not add back, and the atoms it leaves
    /// alone already satisfy its precondition.
    pub fn may_lead_to(&self, target: &[u64]) -> bool {
        (0..target.len()).all(|k| {
            let touched = self.add[k] | self.del[k];
            target[k] & self.add[k] == self.add[k]
                && target[k] & self.del[k] & !self.add[k] == 0
                && self.pre_pos[k] & !touched & !target[k] == 0
                && self.pre_neg[k] & !touched & target[k] == 0
        })
    }
}

/// A derived-predicate rule over the state variables: `head` holds where `pos` hold and
/// `neg` do not.
#[derive(Clone, Debug)]
pub struct MaskAxiom {
    pub head: u32,
    pub pos: Vec<u64>,
    pub neg: Vec<u64>,
}

/// One model from one initial state, over the state variables (the non-static atoms).
#[derive(Clone, Debug)]
pub struct StateTask {
    pub words: usize,
    pub init: Vec<u64>,
    pub actions: Vec<MaskAction>,
    /// Goal disjuncts over the variables; a disjunct whose static part is false is dropped.
    pub goal: Vec<(Vec<u64>, Vec<u64>)>,
    /// The static atoms true in this initial state (the same in every reachable state).
    pub static_true: Vec<AtomId>,
    pub successors: SuccessorGenerator,
    /// How searches store this task's states (one bit per variable unless
    /// [`StateTask::with_codec`] says otherwise).
    pub codec: Arc<Codec>,
    /// The actions over packed states, where they can be applied there.
    pub packed: PackedActions,
    /// Derived-predicate rules, by stratum ([`StateTask::close`]); empty for most tasks.
    pub axioms: Vec<MaskAxiom>,
    /// Where each stratum's rules start in `axioms`, then `axioms.len()`.
    pub strata: Vec<usize>,
    /// The derived atoms' bits.
    pub derived: Vec<u64>,
}

impl StateTask {
    /// The bytes [`StateTask::new`] allocates for `model`'s actions at most: per action,
    /// four masks of `words` words, two more in the successor generator's copy of the
    /// preconditions, and four per conditional effect; per variable, the generator's list.
    /// Dense masks are what makes a model with many atoms and many actions large (160,000
    /// atoms and 320,000 actions take 38 GB), so a caller checks this against the memory
    /// limit first.
    pub fn mask_bytes(table: &FluentTable, model: &GroundModel) -> usize {
        let mask = words_for(table.num_vars()) * std::mem::size_of::<u64>();
        let per_var = table.num_vars() * std::mem::size_of::<Vec<u32>>();
        model
            .actions
            .iter()
            .map(|a| {
                std::mem::size_of::<MaskAction>()
                    + 6 * mask
                    + a.cond.len() * (std::mem::size_of::<MaskEffect>() + 4 * mask)
            })
            .fold(per_var, usize::saturating_add)
    }

    pub fn new(table: &FluentTable, model: &GroundModel, init: &[AtomId]) -> StateTask {
        let words = words_for(table.num_vars());
        let in_init = {
            let mut v = vec![false; table.len()];
            for &a in init {
                v[a as usize] = true;
            }
            v
        };
        // Literals over static atoms are decided now: `None` if false.
        let split = |pos: &[AtomId], neg: &[AtomId]| -> Option<(Vec<u64>, Vec<u64>)> {
            let mut p = vec![0u64; words];
            let mut n = vec![0u64; words];
            for &a in pos {
                match table.var_of[a as usize] {
                    Some(v) => bits::set(&mut p, v as usize),
                    None if !in_init[a as usize] => return None,
                    None => {}
                }
            }
            for &a in neg {
                match table.var_of[a as usize] {
                    Some(v) => bits::set(&mut n, v as usize),
                    None if in_init[a as usize] => return None,
                    None => {}
                }
            }
            Some((p, n))
        };
        let mask = |atoms: &[AtomId]| var_mask(table, atoms);
        let mut actions = Vec::new();
        for (i, a) in model.actions.iter().enumerate() {
            let Some((pre_pos, pre_neg)) = split(&a.pre_pos, &a.pre_neg) else {
                continue;
            };
            let cond = a
                .cond
                .iter()
                .filter_map(|c| {
                    let (pos, neg) = split(&c.pos, &c.neg)?;
                    Some(MaskEffect {
                        pos,
                        neg,
                        add: mask(&c.add),
                        del: mask(&c.del),
                    })
                })
                .collect();
            actions.push(MaskAction {
                index: i as u32,
                cost: a.cost,
                pre_pos,
                pre_neg,
                add: mask(&a.add),
                del: mask(&a.del),
                cond,
            });
        }
        let mut axioms: Vec<(u32, MaskAxiom)> = model
            .axioms
            .iter()
            .filter_map(|x| {
                let head = table.var_of[x.head as usize]?;
                let (pos, neg) = split(&x.pos, &x.neg)?;
                Some((x.stratum, MaskAxiom { head, pos, neg }))
            })
            .collect();
        axioms.sort_by_key(|(s, _)| *s);
        let mut strata = Vec::new();
        for (i, (s, _)) in axioms.iter().enumerate() {
            if i == 0 || axioms[i - 1].0 != *s {
                strata.push(i);
            }
        }
        strata.push(axioms.len());
        let axioms: Vec<MaskAxiom> = axioms.into_iter().map(|(_, a)| a).collect();
        let derived = bits::from_indices(
            words,
            model
                .axioms
                .iter()
                .filter_map(|x| table.var_of[x.head as usize].map(|v| v as usize)),
        );
        let goal = model
            .goal
            .disjuncts
            .iter()
            .filter_map(|(p, n)| split(p, n))
            .collect();
        let mut init_mask = mask(init);
        let static_true = init
            .iter()
            .copied()
            .filter(|&a| table.is_static[a as usize])
            .collect();
        let codec = Codec::identity(table.num_vars());
        close(&axioms, &strata, &derived, &mut init_mask);
        let packed = if axioms.is_empty() {
            codec.packed_actions(&actions)
        } else {
            PackedActions::none(actions.len(), codec.packed_words)
        };
        StateTask {
            words,
            init: init_mask,
            successors: SuccessorGenerator::new(table.num_vars(), &actions),
            packed,
            axioms,
            strata,
            derived,
            actions,
            goal,
            static_true,
            codec: Arc::new(codec),
        }
    }

    /// A task of `num_vars` variables, one bit each, with no ground model behind it:
    /// `actions` and the goal disjuncts `goal`, no derived predicates and no static atoms,
    /// the initial state empty (a search sets its own roots).
    pub fn from_actions(
        num_vars: usize,
        actions: Vec<MaskAction>,
        goal: Vec<(Vec<u64>, Vec<u64>)>,
    ) -> StateTask {
        let words = words_for(num_vars);
        let codec = Codec::identity(num_vars);
        StateTask {
            words,
            init: vec![0; words],
            successors: SuccessorGenerator::new(num_vars, &actions),
            packed: codec.packed_actions(&actions),
            actions,
            goal,
            static_true: Vec::new(),
            codec: Arc::new(codec),
            axioms: Vec::new(),
            strata: vec![0],
            derived: vec![0; words],
        }
    }

    /// The same task, its states stored through `codec` (which must keep every state
    /// reachable from `init` intact: built from mutex groups that hold there).
    pub fn with_codec(mut self, codec: Codec) -> StateTask {
        self.packed = self.packed_actions(&codec);
        self.codec = Arc::new(codec);
        self
    }

    /// The same task without the ground actions in `disabled` (sorted indices into the
    /// ground model's actions): a design that takes actions away.
    pub fn without_actions(self, num_vars: usize, disabled: &[u32]) -> StateTask {
        if disabled.is_empty() {
            return self;
        }
        self.keeping_actions(num_vars, |a| disabled.binary_search(&a.index).is_err())
    }

    /// The same task without the actions whose precondition holds two atoms of one of
    /// `groups` (state-variable indices; each must hold in every state reachable from
    /// `init`): they apply in no reachable state, so every search is the same, but a delete
    /// relaxation no longer uses them (Fast Downward's translator drops them too: IPC depot's
    /// `(drop h c c p)`, which needs `(lifting h c)` and `(at c p)`).
    pub fn without_mutex_preconditions(self, num_vars: usize, groups: &[Vec<u32>]) -> StateTask {
        self.keeping_actions(num_vars, |a| {
            !groups.iter().any(|g| {
                g.iter()
                    .filter(|&&v| bits::get(&a.pre_pos, v as usize))
                    .nth(1)
                    .is_some()
            })
        })
    }

    /// The same task with the actions `keep` keeps, its successor generator and packed
    /// actions rebuilt where it dropped any.
    fn keeping_actions(mut self, num_vars: usize, keep: impl Fn(&MaskAction) -> bool) -> StateTask {
        let before = self.actions.len();
        self.actions.retain(|a| keep(a));
        if self.actions.len() != before {
            self.successors = SuccessorGenerator::new(num_vars, &self.actions);
            self.packed = self.packed_actions(&self.codec.clone());
        }
        self
    }

    /// Successors computed on packed states need the action to say everything that changes:
    /// derived atoms change through their rules, so a task with rules packs nothing.
    fn packed_actions(&self, codec: &Codec) -> PackedActions {
        if self.axioms.is_empty() {
            codec.packed_actions(&self.actions)
        } else {
            PackedActions::none(self.actions.len(), codec.packed_words)
        }
    }

    /// The state `a` leads to from `s`: [`StateTask::apply`], then the derived atoms
    /// recomputed from the others.
    #[inline]
    pub fn successor(&self, a: &MaskAction, s: &[u64], out: &mut [u64]) {
        StateTask::apply(a, s, out);
        if !self.axioms.is_empty() {
            close(&self.axioms, &self.strata, &self.derived, out);
        }
    }

    /// Indices into `self.actions` of the actions applicable in `s`, ascending.
    pub fn applicable_actions(&self, s: &[u64], out: &mut Vec<u32>) {
        self.successors.applicable(s, out)
    }

    #[inline]
    pub fn applicable(a: &MaskAction, s: &[u64]) -> bool {
        bits::holds(s, &a.pre_pos, &a.pre_neg)
    }

    /// `(s \ del) ∪ add`, with conditional effects evaluated in `s`.
    pub fn apply(a: &MaskAction, s: &[u64], out: &mut [u64]) {
        for i in 0..s.len() {
            out[i] = (s[i] & !a.del[i]) | a.add[i];
        }
        if a.cond.is_empty() {
            return;
        }
        let mut add = vec![0u64; s.len()];
        let mut del = vec![0u64; s.len()];
        for c in &a.cond {
            if bits::holds(s, &c.pos, &c.neg) {
                for i in 0..s.len() {
                    add[i] |= c.add[i];
                    del[i] |= c.del[i];
                }
            }
        }
        // Unconditional and conditional effects together: adds win over deletes.
        for i in 0..s.len() {
            out[i] = (s[i] & !(a.del[i] | del[i])) | a.add[i] | add[i];
        }
    }

    /// Whether some goal disjunct's positive atoms are reachable in the delete relaxation
    /// (negative preconditions and goals ignored). When not, no plan exists: a cheap proof
    /// that spares the search, common when a human model lacks an atom it needs.
    pub fn goal_relaxed_reachable(&self) -> bool {
        let have = self.relaxed_reachable_atoms();
        self.goal.iter().any(|(p, _)| covers(&have, p))
    }

    /// The atoms reachable from the initial state in the delete relaxation (negative
    /// preconditions ignored): a superset of the atoms of every reachable state.
    pub fn relaxed_reachable_atoms(&self) -> Vec<u64> {
        self.relaxed_reachable_without(&vec![0; self.words], &mut 0)
    }

    /// [`StateTask::relaxed_reachable_atoms`] where no effect or axiom makes the atoms of
    /// `never` true (they hold only where the initial state holds them); `work` counts the
    /// actions and axioms visited.
    pub fn relaxed_reachable_without(&self, never: &[u64], work: &mut usize) -> Vec<u64> {
        let mut have = self.init.clone();
        loop {
            *work += self.actions.len() + self.axioms.len();
            let before = have.clone();
            for a in self.actions.iter().filter(|a| covers(&before, &a.pre_pos)) {
                let effects = std::iter::once(&a.add).chain(
                    a.cond
                        .iter()
                        .filter(|c| covers(&before, &c.pos))
                        .map(|c| &c.add),
                );
                for add in effects {
                    for ((h, x), n) in have.iter_mut().zip(add).zip(never) {
                        *h |= x & !n;
                    }
                }
            }
            for x in self.axioms.iter().filter(|x| covers(&before, &x.pos)) {
                if !bits::get(never, x.head as usize) {
                    bits::set(&mut have, x.head as usize);
                }
            }
            if have == before {
                break;
            }
        }
        have
    }

    pub fn is_goal(&self, s: &[u64]) -> bool {
        self.goal.iter().any(|(p, n)| bits::holds(s, p, n))
    }

    /// Per goal disjunct, the literals no action can make hold once they fail: atoms it
    /// needs that no action adds (unconditionally or not), atoms it forbids that no action
    /// deletes. Derived atoms are left out: rules, not actions, set them.
    pub fn stuck_goal_literals(&self) -> Vec<(Vec<u64>, Vec<u64>)> {
        let w = self.words;
        let (mut adds, mut dels) = (vec![0u64; w], vec![0u64; w]);
        for a in &self.actions {
            for k in 0..w {
                adds[k] |= a.add[k];
                dels[k] |= a.del[k];
            }
            for c in &a.cond {
                for k in 0..w {
                    adds[k] |= c.add[k];
                    dels[k] |= c.del[k];
                }
            }
        }
        let derived = |k: usize| self.derived.get(k).copied().unwrap_or(0);
        self.goal
            .iter()
            .map(|(p, n)| {
                (
                    (0..w).map(|k| p[k] & !adds[k] & !derived(k)).collect(),
                    (0..w).map(|k| n[k] & !dels[k] & !derived(k)).collect(),
                )
            })
            .collect()
    }
}

/// Whether `s` fails a literal of [`StateTask::stuck_goal_literals`] in every disjunct: no
/// path from it reaches the goal.
pub fn goal_stuck(stuck: &[(Vec<u64>, Vec<u64>)], s: &[u64]) -> bool {
    stuck.iter().all(|(p, n)| {
        p.iter()
            .zip(n)
            .zip(s)
            .any(|((p, n), s)| p & !s != 0 || n & s != 0)
    })
}

/// Whether `have` holds every atom of `need`.
pub fn covers(have: &[u64], need: &[u64]) -> bool {
    have.iter().zip(need).all(|(h, n)| h & n == *n)
}

/// Set `s`'s derived atoms from its other atoms: every derived atom false, then each stratum's
/// rules applied until none adds an atom (negated derived atoms are of lower strata, already
/// final).
pub fn close(axioms: &[MaskAxiom], strata: &[usize], derived: &[u64], s: &mut [u64]) {
    if axioms.is_empty() {
        return;
    }
    for (w, d) in s.iter_mut().zip(derived) {
        *w &= !d;
    }
    for k in strata.windows(2) {
        loop {
            let mut changed = false;
            for x in &axioms[k[0]..k[1]] {
                if !bits::get(s, x.head as usize) && bits::holds(s, &x.pos, &x.neg) {
                    bits::set(s, x.head as usize);
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
    }
}
