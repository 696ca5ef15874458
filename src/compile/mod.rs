//! The paper's compilations (SPEC §4) as PDDL text: `M^λ` for either bound, its flattened
//! variant, and the design compilation `M^λ_U`.
//!
//! They turn a bound into the optimal cost of one classical planning task, so that any
//! optimal planner (ours in [`crate::plan`], or Fast Downward) reproduces the engine's numbers:
//!
//! - [`bound_task`] with [`Costs::Exact`] (the default): model actions cost 0, each counted
//!   check costs 1; the optimal cost is MnGD ([`Bound::Lower`]: disagreement checks counted)
//!   or `|F| − MxGD` ([`Bound::Upper`]: agreement checks counted).
//! - [`Costs::Paper`]: the paper's magnitudes, model actions 1 and a counted check
//!   `P = 2^(|F^R|+|F^H|) + 1 = 4^|F| + 1`, which dominates any pair of plans; the bound is
//!   `⌊cost / P⌋` (or `|F|` minus it). Refused when a plan's cost could pass 2^31 − 1.
//! - [`design_task`]: the design phase first (modifications costing exactly τ), then the
//!   models, agreement checks only: a plan exists iff some design of cost τ, not excluded,
//!   gives MnGD = 0; [`design_of_plan`] reads the design back. [`design_task_priced`] is the
//!   same without a budget, each design action at its modification's cost: the optimal cost
//!   is the cheapest such design's.
//!
//! Non-unit costs in the design compilation: the budget τ is counted in cost units, one pair
//! of fluents `budget_t`/`spent_t` per unit. A modification of cost c consumes c consecutive
//! steps (right after those already spent) and the goal needs every `spent_t`, so the chosen
//! modifications cost exactly τ. Modifications of cost 0 consume none. Modifications are chosen
//! in index order, so each design has exactly one design phase (the paper's form lets a
//! planner permute them: τ! orders of one design).
//!
//! The output is deterministic: everything follows the table's and the pair's order.

mod build;
mod direct;
mod ir;

use crate::diag::Diagnostic;
use crate::engine::reach::{Budget, Interrupt};
use crate::engine::targeted::atom_keys;
use crate::engine::task::StateTask;
use crate::ground::mutex::MutexGroups;
use crate::ground::{AtomId, FluentTable, GroundAction, GroundModel};
use crate::pair::{Design, Modification, Pair};
use crate::plan;
use hashbrown::HashMap;
use std::sync::OnceLock;

/// Which bound the optimal cost gives.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Bound {
    /// MnGD: disagreement checks are counted.
    Lower,
    /// MxGD: agreement checks are counted; the bound is `|F| − count`.
    Upper,
}

impl Bound {
    pub fn name(self) -> &'static str {
        match self {
            Bound::Lower => "lower",
            Bound::Upper => "upper",
        }
    }
    pub fn parse(s: &str) -> Option<Bound> {
        match s {
            "lower" => Some(Bound::Lower),
            "upper" => Some(Bound::Upper),
            _ => None,
        }
    }
}

/// Cost magnitudes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Costs {
    /// Model actions 0, counted checks 1.
    #[default]
    Exact,
    /// The paper's: model actions 1, counted checks `4^|F| + 1`.
    Paper,
}

impl Costs {
    pub fn name(self) -> &'static str {
        match self {
            Costs::Exact => "exact",
            Costs::Paper => "paper",
        }
    }
    pub fn parse(s: &str) -> Option<Costs> {
        match s {
            "exact" => Some(Costs::Exact),
            "paper" => Some(Costs::Paper),
            _ => None,
        }
    }
}

/// What a compiled task computes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Kind {
    Bound(Bound),
    /// The design compilation for a budget τ (in cost units), or, with `None`, priced: no
    /// budget, each design action costs its modification's cost, so the optimal cost is the
    /// cheapest design's ([`design_task_priced`]).
    Design {
        budget: Option<u64>,
    },
}

/// A compiled task: the two PDDL files and how to read a plan of it back.
#[derive(Clone, Debug)]
pub struct Compiled {
    /// [`Compiled::domain`] and [`Compiled::problem`], written on the first call: `main`
    /// plans on the task itself and never reads them.
    text: OnceLock<(String, String)>,
    /// `|F|`: the atoms compared, static ones included.
    pub fluents: usize,
    pub kind: Kind,
    pub flat: bool,
    pub costs: Costs,
    /// Cost of one counted check: 1 (exact), `4^|F| + 1` (paper); 0 in the design task.
    pub check_cost: u64,
    /// Design action name (lower case, no parentheses) to modification index, sorted.
    design_actions: Vec<(String, u32)>,
    /// What the text says, before it is written.
    task: ir::Task,
    /// [`Compiled::planning_task`], once a search has asked for it.
    planning: OnceLock<Planning>,
    /// The planning task split into the robot's copy, the human's copy and the rest, once
    /// a decoupled search has asked for it; `None` where it does not split.
    split: OnceLock<Option<plan::decoupled::Split>>,
}

/// Per copy (robot's, then human's), a mask of its atoms' state bits.
type Copies = Vec<Vec<u64>>;

/// [`Compiled::planning_task`]'s model, task, copies and atom table.
type Planning = (GroundModel, StateTask, Copies, FluentTable);

impl Compiled {
    /// The compiled domain's PDDL text.
    pub fn domain(&self) -> &str {
        &self.text().0
    }

    /// The compiled problem's PDDL text.
    pub fn problem(&self) -> &str {
        &self.text().1
    }

    fn text(&self) -> &(String, String) {
        (self.text).get_or_init(|| (self.task.domain_text(), self.task.problem_text()))
    }

    /// The task's atom table and its one model, as grounding [`Compiled::domain`] and
    /// [`Compiled::problem`] would give them, without the text (`compile/direct.rs`).
    pub fn ground(&self) -> (FluentTable, GroundModel) {
        direct::ground(&self.task)
    }

    /// [`Compiled::ground`]'s model and its state task, built on the first search and kept
    /// for the next (`main` may search an upper-bound task within a bound, then optimally),
    /// the task's bit masks checked against the budget first. Its states stay one bit per
    /// atom: packing them by mutex groups, as `gsd plan` does, made `main` slower on the
    /// paper's pairs (the groups are found anew for every task, and these searches are
    /// small), and would only save memory.
    ///
    /// With them, the state bits of the robot's and the human's copies, which the decoupled
    /// search takes as its leaves, and each state variable's predicate and arguments, from
    /// which its targeted searches grow covers.
    fn planning_task(&self, budget: &Budget) -> Result<&Planning, Interrupt> {
        if let Some(t) = self.planning.get() {
            return Ok(t);
        }
        let (table, model) = self.ground();
        budget.reserve(StateTask::mask_bytes(&table, &model), 0)?;
        let task = StateTask::new(&table, &model, &model.init);
        let mut copies = vec![vec![0u64; task.words]; 2];
        for (v, &atom) in table.atom_of_var.iter().enumerate() {
            let copy = match table.name(atom).trim_start_matches('(').get(..2) {
                Some("r-") => 0,
                Some("h-") => 1,
                _ => continue,
            };
            crate::engine::bits::set(&mut copies[copy], v);
        }
        Ok(self.planning.get_or_init(|| (model, task, copies, table)))
    }

    /// The built-in optimal planner on [`Compiled::ground`]'s task.
    pub fn search(
        &self,
        budget: Budget,
        heuristic: plan::Heuristic,
    ) -> Result<plan::Search, Interrupt> {
        let (model, task, _, _) = self.planning_task(&budget)?;
        plan::search_with(task, model, budget, heuristic)
    }

    /// A plan by decoupled search ([`plan::decoupled`]) for what `goal` asks (a cheapest one,
    /// or one within a bound), the robot's and the human's copies as its leaves: the cost,
    /// and the plan's center actions (design actions, flips and checks) by name, without the
    /// models' actions between them.
    /// `memo` keeps leaf sets for the next search of the same task.
    /// `Ok(None)` where the task does not split that way (model actions that cost, as in
    /// [`Costs::Paper`]).
    pub fn search_decoupled(
        &self,
        memo: &mut plan::decoupled::Memo,
        budget: Budget,
        goal: plan::decoupled::Goal,
    ) -> Result<Option<plan::Search>, Interrupt> {
        let (model, task, copies, table) = self.planning_task(&budget)?;
        let split = self.split.get_or_init(|| {
            plan::decoupled::Split::new(task, copies).map(|s| {
                s.with_atom_keys(&atom_keys(table), &copy_groups(table, model, copies, memo))
            })
        });
        let Some(split) = split else {
            return Ok(None);
        };
        let mut relaxed = plan::heuristic::Relaxed::within_budget(task, &budget, 0, true)?;
        let found = plan::decoupled::search(task, split, Some(&mut relaxed), memo, goal, budget)?;
        Ok(Some(plan::Search {
            solution: found.plan.map(|(cost, actions)| plan::Solution {
                cost,
                plan: actions
                    .iter()
                    .map(|&i| {
                        model.actions[task.actions[i as usize].index as usize]
                            .name
                            .clone()
                    })
                    .collect(),
            }),
            expanded: found.expanded,
            states: found.states,
        }))
    }

    /// [`Compiled::search`] for a plan costing at most `bound`, not necessarily a cheapest
    /// one ([`plan::search_within`]).
    pub fn search_within(&self, budget: Budget, bound: u64) -> Result<plan::Search, Interrupt> {
        let (model, task, _, _) = self.planning_task(&budget)?;
        plan::search_within(task, model, budget, bound)
    }

    /// The bound an optimal plan of this cost shows; `None` for a cost no optimal plan has.
    /// For the design task a plan means MnGD = 0.
    pub fn bound_from_cost(&self, cost: u64) -> Option<usize> {
        let count = match self.kind {
            Kind::Design { .. } => return Some(0),
            Kind::Bound(_) => usize::try_from(cost / self.check_cost.max(1)).ok()?,
        };
        match self.kind {
            Kind::Bound(Bound::Upper) => self.fluents.checked_sub(count),
            _ => (count <= self.fluents).then_some(count),
        }
    }

    /// How to turn the optimal cost into the bound, in words (`cost`, `fluents - cost`, ...).
    pub fn cost_formula(&self) -> String {
        let count = match self.costs {
            Costs::Exact => "cost".to_string(),
            Costs::Paper => format!("cost div {}", self.check_cost),
        };
        match self.kind {
            Kind::Bound(Bound::Upper) => format!("fluents - {count}"),
            Kind::Bound(Bound::Lower) => count,
            Kind::Design { .. } => "cost".to_string(),
        }
    }

    /// The bound this task computes: `upper` only for the MxGD task.
    pub fn bound(&self) -> Bound {
        match self.kind {
            Kind::Bound(b) => b,
            Kind::Design { .. } => Bound::Lower,
        }
    }
}

/// The paper's compilations design initial states: a modification among `mods` that takes
/// actions away is beyond them.
pub fn check_initial_states_only<'a>(
    mut mods: impl Iterator<Item = &'a Modification>,
) -> Result<(), Diagnostic> {
    match mods.find(|m| !m.disable.is_empty()) {
        None => Ok(()),
        Some(m) => Err(Diagnostic::plain(format!(
            "the paper's compilations change initial states only, and `{}` takes actions away",
            m.name
        ))
        .help("`gsd bounds` and `gsd design --method auto` (or naive) handle it")),
    }
}

/// Mutex groups over the copies' state variables, balanced for the models' actions in them
/// (the actions that change copy atoms and nothing else: not the design actions, which
/// change initial-state copies, nor the checks and flips).
fn copy_groups(
    table: &FluentTable,
    model: &GroundModel,
    copies: &Copies,
    memo: &mut plan::decoupled::Memo,
) -> Vec<Vec<u32>> {
    let in_copy = |a: &u32| {
        table.var_of[*a as usize].is_some_and(|v| {
            copies
                .iter()
                .any(|m| crate::engine::bits::get(m, v as usize))
        })
    };
    // Only the actions matter to the balance check (the compiled tasks have no axioms).
    let of_models: Vec<&GroundAction> = (model.actions.iter())
        .filter(|a| {
            let effects = a.cond.iter().flat_map(|c| c.add.iter().chain(&c.del));
            a.add.iter().chain(&a.del).chain(effects).all(in_copy)
        })
        .collect();
    let name = |a: AtomId| Box::<str>::from(table.name(a));
    let mut over: Vec<Box<str>> = (table.atom_of_var.iter())
        .copied()
        .filter(in_copy)
        .map(name)
        .collect();
    over.sort_unstable();
    // The tasks of one run ground the same models' actions over the same copy atoms, most
    // of them, with numbers of their own: the groups found for one are checked for the next
    // (a few checks where finding them makes thousands).
    if let Some(kept) = memo.named_groups(&over) {
        let id: HashMap<&str, AtomId> = (table.atom_of_var.iter())
            .map(|&a| (table.name(a), a))
            .collect();
        let groups: Option<Vec<Vec<AtomId>>> = (kept.iter())
            .map(|g| {
                let mut ids: Vec<AtomId> = g
                    .iter()
                    .map(|n| id.get(&**n).copied())
                    .collect::<Option<_>>()?;
                ids.sort_unstable();
                Some(ids)
            })
            .collect();
        if let Some(groups) = groups
            && MutexGroups::all_balanced(&groups, &of_models)
        {
            return MutexGroups { groups }.vars(table);
        }
    }
    let actions = GroundModel {
        actions: of_models.into_iter().cloned().collect(),
        ..GroundModel::default()
    };
    let found = MutexGroups::find(table, &[actions, GroundModel::default()]);
    // The decoupled search keeps only the groups inside one copy (`Split::with_atom_keys`).
    let found = MutexGroups {
        groups: (found.groups.into_iter())
            .filter(|g| g.iter().all(in_copy))
            .collect(),
    };
    let named = (found.groups.iter())
        .map(|g| g.iter().copied().map(name).collect())
        .collect();
    memo.keep_named_groups(over, named);
    found.vars(table)
}

/// The largest plan cost allowed in paper mode: planners keep costs in 32-bit signed ints.
pub const MAX_PLAN_COST: u64 = i32::MAX as u64;

/// The design compilation refuses budgets above this, or that need more design actions.
pub const MAX_DESIGN_ACTIONS: u64 = 200_000;

/// `M^λ` (ordered, or flattened with `flat`) for one bound, with `design` applied to both
/// initial states.
pub fn bound_task(
    pair: &Pair,
    design: &Design,
    bound: Bound,
    flat: bool,
    costs: Costs,
) -> Result<Compiled, Diagnostic> {
    check_goal(pair)?;
    check_ids(pair, std::slice::from_ref(design))?;
    check_initial_states_only(
        design
            .ids()
            .iter()
            .filter_map(|&i| pair.modifications.get(i as usize)),
    )?;
    let check_cost = match costs {
        Costs::Exact => 1,
        Costs::Paper => paper_check_cost(pair.grounding.table.len())?,
    };
    Ok(finish(
        pair,
        build::Job {
            pair,
            kind: Kind::Bound(bound),
            design,
            excluded: &[],
            flat,
            costs,
            check_cost,
        },
    ))
}

/// `M^λ_U` for a budget τ, with the designs already found excluded (exact costs: every
/// action costs 0, a plan's existence is the answer).
pub fn design_task(
    pair: &Pair,
    budget: u64,
    excluded: &[Design],
    flat: bool,
) -> Result<Compiled, Diagnostic> {
    design_task_with(pair, Some(budget), excluded, flat, 0)
}

/// `M^λ_U` that keeps the disagreement checks at cost 1: its optimal cost is the least MnGD
/// over the designs of cost τ not excluded, so `Main` can look for MnGD ≤ l with l > 0.
pub fn design_task_counting(
    pair: &Pair,
    budget: u64,
    excluded: &[Design],
    flat: bool,
) -> Result<Compiled, Diagnostic> {
    design_task_with(pair, Some(budget), excluded, flat, 1)
}

/// `M^λ_U` without a budget: each design action costs its modification's cost (model actions
/// and agreement checks 0, no disagreement checks), so its optimal cost is the least cost of
/// a design, not excluded, that gives MnGD = 0, and one search replaces the paper's loop
/// over budgets τ = 0, 1, … for l = 0 (`Main` asks it once per design it takes).
pub fn design_task_priced(
    pair: &Pair,
    excluded: &[Design],
    flat: bool,
) -> Result<Compiled, Diagnostic> {
    design_task_with(pair, None, excluded, flat, 0)
}

/// `M^λ_U` for a budget τ, or priced without one (`None`).
fn design_task_with(
    pair: &Pair,
    budget: Option<u64>,
    excluded: &[Design],
    flat: bool,
    check_cost: u64,
) -> Result<Compiled, Diagnostic> {
    check_goal(pair)?;
    check_ids(pair, excluded)?;
    check_initial_states_only(pair.modifications.iter())?;
    if let Some(budget) = budget {
        check_budget(pair, budget)?;
    }
    let empty = Design::empty();
    Ok(finish(
        pair,
        build::Job {
            pair,
            kind: Kind::Design { budget },
            design: &empty,
            excluded,
            flat,
            costs: Costs::Exact,
            check_cost,
        },
    ))
}

/// A budget whose fluents and design actions stay within [`MAX_DESIGN_ACTIONS`].
fn check_budget(pair: &Pair, budget: u64) -> Result<(), Diagnostic> {
    if budget > MAX_DESIGN_ACTIONS {
        return Err(Diagnostic::plain(format!(
            "a design budget of {budget} needs {budget} pairs of budget fluents, more than {MAX_DESIGN_ACTIONS}"
        ))
        .help("the budget is in cost units: give a smaller one"));
    }
    let costs: Vec<u64> = pair.modifications.iter().map(|m| m.cost).collect();
    let sum = |c: &[u64]| c.iter().fold(0u64, |a, &b| a.saturating_add(b));
    let actions: u64 = (0..costs.len())
        .map(|m| match costs[m] {
            0 => 1,
            c => {
                let r = build::first_steps(budget, c, sum(&costs[..m]), sum(&costs[m + 1..]));
                (r.end() + 1).saturating_sub(*r.start())
            }
        })
        .fold(0u64, u64::saturating_add);
    if actions > MAX_DESIGN_ACTIONS {
        return Err(Diagnostic::plain(format!(
            "a design budget of {budget} over {} modifications needs {actions} design actions, more than {MAX_DESIGN_ACTIONS}",
            pair.modifications.len()
        ))
        .help("the budget is in cost units: give a smaller one"));
    }
    Ok(())
}

fn finish(pair: &Pair, job: build::Job) -> Compiled {
    let built = build::build(&job);
    let mut design_actions = built.design_actions;
    design_actions.sort();
    Compiled {
        text: OnceLock::new(),
        fluents: pair.grounding.table.len(),
        kind: job.kind,
        flat: job.flat,
        costs: job.costs,
        check_cost: job.check_cost,
        design_actions,
        task: built.task,
        planning: OnceLock::new(),
        split: OnceLock::new(),
    }
}

/// The modifications a plan of a design task chose. Action names may come with or without
/// parentheses, in any case (our planner prints `(name)`, Fast Downward `(name )`); other
/// actions are ignored.
pub fn design_of_plan(c: &Compiled, plan: &[String]) -> Design {
    let mut ids = Vec::new();
    for step in plan {
        let name = step
            .trim()
            .trim_start_matches('(')
            .trim_end_matches(')')
            .trim()
            .to_lowercase();
        if let Ok(i) = c
            .design_actions
            .binary_search_by(|(n, _)| n.as_str().cmp(name.as_str()))
        {
            ids.push(c.design_actions[i].1);
        }
    }
    Design::new(ids)
}

/// The paper's dominating check cost for `|F| = n`: `2^(|F^R|+|F^H|) + 1 = 4^n + 1`, refused
/// when a plan (n counted checks plus two model plans, each shorter than `2^n` steps) could
/// cost more than [`MAX_PLAN_COST`].
pub fn paper_check_cost(n: usize) -> Result<u64, Diagnostic> {
    let fits = |n: u32| -> Option<u64> {
        let p = 1u64.checked_shl(2 * n).filter(|_| 2 * n < 63)? + 1;
        let plans = 1u64.checked_shl(n + 1).filter(|_| n < 62)?;
        let worst = p.checked_mul(n as u64)?.checked_add(plans)?;
        (worst <= MAX_PLAN_COST).then_some(p)
    };
    u32::try_from(n).ok().and_then(fits).ok_or_else(|| {
        let p = match 1u128.checked_shl(2 * n as u32) {
            Some(v) if n < 60 => format!(" = {}", v + 1),
            _ => String::new(),
        };
        Diagnostic::plain(format!(
            "the paper's costs overflow 31-bit integers for |F| = {n} atoms: a counted check costs 2^(2*{n}) + 1{p}, and a plan may pay for {n} of them, more than {MAX_PLAN_COST}"
        ))
        .help("use `--costs exact` (the default): 0/1 costs give the same bounds")
    })
}

/// The compilations need one conjunctive goal (the flips check it as a precondition).
fn check_goal(pair: &Pair) -> Result<(), Diagnostic> {
    if pair.grounding.models.iter().any(|m| !m.axioms.is_empty()) {
        return Err(Diagnostic::plain(
            "the compilations are written without derived predicates, and this pair has `:derived` rules",
        )
        .help("`gsd bounds` and `gsd design --method auto` (or naive) handle them"));
    }
    let goal = &pair.grounding.model(crate::ground::Side::Robot).goal;
    let p = &pair.problems[0];
    match goal.disjuncts.len() {
        1 => Ok(()),
        0 => Err(Diagnostic::at(&p.source, p.goal_span, "the goal can never hold, so neither model has a plan: there is nothing to compile").label("unsatisfiable goal")),
        n => Err(Diagnostic::at(
            &p.source,
            p.goal_span,
            format!("the compilation needs a conjunctive goal; this one has {n} cases in disjunctive normal form"),
        )
        .label("disjunctive goal")
        .help("the flip actions test the goal as a precondition: rewrite it as one conjunction of literals (the bounds themselves, `gsd bounds`, handle any goal)")),
    }
}

fn check_ids(pair: &Pair, designs: &[Design]) -> Result<(), Diagnostic> {
    let n = pair.modifications.len();
    match designs
        .iter()
        .flat_map(|d| d.ids())
        .find(|&&i| i as usize >= n)
    {
        Some(i) => Err(Diagnostic::plain(format!(
            "a design names modification #{i}, the pair has {n}"
        ))),
        None => Ok(()),
    }
}
