//! One fixpoint over every design at once.
//!
//! Each candidate modification gets a Boolean variable, ordered before the state's. The
//! initial state is a function of them (SPEC §3's `Λ`: an atom holds if a chosen candidate
//! adds it, or if it held and no chosen candidate removes it), and so are the precondition
//! literals over static atoms a candidate changes and the actions a candidate takes away.
//! The design variables never change, so one breadth-first fixpoint from the initial states
//! of all designs together holds, for each design, exactly that design's layers: a design is
//! then a cofactor ([`JointReach::for_design`]), not a search.
//!
//! The finite-domain variables are the mutex groups that hold from every design's initial
//! state ([`MutexGroups::holds_for_all`]): a group one design breaks is left binary here.

use super::SymReach;
use super::layout::Layout;
use super::relation::Relation;
use crate::engine::bits;
use crate::engine::reach::{Budget, Interrupt};
use crate::engine::task::MaskAction;
use crate::ground::mutex::MutexGroups;
use crate::ground::{AtomId, Side};
use crate::pair::{Design, Pair};
use biodivine_lib_bdd::{Bdd, BddVariable};
use std::sync::Arc;

/// The reachable states of one model under every design, as breadth-first layers over the
/// design variables and the state's.
#[derive(Clone)]
pub struct JointReach {
    pub(crate) layout: Arc<Layout>,
    actions: Arc<Vec<(u32, Relation)>>,
    layers: Vec<Bdd>,
    pub(crate) goal_states: Bdd,
    words: usize,
    /// Nodes of the reached set.
    pub nodes: usize,
}

/// Why there is no joint fixpoint for a model.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum NoJoint {
    /// Conditional effects or derived predicates, or too many variables for the library.
    Unsupported,
    /// The reached set passed this many nodes (0: the memory limit came first).
    TooLarge(usize),
    /// Turned off (`Limits::max_joint_nodes` 0).
    Off,
    /// Not finished by the time the automatic choice gave it.
    TooSlow(std::time::Duration),
}

impl std::fmt::Display for NoJoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NoJoint::Unsupported => write!(
                f,
                "conditional effects, derived predicates or too many variables"
            ),
            NoJoint::TooLarge(0) => write!(f, "the memory limit"),
            NoJoint::TooLarge(n) => write!(f, "passed {n} nodes"),
            NoJoint::Off => write!(f, "turned off"),
            NoJoint::TooSlow(t) => write!(f, "not done within {:.0} ms", t.as_secs_f64() * 1e3),
        }
    }
}

/// When a fixpoint gives up.
#[derive(Clone, Copy)]
struct Stops {
    max_nodes: usize,
    deadline: Option<std::time::Instant>,
    time: Option<std::time::Duration>,
}

/// `Λ` for one side, atom by atom, as functions of the design variables.
struct InitOf<'a> {
    pair: &'a Pair,
    side: Side,
    layout: &'a Layout,
}

impl InitOf<'_> {
    /// Whether atom `a` holds in the initial state of a design.
    fn holds(&self, a: AtomId) -> Bdd {
        let vars = &self.layout.vars;
        let mut added = vars.mk_false();
        let mut kept = if self.pair.model_init(self.side).binary_search(&a).is_ok() {
            vars.mk_true()
        } else {
            vars.mk_false()
        };
        for (i, m) in self.pair.modifications.iter().enumerate() {
            if !m.target.applies_to(self.side) {
                continue;
            }
            let x = self.layout.design(i);
            if m.add.contains(&a) {
                added = added.or(&vars.mk_var(x));
            }
            if m.remove.contains(&a) {
                kept = kept.and(&vars.mk_not_var(x));
            }
        }
        added.or(&kept)
    }
}

/// Both models' fixpoints, over one layout (so that their state sets can be compared node
/// by node: [`super::designs`]).
pub type JointPair = [JointReach; 2];

impl JointReach {
    /// Both models' fixpoints (indexed by [`Side::index`]), or why there are none.
    /// `max_nodes` caps each reached set; the memory limit is checked before each layer, as
    /// in the search from one state.
    ///
    /// The layout is shared: the mutex groups that hold from every design's initial state of
    /// both models, the causal graph of both, and, as extra binary variables that no action
    /// changes, the static atoms on which the two models' initial states can differ (so that
    /// a divergence counted on the diagrams counts them too).
    pub fn explore_both(
        pair: &Pair,
        groups: &MutexGroups,
        budget: &Budget,
        max_nodes: usize,
        time: Option<std::time::Duration>,
    ) -> Result<Result<JointPair, NoJoint>, Interrupt> {
        let deadline = time.map(|t| std::time::Instant::now() + t);
        if max_nodes == 0 {
            return Ok(Err(NoJoint::Off));
        }
        let g = &pair.grounding;
        let table = &g.table;
        let m = pair.modifications.len();
        if g.models.iter().any(|model| {
            !model.axioms.is_empty() || model.actions.iter().any(|a| !a.cond.is_empty())
        }) || !Layout::fits(table.num_vars(), m)
        {
            return Ok(Err(NoJoint::Unsupported));
        }
        let adds_of = |side: Side| {
            let mut adds: Vec<AtomId> = pair
                .modifications
                .iter()
                .filter(|x| x.target.applies_to(side))
                .flat_map(|x| x.add.iter().copied())
                .collect();
            adds.sort_unstable();
            adds.dedup();
            adds
        };
        let (adds_h, adds_r) = (adds_of(Side::Human), adds_of(Side::Robot));
        let (init_h, init_r) = (pair.model_init(Side::Human), pair.model_init(Side::Robot));
        let fd = groups.partition_vars_where(table, |gr| {
            MutexGroups::holds_for_all(gr, init_h, &adds_h)
                && MutexGroups::holds_for_all(gr, init_r, &adds_r)
        });
        let mask = |atoms: &[AtomId]| crate::engine::task::var_mask(table, atoms);
        // Actions as masks over the state variables; their static literals stay atoms, for
        // the design conditions.
        // Indexed by `Side::index`, as the models are.
        let masks: [Vec<MaskAction>; 2] = [0, 1].map(|s| {
            g.models[s]
                .actions
                .iter()
                .enumerate()
                .map(|(i, a)| MaskAction {
                    index: i as u32,
                    cost: a.cost,
                    pre_pos: mask(&a.pre_pos),
                    pre_neg: mask(&a.pre_neg),
                    add: mask(&a.add),
                    del: mask(&a.del),
                    cond: Vec::new(),
                })
                .collect()
        });
        let touched: Vec<_> = masks.iter().flatten().map(super::touched).collect();
        // Static atoms the two initial states can disagree on, under some design: found on a
        // layout with the design variables only.
        let probe = Layout::new(0, &[], &[], m);
        let mut maybe: Vec<AtomId> = init_h.iter().chain(init_r).copied().collect();
        for x in &pair.modifications {
            maybe.extend(x.add.iter().chain(&x.remove));
        }
        maybe.sort_unstable();
        maybe.dedup();
        let frozen: Vec<AtomId> = maybe
            .into_iter()
            .filter(|&a| table.is_static[a as usize] && !table.hidden[a as usize])
            .filter(|&a| {
                let h = InitOf {
                    pair,
                    side: Side::Human,
                    layout: &probe,
                }
                .holds(a);
                let r = InitOf {
                    pair,
                    side: Side::Robot,
                    layout: &probe,
                }
                .holds(a);
                !h.iff(&r).is_true()
            })
            .collect();
        let mut layout = Layout::new(table.num_vars() + frozen.len(), &fd, &touched, m);
        layout.real_vars = table.num_vars();
        let layout = Arc::new(layout);
        let stop = Stops {
            max_nodes,
            deadline,
            time,
        };
        // One model twice (the same actions, goal and initial state, every candidate for
        // both): one fixpoint serves both.
        let [r, h] = &g.models;
        let twins = r.actions == h.actions
            && r.goal == h.goal
            && init_h == init_r
            && pair
                .modifications
                .iter()
                .all(|x| x.target == crate::pair::Target::Both && x.disabled[0] == x.disabled[1]);
        let explore = |side: Side| {
            let masks = &masks[side.index()];
            Self::explore_side(pair, side, &layout, masks, &frozen, budget, stop)
        };
        let (robot, human) = if twins {
            let one = explore(Side::Robot);
            let other = match &one {
                Ok(Ok(j)) => Ok(Ok(j.clone())),
                _ => explore(Side::Human),
            };
            (one, other)
        } else {
            (explore(Side::Robot), explore(Side::Human))
        };
        Ok(match (robot?, human?) {
            (Ok(r), Ok(h)) => {
                let mut both = [r, h];
                if Side::Robot.index() != 0 {
                    both.swap(0, 1);
                }
                Ok(both)
            }
            (Err(e), _) | (_, Err(e)) => Err(e),
        })
    }

    /// One model's fixpoint over `layout`; `frozen[j]` is the static atom of layout
    /// variable `real_vars + j`.
    fn explore_side(
        pair: &Pair,
        side: Side,
        layout: &Arc<Layout>,
        masks: &[MaskAction],
        frozen: &[AtomId],
        budget: &Budget,
        stop: Stops,
    ) -> Result<Result<JointReach, NoJoint>, Interrupt> {
        let g = &pair.grounding;
        let (table, model) = (&g.table, g.model(side));
        let words = bits::words_for(table.num_vars());
        let vars = &layout.vars;
        let init_of = InitOf { pair, side, layout };
        // Per static atom, whether it holds, as a function of the design.
        let mut statics: hashbrown::HashMap<AtomId, Bdd> = hashbrown::HashMap::new();
        let mut static_holds =
            |a: AtomId| -> Bdd { statics.entry(a).or_insert_with(|| init_of.holds(a)).clone() };
        let mut actions = Vec::new();
        for (a, ma) in model.actions.iter().zip(masks) {
            if budget.cancelled() {
                return Err(Interrupt::Cancelled);
            }
            let mut cond = vars.mk_true();
            for &p in a
                .pre_pos
                .iter()
                .filter(|&&p| table.var_of[p as usize].is_none())
            {
                cond = cond.and(&static_holds(p));
            }
            for &p in a
                .pre_neg
                .iter()
                .filter(|&&p| table.var_of[p as usize].is_none())
            {
                cond = cond.and_not(&static_holds(p));
            }
            for (i, x) in pair.modifications.iter().enumerate() {
                if x.disabled[side.index()].binary_search(&ma.index).is_ok() {
                    cond = cond.and(&vars.mk_not_var(layout.design(i)));
                }
            }
            if cond.is_false() {
                continue;
            }
            let r = Relation::of_action(layout, ma).when(&cond);
            actions.push((ma.index, r));
        }
        let atom_of = |v: u32| -> AtomId {
            match (v as usize).checked_sub(layout.real_vars) {
                Some(j) => frozen[j],
                None => table.atom_of_var[v as usize],
            }
        };
        let mut start = vars.mk_true();
        for (f, var) in layout.fd.iter().enumerate() {
            let holds: Vec<Bdd> = var
                .atoms
                .iter()
                .map(|&v| init_of.holds(atom_of(v)))
                .collect();
            let value = |k: u32| vars.mk_true().select(&layout.value(f, k, false));
            let none = holds
                .iter()
                .fold(vars.mk_true(), |t, h| t.and_not(h))
                .and(&value(0));
            let some = holds.iter().enumerate().fold(vars.mk_false(), |t, (k, h)| {
                t.or(&h.and(&value(k as u32 + 1)))
            });
            start = start.and(&none.or(&some));
        }
        let mut goal = vars.mk_false();
        for (pos, neg) in &model.goal.disjuncts {
            let mut d = vars.mk_true();
            for &a in pos {
                d = match table.var_of[a as usize] {
                    Some(v) => d.and(&layout.holds(v as usize)),
                    None => d.and(&static_holds(a)),
                };
            }
            for &a in neg {
                d = match table.var_of[a as usize] {
                    Some(v) => d.and_not(&layout.holds(v as usize)),
                    None => d.and_not(&static_holds(a)),
                };
            }
            goal = goal.or(&d);
        }
        let (layers, reached) = match super::breadth_first(
            layout,
            &actions,
            start,
            budget,
            stop.max_nodes,
            stop.deadline,
        )? {
            Ok(found) => found,
            Err(super::Stop::Nodes(nodes)) => return Ok(Err(NoJoint::TooLarge(nodes))),
            Err(super::Stop::Deadline) => {
                return Ok(Err(NoJoint::TooSlow(stop.time.unwrap_or_default())));
            }
        };
        let goal_states = reached.and(&goal);
        Ok(Ok(JointReach {
            layout: layout.clone(),
            actions: Arc::new(actions),
            layers,
            goal_states,
            words,
            nodes: reached.size(),
        }))
    }

    fn cube(&self, d: &Design) -> Vec<(BddVariable, bool)> {
        let chosen = d.ids();
        (0..self.layout.design_vars)
            .map(|i| (self.layout.design(i), chosen.contains(&(i as u32))))
            .collect()
    }

    /// The search from design `d`'s initial state, as a cofactor of the fixpoint: its
    /// layers and goal states (the actions are restricted to it only when a plan is rebuilt).
    pub fn for_design(&self, d: &Design) -> SymReach {
        let cube = self.cube(d);
        let mut layers: Vec<Bdd> = self.layers.iter().map(|l| l.restrict(&cube)).collect();
        while layers.len() > 1 && layers.last().is_some_and(Bdd::is_false) {
            layers.pop();
        }
        let goal_states = self.goal_states.restrict(&cube);
        SymReach::from_parts(
            self.layout.clone(),
            self.actions.clone(),
            cube,
            layers,
            goal_states,
            self.words,
        )
    }

    /// Breadth-first layers of the fixpoint (the deepest design's depth, plus one).
    pub fn depth(&self) -> usize {
        self.layers.len()
    }
}
