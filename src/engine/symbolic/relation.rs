//! Transition relations over the finite-domain layout, and images by relational product.
//!
//! An action's relation `T(x, x')` is its precondition over the unprimed variables and, for
//! each finite-domain variable it writes, how the primed value follows: the value it adds
//! (adds win over deletes), or "none" where it deletes the current value and "unchanged"
//! where it deletes some other one (a delete the precondition leaves uncertain). Variables it
//! does not write are left out of `T` altogether: the image `∃x_W. S ∧ T` keeps them as they
//! are, and only the written variables' primed copies are renamed back.
//!
//! Relations are merged by disjunction, in order, while the merged diagram stays under
//! [`MERGE_NODES`] (SymBA* merges to about 100,000 nodes): a variable one relation writes and
//! another does not gets a frame (`x' = x`) in the other first. Fewer, larger relations mean
//! fewer images per layer.

use super::layout::Layout;
use crate::engine::bits;
use crate::engine::task::MaskAction;
use biodivine_lib_bdd::{Bdd, BddVariable, op_function};

/// Nodes a merged relation may reach.
pub const MERGE_NODES: usize = 20_000;

/// A transition relation over some written finite-domain variables.
#[derive(Clone, Debug)]
pub struct Relation {
    pub bdd: Bdd,
    /// The finite-domain variables written, ascending.
    pub written: Vec<u32>,
    /// Their unprimed BDD variables: what the image quantifies.
    quantify: Vec<BddVariable>,
}

impl Relation {
    /// `∃x_W. S ∧ T`, primed variables renamed to unprimed.
    pub fn image(&self, layout: &Layout, states: &Bdd) -> Bdd {
        let img = Bdd::binary_op_with_exists(states, &self.bdd, op_function::and, &self.quantify);
        unprime(layout, img)
    }

    /// The same relation where `condition` (over the design variables) holds as well.
    pub fn when(mut self, condition: &Bdd) -> Relation {
        self.bdd = self.bdd.and(condition);
        self
    }

    /// The relation of `a` over `layout`.
    pub fn of_action(layout: &Layout, a: &MaskAction) -> Relation {
        let vars = &layout.vars;
        let cube = |lits: &[(BddVariable, bool)]| vars.mk_true().select(lits);
        let mut t = vars.mk_true();
        for v in bits::ones(&a.pre_pos) {
            t = t.and(&layout.holds(v));
        }
        for v in bits::ones(&a.pre_neg) {
            t = t.and_not(&layout.holds(v));
        }
        let n = layout.fd.len();
        let (mut added, mut deleted) = (vec![0u32; n], vec![Vec::new(); n]);
        for v in bits::ones(&a.add) {
            let (f, k) = layout.place[v];
            added[f as usize] = k;
        }
        for v in bits::ones(&a.del) {
            let (f, k) = layout.place[v];
            deleted[f as usize].push(k);
        }
        let mut written = Vec::new();
        for f in 0..n {
            let eff = if added[f] != 0 {
                cube(&layout.value(f, added[f], true))
            } else if !deleted[f].is_empty() {
                // The deleted value becomes "none"; any other value stays.
                let mut is_deleted = vars.mk_false();
                for &k in &deleted[f] {
                    is_deleted = is_deleted.or(&cube(&layout.value(f, k, false)));
                }
                let none = cube(&layout.value(f, 0, true));
                is_deleted
                    .and(&none)
                    .or(&is_deleted.not().and(&frame(layout, f)))
            } else {
                continue;
            };
            t = t.and(&eff);
            written.push(f as u32);
        }
        Relation::new(layout, t, written)
    }

    fn new(layout: &Layout, bdd: Bdd, written: Vec<u32>) -> Relation {
        let quantify = written
            .iter()
            .flat_map(|&f| layout.fd[f as usize].levels.iter())
            .map(|&l| layout.unprimed(l))
            .collect();
        Relation {
            bdd,
            written,
            quantify,
        }
    }

    /// `self ∨ other`, each framed on the variables only the other writes.
    fn or(&self, other: &Relation, layout: &Layout) -> Relation {
        let mut written = self.written.clone();
        written.extend(&other.written);
        written.sort_unstable();
        written.dedup();
        let framed = |r: &Relation| {
            written
                .iter()
                .filter(|f| r.written.binary_search(f).is_err())
                .fold(r.bdd.clone(), |t, &f| t.and(&frame(layout, f as usize)))
        };
        let bdd = framed(self).or(&framed(other));
        Relation::new(layout, bdd, written)
    }

    /// The preimage of the single state `target` (its unprimed literals), as a set of
    /// unprimed states: the states from which this relation leads to `target`, under the
    /// design whose variables' values are `design` (empty outside a joint fixpoint).
    pub fn preimage_of_state(
        &self,
        layout: &Layout,
        target: &[u32],
        design: &[(BddVariable, bool)],
    ) -> Bdd {
        let mut primed = design.to_vec();
        let mut kept = Vec::new();
        for (f, &value) in target.iter().enumerate() {
            if layout.is_frozen(f) {
                continue;
            }
            if self.written.binary_search(&(f as u32)).is_ok() {
                primed.extend(layout.value(f, value, true));
            } else {
                kept.extend(layout.value(f, value, false));
            }
        }
        self.bdd.restrict(&primed).select(&kept)
    }
}

/// `x'_f = x_f`, bit by bit.
fn frame(layout: &Layout, f: usize) -> Bdd {
    let vars = &layout.vars;
    layout.fd[f].levels.iter().fold(vars.mk_true(), |t, &l| {
        t.and(
            &vars
                .mk_var(layout.unprimed(l))
                .iff(&vars.mk_var(layout.primed(l))),
        )
    })
}

/// Renames every primed variable of `b` to its unprimed twin. Only valid where `b` has no
/// unprimed variable whose primed twin it also has: then, the twins being adjacent, the
/// order is kept.
fn unprime(layout: &Layout, b: Bdd) -> Bdd {
    let mut nodes = b.to_nodes();
    for n in nodes.iter_mut().skip(2) {
        if layout.is_primed(n.var) {
            n.var = BddVariable::from_index(n.var.to_index() - 1);
        }
    }
    match Bdd::from_nodes(&nodes) {
        Ok(b) => b,
        // Cannot happen (see above); a broken order would be a bug in the image.
        Err(e) => unreachable!("renaming primed variables broke the order: {e}"),
    }
}

/// The relations of `actions`, merged in order while each merged one stays under
/// `max_nodes`.
pub fn merged(layout: &Layout, relations: &[Relation], max_nodes: usize) -> Vec<Relation> {
    let mut out: Vec<Relation> = Vec::new();
    let mut current: Option<Relation> = None;
    for r in relations {
        current = Some(match current.take() {
            None => r.clone(),
            Some(c) => {
                let m = c.or(r, layout);
                if m.bdd.size() > max_nodes {
                    out.push(c);
                    r.clone()
                } else {
                    m
                }
            }
        });
    }
    out.extend(current);
    out
}
