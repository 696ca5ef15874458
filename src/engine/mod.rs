//! Engines compute final-state sets, the two bounds and their witnesses for a design.
//!
//! [`Engine`] is the interface the CLI, the TUI and the design search use; [`ExplicitEngine`]
//! is exact explicit-state search with a cache of reachable sets keyed by initial state, so
//! designs that lead to the same initial state share one search.

pub mod apart;
pub mod bits;
pub mod cheapest;
pub mod codec;
pub mod divergence;
pub mod lazy;
pub mod potential;
pub mod reach;
pub mod squeeze;
pub mod store;
pub mod successors;
pub mod symbolic;
pub mod targeted;
pub mod task;

use crate::ground::mutex::MutexGroups;
use crate::ground::{AtomId, Side};
use crate::limits::{LimitHit, MemoryLimit, human_bytes, thousands};
use crate::pair::{Design, Pair};
use codec::Codec;
use divergence::StateSet;
use reach::{Budget, Interrupt, Reach};
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;
use symbolic::SymReach;
use symbolic::designs::DesignDiagram;
use symbolic::joint::{JointPair, JointReach, NoJoint};
use task::StateTask;

/// Default cap on the states stored per model: none in practice (state ids are 32-bit);
/// the memory limit ([`Limits::memory`]) is what stops a search.
pub const DEFAULT_MAX_STATES: usize = u32::MAX as usize;

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum EngineError {
    /// A resource limit reached: states stored or memory (exit 3 in the CLI).
    Limit(LimitHit),
    Cancelled,
}

impl std::fmt::Display for EngineError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            EngineError::Limit(hit) => write!(f, "{hit}"),
            EngineError::Cancelled => write!(f, "cancelled"),
        }
    }
}

/// A search's interruption as the engine reports it: which model, what was reached, the
/// flag that raises the limit.
pub fn interrupt_error(what: &str, i: Interrupt) -> EngineError {
    match i {
        Interrupt::StateLimit(limit) => EngineError::Limit(LimitHit {
            resource: "states",
            reached: format!("more than {} states stored {what}", thousands(limit as u64)),
            flag: format!("--max-states {limit}"),
        }),
        Interrupt::MemoryLimit {
            live,
            states,
            limit,
        } => EngineError::Limit(memory_hit(
            live,
            &format!("{} states stored {what}", thousands(states as u64)),
            limit,
        )),
        Interrupt::Cancelled => EngineError::Cancelled,
    }
}

/// The memory limit reached at `live` bytes, with `holding` saying what was held.
pub fn memory_hit(live: u64, holding: &str, limit: MemoryLimit) -> LimitHit {
    LimitHit {
        resource: "memory",
        reached: format!("{} with {holding}", human_bytes(live)),
        flag: format!("--max-memory {limit}"),
    }
}

impl std::error::Error for EngineError {}

/// Which models have a plan.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    Ok,
    HumanUnsolvable,
    RobotUnsolvable,
    BothUnsolvable,
}

impl Status {
    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::HumanUnsolvable => "human-unsolvable",
            Status::RobotUnsolvable => "robot-unsolvable",
            Status::BothUnsolvable => "both-unsolvable",
        }
    }
    fn of(human: bool, robot: bool) -> Status {
        match (human, robot) {
            (true, true) => Status::Ok,
            (false, true) => Status::HumanUnsolvable,
            (true, false) => Status::RobotUnsolvable,
            (false, false) => Status::BothUnsolvable,
        }
    }
}

/// A pair of final states attaining a bound, with a shortest plan to each.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Witness {
    pub value: usize,
    pub human_state: Vec<AtomId>,
    pub robot_state: Vec<AtomId>,
    /// Atoms the human expects and the robot's state lacks.
    pub human_only: Vec<AtomId>,
    /// Atoms of the robot's state the human does not expect.
    pub robot_only: Vec<AtomId>,
    pub human_plan: Vec<String>,
    pub robot_plan: Vec<String>,
}

impl Witness {
    /// The witness of `value` between the human's final state `human_state` and the robot's
    /// `robot_state` (sorted atom ids), with the plans to them.
    fn new(
        value: usize,
        human_state: Vec<AtomId>,
        robot_state: Vec<AtomId>,
        human_plan: Vec<String>,
        robot_plan: Vec<String>,
    ) -> Witness {
        let only = |a: &[AtomId], b: &[AtomId]| -> Vec<AtomId> {
            a.iter()
                .filter(|x| b.binary_search(x).is_err())
                .copied()
                .collect()
        };
        Witness {
            value,
            human_only: only(&human_state, &robot_state),
            robot_only: only(&robot_state, &human_state),
            human_state,
            robot_state,
            human_plan,
            robot_plan,
        }
    }
}

/// The bounds for one design.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Bounds {
    pub status: Status,
    pub fluents: usize,
    /// Each side's final states, counted; `None` where the bounds were squeezed
    /// ([`squeeze`]), which proves them without enumerating every final state.
    pub human_final_states: Option<usize>,
    pub robot_final_states: Option<usize>,
    /// States each model's search stored for this design ([`FinalStates::explored`]).
    pub human_states: usize,
    pub robot_states: usize,
    pub lower: Option<Witness>,
    pub upper: Option<Witness>,
}

impl Bounds {
    pub fn lower_value(&self) -> Option<usize> {
        self.lower.as_ref().map(|w| w.value)
    }
    pub fn upper_value(&self) -> Option<usize> {
        self.upper.as_ref().map(|w| w.value)
    }
}

/// How final states were found, and so how plans to them are rebuilt.
enum Search {
    /// With the task searched, from which plans are rebuilt.
    Explicit(Reach, Arc<StateTask>),
    /// With each final state's packed words over the state variables.
    Symbolic(SymReach, Vec<Vec<u64>>),
    /// A targeted search's states ([`targeted`]), with the task and the limits the search
    /// for plans gets, and the plans to every final state once one was asked for.
    Targeted(Box<TargetedSearch>),
}

struct TargetedSearch {
    found: targeted::Targeted,
    task: Arc<StateTask>,
    max_states: usize,
    memory: MemoryLimit,
    plans: Mutex<Option<Vec<Vec<u32>>>>,
}

/// The final states of one model under one design, as bitsets over F.
pub struct FinalStates {
    pub set: StateSet,
    search: Search,
}

impl FinalStates {
    pub fn len(&self) -> usize {
        self.set.len()
    }
    pub fn is_empty(&self) -> bool {
        self.set.is_empty()
    }
    /// Atom ids of final state `i`.
    pub fn atoms(&self, i: usize) -> Vec<AtomId> {
        bits::ones(self.set.get(i)).map(|a| a as AtomId).collect()
    }
    /// The states the search stored for this model: every state reachable from the
    /// design's initial state, except that (1) a model whose goal is unreachable even with
    /// deletes ignored stores its initial state only (1), and (2) with a plan subset
    /// ([`PlanSet`] not `All`) the cost-bounded search stores only the states it generated
    /// within its cost bound. The explicit search counts its state store; the symbolic search
    /// counts the states of its BDD layers exactly (saturating at `usize::MAX`).
    pub fn explored(&self) -> usize {
        match &self.search {
            Search::Explicit(r, _) => r.store.len(),
            Search::Symbolic(s, _) => s.count_reached(),
            Search::Targeted(t) => t.found.store.len(),
        }
    }
    /// The bytes the explicit search's state store holds (arena, hash table, parent links);
    /// `None` for the symbolic search.
    pub fn store_bytes(&self) -> Option<usize> {
        match &self.search {
            Search::Explicit(r, _) => Some(r.bytes()),
            Search::Symbolic(..) => None,
            Search::Targeted(t) => Some(t.found.store.bytes()),
        }
    }
    /// Whether the symbolic engine found these states.
    pub fn symbolic(&self) -> bool {
        matches!(self.search, Search::Symbolic(..))
    }
    /// Whether a targeted search found these states ([`targeted`]): it stored fewer states
    /// than are reachable, unless it ran out of states to expand.
    pub fn targeted(&self) -> bool {
        matches!(self.search, Search::Targeted(..))
    }
    /// Ground action indices of a shortest plan to final state `i`. After a targeted search
    /// the first call searches for the plans to every final state, which can pass a limit.
    pub fn plan(&self, i: usize) -> Result<Vec<u32>, Interrupt> {
        match &self.search {
            Search::Explicit(r, task) => Ok(r.path_to(task, r.goals[i])),
            Search::Symbolic(s, goals) => Ok(s.plan_to(&goals[i])),
            Search::Targeted(t) => {
                let mut plans = t.plans.lock().map_err(|_| Interrupt::Cancelled)?;
                if plans.is_none() {
                    let targets: Vec<Vec<u64>> = t
                        .found
                        .goals
                        .iter()
                        .map(|&id| t.found.store.get(id))
                        .collect();
                    let budget = Budget {
                        max_states: t.max_states,
                        memory: t.memory,
                        cancel: None,
                    };
                    *plans = Some(targeted::shortest_plans(&t.task, &targets, budget)?);
                }
                Ok(plans.as_ref().map_or_else(Vec::new, |p| p[i].clone()))
            }
        }
    }
}

/// What every engine offers.
pub trait Engine: Send + Sync {
    fn name(&self) -> &'static str;
    /// What answered so far, for a status line or `--json`'s `"engine"`: by default the
    /// engine's name.
    fn describe(&self) -> String {
        self.name().to_string()
    }
    fn pair(&self) -> &Pair;
    /// Whether searches may stop before every reachable state is stored, where a targeted
    /// search finds what they look for ([`Limits::targeted_after`] below `usize::MAX`):
    /// `main`'s closures follow the engine in this.
    fn targeted(&self) -> bool {
        true
    }
    /// Which plans' final states count.
    fn plans(&self) -> PlanSet {
        PlanSet::All
    }
    /// `RG(Λ(M, ξ))` for one side.
    fn final_states(&self, side: Side, design: &Design) -> Result<Arc<FinalStates>, EngineError>;
    /// A shortest plan reaching final state `index` of `final_states(side, design)`.
    fn plan_to(
        &self,
        side: Side,
        design: &Design,
        index: usize,
    ) -> Result<Vec<String>, EngineError>;
    /// `final_states(side, design)` if each of its states is within `max_upper` of each state
    /// of `other`, else `None`. An engine may stop searching at the first final state that is
    /// not: the design search asks this when only designs with MxGD ≤ `max_upper` count.
    fn final_states_within(
        &self,
        side: Side,
        design: &Design,
        other: &StateSet,
        max_upper: u32,
    ) -> Result<Option<Arc<FinalStates>>, EngineError> {
        let f = self.final_states(side, design)?;
        Ok(divergence::all_within(&f.set, other, max_upper).then_some(f))
    }
    /// Whether a final state of each model more than `max_upper` apart (then MxGD >
    /// `max_upper` after `design`), or a model without a plan, was found quickly. The design
    /// search asks this before it searches for every final state.
    fn probe_apart(&self, design: &Design, max_upper: u32) -> Result<apart::Probe, EngineError> {
        let _ = (design, max_upper);
        Ok(apart::Probe::Unknown)
    }
    /// `(final_states(Human, design), final_states(Robot, design))`; an engine may compute
    /// the two at once.
    fn final_states_both(
        &self,
        design: &Design,
    ) -> Result<(Arc<FinalStates>, Arc<FinalStates>), EngineError> {
        Ok((
            self.final_states(Side::Human, design)?,
            self.final_states(Side::Robot, design)?,
        ))
    }
    /// The designs after which both models have a plan and MnGD ≤ `max_lower`, MxGD ≤
    /// `max_upper`, as a diagram over the candidates (from the symbolic fixpoint over every
    /// design); `Ok(Err(why))` where this engine has none.
    fn design_diagram(
        &self,
        max_lower: crate::pair::Limit,
        max_upper: crate::pair::Limit,
    ) -> Result<Result<DesignDiagram, String>, EngineError> {
        let _ = (max_lower, max_upper);
        Ok(Err(format!(
            "the {} engine has no design diagram",
            self.name()
        )))
    }
    /// The design frontier on the diagrams ([`symbolic::designs::frontier`]); `Ok(Err(why))`
    /// where this engine has none, `Ok(Ok(Err(n)))` once a point has more than `max_designs`
    /// designs.
    fn frontier_diagram(&self, max_designs: usize) -> Result<FrontierOutcome, EngineError> {
        let _ = max_designs;
        Ok(Err(format!(
            "the {} engine has no design diagram",
            self.name()
        )))
    }
    /// Both bounds with witnesses.
    fn bounds(&self, design: &Design) -> Result<Bounds, EngineError> {
        bounds_of_final_states(self, design)
    }
}

/// Both bounds with witnesses, from both sides' final states.
fn bounds_of_final_states<E: Engine + ?Sized>(
    engine: &E,
    design: &Design,
) -> Result<Bounds, EngineError> {
    let (h, r) = engine.final_states_both(design)?;
    let fluents = engine.pair().grounding.table.num_visible();
    let status = Status::of(!h.is_empty(), !r.is_empty());
    let mut out = Bounds {
        status,
        fluents,
        human_final_states: Some(h.len()),
        robot_final_states: Some(r.len()),
        human_states: h.explored(),
        robot_states: r.explored(),
        lower: None,
        upper: None,
    };
    if status != Status::Ok {
        return Ok(out);
    }
    let witness = |(hi, ri, v): divergence::Extreme| -> Result<Witness, EngineError> {
        Ok(Witness::new(
            v as usize,
            h.atoms(hi),
            r.atoms(ri),
            engine.plan_to(Side::Human, design, hi)?,
            engine.plan_to(Side::Robot, design, ri)?,
        ))
    };
    // Both sets are non-empty (status Ok), so both extremes exist.
    let (Some(lo), Some(hi)) = (
        divergence::min_divergence(&h.set, &r.set),
        divergence::max_divergence(&h.set, &r.set, fluents as u32),
    ) else {
        return Ok(out);
    };
    out.lower = Some(witness(lo)?);
    out.upper = Some(witness(hi)?);
    Ok(out)
}

/// Which search finds the reachable states.
///
/// Explicit search is the default: on the paper's benchmarks it is 10–100× faster than the
/// symbolic search (measured with `gsd bounds --engine symbolic`), whose BDDs grow with a
/// poor variable order. Symbolic search is exact too and is there to be chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Reachability {
    #[default]
    Explicit,
    /// BDD-based: the fixpoint over every design at once, else one search per design;
    /// models with conditional effects or derived predicates still use the explicit search.
    Symbolic,
    /// Explicit while a model's states are few ([`AUTO_PROBE_STATES`]), else symbolic over
    /// every design at once, else explicit.
    Auto,
}

impl Reachability {
    pub fn name(self) -> &'static str {
        match self {
            Reachability::Explicit => "explicit",
            Reachability::Symbolic => "symbolic",
            Reachability::Auto => "auto",
        }
    }
}

/// How the explicit search stores states (SPEC §8: never what the bounds count).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Encoding {
    /// A finite-domain variable per mutex group that holds from the design's initial state
    /// ([`crate::ground::mutex`]), one bit per other atom, where that saves a byte per state
    /// (else a plain copy, which is faster); no parent links (plans are rebuilt from the
    /// breadth-first layers).
    #[default]
    FiniteDomain,
    /// The same, packed even where that saves nothing: what the tests compare on small tasks.
    Packed,
    /// One bit per atom and a parent link per state: the reference the tests check the
    /// finite-domain encoding against.
    Atoms,
}

impl Encoding {
    pub fn name(self) -> &'static str {
        match self {
            Encoding::FiniteDomain => "fdr",
            Encoding::Packed => "fdr-packed",
            Encoding::Atoms => "atoms",
        }
    }
}

/// Which plans' final states the bounds range over (SPEC §6). The paper's, and the
/// default, is every plan; the others keep a final state by the cost of its cheapest plan
/// from the model's initial state (action costs from `:action-costs`, else 1 per action).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PlanSet {
    #[default]
    All,
    /// Optimal plans only: `GD*`.
    Optimal,
    /// Plans costing at most this much.
    CostAtMost(u64),
    /// Plans costing at most the optimum plus this much (a noisy-rational human).
    Slack(u64),
}

impl PlanSet {
    /// `all`, `optimal`, `cost:N` or `slack:N`.
    pub fn parse(s: &str) -> Option<PlanSet> {
        match s.split_once(':') {
            None if s == "all" => Some(PlanSet::All),
            None if s == "optimal" => Some(PlanSet::Optimal),
            Some(("cost", n)) => n.parse().ok().map(PlanSet::CostAtMost),
            Some(("slack", n)) => n.parse().ok().map(PlanSet::Slack),
            _ => None,
        }
    }
    pub fn name(self) -> String {
        match self {
            PlanSet::All => "all".into(),
            PlanSet::Optimal => "optimal".into(),
            PlanSet::CostAtMost(c) => format!("cost:{c}"),
            PlanSet::Slack(s) => format!("slack:{s}"),
        }
    }
}

impl std::str::FromStr for PlanSet {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        PlanSet::parse(s).ok_or_else(|| {
            format!(
                "`{s}` is not a plan set: expected `all`, `optimal`, `cost:N` or `slack:N` (N a whole number ≥ 0)"
            )
        })
    }
}

/// Limits an engine respects.
#[derive(Clone, Debug)]
pub struct Limits {
    /// Cap on reachable states per model (explicit), and on final states enumerated and
    /// BDD nodes (symbolic).
    pub max_states: usize,
    /// Cap on the process's live heap: a search stops before a growth would pass it.
    pub memory: MemoryLimit,
    pub cancel: Option<Arc<AtomicBool>>,
    pub reachability: Reachability,
    /// How the explicit search stores states.
    pub encoding: Encoding,
    /// Not strictly a limit: which plans count. Not `All` means explicit search.
    pub plans: PlanSet,
    /// Nodes the symbolic fixpoint over every design may reach before the engine searches
    /// each design on its own instead (0: always per design).
    pub max_joint_nodes: usize,
    /// With `Reachability::Auto`: the states a side's first explicit search may store
    /// before the engine turns to the symbolic fixpoint ([`AUTO_PROBE_STATES`]).
    pub auto_probe_states: usize,
    /// With `Reachability::Auto`: how many times the probe's time the joint fixpoint may take
    /// ([`AUTO_JOINT_PROBES`]; 0: no limit).
    pub auto_joint_probes: u32,
    /// The states a breadth-first search may store before the engine tries a targeted
    /// search instead, where the goal pins its final states down ([`targeted`],
    /// [`TARGETED_AFTER`]; `usize::MAX`: never, so every reachable state is stored).
    pub targeted_after: usize,
    /// The states a model's breadth-first search may store, when `bounds` is asked for,
    /// before the engine tries to squeeze the bounds instead ([`squeeze`],
    /// [`SQUEEZE_AFTER`]; `usize::MAX`: never).
    pub squeeze_after: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_states: DEFAULT_MAX_STATES,
            memory: MemoryLimit::process_default(),
            cancel: None,
            reachability: Reachability::Explicit,
            encoding: Encoding::FiniteDomain,
            plans: PlanSet::All,
            max_joint_nodes: JOINT_MAX_NODES,
            auto_probe_states: AUTO_PROBE_STATES,
            auto_joint_probes: AUTO_JOINT_PROBES,
            targeted_after: TARGETED_AFTER,
            squeeze_after: SQUEEZE_AFTER,
        }
    }
}

/// A model (0 when both sides share one, else 1 + side), an initial state, and the ground
/// actions a design takes away.
type CacheKey = (u8, Vec<AtomId>, Vec<u32>);

/// The exact engine: explicit-state search, or symbolic search for large models.
pub struct ExplicitEngine {
    pair: Arc<Pair>,
    limits: Limits,
    cache: Mutex<HashMap<CacheKey, Arc<FinalStates>>>,
    /// Both sides have the same ground actions and goal (the same domain, as in the paper's
    /// benchmarks): one search then serves both sides for equal initial states.
    same_model: bool,
    /// The pair's mutex groups, found on first use.
    groups: std::sync::OnceLock<MutexGroups>,
    /// Per side, the symbolic fixpoint over every design, built on first use (symbolic
    /// reachability only); `Err` says why the engine searches per design instead.
    joint: Mutex<Option<JointOutcome>>,
    /// Per side, what `Reachability::Auto` picked, once it has.
    picks: [Mutex<Option<Pick>>; 2],
    /// How long the explicit probe that sent `Reachability::Auto` to the joint fixpoint took.
    probe_time: Mutex<Option<Duration>>,
    /// Per side, the targeted searches that gave up: past [`TARGETED_MAX_FAILURES`] the
    /// engine stops trying them for that side (their invariants leave targets no plan
    /// reaches, and each try costs its states).
    targeted_failures: [std::sync::atomic::AtomicUsize; 2],
    /// Breadth-first searches paused at [`Limits::squeeze_after`] states while the bounds were
    /// squeezed: the search of every state goes on from them if the squeeze gives up.
    paused: Mutex<HashMap<CacheKey, reach::BreadthFirst>>,
    /// Per side, the most states a breadth-first search of every reachable state stored
    /// (0 before any): [`apart`]'s probe is not worth its states below [`TARGETED_AFTER`].
    bfs_most: [std::sync::atomic::AtomicUsize; 2],
    /// Per side, whether its goal pins its final states down ([`apart`]), once asked.
    pinned: [std::sync::OnceLock<bool>; 2],
}

/// A state over the variables, `w`, as a state over F into `full`: the static atoms `base`
/// of its initial state, and its variables' atoms (the grounder's auxiliary atoms are not
/// atoms of F).
fn full_state(table: &crate::ground::FluentTable, base: &[u64], w: &[u64], full: &mut [u64]) {
    full.copy_from_slice(base);
    for v in bits::ones(w) {
        let atom = table.atom_of_var[v] as usize;
        if !table.hidden[atom] {
            bits::set(full, atom);
        }
    }
}

/// The static atoms of `task`'s initial state, as a state over F: what [`full_state`]
/// starts each state from.
fn static_base(table: &crate::ground::FluentTable, task: &StateTask) -> Vec<u64> {
    bits::from_indices(
        bits::words_for(table.len()),
        task.static_true.iter().map(|&a| a as usize),
    )
}

/// `f` for the human's side on this thread and for the robot's on another, at once (one
/// model per core); both on this thread if no thread can be started.
fn on_two_threads<T: Send>(f: impl Fn(Side) -> T + Sync) -> (T, T) {
    std::thread::scope(|scope| {
        let robot = std::thread::Builder::new()
            .name("gsd-robot-search".into())
            .stack_size(16 << 20)
            .spawn_scoped(scope, || f(Side::Robot));
        let h = f(Side::Human);
        let r = match robot {
            Ok(t) => t.join().unwrap_or_else(|p| std::panic::resume_unwind(p)),
            Err(_) => f(Side::Robot),
        };
        (h, r)
    })
}

fn timed<T>(f: impl FnOnce() -> T) -> (T, Duration) {
    let t = std::time::Instant::now();
    let v = f();
    (v, t.elapsed())
}

/// What `Reachability::Auto` runs for a side.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pick {
    Explicit,
    Joint,
}

/// States the automatic choice lets the explicit search store before it turns to the
/// symbolic fixpoint over every design.
pub const AUTO_PROBE_STATES: usize = 50_000;

/// How many times the explicit probe's time the automatic choice gives the joint fixpoint
/// before it goes back to explicit search for good. On the paper's pairs (docs/benchmarks.md)
/// Logistics' fixpoints (941,192 states per model) take about ten to twenty probes, and the
/// design search is then 2× faster than explicit (ten was too few: no gain); Blocksworld's
/// take more, where explicit is faster, so there `auto` pays up to twenty probes, some
/// 0.3 s, for finding out.
pub const AUTO_JOINT_PROBES: u32 = 20;

/// States a breadth-first search stores before it pauses for a targeted search: below it,
/// every reachable state is stored and counted.
pub const TARGETED_AFTER: usize = 20_000;

/// States a model's breadth-first search stores, when the bounds are asked for, before the
/// engine tries to squeeze them ([`squeeze`]): below it, the bounds come from every final
/// state, counted.
pub const SQUEEZE_AFTER: usize = 500_000;

/// States each of a squeeze's A* searches may store (for the plans to the final states), and
/// states each of its greedy searches for those states may evaluate.
const SQUEEZE_MAX_STATES: usize = 100_000;

/// Targeted searches of one side that may give up before the engine stops trying them.
const TARGETED_MAX_FAILURES: usize = 2;

/// The fewest states a targeted search may store before it gives up.
const TARGETED_MIN_STATES: usize = 1_000;

/// [`Engine::frontier_diagram`]'s answer.
pub type FrontierOutcome = Result<Result<symbolic::designs::DiagramFrontier, usize>, String>;

/// Both sides' joint fixpoints, or why there are none.
type JointOutcome = Result<Arc<JointPair>, NoJoint>;

/// Nodes the joint fixpoint over every design may reach before the engine gives it up and
/// searches each design on its own.
pub const JOINT_MAX_NODES: usize = 4_000_000;

/// Cached final-state sets are dropped once their explored states pass this many.
const CACHE_STATE_BUDGET: usize = 20_000_000;

impl ExplicitEngine {
    pub fn new(pair: Arc<Pair>, limits: Limits) -> Self {
        let [r, h] = &pair.grounding.models;
        let same_model = r.actions == h.actions && r.axioms == h.axioms && r.goal == h.goal;
        ExplicitEngine {
            pair,
            limits,
            cache: Mutex::new(HashMap::new()),
            same_model,
            groups: std::sync::OnceLock::new(),
            joint: Mutex::new(None),
            picks: [Mutex::new(None), Mutex::new(None)],
            probe_time: Mutex::new(None),
            targeted_failures: Default::default(),
            paused: Mutex::new(HashMap::new()),
            bfs_most: Default::default(),
            pinned: Default::default(),
        }
    }

    fn groups(&self) -> &MutexGroups {
        let g = &self.pair.grounding;
        self.groups
            .get_or_init(|| MutexGroups::find(&g.table, &g.models))
    }

    /// Both sides' joint fixpoints, built on first call; `Ok(Err(why))` when there are
    /// none (the engine then searches per design).
    pub fn joint(&self) -> Result<JointOutcome, EngineError> {
        self.joint_within(None)
    }

    /// [`ExplicitEngine::joint`], given up (for good) if not built within `time`.
    fn joint_within(&self, time: Option<Duration>) -> Result<JointOutcome, EngineError> {
        let mut slot = self.joint.lock().map_err(|_| EngineError::Cancelled)?;
        if let Some(j) = slot.as_ref() {
            return Ok(j.clone());
        }
        let budget = Budget {
            max_states: self.limits.max_states,
            memory: self.limits.memory,
            cancel: self.limits.cancel.as_deref(),
        };
        let max_nodes = self.limits.max_joint_nodes;
        let j = match JointReach::explore_both(&self.pair, self.groups(), &budget, max_nodes, time)
        {
            Ok(j) => j.map(Arc::new),
            Err(Interrupt::Cancelled) => return Err(EngineError::Cancelled),
            // Past the memory limit the fixpoint gives way to the searches per design, which
            // hold one design's states at a time.
            Err(Interrupt::MemoryLimit { .. } | Interrupt::StateLimit(_)) => {
                Err(NoJoint::TooLarge(0))
            }
        };
        *slot = Some(j.clone());
        Ok(j)
    }

    /// The joint fixpoints the design diagrams are read from, or why there are none (a plan
    /// subset: the diagrams range over every plan).
    fn joint_for_diagrams(&self) -> Result<Result<Arc<JointPair>, String>, EngineError> {
        if self.limits.plans != PlanSet::All {
            return Ok(Err(format!(
                "the diagrams range over every plan, not `{}`",
                self.limits.plans.name()
            )));
        }
        Ok(self
            .joint()?
            .map_err(|why| format!("no symbolic fixpoint over every design ({why})")))
    }

    /// How the symbolic engine answers for each side: `None` before its first search.
    pub fn joint_status(&self, side: Side) -> Option<Result<usize, NoJoint>> {
        let slot = self.joint.lock().ok()?;
        slot.as_ref().map(|j| {
            j.as_ref()
                .map(|j| j[side.index()].nodes)
                .map_err(Clone::clone)
        })
    }

    /// `RG` of one side from `init`. With `within = Some((other, k))`, the explicit search
    /// stops at the first final state farther than `k` from a state of `other` and returns
    /// `None`.
    fn compute(
        &self,
        side: Side,
        design: &Design,
        key: &CacheKey,
        within: Option<(&StateSet, u32)>,
    ) -> Result<Option<FinalStates>, EngineError> {
        let g = &self.pair.grounding;
        let model = g.model(side);
        // A plan subset is searched explicitly, whatever the engine.
        let supported = self.limits.plans == PlanSet::All && symbolic::supports(&g.table, model);
        match self.limits.reachability {
            Reachability::Explicit => self.search(side, key, within, false, self.limits.max_states),
            Reachability::Symbolic if supported => match self.joint()? {
                Ok(j) => self.cofactor(side, &j[side.index()], design, key).map(Some),
                Err(_) => self.search(side, key, within, true, self.limits.max_states),
            },
            Reachability::Symbolic => self.search(side, key, within, false, self.limits.max_states),
            Reachability::Auto => self.auto(side, design, key, within, supported),
        }
    }

    /// `Reachability::Auto`: the first search of a side runs explicitly up to
    /// [`AUTO_PROBE_STATES`]; a side that fits stays explicit, and one that does not moves to
    /// the joint fixpoint (explicit again if that passes its node limit).
    fn auto(
        &self,
        side: Side,
        design: &Design,
        key: &CacheKey,
        within: Option<(&StateSet, u32)>,
        supported: bool,
    ) -> Result<Option<FinalStates>, EngineError> {
        let (max, probe) = (self.limits.max_states, self.limits.auto_probe_states);
        let pick = *self.picks[side.index()]
            .lock()
            .map_err(|_| EngineError::Cancelled)?;
        let set_pick = |p: Pick| -> Result<(), EngineError> {
            *self.picks[side.index()]
                .lock()
                .map_err(|_| EngineError::Cancelled)? = Some(p);
            Ok(())
        };
        match pick {
            _ if !supported || max <= probe => self.search(side, key, within, false, max),
            Some(Pick::Explicit) => self.search(side, key, within, false, max),
            Some(Pick::Joint) => match self.joint_within(self.joint_time()?)? {
                Ok(j) => self.cofactor(side, &j[side.index()], design, key).map(Some),
                Err(_) => {
                    set_pick(Pick::Explicit)?;
                    self.search(side, key, within, false, max)
                }
            },
            None => match timed(|| self.search(side, key, within, false, probe)) {
                (Ok(Some(f)), _) => {
                    set_pick(Pick::Explicit)?;
                    Ok(Some(f))
                }
                // Stopped early by `within`: nothing learnt about the size.
                (Ok(None), _) => Ok(None),
                (Err(EngineError::Limit(hit)), t) if hit.resource == "states" => {
                    *self.probe_time.lock().map_err(|_| EngineError::Cancelled)? = Some(t);
                    set_pick(Pick::Joint)?;
                    self.auto(side, design, key, within, supported)
                }
                (Err(e), _) => Err(e),
            },
        }
    }

    /// The time the automatic choice gives the joint fixpoint: `auto_joint_probes` times
    /// the probe that sent it there, and at least 50 ms; `None`: no limit.
    fn joint_time(&self) -> Result<Option<Duration>, EngineError> {
        let probe = *self.probe_time.lock().map_err(|_| EngineError::Cancelled)?;
        let n = self.limits.auto_joint_probes;
        Ok((n > 0).then(|| (probe.unwrap_or_default() * n).max(Duration::from_millis(50))))
    }

    /// A search from one initial state: explicit, or symbolic for that state alone, with a
    /// cap of `max` states.
    fn search(
        &self,
        side: Side,
        key: &CacheKey,
        within: Option<(&StateSet, u32)>,
        symbolic: bool,
        max: usize,
    ) -> Result<Option<FinalStates>, EngineError> {
        self.search_with(side, key, within, symbolic, max, usize::MAX)
    }

    /// One side's task for the design `key` stands for, its states in the engine's encoding.
    fn state_task(&self, side: Side, key: &CacheKey) -> Result<StateTask, EngineError> {
        let g = &self.pair.grounding;
        let model = g.model(side);
        let masks = StateTask::mask_bytes(&g.table, model);
        if !self.limits.memory.allows(masks) {
            return Err(EngineError::Limit(memory_hit(
                crate::limits::live_bytes() as u64,
                &format!(
                    "{} ground actions of the {}'s model still to be laid out as bit masks ({} more)",
                    thousands(model.actions.len() as u64),
                    side.name(),
                    human_bytes(masks as u64)
                ),
                self.limits.memory,
            )));
        }
        let task =
            StateTask::new(&g.table, model, &key.1).without_actions(g.table.num_vars(), &key.2);
        Ok(match self.limits.encoding {
            Encoding::Atoms => task,
            Encoding::Packed => {
                task.with_codec(Codec::finite_domain(&g.table, self.groups(), &key.1))
            }
            _ => task.with_codec(Codec::for_init(&g.table, self.groups(), &key.1)),
        })
    }

    /// [`ExplicitEngine::search`]; an explicit breadth-first search past `pause_at` states is
    /// kept in `paused` and `None` returned (see [`ExplicitEngine::too_many_states`]). A
    /// search without `within` goes on from a paused one for its key.
    fn search_with(
        &self,
        side: Side,
        key: &CacheKey,
        within: Option<(&StateSet, u32)>,
        symbolic: bool,
        max: usize,
        pause_at: usize,
    ) -> Result<Option<FinalStates>, EngineError> {
        let g = &self.pair.grounding;
        let what = format!("of the {}'s model", side.name());
        let keep_parents = self.limits.encoding == Encoding::Atoms;
        let task = Arc::new(self.state_task(side, key)?);
        let interrupt = |e| interrupt_error(&what, e);
        let budget = Budget {
            max_states: max,
            memory: self.limits.memory,
            cancel: self.limits.cancel.as_deref(),
        };
        let fw = bits::words_for(g.table.len());
        let base = static_base(&g.table, &task);
        let to_full = |w: &[u64], full: &mut Vec<u64>| full_state(&g.table, &base, w, full);
        let mut set = StateSet::new(fw);
        let mut full = base.clone();
        // The final states over F, straight from the store (no copy per state in between:
        // a task can have millions of them).
        let from_store = |r: &Reach, set: &mut StateSet| {
            let mut w = vec![0u64; task.words];
            let mut full = base.clone();
            for &id in &r.goals {
                r.store.get_into(id, &mut w);
                to_full(&w, &mut full);
                set.push(&full);
            }
        };
        let search = if !symbolic && self.limits.plans != PlanSet::All {
            let r = Reach::explore_cheapest(&task, self.limits.plans, budget).map_err(interrupt)?;
            from_store(&r, &mut set);
            Search::Explicit(r, task.clone())
        } else if symbolic {
            let fd = self.groups().partition_vars(&g.table, &key.1);
            let s = SymReach::explore(&g.table, &task, &fd, budget).map_err(interrupt)?;
            let goals = s.count_goal_states();
            if goals > max as f64 {
                return Err(interrupt(Interrupt::StateLimit(max)));
            }
            // Enumerated, each final state is a vector here and a row of the state set.
            let bytes = goals * (task.words * 16 + 24) as f64;
            budget
                .reserve(bytes.min(usize::MAX as f64) as usize, goals as usize)
                .map_err(interrupt)?;
            let goals = s.goal_states(task.words);
            for w in &goals {
                to_full(w, &mut full);
                set.push(&full);
            }
            Search::Symbolic(s, goals)
        } else {
            // Its own buffer: `full` is still needed below while this closure lives.
            let mut goal_full = base.clone();
            let mut keep_going = |w: &[u64]| {
                within.is_none_or(|(other, k)| {
                    to_full(w, &mut goal_full);
                    divergence::within(&goal_full, other, k)
                })
            };
            // Past `targeted_after` states the breadth-first search pauses for a targeted
            // search, and goes on if that gives up.
            let after = self.limits.targeted_after;
            let failures = &self.targeted_failures[side.index()];
            let tried_enough = failures.load(Ordering::Relaxed) >= TARGETED_MAX_FAILURES;
            let pause = if keep_parents || after >= max || tried_enough {
                usize::MAX
            } else {
                after
            };
            let resumed = match within {
                None => self
                    .paused
                    .lock()
                    .map_err(|_| EngineError::Cancelled)?
                    .remove(key),
                Some(_) => None,
            };
            // Paused for the targeted search, not at `pause_at`.
            let for_targeted = resumed.is_none() && pause <= pause_at;
            let (mut bfs, mut step) = match resumed {
                // Its targeted search was tried before it paused.
                Some(mut bfs) => {
                    let step = bfs
                        .run(&task, budget, &mut keep_going, pause_at)
                        .map_err(interrupt)?;
                    (bfs, step)
                }
                None => {
                    let mut bfs = reach::BreadthFirst::new(&task, keep_parents);
                    let step = bfs
                        .run(&task, budget, &mut keep_going, pause.min(pause_at))
                        .map_err(interrupt)?;
                    (bfs, step)
                }
            };
            if step == reach::Step::Paused && for_targeted {
                match self
                    .targeted(&task, &key.1, budget, within.is_some(), &mut keep_going)
                    .map_err(interrupt)?
                {
                    targeted::Outcome::Stopped => return Ok(None),
                    targeted::Outcome::Found(t) => {
                        return Ok(Some(self.targeted_final_states(task, t)));
                    }
                    targeted::Outcome::GaveUp => {
                        failures.fetch_add(1, Ordering::Relaxed);
                        step = bfs
                            .run(&task, budget, &mut keep_going, pause_at)
                            .map_err(interrupt)?;
                    }
                }
            }
            if step == reach::Step::Paused {
                self.paused
                    .lock()
                    .map_err(|_| EngineError::Cancelled)?
                    .insert(key.clone(), bfs);
                return Ok(None);
            }
            if step == reach::Step::Stopped {
                return Ok(None);
            }
            let r = bfs.finish();
            from_store(&r, &mut set);
            Search::Explicit(r, task.clone())
        };
        Ok(Some(FinalStates { set, search }))
    }

    /// The final states of a search that stored every reachable goal state (`t.goals`).
    fn targeted_final_states(&self, task: Arc<StateTask>, t: targeted::Targeted) -> FinalStates {
        let g = &self.pair.grounding;
        let base = static_base(&g.table, &task);
        let mut set = StateSet::new(base.len());
        let (mut w, mut full) = (vec![0u64; task.words], base.clone());
        for &id in &t.goals {
            t.store.get_into(id, &mut w);
            full_state(&g.table, &base, &w, &mut full);
            set.push(&full);
        }
        let search = Search::Targeted(Box::new(TargetedSearch {
            found: t,
            task,
            // The engine's cap, not the search's: `Reachability::Auto`'s probe passes a lower
            // one, which the plans' search must not inherit.
            max_states: self.limits.max_states,
            memory: self.limits.memory,
            plans: Mutex::new(None),
        }));
        FinalStates { set, search }
    }

    /// The completions of `task`'s goal that some action can lead to ([`targeted::targets`],
    /// with the mutex groups that hold from `init`); `None` where there are too many.
    fn goal_targets(&self, task: &StateTask, init: &[AtomId]) -> Option<Vec<Vec<u64>>> {
        let g = &self.pair.grounding;
        let groups = self.groups().vars_holding_in(&g.table, init);
        targeted::Invariants::new(task, g.table.num_vars(), &groups)
            .and_then(|mut inv| targeted::targets(task, &g.table, &mut inv))
    }

    /// The targeted search ([`targeted`]) for a task whose breadth-first search paused at
    /// [`Limits::targeted_after`] states: where the goal pins its final states down, or where
    /// `keep_going` may stop it at a final state (`stops`). [`targeted::Outcome::GaveUp`]
    /// where it does not apply or passes its cap; the breadth-first search then goes on.
    fn targeted(
        &self,
        task: &StateTask,
        init: &[AtomId],
        budget: Budget,
        stops: bool,
        keep_going: &mut dyn FnMut(&[u64]) -> bool,
    ) -> Result<targeted::Outcome, Interrupt> {
        let targets = self.goal_targets(task, init).map(|t| t.len());
        // Without targets the search cannot stop early unless a final state stops it.
        if targets.is_none() && !stops {
            return Ok(targeted::Outcome::GaveUp);
        }
        // A target the invariants do not rule out may still be unreachable, and then the
        // search cannot stop early: it gets a twentieth of the states the breadth-first
        // search paused at (h^add costs about ten breadth-first expansions), so that a
        // failed try costs about half the pause's states.
        let after = self.limits.targeted_after;
        let cap = if after == 0 {
            TARGETED_AFTER
        } else {
            (after / 20).max(TARGETED_MIN_STATES)
        };
        targeted::search(task, targets, cap, None, budget, keep_going)
    }

    /// One design's final states as a cofactor of the joint fixpoint `j`.
    fn cofactor(
        &self,
        side: Side,
        j: &JointReach,
        design: &Design,
        key: &CacheKey,
    ) -> Result<FinalStates, EngineError> {
        let g = &self.pair.grounding;
        let what = format!("of the {}'s model", side.name());
        let interrupt = |e| interrupt_error(&what, e);
        let mut view = j.for_design(design);
        if view.goal_states.is_false() {
            // As a search from this design's state would: a goal unreachable with deletes
            // ignored stops it at the initial state.
            let task = StateTask::new(&g.table, g.model(side), &key.1)
                .without_actions(g.table.num_vars(), &key.2);
            if !task.goal_relaxed_reachable() {
                view.truncate_to_init();
            }
        }
        let max = self.limits.max_states;
        let count = view.count_goal_states();
        if count > max as f64 {
            return Err(interrupt(Interrupt::StateLimit(max)));
        }
        let words = bits::words_for(g.table.num_vars());
        let budget = Budget {
            max_states: max,
            memory: self.limits.memory,
            cancel: self.limits.cancel.as_deref(),
        };
        let bytes = count * (words * 16 + 24) as f64;
        budget
            .reserve(bytes.min(usize::MAX as f64) as usize, count as usize)
            .map_err(interrupt)?;
        let goals = view.goal_states(words);
        let fw = bits::words_for(g.table.len());
        let base = bits::from_indices(
            fw,
            key.1
                .iter()
                .filter(|&&a| g.table.is_static[a as usize])
                .map(|&a| a as usize),
        );
        let mut set = StateSet::new(fw);
        let mut full = base.clone();
        for w in &goals {
            full_state(&g.table, &base, w, &mut full);
            set.push(&full);
        }
        Ok(FinalStates {
            set,
            search: Search::Symbolic(view, goals),
        })
    }

    /// Whether a model's breadth-first search passes [`Limits::squeeze_after`] states under
    /// `design` (explicit search of every plan only; a side already searched is not). The
    /// searches that finish are cached for the bounds; one that does not is dropped.
    fn too_many_states(&self, design: &Design) -> Result<bool, EngineError> {
        let cap = self.limits.squeeze_after;
        if cap >= self.limits.max_states
            || self.limits.plans != PlanSet::All
            || self.limits.reachability != Reachability::Explicit
        {
            return Ok(false);
        }
        let probe = |side: Side| -> Result<bool, EngineError> {
            let key = self.key(side, design);
            if self.cached(&key)?.is_some() {
                return Ok(false);
            }
            // Paused past `cap` (`None`), it goes on later if the squeeze gives up.
            match self.search_with(side, &key, None, false, self.limits.max_states, cap)? {
                Some(f) => {
                    self.remember(side, key, f)?;
                    Ok(false)
                }
                None => Ok(true),
            }
        };
        // One model per core, as `final_states_both` searches.
        let (hk, rk) = (self.key(Side::Human, design), self.key(Side::Robot, design));
        let parallel = hk != rk && std::thread::available_parallelism().is_ok_and(|n| n.get() > 1);
        if !parallel {
            return Ok(probe(Side::Human)? || probe(Side::Robot)?);
        }
        let (h, r) = on_two_threads(probe);
        Ok(h? || r?)
    }

    /// Both bounds squeezed between the delete relaxation and a pair of final states
    /// ([`squeeze`]); `None` where no pair within the squeeze's caps meets the relaxation.
    fn squeeze(&self, design: &Design) -> Result<Option<Bounds>, EngineError> {
        let g = &self.pair.grounding;
        let (hk, rk) = (self.key(Side::Human, design), self.key(Side::Robot, design));
        let task = |side: Side, key: &CacheKey| {
            StateTask::new(&g.table, g.model(side), &key.1)
                .without_actions(g.table.num_vars(), &key.2)
                .with_codec(Codec::for_init(&g.table, self.groups(), &key.1))
        };
        // Equal keys: the same task, groups and invariants on both sides.
        let same = hk == rk;
        let th = task(Side::Human, &hk);
        let tr_own = (!same).then(|| task(Side::Robot, &rk));
        let tr = tr_own.as_ref().unwrap_or(&th);
        let visible = |v: &u32| !g.table.hidden[g.table.atom_of_var[*v as usize] as usize];
        let mut blocks: Vec<Vec<u32>> = self
            .groups()
            .partition_vars_where(&g.table, |grp| {
                MutexGroups::holds_in(grp, &hk.1) && MutexGroups::holds_in(grp, &rk.1)
            })
            .into_iter()
            .map(|b| b.into_iter().filter(visible).collect::<Vec<u32>>())
            .filter(|b| !b.is_empty())
            .collect();
        let mut grouped = vec![false; g.table.num_vars()];
        for &v in blocks.iter().flatten() {
            grouped[v as usize] = true;
        }
        blocks.extend(
            (0..g.table.num_vars() as u32)
                .filter(|v| !grouped[*v as usize] && visible(v))
                .map(|v| vec![v]),
        );
        let shown = |atoms: &[AtomId]| -> std::collections::BTreeSet<AtomId> {
            atoms
                .iter()
                .copied()
                .filter(|&a| !g.table.hidden[a as usize])
                .collect()
        };
        let (sh, sr) = (shown(&th.static_true), shown(&tr.static_true));
        let gh = self.groups().vars_holding_in(&g.table, &hk.1);
        let gr_own = (!same).then(|| self.groups().vars_holding_in(&g.table, &rk.1));
        let gr = gr_own.as_ref().unwrap_or(&gh);
        let invariants = |task: &StateTask, groups: &[Vec<u32>]| {
            let mut inv = targeted::Invariants::new(task, g.table.num_vars(), groups)?;
            inv.add_covers(task, &g.table);
            Some(inv)
        };
        let ih = invariants(&th, &gh);
        let ir_own = if same { None } else { invariants(tr, gr) };
        let ir = if same { ih.as_ref() } else { ir_own.as_ref() };
        let input = squeeze::Input {
            tasks: [&th, tr],
            blocks: &blocks,
            groups: [&gh, gr],
            invariants: [ih.as_ref(), ir],
            static_difference: sh.symmetric_difference(&sr).count() as u32,
            identical: same,
            max_states: SQUEEZE_MAX_STATES,
        };
        let budget = Budget {
            max_states: usize::MAX,
            memory: self.limits.memory,
            cancel: self.limits.cancel.as_deref(),
        };
        let Some(sq) = squeeze::squeeze(&input, budget)
            .map_err(|e| interrupt_error("while squeezing the bounds", e))?
        else {
            return Ok(None);
        };
        // Their searches are not needed now.
        let mut paused = self.paused.lock().map_err(|_| EngineError::Cancelled)?;
        paused.remove(&hk);
        paused.remove(&rk);
        drop(paused);
        let atoms_of = |task: &StateTask, w: &[u64]| -> Vec<AtomId> {
            let base = static_base(&g.table, task);
            let mut full = base.clone();
            full_state(&g.table, &base, w, &mut full);
            bits::ones(&full).map(|a| a as AtomId).collect()
        };
        let names = |side: Side, plan: &[u32]| -> Vec<String> {
            let model = g.model(side);
            plan.iter()
                .map(|&a| model.actions[a as usize].name.clone())
                .collect()
        };
        let witness = |w: &squeeze::WitnessPair| {
            Witness::new(
                w.value as usize,
                atoms_of(&th, &w.states[0]),
                atoms_of(tr, &w.states[1]),
                names(Side::Human, &w.plans[0]),
                names(Side::Robot, &w.plans[1]),
            )
        };
        Ok(Some(Bounds {
            status: Status::Ok,
            fluents: g.table.num_visible(),
            human_final_states: None,
            robot_final_states: None,
            human_states: sq.stored[0],
            robot_states: sq.stored[1],
            lower: Some(witness(&sq.lower)),
            upper: Some(witness(&sq.upper)),
        }))
    }

    fn key(&self, side: Side, design: &Design) -> CacheKey {
        let init = self.pair.initial_state(side, design);
        let disabled = self.pair.disabled_actions(side, design);
        (
            if self.same_model { 0 } else { 1 + side as u8 },
            init,
            disabled,
        )
    }

    fn cached(&self, key: &CacheKey) -> Result<Option<Arc<FinalStates>>, EngineError> {
        let cache = self.cache.lock().map_err(|_| EngineError::Cancelled)?;
        Ok(cache.get(key).cloned())
    }

    fn remember(
        &self,
        side: Side,
        key: CacheKey,
        f: FinalStates,
    ) -> Result<Arc<FinalStates>, EngineError> {
        let f = Arc::new(f);
        // A model whose goal the delete relaxation refutes stores its initial state alone,
        // and a targeted search fewer states than are reachable: neither tells its size.
        if f.explored() > 1 && matches!(f.search, Search::Explicit(..)) {
            self.bfs_most[side.index()].fetch_max(f.explored(), Ordering::Relaxed);
        }
        let mut cache = self.cache.lock().map_err(|_| EngineError::Cancelled)?;
        let held: usize = cache.values().map(|f| f.explored()).sum();
        // Past half the memory limit the cache gives way, so the next search has room.
        let memory_tight = crate::limits::live_bytes() as u64 > self.limits.memory.bytes / 2;
        if held + f.explored() > CACHE_STATE_BUDGET || memory_tight {
            cache.clear();
        }
        cache.insert(key, f.clone());
        Ok(f)
    }
}

impl Engine for ExplicitEngine {
    fn name(&self) -> &'static str {
        self.limits.reachability.name()
    }
    fn targeted(&self) -> bool {
        self.limits.targeted_after != usize::MAX
    }
    /// Per side, how its answers came: `explicit`, `symbolic-joint` (cofactors of the
    /// fixpoint over every design, with its BDD nodes), `symbolic` (per design, with why
    /// not joint); `symbolic:` and `auto:` say which engine was asked for.
    fn describe(&self) -> String {
        if self.limits.reachability == Reachability::Explicit {
            return "explicit".into();
        }
        let side_says = |side: Side| -> String {
            let g = &self.pair.grounding;
            let supported =
                self.limits.plans == PlanSet::All && symbolic::supports(&g.table, g.model(side));
            let pick_of = |s: Side| self.picks[s.index()].lock().ok().and_then(|p| *p);
            // With one model on both sides, a side whose initial state equals the other's is
            // answered from the other's search (the cache), so it never picks for itself.
            let pick =
                pick_of(side).or_else(|| self.same_model.then(|| pick_of(side.other())).flatten());
            let joint = self.joint_status(side);
            match (self.limits.reachability, supported, pick, joint) {
                (_, false, _, _) => "explicit (not supported symbolically)".into(),
                (Reachability::Auto, _, None, _) => "not searched yet".into(),
                (Reachability::Auto, _, Some(Pick::Explicit), Some(Err(why))) => {
                    format!("explicit (joint fixpoint: {why})")
                }
                (Reachability::Auto, _, Some(Pick::Explicit), _) => format!(
                    "explicit (at most {} states)",
                    thousands(self.limits.auto_probe_states as u64)
                ),
                (_, _, _, Some(Ok(nodes))) => format!(
                    "symbolic-joint over {} candidates ({} nodes)",
                    self.pair
                        .modifications
                        .iter()
                        .filter(
                            |m| m.target.applies_to(side) || !m.disabled[side.index()].is_empty()
                        )
                        .count(),
                    thousands(nodes as u64)
                ),
                (_, _, _, Some(Err(why))) => format!("symbolic per design (joint fixpoint: {why})"),
                (_, _, _, None) => "not searched yet".into(),
            }
        };
        format!(
            "{}: human {}; robot {}",
            self.name(),
            side_says(Side::Human),
            side_says(Side::Robot)
        )
    }
    fn pair(&self) -> &Pair {
        &self.pair
    }
    fn plans(&self) -> PlanSet {
        self.limits.plans
    }
    /// From the joint fixpoint, whichever reachability search the engine runs per design.
    fn design_diagram(
        &self,
        max_lower: crate::pair::Limit,
        max_upper: crate::pair::Limit,
    ) -> Result<Result<DesignDiagram, String>, EngineError> {
        let cancel = self.limits.cancel.as_deref();
        Ok(match self.joint_for_diagrams()? {
            Ok(j) => Ok(DesignDiagram::build(&j, max_lower, max_upper, cancel)
                .ok_or(EngineError::Cancelled)?),
            Err(why) => Err(why),
        })
    }
    fn frontier_diagram(&self, max_designs: usize) -> Result<FrontierOutcome, EngineError> {
        let costs: Vec<u64> = self.pair.modifications.iter().map(|m| m.cost).collect();
        let cancel = self.limits.cancel.as_deref();
        Ok(match self.joint_for_diagrams()? {
            Ok(j) => Ok(symbolic::designs::frontier(&j, &costs, max_designs, cancel)
                .ok_or(EngineError::Cancelled)?),
            Err(why) => Err(why),
        })
    }
    fn final_states(&self, side: Side, design: &Design) -> Result<Arc<FinalStates>, EngineError> {
        let key = self.key(side, design);
        if let Some(f) = self.cached(&key)? {
            return Ok(f);
        }
        match self.compute(side, design, &key, None)? {
            Some(f) => self.remember(side, key, f),
            // A search without `within` runs to the end or stops with an error.
            None => Err(EngineError::Cancelled),
        }
    }
    /// The two models' searches run on two threads when neither is cached and they differ
    /// (one model per core: on two cores, the bounds of a new design take the longer search's
    /// time instead of the sum).
    fn final_states_both(
        &self,
        design: &Design,
    ) -> Result<(Arc<FinalStates>, Arc<FinalStates>), EngineError> {
        let (hk, rk) = (self.key(Side::Human, design), self.key(Side::Robot, design));
        let parallel = hk != rk
            && self.cached(&hk)?.is_none()
            && self.cached(&rk)?.is_none()
            && std::thread::available_parallelism().is_ok_and(|n| n.get() > 1);
        if !parallel {
            return Ok((
                self.final_states(Side::Human, design)?,
                self.final_states(Side::Robot, design)?,
            ));
        }
        let (h, r) = on_two_threads(|side| self.final_states(side, design));
        Ok((h?, r?))
    }
    fn final_states_within(
        &self,
        side: Side,
        design: &Design,
        other: &StateSet,
        max_upper: u32,
    ) -> Result<Option<Arc<FinalStates>>, EngineError> {
        let key = self.key(side, design);
        if let Some(f) = self.cached(&key)? {
            return Ok(divergence::all_within(&f.set, other, max_upper).then_some(f));
        }
        // A search stopped early is not cached: its set is incomplete.
        match self.compute(side, design, &key, Some((other, max_upper)))? {
            Some(f) => {
                let f = self.remember(side, key, f)?;
                Ok(divergence::all_within(&f.set, other, max_upper).then_some(f))
            }
            None => Ok(None),
        }
    }
    fn probe_apart(&self, design: &Design, max_upper: u32) -> Result<apart::Probe, EngineError> {
        self.greedy_apart(design, max_upper)
    }
    /// From every final state, except for models past [`Limits::squeeze_after`] states,
    /// whose bounds are first squeezed ([`squeeze`]).
    fn bounds(&self, design: &Design) -> Result<Bounds, EngineError> {
        if self.too_many_states(design)?
            && let Some(b) = self.squeeze(design)?
        {
            return Ok(b);
        }
        bounds_of_final_states(self, design)
    }
    fn plan_to(
        &self,
        side: Side,
        design: &Design,
        index: usize,
    ) -> Result<Vec<String>, EngineError> {
        let f = self.final_states(side, design)?;
        let model = self.pair.grounding.model(side);
        let what = format!(
            "by the search for a shortest plan in the {}'s model",
            side.name()
        );
        Ok(f.plan(index)
            .map_err(|e| interrupt_error(&what, e))?
            .into_iter()
            .map(|a| model.actions[a as usize].name.clone())
            .collect())
    }
}
