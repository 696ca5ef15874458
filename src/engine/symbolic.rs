//! Symbolic reachability with binary decision diagrams (biodivine-lib-bdd).
//!
//! One BDD variable per state variable, no primed copies: for a STRIPS action the image of a
//! set `S` is `∃M. (S ∧ pre) ∧ eff`, where `M` are the variables the action writes. Breadth-
//! first layers are kept so that a shortest plan to any final state can be rebuilt backwards.
//! Actions with conditional effects are not handled here; the caller uses the explicit
//! engine for such models.

use super::reach::{Budget, Interrupt};
use super::task::StateTask;
use crate::ground::{FluentTable, GroundModel};
use biodivine_lib_bdd::{Bdd, BddValuation, BddVariable, BddVariableSet};

struct SymAction {
    index: u32,
    pre: Vec<(BddVariable, bool)>,
    written: Vec<BddVariable>,
    effect: Vec<(BddVariable, bool)>,
}

/// The reachable states of one model from one initial state, as BFS layers.
pub struct SymReach {
    vars: BddVariableSet,
    actions: Vec<SymAction>,
    /// `layers[d]`: states first reached after `d` steps.
    layers: Vec<Bdd>,
    /// Reachable states satisfying the goal.
    pub goal_states: Bdd,
    nvars: usize,
}

/// Bytes per BDD node in biodivine-lib-bdd (a 16-bit variable and two 32-bit pointers,
/// padded), counted twice: an operation builds its result beside its operands.
pub const BDD_NODE_BYTES: usize = 24;

/// Whether every action of the model is plain STRIPS (no conditional effects) and the
/// variables fit the BDD library's 16-bit variable ids.
pub fn supports(table: &FluentTable, model: &GroundModel) -> bool {
    table.num_vars() < u16::MAX as usize
        && model.axioms.is_empty()
        && model.actions.iter().all(|a| a.cond.is_empty())
}

fn bits_of(words: &[u64], nvars: usize) -> impl Iterator<Item = (usize, bool)> + '_ {
    (0..nvars).map(move |i| (i, words[i / 64] >> (i % 64) & 1 == 1))
}

impl SymReach {
    /// `budget.max_states` caps the BDD nodes of the reached set; before each layer the
    /// memory limit must allow the layer's image to be as large again as the reached set.
    pub fn explore(
        table: &FluentTable,
        task: &StateTask,
        budget: Budget,
    ) -> Result<SymReach, Interrupt> {
        let max_nodes = budget.max_states;
        let nvars = table.num_vars();
        // One spare variable, always false, so that a model without state variables still
        // has a well-formed variable set.
        let vars = BddVariableSet::new_anonymous(nvars as u16 + 1);
        let v = vars.variables();
        let literals = |pos: &[u64], neg: &[u64]| -> Vec<(BddVariable, bool)> {
            bits_of(pos, nvars)
                .filter(|b| b.1)
                .map(|(i, _)| (v[i], true))
                .chain(
                    bits_of(neg, nvars)
                        .filter(|b| b.1)
                        .map(|(i, _)| (v[i], false)),
                )
                .collect()
        };
        let actions: Vec<SymAction> = task
            .actions
            .iter()
            .map(|a| {
                let written: Vec<BddVariable> = (0..nvars)
                    .filter(|&i| (a.add[i / 64] | a.del[i / 64]) >> (i % 64) & 1 == 1)
                    .map(|i| v[i])
                    .collect();
                // Adds win over deletes.
                let effect = (0..nvars)
                    .filter_map(|i| {
                        let add = a.add[i / 64] >> (i % 64) & 1 == 1;
                        let del = a.del[i / 64] >> (i % 64) & 1 == 1;
                        (add || del).then_some((v[i], add))
                    })
                    .collect();
                SymAction {
                    index: a.index,
                    pre: literals(&a.pre_pos, &a.pre_neg),
                    written,
                    effect,
                }
            })
            .collect();
        let mut init: Vec<(BddVariable, bool)> =
            bits_of(&task.init, nvars).map(|(i, b)| (v[i], b)).collect();
        init.push((v[nvars], false));
        let init = vars.mk_true().select(&init);
        let mut reached = init.clone();
        let mut frontier = init.clone();
        let mut layers = vec![init];
        // As in the explicit search: a goal unreachable with deletes ignored proves there is
        // no plan, and the search stops at the initial state (one state stored).
        if !task.goal_relaxed_reachable() {
            frontier = vars.mk_false();
        }
        while !frontier.is_false() {
            if budget.cancelled() {
                return Err(Interrupt::Cancelled);
            }
            budget.reserve(
                reached.size().saturating_mul(BDD_NODE_BYTES),
                reached.size(),
            )?;
            let mut next = vars.mk_false();
            for a in &actions {
                let applicable = frontier.select(&a.pre);
                if applicable.is_false() {
                    continue;
                }
                let img = applicable.exists(&a.written).select(&a.effect);
                next = next.or(&img);
            }
            let new = next.and_not(&reached);
            if new.is_false() {
                break;
            }
            reached = reached.or(&new);
            if reached.size() > max_nodes {
                return Err(Interrupt::StateLimit(max_nodes));
            }
            frontier = new.clone();
            layers.push(new);
        }
        let mut goal = vars.mk_false();
        for (p, n) in &task.goal {
            // `select` keeps the last of two clashing literals: a contradictory disjunct
            // must be false instead.
            if p.iter().zip(n).any(|(x, y)| x & y != 0) {
                continue;
            }
            goal = goal.or(&vars.mk_true().select(&literals(p, n)));
        }
        let goal_states = reached.and(&goal);
        Ok(SymReach {
            vars,
            actions,
            layers,
            goal_states,
            nvars,
        })
    }

    /// The states reached, exactly: the layers are disjoint, and every layer fixes the spare
    /// variable to false, so a layer's satisfying assignments over all `nvars + 1` BDD
    /// variables are its states over the `nvars` state variables. Saturates at `usize::MAX`.
    pub fn count_reached(&self) -> usize {
        self.layers
            .iter()
            .map(|l| usize::try_from(&l.exact_cardinality()).unwrap_or(usize::MAX))
            .fold(0, usize::saturating_add)
    }

    pub fn count_goal_states(&self) -> f64 {
        self.goal_states.cardinality()
    }

    /// Every goal state as packed words over the state variables.
    pub fn goal_states(&self, words: usize) -> Vec<Vec<u64>> {
        let v = self.vars.variables();
        self.goal_states
            .sat_valuations()
            .map(|val: BddValuation| {
                let mut w = vec![0u64; words];
                for i in 0..self.nvars {
                    if val.value(v[i]) {
                        w[i / 64] |= 1 << (i % 64);
                    }
                }
                w
            })
            .collect()
    }

    /// A shortest plan (model action indices) to the state `target`.
    pub fn plan_to(&self, target: &[u64]) -> Vec<u32> {
        let v = self.vars.variables();
        let as_lits = |w: &[u64]| -> Vec<(BddVariable, bool)> {
            bits_of(w, self.nvars)
                .map(|(i, b)| (v[i], b))
                .chain([(v[self.nvars], false)])
                .collect()
        };
        let Some(mut depth) = self
            .layers
            .iter()
            .position(|l| !l.select(&as_lits(target)).is_false())
        else {
            return Vec::new();
        };
        let mut plan = Vec::new();
        let mut cur: Vec<u64> = target.to_vec();
        while depth > 0 {
            let lits = as_lits(&cur);
            let mut stepped = false;
            for a in &self.actions {
                // `cur` must show the action's effects; a predecessor agrees elsewhere.
                if !a.effect.iter().all(|&(x, b)| lits[x.to_index()].1 == b) {
                    continue;
                }
                let keep: Vec<(BddVariable, bool)> = lits
                    .iter()
                    .copied()
                    .filter(|(x, _)| !a.written.contains(x))
                    .collect();
                let pred = self.layers[depth - 1].select(&keep).select(&a.pre);
                if let Some(val) = pred.first_valuation() {
                    let mut w = vec![0u64; cur.len()];
                    for i in 0..self.nvars {
                        if val.value(v[i]) {
                            w[i / 64] |= 1 << (i % 64);
                        }
                    }
                    plan.push(a.index);
                    cur = w;
                    depth -= 1;
                    stepped = true;
                    break;
                }
            }
            if !stepped {
                // Cannot happen for a state in layer `depth`; stop rather than loop.
                break;
            }
        }
        plan.reverse();
        plan
    }
}
