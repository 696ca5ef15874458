//! A compiled task as a ground model, straight from its [`Task`]: what grounding its PDDL text
//! gives, without writing, parsing and grounding that text. Every compiled action has no
//! parameters, so each literal names one atom, written `(predicate object ...)`.
//!
//! `Main` plans on tasks built this way: on the paper's smaller pairs most of its time went to
//! reading its own compiled text back. The text stays what `gsd compile` writes and what Fast
//! Downward checks; the closed-loop tests check that both routes give the same optimal cost
//! after expanding the same number of states.

use super::ir::{Action, Lit, Task};
use crate::ground::{
    AtomId, CondEffect, FluentTable, Goal, GroundAction, GroundAtom, GroundModel, Symbols,
};
use hashbrown::{HashMap, HashSet};

/// The atoms a task's literals name, parsed into predicates and objects as the grounder
/// would, so that the atom table comes out as it does from the text: the same atoms, in the
/// same order.
#[derive(Default)]
struct Atoms<'a> {
    symbols: Symbols,
    predicates: HashMap<&'a str, u32>,
    objects: HashMap<&'a str, u32>,
    parsed: HashMap<&'a str, GroundAtom>,
}

impl<'a> Atoms<'a> {
    fn note(&mut self, atom: &'a str) {
        if self.parsed.contains_key(atom) {
            return;
        }
        let inner = atom
            .strip_prefix('(')
            .and_then(|s| s.strip_suffix(')'))
            .unwrap_or(atom);
        let mut words = inner.split_whitespace();
        let name = words.next().unwrap_or(inner);
        let next = self.predicates.len() as u32;
        let predicate = *self.predicates.entry(name).or_insert_with(|| {
            self.symbols.predicates.push(name.to_string());
            next
        });
        let args = words
            .map(|o| {
                let next = self.objects.len() as u32;
                *self.objects.entry(o).or_insert_with(|| {
                    self.symbols.objects.push(o.to_string());
                    next
                })
            })
            .collect();
        self.parsed.insert(atom, GroundAtom { predicate, args });
    }
}

/// Whether every positive literal names a reached atom.
fn holds(reached: &[bool], lits: &[Lit]) -> bool {
    lits.iter().all(|l| !l.pos || reached[l.atom as usize])
}

/// The atoms the delete relaxation reaches from the initial state: an action counts once its
/// positive preconditions are reached, a conditional effect once its positive conditions
/// are too (negative literals ignored), as in the grounder.
fn reached(task: &Task) -> Vec<bool> {
    let mut have = vec![false; task.atoms.len()];
    for &a in task.init.iter().flat_map(|g| &g.items) {
        have[a as usize] = true;
    }
    loop {
        let mut grew = false;
        for a in task.blocks.iter().flat_map(|b| &b.actions) {
            if !holds(&have, &a.pre) {
                continue;
            }
            // Adding as we go only reaches the fixpoint sooner.
            let mut add = |have: &mut [bool], eff: &[Lit]| {
                for l in eff {
                    if l.pos && !have[l.atom as usize] {
                        have[l.atom as usize] = true;
                        grew = true;
                    }
                }
            };
            add(&mut have, &a.eff);
            for w in &a.when {
                if holds(&have, &w.cond) {
                    add(&mut have, &w.eff);
                }
            }
        }
        if !grew {
            return have;
        }
    }
}

/// The task's atom table and its one model, by the grounder's rules: the table holds the
/// atoms the relaxation reaches and the goal's; an action whose positive precondition is
/// out of reach is dropped, literals on unreached atoms are dropped (negated, they always
/// hold), and so are effects on unreached atoms or under an unreachable condition; an atom
/// is static unless a kept action changes it. Actions are sorted by name and named as a plan
/// prints them.
pub(super) fn ground(task: &Task) -> (FluentTable, GroundModel) {
    let n = task.atoms.len();
    let reached = reached(task);
    let kept: Vec<&Action> = (task.blocks.iter())
        .flat_map(|b| &b.actions)
        .filter(|a| holds(&reached, &a.pre))
        .collect();
    let goal: Vec<Lit> = (task.goal.iter())
        .flat_map(|g| g.items.iter().copied())
        .collect();
    // The table's atoms: the reached ones and the goal's.
    let mut listed = reached.clone();
    for l in &goal {
        listed[l.atom as usize] = true;
    }
    let mut changed = vec![false; n];
    for a in &kept {
        for l in a.eff.iter().chain(a.when.iter().flat_map(|w| &w.eff)) {
            if reached[l.atom as usize] {
                changed[l.atom as usize] = true;
            }
        }
    }
    let mut atoms = Atoms::default();
    for (i, name) in task.atoms.iter().enumerate() {
        if listed[i] {
            atoms.note(name);
        }
    }
    let changed: HashSet<&GroundAtom> = (0..n)
        .filter(|&i| changed[i])
        .filter_map(|i| atoms.parsed.get(task.atoms[i].as_str()))
        .collect();
    let table = FluentTable::new(
        &atoms.symbols,
        atoms.parsed.values().cloned().collect(),
        |a| changed.contains(a),
    );
    let atom_id: Vec<Option<AtomId>> = (task.atoms.iter())
        .map(|name| atoms.parsed.get(name.as_str()).and_then(|a| table.id(a)))
        .collect();
    // Sorted, without repeats.
    let ids = |lits: &[Lit], pos: bool| {
        let mut out: Vec<AtomId> = (lits.iter())
            .filter(|l| l.pos == pos)
            .filter_map(|l| atom_id[l.atom as usize])
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    };
    let mut actions: Vec<GroundAction> = kept
        .iter()
        .filter_map(|a| {
            let (pre_pos, pre_neg) = (ids(&a.pre, true), ids(&a.pre, false));
            if pre_pos.iter().any(|x| pre_neg.contains(x)) {
                return None;
            }
            let cond = a
                .when
                .iter()
                .filter(|w| holds(&reached, &w.cond))
                .map(|w| CondEffect {
                    pos: ids(&w.cond, true),
                    neg: ids(&w.cond, false),
                    add: ids(&w.eff, true),
                    del: ids(&w.eff, false),
                })
                .filter(|c| !c.pos.iter().any(|x| c.neg.contains(x)))
                .filter(|c| !c.add.is_empty() || !c.del.is_empty())
                .collect();
            Some(GroundAction {
                name: format!("({})", a.name),
                cost: a.cost,
                pre_pos,
                pre_neg,
                add: ids(&a.eff, true),
                del: ids(&a.eff, false),
                cond,
            })
        })
        .collect();
    // In the grounder's order (by name), which is the order a search tries them in: on a
    // design task's plateau of zero-cost actions that decides how soon it meets a plan.
    actions.sort_by(|a, b| a.name.cmp(&b.name));
    let mut init: Vec<AtomId> = (task.init.iter())
        .flat_map(|g| &g.items)
        .filter_map(|&a| atom_id[a as usize])
        .collect();
    init.sort_unstable();
    init.dedup();
    let goal = Goal {
        disjuncts: vec![(ids(&goal, true), ids(&goal, false))],
    };
    let model = GroundModel {
        init,
        actions,
        axioms: Vec::new(),
        goal,
        objects: atoms.symbols.objects.len(),
        uses_costs: true,
    };
    (table, model)
}
