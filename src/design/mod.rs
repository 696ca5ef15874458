//! The design problem (SPEC §3): the cheapest sets of candidate modifications after which
//! both models have a plan, MnGD ≤ l and MxGD ≤ k.
//!
//! Every method returns the same cheapest cost and the same set of cheapest designs:
//! - [`Method::Naive`] walks subsets by increasing cost (then size) and computes both bounds;
//! - [`Method::Main`] / [`Method::MainFl`] are the paper's Algorithm 1, whose inner step
//!   plans in the design compilation `M^λ_U` (see [`paper`]);
//! - [`Method::Auto`] is the same cost-ordered walk as naive, but the inner test is
//!   decomposed (MnGD = 0 iff the two final-state sets intersect, and no MxGD is computed
//!   for a design whose MnGD already fails), a finite MxGD limit is first tried against
//!   a few final states that greedy searches reach ([`Engine::probe_apart`]), the human's
//!   search stops at its first final state that breaks it, and reachable sets are shared
//!   across designs through the engine's cache keyed by initial state.

pub mod frontier;
mod order;
pub mod paper;

use crate::engine::apart::Probe;
use crate::engine::{Engine, EngineError, PlanSet, Status};
use crate::ground::Side;
use crate::limits::{LimitHit, MemoryLimit, thousands};
use crate::pair::{Design, Limit};
use order::CostOrder;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    Auto,
    Main,
    MainFl,
    Naive,
    /// The qualifying designs as a diagram over the candidates, cheapest by a shortest path
    /// ([`crate::engine::symbolic::designs`]).
    Symbolic,
}

impl Method {
    pub fn parse(s: &str) -> Option<Method> {
        match s {
            "auto" => Some(Method::Auto),
            "main" => Some(Method::Main),
            "main-fl" => Some(Method::MainFl),
            "naive" => Some(Method::Naive),
            "symbolic" => Some(Method::Symbolic),
            _ => None,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Method::Auto => "auto",
            Method::Main => "main",
            Method::MainFl => "main-fl",
            Method::Naive => "naive",
            Method::Symbolic => "symbolic",
        }
    }
    pub const ALL: [Method; 5] = [
        Method::Auto,
        Method::Main,
        Method::MainFl,
        Method::Naive,
        Method::Symbolic,
    ];
}

#[derive(Clone, Debug)]
pub struct SearchConfig {
    pub max_lower: Limit,
    pub max_upper: Limit,
    pub method: Method,
    /// Every cheapest design, not just the first found.
    pub all: bool,
    /// Stop with [`EngineError::Cancelled`] once this is set.
    pub cancel: Option<Arc<AtomicBool>>,
    /// Give up (as a resource limit) after checking this many designs.
    pub max_designs: usize,
    /// Cap on the process's live heap for the walk's own structures and the planner's
    /// searches (the engine's searches have their own, in its `Limits`).
    pub memory: MemoryLimit,
    /// `main`: the states the optimal search of an upper-bound task may store before it
    /// stops and the task is searched within the bound k sets (`usize::MAX`: never; tests
    /// set 0 to check that path on small pairs).
    pub bounded_upper_after: usize,
    /// `main`: the states each of the planner's searches on a compiled task may store
    /// (`--max-states`); past it the search stops with a limit.
    pub max_states: usize,
}

/// Designs checked before the walk gives up, unless `--max-designs` says otherwise.
pub const DEFAULT_MAX_DESIGNS: usize = 1_000_000;

impl Default for SearchConfig {
    fn default() -> Self {
        SearchConfig {
            max_lower: Limit::AtMost(0),
            max_upper: Limit::AtMost(0),
            method: Method::Auto,
            all: false,
            cancel: None,
            max_designs: DEFAULT_MAX_DESIGNS,
            memory: MemoryLimit::process_default(),
            bounded_upper_after: paper::BOUNDED_UPPER_AFTER,
            max_states: crate::engine::DEFAULT_MAX_STATES,
        }
    }
}

/// Reported to the caller as the search goes.
#[derive(Clone, Debug)]
pub struct Progress {
    pub designs_checked: usize,
    /// The design cost currently being searched (τ).
    pub budget: u64,
    pub elapsed: Duration,
}

/// Why no design qualifies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NoneReason {
    /// Some designs make both models solvable; none meets the limits.
    Bounds,
    /// No subset of the candidates gives both models a plan.
    Unsolvable,
}

impl NoneReason {
    pub fn name(self) -> &'static str {
        match self {
            NoneReason::Bounds => "bounds",
            NoneReason::Unsolvable => "unsolvable",
        }
    }
}

/// A qualifying design and its bounds.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Found {
    pub design: Design,
    pub lower: usize,
    pub upper: usize,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Outcome {
    Found { cost: u64, designs: Vec<Found> },
    None(NoneReason),
}

#[derive(Clone, Debug)]
pub struct SearchResult {
    pub outcome: Outcome,
    pub method: Method,
    pub designs_checked: usize,
    pub elapsed: Duration,
}

/// Errors of the search: the engine's, a resource limit of the walk or the planner, or a
/// compilation that cannot be built.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SearchError {
    Engine(EngineError),
    /// Designs checked, the walk's memory, or the planner's states or memory on a compiled
    /// task.
    Limit(LimitHit),
    /// The paper's compilation could not be built (e.g. a disjunctive goal).
    Compile(String),
}

impl SearchError {
    /// The resource limit this error reports, if it is one (the CLI exits 3 for it).
    pub fn limit(&self) -> Option<&LimitHit> {
        match self {
            SearchError::Limit(hit) | SearchError::Engine(EngineError::Limit(hit)) => Some(hit),
            _ => None,
        }
    }
}

impl From<EngineError> for SearchError {
    fn from(e: EngineError) -> Self {
        SearchError::Engine(e)
    }
}

impl std::fmt::Display for SearchError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SearchError::Engine(e) => write!(f, "{e}"),
            SearchError::Limit(hit) => write!(f, "{hit}"),
            SearchError::Compile(m) => write!(f, "{m}"),
        }
    }
}

impl std::error::Error for SearchError {}

pub(crate) struct Ticker<'a> {
    start: Instant,
    checked: usize,
    budget: u64,
    cfg: &'a SearchConfig,
    progress: &'a mut dyn FnMut(&Progress),
}

impl Ticker<'_> {
    /// Called before each design is checked; `growth` is the bytes the walk's own
    /// structures take on for the next one.
    pub(crate) fn tick(&mut self, budget: u64, growth: usize) -> Result<(), SearchError> {
        self.checked += 1;
        self.budget = budget;
        if self
            .cfg
            .cancel
            .as_ref()
            .is_some_and(|c| c.load(Ordering::Relaxed))
        {
            return Err(EngineError::Cancelled.into());
        }
        if self.checked > self.cfg.max_designs {
            return Err(SearchError::Limit(LimitHit {
                resource: "designs",
                reached: format!(
                    "{} designs checked (up to cost {budget}) without finishing the search",
                    thousands(self.cfg.max_designs as u64)
                ),
                flag: format!("--max-designs {}", self.cfg.max_designs),
            }));
        }
        if !self.cfg.memory.allows(growth) {
            return Err(SearchError::Limit(self.memory_hit()));
        }
        (self.progress)(&Progress {
            designs_checked: self.checked,
            budget,
            elapsed: self.start.elapsed(),
        });
        Ok(())
    }
}

impl Ticker<'_> {
    pub(crate) fn memory_hit(&self) -> LimitHit {
        crate::engine::memory_hit(
            crate::limits::live_bytes() as u64,
            &format!(
                "{} designs checked (up to cost {})",
                thousands(self.checked as u64),
                self.budget
            ),
            self.cfg.memory,
        )
    }
}

/// Run the design search.
pub fn search(
    engine: &dyn Engine,
    cfg: &SearchConfig,
    progress: &mut dyn FnMut(&Progress),
) -> Result<SearchResult, SearchError> {
    let mut t = Ticker {
        start: Instant::now(),
        checked: 0,
        budget: 0,
        cfg,
        progress,
    };
    let outcome = match cfg.method {
        Method::Naive => walk(engine, cfg, &mut t, false)?,
        Method::Auto => walk(engine, cfg, &mut t, true)?,
        Method::Symbolic => on_diagram(engine, cfg, &mut t)?,
        Method::Main | Method::MainFl => {
            crate::compile::check_initial_states_only(engine.pair().modifications.iter())
                .map_err(|d| SearchError::Compile(d.to_string()))?;
            if engine.plans() != PlanSet::All {
                return Err(SearchError::Compile(format!(
                    "the paper's compilations range over every plan, not `{}`: use --method auto or naive",
                    engine.plans().name()
                )));
            }
            paper::main(engine, cfg, cfg.method == Method::MainFl, &mut t)?
        }
    };
    Ok(SearchResult {
        outcome,
        method: cfg.method,
        designs_checked: t.checked,
        elapsed: t.start.elapsed(),
    })
}

/// Both bounds of a design if it qualifies; `None` if it does not. `solvable` is set when
/// both models have a plan.
fn qualifies(
    engine: &dyn Engine,
    cfg: &SearchConfig,
    d: &Design,
    decomposed: bool,
    solvable: &mut bool,
) -> Result<Option<(usize, usize)>, SearchError> {
    if decomposed {
        // The inner step decomposed: final-state sets first, MnGD = 0 iff they intersect;
        // MxGD only for a design whose MnGD passes. With a finite `k`, the human's search
        // stops at its first final state farther than `k` from one of the robot's: the
        // design fails whatever the rest of the set holds.
        if let Limit::AtMost(k) = cfg.max_upper {
            match engine.probe_apart(d, u32::try_from(k).unwrap_or(u32::MAX - 1))? {
                Probe::Apart => {
                    // A final state of each model, farther apart than `k`: both have a plan.
                    *solvable = true;
                    return Ok(None);
                }
                Probe::NoPlan => return Ok(None),
                Probe::Unknown => {}
            }
        }
        let r = engine.final_states(Side::Robot, d)?;
        if r.is_empty() {
            return Ok(None);
        }
        let h = match cfg.max_upper {
            Limit::Any => engine.final_states(Side::Human, d)?,
            Limit::AtMost(k) => {
                let k = u32::try_from(k).unwrap_or(u32::MAX - 1);
                match engine.final_states_within(Side::Human, d, &r.set, k)? {
                    Some(h) => h,
                    None => {
                        // The human reached a final state, so both models have a plan.
                        *solvable = true;
                        return Ok(None);
                    }
                }
            }
        };
        if h.is_empty() {
            return Ok(None);
        }
        *solvable = true;
        let lo =
            crate::engine::divergence::min_divergence(&h.set, &r.set).map_or(0, |e| e.2 as usize);
        if !cfg.max_lower.allows(lo) {
            return Ok(None);
        }
        let f = engine.pair().grounding.table.num_visible() as u32;
        let hi = crate::engine::divergence::max_divergence(&h.set, &r.set, f)
            .map_or(0, |e| e.2 as usize);
        return Ok(cfg.max_upper.allows(hi).then_some((lo, hi)));
    }
    let b = engine.bounds(d)?;
    if b.status != Status::Ok {
        return Ok(None);
    }
    *solvable = true;
    let (lo, hi) = (b.lower_value().unwrap_or(0), b.upper_value().unwrap_or(0));
    Ok((cfg.max_lower.allows(lo) && cfg.max_upper.allows(hi)).then_some((lo, hi)))
}

/// Subsets by increasing cost, then size: the first cost at which some design qualifies is
/// the answer; with `all`, every design of that cost is checked.
fn walk(
    engine: &dyn Engine,
    cfg: &SearchConfig,
    t: &mut Ticker,
    decomposed: bool,
) -> Result<Outcome, SearchError> {
    let pair = engine.pair();
    let costs: Vec<u64> = pair.modifications.iter().map(|m| m.cost).collect();
    let mut found: Vec<Found> = Vec::new();
    let mut best: Option<u64> = None;
    let mut solvable = false;
    let mut order = CostOrder::new(costs);
    while let Some((d, cost)) = order.next() {
        if best.is_some_and(|b| cost > b) {
            break;
        }
        let growth = order.growth_bytes() + crate::engine::reach::vec_growth(&found, 1);
        t.tick(cost, growth)?;
        if let Some((lower, upper)) = qualifies(engine, cfg, &d, decomposed, &mut solvable)? {
            best = Some(cost);
            found.push(Found {
                design: d,
                lower,
                upper,
            });
            if !cfg.all {
                break;
            }
        }
    }
    Ok(finish(engine, best, found, solvable))
}

/// [`Method::Symbolic`]: the cheapest designs of the diagram, then each one's bounds.
fn on_diagram(
    engine: &dyn Engine,
    cfg: &SearchConfig,
    t: &mut Ticker,
) -> Result<Outcome, SearchError> {
    let diagram = engine
        .design_diagram(cfg.max_lower, cfg.max_upper)?
        .map_err(|why| {
            SearchError::Compile(format!("--method symbolic: {why}; use --method auto"))
        })?;
    t.checked = diagram.set_pairs;
    let pair = engine.pair();
    let costs: Vec<u64> = pair.modifications.iter().map(|m| m.cost).collect();
    let cheapest = diagram.cheapest(&costs, cfg.max_designs).map_err(|n| {
        SearchError::Limit(LimitHit {
            resource: "designs",
            reached: format!(
                "more than {} designs of the cheapest cost",
                thousands(n as u64)
            ),
            flag: format!("--max-designs {n}"),
        })
    })?;
    let Some((cost, mut designs)) = cheapest else {
        return Ok(finish(
            engine,
            None,
            Vec::new(),
            !diagram.solvable.is_false(),
        ));
    };
    if !cfg.all {
        // The one the cost-ordered walk finds first: fewest candidates, then lowest indices.
        designs.sort_by(|a, b| (a.ids().len(), a.ids()).cmp(&(b.ids().len(), b.ids())));
        designs.truncate(1);
    }
    let mut found = Vec::new();
    for d in designs {
        // A qualifying design has both plans, so both sets are non-empty.
        let (lower, upper) = diagram.bounds(&d).unwrap_or((0, 0));
        found.push(Found {
            design: d,
            lower: lower as usize,
            upper: upper as usize,
        });
    }
    Ok(finish(engine, Some(cost), found, true))
}

pub(crate) fn finish(
    engine: &dyn Engine,
    best: Option<u64>,
    mut found: Vec<Found>,
    solvable: bool,
) -> Outcome {
    match best {
        Some(cost) => {
            let pair = engine.pair();
            found.sort_by_key(|f| pair.design_names(&f.design));
            Outcome::Found {
                cost,
                designs: found,
            }
        }
        None => Outcome::None(if solvable {
            NoneReason::Bounds
        } else {
            NoneReason::Unsolvable
        }),
    }
}
