//! A compiled task as a ground model, straight from its [`Task`]: what grounding its PDDL text
//! gives, without writing, parsing and grounding that text. Every compiled action has no
//! parameters, so each literal names one atom, written `(predicate object ...)`.
//!
//! `Main` plans on tasks built this way: on the paper's smaller pairs most of its time went to
//! reading its own compiled text back. The text stays what `gsd compile` writes and what Fast
//! Downward checks; the tests check that both routes give the same optimal costs.

use super::ir::{Lit, Task};
use crate::ground::{
    AtomId, CondEffect, FluentTable, Goal, GroundAction, GroundAtom, GroundModel, Symbols,
};
use hashbrown::{HashMap, HashSet};

/// The atoms a task's literals name, parsed into predicates and objects as the grounder
/// would, so that the atom table (and the mutex groups found over it) come out as they do
/// from the text.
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

/// The task's atom table and its one model (actions in the order the text declares them,
/// named as a plan prints them).
pub(super) fn ground(task: &Task) -> (FluentTable, GroundModel) {
    let mut atoms = Atoms::default();
    let mut changed: HashSet<&str> = HashSet::new();
    for a in task.blocks.iter().flat_map(|b| &b.actions) {
        for l in &a.pre {
            atoms.note(&l.atom);
        }
        for l in &a.eff {
            atoms.note(&l.atom);
            changed.insert(&l.atom);
        }
        for w in &a.when {
            for l in &w.cond {
                atoms.note(&l.atom);
            }
            for l in &w.eff {
                atoms.note(&l.atom);
                changed.insert(&l.atom);
            }
        }
    }
    for a in task.init.iter().flat_map(|g| &g.items) {
        atoms.note(a);
    }
    for l in task.goal.iter().flat_map(|g| &g.items) {
        atoms.note(&l.atom);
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
    let actions = task
        .blocks
        .iter()
        .flat_map(|b| &b.actions)
        .map(|a| GroundAction {
            name: format!("({})", a.name),
            cost: a.cost,
            pre_pos: ids(&table, &atoms, &a.pre, true),
            pre_neg: ids(&table, &atoms, &a.pre, false),
            add: ids(&table, &atoms, &a.eff, true),
            del: ids(&table, &atoms, &a.eff, false),
            cond: a
                .when
                .iter()
                .map(|w| CondEffect {
                    pos: ids(&table, &atoms, &w.cond, true),
                    neg: ids(&table, &atoms, &w.cond, false),
                    add: ids(&table, &atoms, &w.eff, true),
                    del: ids(&table, &atoms, &w.eff, false),
                })
                .collect(),
        })
        .collect();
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
        disjuncts: vec![(
            ids(&table, &atoms, &goal, true),
            ids(&table, &atoms, &goal, false),
        )],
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
