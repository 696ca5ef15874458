//! The grounded pair: one table of ground atoms shared by both models.

use hashbrown::HashMap;

/// Index of a ground atom in the shared [`FluentTable`].
pub type AtomId = u32;

#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct GroundAtom {
    pub predicate: u32,
    pub args: Vec<u32>,
}

/// Predicate and object names, indexed densely.
#[derive(Clone, Debug, Default)]
pub struct Symbols {
    pub predicates: Vec<String>,
    pub objects: Vec<String>,
}

impl Symbols {
    pub fn atom_name(&self, a: &GroundAtom) -> String {
        let mut s = format!("({}", self.predicates[a.predicate as usize]);
        for &o in &a.args {
            s.push(' ');
            s.push_str(&self.objects[o as usize]);
        }
        s.push(')');
        s
    }
}

/// Every ground atom of both models (SPEC §1: F), static atoms included.
///
/// Atoms no action of either model changes are *static*: they keep their initial value in
/// every reachable state, so states store only the others (the *variables*).
#[derive(Clone, Debug, Default)]
pub struct FluentTable {
    pub atoms: Vec<GroundAtom>,
    pub names: Vec<String>,
    index: HashMap<GroundAtom, AtomId>,
    pub is_static: Vec<bool>,
    /// For each atom, its bit in a state, if it is not static.
    pub var_of: Vec<Option<u32>>,
    /// For each state bit, its atom.
    pub atom_of_var: Vec<AtomId>,
    /// Atoms of the grounder's auxiliary predicates ([`super::axiomatize`]): stored in
    /// states, but not atoms of F, so never reported or counted.
    pub hidden: Vec<bool>,
}

impl FluentTable {
    pub fn new(
        symbols: &Symbols,
        mut atoms: Vec<GroundAtom>,
        changed: impl Fn(&GroundAtom) -> bool,
    ) -> Self {
        // By name: predicate, then arguments. Ranking the names once keeps the comparisons
        // free of allocation (the compiled tasks of `main` build a table per task).
        let rank = |names: &[String]| {
            let mut order: Vec<u32> = (0..names.len() as u32).collect();
            order.sort_by(|&x, &y| names[x as usize].cmp(&names[y as usize]));
            let mut rank = vec![0u32; names.len()];
            for (r, &i) in order.iter().enumerate() {
                rank[i as usize] = r as u32;
            }
            rank
        };
        let (pred_rank, obj_rank) = (rank(&symbols.predicates), rank(&symbols.objects));
        atoms.sort_by(|a, b| {
            (pred_rank[a.predicate as usize].cmp(&pred_rank[b.predicate as usize])).then_with(
                || {
                    let (x, y) = (a.args.iter(), b.args.iter());
                    x.map(|&o| obj_rank[o as usize])
                        .cmp(y.map(|&o| obj_rank[o as usize]))
                },
            )
        });
        atoms.dedup();
        let names = atoms.iter().map(|a| symbols.atom_name(a)).collect();
        let index = atoms
            .iter()
            .enumerate()
            .map(|(i, a)| (a.clone(), i as AtomId))
            .collect();
        let is_static: Vec<bool> = atoms.iter().map(|a| !changed(a)).collect();
        let mut var_of = vec![None; atoms.len()];
        let mut atom_of_var = Vec::new();
        for (i, s) in is_static.iter().enumerate() {
            if !s {
                var_of[i] = Some(atom_of_var.len() as u32);
                atom_of_var.push(i as AtomId);
            }
        }
        let hidden = atoms
            .iter()
            .map(|a| super::axiomatize::is_aux(&symbols.predicates[a.predicate as usize]))
            .collect();
        FluentTable {
            atoms,
            names,
            index,
            is_static,
            var_of,
            atom_of_var,
            hidden,
        }
    }
    pub fn len(&self) -> usize {
        self.atoms.len()
    }
    pub fn is_empty(&self) -> bool {
        self.atoms.is_empty()
    }
    pub fn id(&self, a: &GroundAtom) -> Option<AtomId> {
        self.index.get(a).copied()
    }
    pub fn name(&self, id: AtomId) -> &str {
        &self.names[id as usize]
    }
    pub fn id_by_name(&self, name: &str) -> Option<AtomId> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| i as AtomId)
    }
    pub fn num_static(&self) -> usize {
        self.is_static.iter().filter(|s| **s).count()
    }
    /// The atoms of F: every atom but the auxiliary ones.
    pub fn num_visible(&self) -> usize {
        self.hidden.iter().filter(|h| !**h).count()
    }
    pub fn num_vars(&self) -> usize {
        self.atom_of_var.len()
    }
}

/// A conditional effect `when (pos ∧ ¬neg) then add, del`, over atom ids.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct CondEffect {
    pub pos: Vec<AtomId>,
    pub neg: Vec<AtomId>,
    pub add: Vec<AtomId>,
    pub del: Vec<AtomId>,
}

/// A ground action. Preconditions may mention static atoms; engines fold those away once
/// per initial state.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct GroundAction {
    /// `(name obj ...)`, as a plan prints it.
    pub name: String,
    pub cost: u64,
    pub pre_pos: Vec<AtomId>,
    pub pre_neg: Vec<AtomId>,
    pub add: Vec<AtomId>,
    pub del: Vec<AtomId>,
    pub cond: Vec<CondEffect>,
}

/// A ground derived-predicate rule: `head` holds where `pos` hold and `neg` do not (one
/// disjunct of the rule's body). Rules are evaluated stratum by stratum after every action
/// (and on the initial state), each stratum to its least fixpoint.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct GroundAxiom {
    pub head: AtomId,
    pub pos: Vec<AtomId>,
    pub neg: Vec<AtomId>,
    pub stratum: u32,
}

/// A goal in disjunctive normal form; a plain conjunctive goal has one disjunct.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Goal {
    pub disjuncts: Vec<(Vec<AtomId>, Vec<AtomId>)>,
}

/// One grounded model (robot's or human's) over the shared table.
#[derive(Clone, Debug, Default)]
pub struct GroundModel {
    /// Sorted atom ids of the initial state.
    pub init: Vec<AtomId>,
    pub actions: Vec<GroundAction>,
    /// Derived-predicate rules, by head; their heads are atoms no action changes.
    pub axioms: Vec<GroundAxiom>,
    pub goal: Goal,
    pub objects: usize,
    pub uses_costs: bool,
}
