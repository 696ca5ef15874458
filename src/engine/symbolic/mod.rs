//! Symbolic reachability with binary decision diagrams (biodivine-lib-bdd), done as the
//! symbolic planners do it (Gamer, SymBA*, SymK): BDD variables per finite-domain variable
//! ([`layout`]: a mutex group of `n` atoms takes `⌈log₂(n + 1)⌉` of them), ordered after the
//! causal graph, and transition relations with primed variables merged into a few
//! partitions, each image one relational product ([`relation`]).
//!
//! Breadth-first layers are kept so that a shortest plan to any final state can be rebuilt
//! backwards. Actions with conditional effects and derived predicates are not handled here;
//! the caller uses the explicit engine for such models.

pub mod designs;
pub mod joint;
pub mod layout;
pub mod relation;

use super::reach::{Budget, Interrupt};
use super::task::StateTask;
use crate::ground::{FluentTable, GroundModel};
use biodivine_lib_bdd::{Bdd, BddPointer, BddVariable};
use layout::Layout;
use relation::Relation;
use std::sync::Arc;

/// The reachable states of one model from one initial state, as BFS layers.
pub struct SymReach {
    layout: Arc<Layout>,
    /// One relation per action of the task, in the task's order: what plans are rebuilt with
    /// (shared with the joint fixpoint a view comes from).
    actions: Arc<Vec<(u32, Relation)>>,
    /// For a view of one design in a joint fixpoint, its design variables' values: the
    /// relations are restricted to them when a plan is rebuilt, not before.
    design: Vec<(BddVariable, bool)>,
    /// `layers[d]`: states first reached after `d` steps.
    layers: Vec<Bdd>,
    /// Reachable states satisfying the goal.
    pub goal_states: Bdd,
    /// Words of a state over the task's variables.
    words: usize,
    /// [`SymReach::count_reached`], once counted (the engine's cache asks often).
    reached: std::sync::OnceLock<usize>,
    /// [`SymReach::plan_to`]'s answers by target: both witnesses often end in the same final
    /// state (one final state per model is common), and each plan is a backward walk.
    plans: std::sync::Mutex<std::collections::HashMap<Vec<u64>, Vec<u32>>>,
}

/// Bytes per BDD node in biodivine-lib-bdd (a 16-bit variable and two 32-bit pointers,
/// padded), counted twice: an operation builds its result beside its operands.
pub const BDD_NODE_BYTES: usize = 24;

/// Whether every action of the model is plain STRIPS (no conditional effects), there are no
/// derived predicates, and the variables, primed and unprimed, fit the BDD library's 16-bit
/// variable ids.
pub fn supports(table: &FluentTable, model: &GroundModel) -> bool {
    Layout::fits(table.num_vars(), 0)
        && model.axioms.is_empty()
        && model.actions.iter().all(|a| a.cond.is_empty())
}

/// Variables an action reads and writes, for the causal graph.
pub(crate) fn touched(a: &crate::engine::task::MaskAction) -> (Vec<u32>, Vec<u32>) {
    let ones = |w: &[u64]| super::bits::ones(w).map(|v| v as u32).collect::<Vec<u32>>();
    let mut read = ones(&a.pre_pos);
    read.extend(ones(&a.pre_neg));
    let mut written = ones(&a.add);
    written.extend(ones(&a.del));
    (read, written)
}

impl SymReach {
    /// `groups`: mutex groups of the task's variables that hold in every state reachable
    /// from its initial state. `budget.max_states` caps the BDD nodes of the reached set;
    /// before each layer the memory limit must allow the layer's image to be as large again
    /// as the reached set.
    pub fn explore(
        table: &FluentTable,
        task: &StateTask,
        groups: &[Vec<u32>],
        budget: Budget,
    ) -> Result<SymReach, Interrupt> {
        let max_nodes = budget.max_states;
        let touched: Vec<_> = task.actions.iter().map(touched).collect();
        let layout = Arc::new(Layout::new(table.num_vars(), groups, &touched, 0));
        let vars = &layout.vars;
        let actions: Vec<(u32, Relation)> = task
            .actions
            .iter()
            .map(|a| (a.index, Relation::of_action(&layout, a)))
            .collect();
        let init = vars.mk_true().select(&layout.state(&task.init));
        // As in the explicit search: a goal unreachable with deletes ignored proves there is
        // no plan, and the search stops at the initial state (one state stored).
        let (layers, reached) = if task.goal_relaxed_reachable() {
            match breadth_first(&layout, &actions, init, &budget, max_nodes, None)? {
                Ok(found) => found,
                Err(_) => return Err(Interrupt::StateLimit(max_nodes)),
            }
        } else {
            (vec![init.clone()], init)
        };
        let mut goal = vars.mk_false();
        for (p, n) in &task.goal {
            // A disjunct asking an atom both true and false is false.
            if p.iter().zip(n).any(|(x, y)| x & y != 0) {
                continue;
            }
            let mut d = vars.mk_true();
            for v in super::bits::ones(p) {
                d = d.and(&layout.holds(v));
            }
            for v in super::bits::ones(n) {
                d = d.and_not(&layout.holds(v));
            }
            goal = goal.or(&d);
        }
        let goal_states = reached.and(&goal);
        Ok(SymReach {
            layout,
            actions: Arc::new(actions),
            design: Vec::new(),
            layers,
            goal_states,
            words: task.words,
            reached: std::sync::OnceLock::new(),
            plans: Default::default(),
        })
    }

    /// A search's result from its parts (the view of one design in a joint fixpoint).
    fn from_parts(
        layout: Arc<Layout>,
        actions: Arc<Vec<(u32, Relation)>>,
        design: Vec<(BddVariable, bool)>,
        layers: Vec<Bdd>,
        goal_states: Bdd,
        words: usize,
    ) -> SymReach {
        SymReach {
            layout,
            actions,
            design,
            layers,
            goal_states,
            words,
            reached: std::sync::OnceLock::new(),
            plans: Default::default(),
        }
    }

    /// Layers searched (the depth of the deepest state, plus one).
    pub fn depth(&self) -> usize {
        self.layers.len()
    }

    /// Stops the search at its initial state, as a search whose goal is unreachable even
    /// with deletes ignored does.
    pub fn truncate_to_init(&mut self) {
        self.layers.truncate(1);
        self.goal_states = self.layout.vars.mk_false();
        self.reached = std::sync::OnceLock::new();
        self.plans = Default::default();
    }

    /// BDD variables that are not state bits (the primed copies, and the spare when there
    /// are no state bits): every state set is free in them.
    fn free_vars(&self) -> usize {
        self.layout.vars.num_vars() as usize - self.layout.levels
    }

    /// The states reached, exactly: the layers are disjoint, and each layer's satisfying
    /// assignments, divided by the assignments of the variables it is free in, are its
    /// states. Saturates at `usize::MAX`.
    pub fn count_reached(&self) -> usize {
        *self.reached.get_or_init(|| {
            let free = self.free_vars();
            self.layers
                .iter()
                .map(|l| usize::try_from(&(l.exact_cardinality() >> free)).unwrap_or(usize::MAX))
                .fold(0, usize::saturating_add)
        })
    }

    pub fn count_goal_states(&self) -> f64 {
        self.goal_states.cardinality() / 2f64.powi(self.free_vars() as i32)
    }

    /// Every goal state as words over the state variables.
    pub fn goal_states(&self, words: usize) -> Vec<Vec<u64>> {
        let mut out = Vec::new();
        for_each_state(&self.goal_states, &self.layout, &mut |bits| {
            out.push(self.layout.decode(bits, words));
        });
        out
    }

    /// A shortest plan (model action indices) to the state `target`: backwards through the
    /// layers, the first action (in the task's order) with a predecessor in the layer above.
    pub fn plan_to(&self, target: &[u64]) -> Vec<u32> {
        if let Some(p) = self.plans.lock().ok().and_then(|m| m.get(target).cloned()) {
            return p;
        }
        let plan = self.walk_back(target);
        if let Ok(mut m) = self.plans.lock() {
            m.insert(target.to_vec(), plan.clone());
        }
        plan
    }

    /// [`SymReach::plan_to`], uncached.
    fn walk_back(&self, target: &[u64]) -> Vec<u32> {
        let lits = self.layout.state(target);
        let Some(mut depth) = self.layers.iter().position(|l| !l.select(&lits).is_false()) else {
            return Vec::new();
        };
        let mut plan = Vec::new();
        let mut cur = self.layout.values_of(target);
        while depth > 0 {
            let above = &self.layers[depth - 1];
            let step = self.actions.iter().find_map(|(index, r)| {
                let pred = r
                    .preimage_of_state(&self.layout, &cur, &self.design)
                    .and(above);
                let val = pred.first_valuation()?;
                let bits: Vec<bool> = (0..self.layout.levels)
                    .map(|l| val.value(self.layout.unprimed(l)))
                    .collect();
                Some((*index, self.layout.decode(&bits, self.words)))
            });
            let Some((index, pred)) = step else {
                // Cannot happen for a state in layer `depth`; stop rather than loop.
                break;
            };
            plan.push(index);
            cur = self.layout.values_of(&pred);
            depth -= 1;
        }
        plan.reverse();
        plan
    }
}

/// Why [`breadth_first`] stopped before its fixpoint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stop {
    /// The reached set passed its node limit, at this many nodes.
    Nodes(usize),
    Deadline,
}

/// Breadth-first layers from `start` under `actions` (their relations merged into
/// partitions first), and the reached set; `Err(Stop)` once the reached set passes
/// `max_nodes`, or `deadline`. Before each layer the memory limit must allow the layer's
/// image to be as large again as the reached set.
pub(crate) fn breadth_first(
    layout: &Layout,
    actions: &[(u32, Relation)],
    start: Bdd,
    budget: &Budget,
    max_nodes: usize,
    deadline: Option<std::time::Instant>,
) -> Result<Result<(Vec<Bdd>, Bdd), Stop>, Interrupt> {
    let mut sorted: Vec<Relation> = actions.iter().map(|(_, r)| r.clone()).collect();
    sorted.sort_by(|a, b| a.written.cmp(&b.written));
    let partitions = relation::merged(layout, &sorted, relation::MERGE_NODES);
    let vars = &layout.vars;
    let mut reached = start.clone();
    let mut frontier = start.clone();
    let mut layers = vec![start];
    while !frontier.is_false() {
        budget.reserve(
            reached.size().saturating_mul(BDD_NODE_BYTES),
            reached.size(),
        )?;
        let mut next = vars.mk_false();
        for p in &partitions {
            if budget.cancelled() {
                return Err(Interrupt::Cancelled);
            }
            if deadline.is_some_and(|d| std::time::Instant::now() > d) {
                return Ok(Err(Stop::Deadline));
            }
            next = next.or(&p.image(layout, &frontier));
        }
        let new = next.and_not(&reached);
        if new.is_false() {
            break;
        }
        reached = reached.or(&new);
        if reached.size() > max_nodes {
            return Ok(Err(Stop::Nodes(reached.size())));
        }
        frontier = new.clone();
        layers.push(new);
    }
    Ok(Ok((layers, reached)))
}

/// Calls `visit` with the state bits (by level) of every state in `set`, a BDD over the
/// layout's unprimed state variables only; levels the diagram skips take both values.
fn for_each_state(set: &Bdd, layout: &Layout, visit: &mut dyn FnMut(&[bool])) {
    let levels = layout.levels;
    if set.is_false() {
        return;
    }
    let mut bits = vec![false; levels];
    // (level, node, value of this level to try next: 0, then 1, then done)
    let mut stack: Vec<(usize, BddPointer, u8)> = vec![(0, set.root_pointer(), 0)];
    while let Some(top) = stack.last_mut() {
        let (level, node) = (top.0, top.1);
        if level == levels {
            if node.is_one() {
                visit(&bits);
            }
            stack.pop();
            continue;
        }
        if top.2 == 2 {
            stack.pop();
            continue;
        }
        let value = top.2 == 1;
        top.2 += 1;
        bits[level] = value;
        let child = if !node.is_terminal() && set.var_of(node) == layout.unprimed(level) {
            if value {
                set.high_link_of(node)
            } else {
                set.low_link_of(node)
            }
        } else {
            node
        };
        if !child.is_zero() {
            stack.push((level + 1, child, 0));
        }
    }
}
