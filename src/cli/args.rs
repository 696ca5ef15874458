//! The command line's flags, parsed once by clap into typed values.

use clap::{Args, Parser, Subcommand, ValueEnum};
use gsd::engine::{Encoding, PlanSet, Reachability};
use gsd::limits::MemoryLimit;
use gsd::pair::Limit;
use std::path::PathBuf;

#[derive(Parser, Debug)]
#[command(name = "gsd", version, about = "Goal state divergence between a robot's model and a human's model of it", long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    /// A pair (manifest or folder with pair.toml) to open in the explorer.
    pub pair: Option<PathBuf>,
    /// Explorer theme: a bundled name (dark, light, high-contrast) or a TOML file.
    #[arg(long, global = true)]
    pub theme: Option<String>,
    #[command(flatten)]
    pub limits: SearchLimits,
    /// The explorer's reachability search (`gsd PAIR`) [default: explicit; see docs/tui.md];
    /// written before a subcommand, that subcommand's, unless it names its own.
    #[arg(long, value_enum, value_name = "ENGINE")]
    pub engine: Option<EngineArg>,
    /// The explorer's cap on the BDD nodes of the fixpoint over every design (symbolic and
    /// auto; 0: always per design).
    #[arg(long, value_name = "N", default_value_t = gsd::engine::JOINT_MAX_NODES)]
    pub max_joint_nodes: usize,
}

/// The resource limits of every command that searches (SPEC §9): a search stops with exit 3
/// at the first one it reaches.
#[derive(Args, Debug, Clone, Copy)]
pub struct SearchLimits {
    /// Cap on the process's live heap, e.g. `4G`, `512M` or `none` [default: 3/4 of the
    /// machine's memory].
    #[arg(long, value_name = "SIZE", global = true)]
    pub max_memory: Option<MemoryLimit>,
    /// Cap on the states a search stores: per model, and per search of `main`'s planner on a
    /// compiled task [default: none; memory is the limit].
    #[arg(long, value_name = "N", global = true)]
    pub max_states: Option<usize>,
}

impl SearchLimits {
    /// `--max-memory`, or its default.
    pub fn memory(&self) -> MemoryLimit {
        self.max_memory.unwrap_or_else(MemoryLimit::process_default)
    }
    /// `--max-states`, or the engine's default (no cap in practice).
    pub fn states(&self) -> usize {
        self.max_states.unwrap_or(gsd::engine::DEFAULT_MAX_STATES)
    }
}

/// Which reachability search the engine runs.
#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum EngineArg {
    /// Explicit-state search (the default, fastest here).
    Explicit,
    /// BDDs: one fixpoint over every design at once, else per design; models with
    /// conditional effects or derived predicates still search explicitly.
    Symbolic,
    /// Explicit while a model has few states, symbolic over every design when it has many.
    Auto,
}

impl From<EngineArg> for Reachability {
    fn from(e: EngineArg) -> Self {
        match e {
            EngineArg::Explicit => Reachability::Explicit,
            EngineArg::Symbolic => Reachability::Symbolic,
            EngineArg::Auto => Reachability::Auto,
        }
    }
}

/// Candidate modifications when the pair names none.
#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum CandidateSet {
    /// SPEC §3: add or remove each differing atom for both.
    Default,
    /// The paper's: add to the human each atom of the robot's initial state it lacks.
    RestoreHuman,
}

/// A design method (all give the same answer).
#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum MethodArg {
    /// The fastest exact method.
    Auto,
    /// The paper's Algorithm 1 over the compiled tasks.
    Main,
    /// Algorithm 1 over the flattened compilation.
    MainFl,
    /// Every subset by cost.
    Naive,
    /// The qualifying designs as one diagram over the candidates, from the symbolic
    /// fixpoint over every design; cheapest by a shortest path through it.
    Symbolic,
}

impl From<MethodArg> for gsd::design::Method {
    fn from(m: MethodArg) -> Self {
        use gsd::design::Method;
        match m {
            MethodArg::Auto => Method::Auto,
            MethodArg::Main => Method::Main,
            MethodArg::MainFl => Method::MainFl,
            MethodArg::Naive => Method::Naive,
            MethodArg::Symbolic => Method::Symbolic,
        }
    }
}

/// `--max-lower` / `--max-upper`: a whole number ≥ 0, or `any`.
pub fn parse_limit(s: &str) -> Result<Limit, String> {
    if s == "any" {
        return Ok(Limit::Any);
    }
    if !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit()) {
        return s.parse().map(Limit::AtMost).map_err(|_| {
            format!(
                "`{s}` is too large: expected a whole number from 0 to {} or `any`",
                usize::MAX
            )
        });
    }
    Err(format!(
        "`{s}` is not a limit: expected a whole number ≥ 0 (such as 0 or 3) or `any`"
    ))
}

impl Command {
    /// The pair flags of a subcommand that reads a pair (`plan` and `bench` read none).
    pub fn pair_args_mut(&mut self) -> Option<&mut PairArgs> {
        match self {
            Command::Check { pair, .. }
            | Command::Diff { pair, .. }
            | Command::Bounds { pair, .. }
            | Command::Tui { pair } => Some(pair),
            Command::Design(a) => Some(&mut a.pair),
            Command::Frontier(a) => Some(&mut a.pair),
            Command::Compile(a) => Some(&mut a.pair),
            Command::Plan(_) | Command::Bench(_) => None,
        }
    }
}

/// Where the pair comes from: a manifest, or the files directly.
#[derive(Args, Debug, Clone)]
pub struct PairArgs {
    /// A `pair.toml`, or a folder holding one.
    pub pair: Option<PathBuf>,
    /// The robot's domain (instead of a manifest).
    #[arg(long, value_name = "D")]
    pub robot_domain: Option<PathBuf>,
    /// The robot's problem.
    #[arg(long, value_name = "P")]
    pub robot_problem: Option<PathBuf>,
    /// Defaults to the robot's domain.
    #[arg(long, value_name = "D2")]
    pub human_domain: Option<PathBuf>,
    /// The human's problem (the same goal as the robot's).
    #[arg(long, value_name = "P2")]
    pub human_problem: Option<PathBuf>,
    /// Candidate modifications when the pair names none.
    #[arg(long, value_name = "SET", value_enum, default_value_t = CandidateSet::Default)]
    pub candidates: CandidateSet,
    /// Reachability search [default: explicit].
    #[arg(long, value_enum, value_name = "ENGINE")]
    pub engine: Option<EngineArg>,
    /// With `--engine symbolic` or `auto`: the BDD nodes the fixpoint over every design at once may
    /// reach before the engine searches each design on its own (0: always per design).
    #[arg(long, value_name = "N", default_value_t = gsd::engine::JOINT_MAX_NODES)]
    pub max_joint_nodes: usize,
    /// How the explicit search stores states (never what the bounds count).
    #[arg(long, value_enum, default_value_t = EncodingArg::Fdr)]
    pub encoding: EncodingArg,
    /// Store every reachable state: never turn to the targeted search, which stops once it
    /// has reached every state a pinned-down goal allows (docs/concepts.md §12), nor squeeze
    /// the bounds of a model past 500,000 states (§13).
    #[arg(long)]
    pub exhaustive: bool,
}

/// `--encoding`: how the explicit search stores states.
#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum EncodingArg {
    /// A finite-domain variable per mutex group where that saves a byte per state, no parent
    /// links (the default).
    Fdr,
    /// The same, packed even where that saves nothing.
    FdrPacked,
    /// One bit per atom and a parent link per state (the reference).
    Atoms,
}

impl From<EncodingArg> for Encoding {
    fn from(e: EncodingArg) -> Self {
        match e {
            EncodingArg::Fdr => Encoding::FiniteDomain,
            EncodingArg::FdrPacked => Encoding::Packed,
            EncodingArg::Atoms => Encoding::Atoms,
        }
    }
}

/// `--plans`: which plans' final states count (SPEC §6).
#[derive(Args, Debug, Clone, Copy)]
pub struct PlansArg {
    /// Which plans' final states count (SPEC §6): `all` (the paper's), `optimal` (GD*),
    /// `cost:C` (plans of cost at most C) or `slack:S` (at most the optimum plus S).
    #[arg(long, value_name = "SET", default_value = "all")]
    pub plans: PlanSet,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Parse and ground both models; print counts.
    Check {
        #[command(flatten)]
        pair: PairArgs,
        /// Print JSON (the shapes are in docs/formats.md).
        #[arg(long)]
        json: bool,
    },
    /// The initial-state differences, and the atoms on which final states can disagree.
    Diff {
        #[command(flatten)]
        pair: PairArgs,
        /// Print JSON (the shapes are in docs/formats.md).
        #[arg(long)]
        json: bool,
    },
    /// Exact lower and upper goal-state-divergence bounds (MnGD, MxGD) with witnesses.
    Bounds {
        #[command(flatten)]
        pair: PairArgs,
        /// Apply a modification by name (repeatable).
        #[arg(long = "apply", value_name = "NAME")]
        apply: Vec<String>,
        #[command(flatten)]
        plans: PlansArg,
        /// Print JSON (the shapes are in docs/formats.md).
        #[arg(long)]
        json: bool,
    },
    /// Cheapest sets of modifications that bring the bounds within limits (SPEC §3).
    Design(DesignArgs),
    /// The design frontier: every undominated (cost, MnGD, MxGD) point and its designs.
    Frontier(FrontierArgs),
    /// Write the paper's compiled planning task (M^λ, flattened, or with design) as PDDL.
    Compile(crate::cli::compile_cmd::CompileArgs),
    /// Solve a PDDL task optimally with the built-in planner.
    Plan(crate::cli::plan_cmd::PlanArgs),
    /// Time the engines and design methods on the samples and the paper's benchmarks.
    Bench(crate::cli::bench_cmd::BenchArgs),
    /// Open the interactive explorer.
    Tui {
        #[command(flatten)]
        pair: PairArgs,
    },
}

/// `gsd design`.
#[derive(Args, Debug)]
pub struct DesignArgs {
    #[command(flatten)]
    pub pair: PairArgs,
    /// Limit on MnGD: a whole number ≥ 0 or `any`; default from the manifest's [search],
    /// else 0.
    #[arg(long, value_name = "L", value_parser = parse_limit, allow_hyphen_values = true)]
    pub max_lower: Option<Limit>,
    /// Limit on MxGD: a whole number ≥ 0 or `any`; default from the manifest's [search],
    /// else 0.
    #[arg(long, value_name = "K", value_parser = parse_limit, allow_hyphen_values = true)]
    pub max_upper: Option<Limit>,
    /// How to search (all methods give the same answer).
    #[arg(long, value_enum, default_value_t = MethodArg::Auto)]
    pub method: MethodArg,
    /// Every cheapest design, not just one.
    #[arg(long)]
    pub all: bool,
    /// Give up (exit 3) after checking this many designs.
    #[arg(long, value_name = "N", default_value_t = gsd::design::DEFAULT_MAX_DESIGNS)]
    pub max_designs: usize,
    #[command(flatten)]
    pub plans: PlansArg,
    /// Print JSON (see docs/design-search.md).
    #[arg(long)]
    pub json: bool,
}

/// `gsd frontier`.
#[derive(Args, Debug)]
pub struct FrontierArgs {
    #[command(flatten)]
    pub pair: PairArgs,
    /// Give up (exit 3) after checking this many designs.
    #[arg(long, value_name = "N", default_value_t = gsd::design::DEFAULT_MAX_DESIGNS)]
    pub max_designs: usize,
    #[command(flatten)]
    pub plans: PlansArg,
    /// Print JSON (see docs/design-search.md).
    #[arg(long)]
    pub json: bool,
    /// Also draw the frontier (cost against MnGD and MxGD) as an SVG file.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Compute the frontier on the diagrams of the symbolic fixpoint over every design
    /// instead of walking every design (STRIPS pairs; the same points).
    #[arg(long)]
    pub symbolic: bool,
}
