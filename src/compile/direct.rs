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

/// Sorted, without repeats.
fn ids(table: &FluentTable, atoms: &Atoms, lits: &[Lit], pos: bool) -> Vec<AtomId> {
    let mut out: Vec<AtomId> = lits
        .iter()
        .filter(|l| l.pos == pos)
        .filter_map(|l| atoms.parsed.get(l.atom.as_str()))
        .filter_map(|a| table.id(a))
        .collect();
    out.sort_unstable();
    out.dedup();
    out
}

/// The atoms the delete relaxation reaches from the initial state: an action counts once its
/// positive preconditions are reached, a conditional effect once its positive conditions
/// are too (negative literals ignored), as in the grounder.
fn reached(task: &Task) -> HashSet<&str> {
    let mut have: HashSet<&str> = task
        .init
        .iter()
        .flat_map(|g| &g.items)
        .map(String::as_str)
        .collect();
    let holds = |have: &HashSet<&str>, lits: &[Lit]| {
        lits.iter()
            .all(|l| !l.pos || have.contains(l.atom.as_str()))
    };
    loop {
        let before = have.len();
        for a in task.blocks.iter().flat_map(|b| &b.actions) {
            if !holds(&have, &a.pre) {
                continue;
            }
            let whens = a.when.iter().filter(|w| holds(&have, &w.cond));
            let adds: Vec<&str> = a
                .eff
                .iter()
                .chain(whens.flat_map(|w| &w.eff))
                .filter(|l| l.pos)
                .map(|l| l.atom.as_str())
                .collect();
            have.extend(adds);
        }
        if have.len() == before {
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
    let reached = reached(task);
    let kept: Vec<&Action> = task
        .blocks
        .iter()
        .flat_map(|b| &b.actions)
        .filter(|a| {
            a.pre
                .iter()
                .all(|l| !l.pos || reached.contains(l.atom.as_str()))
        })
        .collect();
    let mut atoms = Atoms::default();
    let mut changed: HashSet<&str> = HashSet::new();
    for &a in &reached {
        atoms.note(a);
    }
    for l in task.goal.iter().flat_map(|g| &g.items) {
        atoms.note(&l.atom);
    }
    for a in &kept {
        for l in a.eff.iter().chain(a.when.iter().flat_map(|w| &w.eff)) {
            if reached.contains(l.atom.as_str()) {
                changed.insert(&l.atom);
            }
        }
    }
    let changed: HashSet<GroundAtom> = changed
        .iter()
        .filter_map(|a| atoms.parsed.get(a).cloned())
        .collect();
    let table = FluentTable::new(
        &atoms.symbols,
        atoms.parsed.values().cloned().collect(),
        |a| changed.contains(a),
    );
    let ids = |lits: &[Lit], pos: bool| ids(&table, &atoms, lits, pos);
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
                .filter(|w| {
                    w.cond
                        .iter()
                        .all(|l| !l.pos || reached.contains(l.atom.as_str()))
                })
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
    let mut init: Vec<AtomId> = task
        .init
        .iter()
        .flat_map(|g| &g.items)
        .filter_map(|a| atoms.parsed.get(a.as_str()))
        .filter_map(|a| table.id(a))
        .collect();
    init.sort_unstable();
    init.dedup();
    let goal: Vec<Lit> = task
        .goal
        .iter()
        .flat_map(|g| g.items.iter().cloned())
        .collect();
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
