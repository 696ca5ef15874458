//! Mutex groups of the grounded pair: sets of atoms of which no reachable state holds two.
//!
//! A group is found in two halves, because designs change initial states but not actions:
//!
//! 1. *Balance*, checked here once for the pair: every action of either model that may add
//!    an atom of the group adds at most one, and only when it requires an atom of the group
//!    that it deletes (or the one it adds). From a state with at most one atom of the group,
//!    no action then reaches a state with two. Taking actions away (a design may) keeps this.
//! 2. *The initial state*: it holds at most one atom of the group. Checked per initial state
//!    ([`MutexGroups::partition`]), so a candidate that adds `(at pkg pos2)` while
//!    `(at pkg pos1)` stays true loses that group for that design only (SPEC §8).
//!
//! Candidates come from the atoms' structure, as the lifted invariants of Fast Downward's
//! translator do (Helmert 2009): the atoms of one predicate that agree on every argument but
//! one (`(at truck1 ?l)`), extended by an atom an unbalanced action requires and deletes, or
//! by a base group holding it (`(in pkg1 ?t)` joins `(at pkg1 ?l)` because `unload` adds the
//! one and deletes the other; `(holding b1)` joins `(on b1 ?x)` because `stack` does). The
//! check, not the guess, is what makes a group valid.

use super::{AtomId, FluentTable, GroundAction, GroundModel};
use hashbrown::HashMap;
use std::collections::BTreeSet;

/// Balanced groups of the pair's state variables (atoms some action changes).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct MutexGroups {
    /// Each group's atoms, sorted; groups sorted largest first, then by their atoms. Groups
    /// overlap: an atom may be in several.
    pub groups: Vec<Vec<AtomId>>,
}

/// How many extensions a candidate may go through, and how many candidate checks in all: a
/// bound on the synthesis's time on tasks with many atoms.
const MAX_EXTENSIONS: usize = 3;
const MAX_CHECKS: usize = 200_000;

impl MutexGroups {
    /// The balanced groups of both models' actions.
    pub fn find(table: &FluentTable, models: &[GroundModel; 2]) -> MutexGroups {
        let actions: Vec<&GroundAction> = models.iter().flat_map(|m| &m.actions).collect();
        let (all_adds, adders) = adds_of(&actions);
        // Base candidates: a predicate's atoms with every argument but one fixed.
        let mut base: HashMap<(u32, usize, Vec<u32>), Vec<AtomId>> = HashMap::new();
        // Derived atoms change through their rules, which the balance check does not see.
        let derived: BTreeSet<AtomId> = models
            .iter()
            .flat_map(|m| m.axioms.iter().map(|x| x.head))
            .collect();
        for &atom in table.atom_of_var.iter().filter(|a| !derived.contains(a)) {
            let ga = &table.atoms[atom as usize];
            for c in 0..ga.args.len() {
                let mut key = ga.args.clone();
                key.remove(c);
                base.entry((ga.predicate, c, key)).or_default().push(atom);
            }
        }
        let mut of_atom: HashMap<AtomId, Vec<usize>> = HashMap::new();
        let mut bases: Vec<Vec<AtomId>> = base.into_values().filter(|g| g.len() > 1).collect();
        for g in &mut bases {
            g.sort_unstable();
        }
        bases.sort();
        for (i, g) in bases.iter().enumerate() {
            for &a in g {
                of_atom.entry(a).or_default().push(i);
            }
        }
        let mut checks = 0usize;
        let mut found: BTreeSet<Vec<AtomId>> = BTreeSet::new();
        let mut tried: BTreeSet<Vec<AtomId>> = BTreeSet::new();
        let mut queue: Vec<(Vec<AtomId>, usize)> = bases.iter().map(|g| (g.clone(), 0)).collect();
        // Which actions a check has looked at: the check's number, per action (no set to
        // allocate and clear per candidate).
        let mut seen = vec![0u32; actions.len()];
        queue.reverse();
        while let Some((g, depth)) = queue.pop() {
            if checks >= MAX_CHECKS || !tried.insert(g.clone()) {
                continue;
            }
            checks += 1;
            match check(&g, &actions, &all_adds, &adders, &mut seen, checks as u32) {
                Verdict::Balanced => {
                    found.insert(g);
                }
                Verdict::Broken => {}
                Verdict::Unbalanced(a) if depth < MAX_EXTENSIONS => {
                    // Try each group of an atom the action requires and deletes.
                    let act = actions[a];
                    // Try the atom itself, and each base group holding it.
                    for d in act.pre_pos.iter().filter(|d| act.del.contains(d)) {
                        if table.var_of[*d as usize].is_none() || derived.contains(d) {
                            continue;
                        }
                        let with = std::iter::once(std::slice::from_ref(d)).chain(
                            of_atom
                                .get(d)
                                .into_iter()
                                .flatten()
                                .map(|&b| bases[b].as_slice()),
                        );
                        for extra in with {
                            let mut ext: Vec<AtomId> = g.iter().chain(extra).copied().collect();
                            ext.sort_unstable();
                            ext.dedup();
                            queue.push((ext, depth + 1));
                        }
                    }
                }
                Verdict::Unbalanced(_) => {}
            }
        }
        // A group inside a larger one adds nothing where the larger one holds. Where it does
        // not (two boxes' places and hands form a balanced set, but it starts with both
        // boxes placed), the smaller one is kept: each box's place or hand alone holds.
        let mut groups: Vec<Vec<AtomId>> = found.into_iter().collect();
        groups.sort_by(|a, b| b.len().cmp(&a.len()).then_with(|| a.cmp(b)));
        let inits: Vec<Vec<AtomId>> = models
            .iter()
            .map(|m| {
                let mut i = m.init.clone();
                i.sort_unstable();
                i
            })
            .collect();
        let mut kept: Vec<Vec<AtomId>> = Vec::new();
        for g in groups {
            let covered =
                |k: &Vec<AtomId>| is_subset(&g, k) && inits.iter().all(|i| Self::holds_in(k, i));
            if !kept.iter().any(covered) {
                kept.push(g);
            }
        }
        MutexGroups { groups: kept }
    }

    /// Whether each of `groups` (sorted atoms) is balanced for `actions`: the check
    /// [`MutexGroups::find`] makes of each candidate, for groups found on another grounding.
    pub fn all_balanced(groups: &[Vec<AtomId>], actions: &[&GroundAction]) -> bool {
        let (all_adds, adders) = adds_of(actions);
        let mut seen = vec![0u32; actions.len()];
        groups.iter().zip(1u32..).all(|(g, stamp)| {
            matches!(
                check(g, actions, &all_adds, &adders, &mut seen, stamp),
                Verdict::Balanced
            )
        })
    }

    /// A partition of some state variables into groups that hold from `init` (sorted atom
    /// ids): largest groups first, each keeping the atoms no earlier group took, as Fast
    /// Downward's translator covers the atoms. Groups left with fewer than two atoms are
    /// dropped; their atoms stay binary.
    pub fn partition(&self, init: &[AtomId]) -> Vec<Vec<AtomId>> {
        self.partition_where(|g| Self::holds_in(g, init))
    }

    /// Whether `group` holds in the initial state `init` (sorted): at most one of its atoms.
    pub fn holds_in(group: &[AtomId], init: &[AtomId]) -> bool {
        group
            .iter()
            .filter(|a| init.binary_search(a).is_ok())
            .count()
            <= 1
    }

    /// Every group over the table's state variables.
    pub fn vars(&self, table: &crate::ground::FluentTable) -> Vec<Vec<u32>> {
        to_vars(table, self.groups.clone())
    }

    /// Every group that holds from `init` (not a partition: groups overlap), over the table's
    /// state variables.
    pub fn vars_holding_in(
        &self,
        table: &crate::ground::FluentTable,
        init: &[AtomId],
    ) -> Vec<Vec<u32>> {
        let holding = self.groups.iter().filter(|g| Self::holds_in(g, init));
        to_vars(table, holding.cloned().collect())
    }

    /// A partition as [`MutexGroups::partition`] does it, over the groups `valid` keeps.
    pub fn partition_where(&self, valid: impl Fn(&[AtomId]) -> bool) -> Vec<Vec<AtomId>> {
        let valid: Vec<&Vec<AtomId>> = self.groups.iter().filter(|g| valid(g)).collect();
        // Lazy greedy: a group's count of free atoms only falls, so a popped entry whose
        // count is still right is the largest.
        let mut heap: std::collections::BinaryHeap<(usize, std::cmp::Reverse<usize>)> = valid
            .iter()
            .enumerate()
            .map(|(i, g)| (g.len(), std::cmp::Reverse(i)))
            .collect();
        let mut taken = BTreeSet::new();
        let mut out = Vec::new();
        while let Some((count, std::cmp::Reverse(i))) = heap.pop() {
            let free: Vec<AtomId> = valid[i]
                .iter()
                .copied()
                .filter(|a| !taken.contains(a))
                .collect();
            if free.len() < 2 {
                continue;
            }
            if free.len() < count {
                heap.push((free.len(), std::cmp::Reverse(i)));
                continue;
            }
            taken.extend(free.iter().copied());
            out.push(free);
        }
        out
    }

    /// [`MutexGroups::partition`] over the table's state variables (static atoms left out).
    pub fn partition_vars(
        &self,
        table: &crate::ground::FluentTable,
        init: &[AtomId],
    ) -> Vec<Vec<u32>> {
        to_vars(table, self.partition(init))
    }

    /// A partition as [`MutexGroups::partition_where`] makes it, over the table's state
    /// variables.
    pub fn partition_vars_where(
        &self,
        table: &crate::ground::FluentTable,
        valid: impl Fn(&[AtomId]) -> bool,
    ) -> Vec<Vec<u32>> {
        to_vars(table, self.partition_where(valid))
    }

    /// A partition over the table's state variables into groups that hold from every initial
    /// state a design can produce from `init` with the atoms `adds` (sorted) its candidates
    /// may add ([`MutexGroups::holds_for_all`]).
    pub fn partition_vars_for_all(
        &self,
        table: &crate::ground::FluentTable,
        init: &[AtomId],
        adds: &[AtomId],
    ) -> Vec<Vec<u32>> {
        to_vars(
            table,
            self.partition_where(|g| MutexGroups::holds_for_all(g, init, adds)),
        )
    }

    /// Whether `group` holds in every initial state a design can produce: the most atoms of
    /// it a design can make true is the original atoms plus every candidate's adds (adds win
    /// over removes), so at most one of those means the group holds for all designs.
    pub fn holds_for_all(group: &[AtomId], init: &[AtomId], adds: &[AtomId]) -> bool {
        group
            .iter()
            .filter(|a| init.binary_search(a).is_ok() || adds.contains(a))
            .count()
            <= 1
    }
}

/// Groups of atoms as groups of the table's state variables (static atoms left out).
fn to_vars(table: &crate::ground::FluentTable, groups: Vec<Vec<AtomId>>) -> Vec<Vec<u32>> {
    groups
        .into_iter()
        .map(|g| {
            g.into_iter()
                .filter_map(|a| table.var_of[a as usize])
                .collect()
        })
        .collect()
}

/// Per action, every atom it may add (unconditionally or not), sorted; per atom, the actions
/// that may add it.
type Adds = (Vec<Vec<AtomId>>, HashMap<AtomId, Vec<usize>>);

fn adds_of(actions: &[&GroundAction]) -> Adds {
    let mut adders: HashMap<AtomId, Vec<usize>> = HashMap::new();
    let mut all_adds: Vec<Vec<AtomId>> = Vec::with_capacity(actions.len());
    for (i, a) in actions.iter().enumerate() {
        let mut added: Vec<AtomId> = a
            .add
            .iter()
            .chain(a.cond.iter().flat_map(|c| &c.add))
            .copied()
            .collect();
        added.sort_unstable();
        added.dedup();
        for &g in &added {
            adders.entry(g).or_default().push(i);
        }
        all_adds.push(added);
    }
    (all_adds, adders)
}

fn is_subset(small: &[AtomId], big: &[AtomId]) -> bool {
    small.iter().all(|a| big.binary_search(a).is_ok())
}

enum Verdict {
    Balanced,
    /// An action adds two atoms of the group: no extension repairs that.
    Broken,
    /// This action (an index) may add an atom of the group without deleting one it requires.
    Unbalanced(usize),
}

fn check(
    g: &[AtomId],
    actions: &[&GroundAction],
    all_adds: &[Vec<AtomId>],
    adders: &HashMap<AtomId, Vec<usize>>,
    seen: &mut [u32],
    stamp: u32,
) -> Verdict {
    for a in g {
        for &i in adders.get(a).into_iter().flatten() {
            if seen[i] == stamp {
                continue;
            }
            seen[i] = stamp;
            let act = actions[i];
            let in_g = |x: &AtomId| g.binary_search(x).is_ok();
            // The group's atoms the action may add: the smaller list searched in the larger.
            let adds = &all_adds[i];
            let mut added = None;
            let mut two = false;
            let mut note = |x: AtomId| match added {
                None => added = Some(x),
                Some(y) if y != x => two = true,
                _ => {}
            };
            if adds.len() <= g.len() {
                adds.iter().copied().filter(|x| in_g(x)).for_each(&mut note);
            } else {
                g.iter()
                    .copied()
                    .filter(|x| adds.binary_search(x).is_ok())
                    .for_each(&mut note);
            }
            if two {
                return Verdict::Broken;
            }
            let Some(added) = added else {
                continue;
            };
            // Every way the action adds it must be balanced on its own: it surely holds an
            // atom of the group first (its precondition, plus the condition of a conditional
            // effect) that it deletes along with the add, or the added atom itself.
            let balanced = |sure: &[&[AtomId]], dels: &[&[AtomId]]| {
                sure.iter()
                    .flat_map(|s| s.iter())
                    .any(|x| *x == added || (in_g(x) && dels.iter().any(|d| d.contains(x))))
            };
            if act.add.contains(&added) && !balanced(&[&act.pre_pos], &[&act.del]) {
                return Verdict::Unbalanced(i);
            }
            for c in act.cond.iter().filter(|c| c.add.contains(&added)) {
                if !balanced(&[&act.pre_pos, &c.pos], &[&act.del, &c.del]) {
                    return Verdict::Unbalanced(i);
                }
            }
        }
    }
    Verdict::Balanced
}

#[cfg(test)]
mod tests {
    use crate::diag::Source;
    use std::path::Path;

    /// Two boxes, each on the floor of a room or in the hand. `(at ?o ?l)` over both boxes
    /// with `(held ?o)` is balanced (no action adds two of its atoms), but the initial state
    /// places both boxes, so it is no mutex group; each box's own places and hand are.
    #[test]
    fn a_balanced_set_that_does_not_hold_keeps_the_groups_inside_it() {
        let domain = "(define (domain mover) (:requirements :strips :typing) (:types obj loc)
            (:predicates (at ?o - obj ?l - loc) (held ?o - obj) (handfree) (robot-at ?l - loc))
            (:action go :parameters (?a ?b - loc) :precondition (robot-at ?a)
              :effect (and (not (robot-at ?a)) (robot-at ?b)))
            (:action pick :parameters (?o - obj ?l - loc)
              :precondition (and (at ?o ?l) (robot-at ?l) (handfree))
              :effect (and (not (at ?o ?l)) (held ?o) (not (handfree))))
            (:action drop :parameters (?o - obj ?l - loc) :precondition (and (held ?o) (robot-at ?l))
              :effect (and (at ?o ?l) (not (held ?o)) (handfree))))";
        let problem = "(define (problem p) (:domain mover) (:objects o1 o2 - obj l1 l2 - loc)
            (:init (robot-at l1) (handfree) (at o1 l1) (at o2 l2)) (:goal (at o1 l2)))";
        let d = crate::pddl::parse_domain(&Source::new(Path::new("d.pddl"), domain));
        let p = crate::pddl::parse_problem(&Source::new(Path::new("p.pddl"), problem));
        let g =
            crate::plan::ground_task(&d.expect("domain"), &p.expect("problem")).expect("grounds");
        let groups = super::MutexGroups::find(&g.table, &g.models);
        let init = {
            let mut i = g.models[0].init.clone();
            i.sort_unstable();
            i
        };
        let holding: Vec<Vec<String>> = groups
            .partition(&init)
            .iter()
            .map(|grp| grp.iter().map(|&a| g.table.name(a).to_string()).collect())
            .collect();
        let box1 = ["(at o1 l1)", "(at o1 l2)", "(held o1)"]
            .map(String::from)
            .to_vec();
        let box2 = ["(at o2 l1)", "(at o2 l2)", "(held o2)"]
            .map(String::from)
            .to_vec();
        assert!(holding.contains(&box1), "{holding:?}");
        assert!(holding.contains(&box2), "{holding:?}");
    }

    /// Groups found on one grounding, checked against another's actions: they pass where the
    /// actions are the same, and fail where an action adds an atom of a group without
    /// deleting the one it requires (`drop` keeps `(held ?o)` here).
    #[test]
    fn groups_found_elsewhere_are_checked_against_these_actions() {
        let domain = |drop_effect: &str| {
            format!(
                "(define (domain mover) (:requirements :strips :typing) (:types obj loc)
                (:predicates (at ?o - obj ?l - loc) (held ?o - obj) (robot-at ?l - loc))
                (:action go :parameters (?a ?b - loc) :precondition (robot-at ?a)
                  :effect (and (not (robot-at ?a)) (robot-at ?b)))
                (:action pick :parameters (?o - obj ?l - loc)
                  :precondition (and (at ?o ?l) (robot-at ?l))
                  :effect (and (not (at ?o ?l)) (held ?o)))
                (:action drop :parameters (?o - obj ?l - loc)
                  :precondition (and (held ?o) (robot-at ?l)) :effect {drop_effect}))"
            )
        };
        let problem = "(define (problem p) (:domain mover) (:objects o1 - obj l1 l2 - loc)
            (:init (robot-at l1) (at o1 l1)) (:goal (at o1 l2)))";
        let ground = |d: &str| {
            let d = crate::pddl::parse_domain(&Source::new(Path::new("d.pddl"), d));
            let p = crate::pddl::parse_problem(&Source::new(Path::new("p.pddl"), problem));
            crate::plan::ground_task(&d.expect("domain"), &p.expect("problem")).expect("grounds")
        };
        let good = ground(&domain("(and (at ?o ?l) (not (held ?o)))"));
        let bad = ground(&domain("(at ?o ?l)"));
        let groups = super::MutexGroups::find(&good.table, &good.models).groups;
        let named = |g: &Vec<super::AtomId>| -> Vec<String> {
            g.iter().map(|&a| good.table.name(a).to_string()).collect()
        };
        let object = ["(at o1 l1)", "(at o1 l2)", "(held o1)"];
        assert!(groups.iter().any(|g| named(g) == object), "{groups:?}");
        // The groups by name, numbered as the other grounding numbers its atoms.
        let in_bad = |gs: &[Vec<super::AtomId>]| -> Vec<Vec<super::AtomId>> {
            let id =
                |n: &str| (0..bad.table.len() as super::AtomId).find(|&a| bad.table.name(a) == n);
            gs.iter()
                .map(|g| {
                    let mut ids: Vec<_> = named(g)
                        .iter()
                        .map(|n| id(n).expect("same atoms"))
                        .collect();
                    ids.sort_unstable();
                    ids
                })
                .collect()
        };
        fn actions(g: &super::GroundModel) -> Vec<&super::GroundAction> {
            g.actions.iter().collect()
        }
        assert!(super::MutexGroups::all_balanced(
            &groups,
            &actions(&good.models[0])
        ));
        assert!(!super::MutexGroups::all_balanced(
            &in_bad(&groups),
            &actions(&bad.models[0])
        ));
        // The robot's place alone stays balanced under the other actions.
        let place: Vec<Vec<super::AtomId>> = groups
            .iter()
            .filter(|g| named(g).iter().all(|n| n.starts_with("(robot-at")))
            .cloned()
            .collect();
        assert!(!place.is_empty());
        assert!(super::MutexGroups::all_balanced(
            &in_bad(&place),
            &actions(&bad.models[0])
        ));
    }
}
