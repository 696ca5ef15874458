use clap::{Args, Parser, Subcommand};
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
    /// Candidate modifications when the pair names none: `default` (SPEC §3: add or remove
    /// each differing atom for both) or `restore-human` (the paper's: add to the human each
    /// atom of the robot's initial state it lacks).
    #[arg(long, value_name = "SET", default_value = "default")]
    pub candidates: String,
    /// Cap on reachable states per model.
    #[arg(long, default_value_t = gsd::engine::DEFAULT_MAX_STATES)]
    pub max_states: usize,
    /// Reachability search: `explicit` (the default, fastest here) or `symbolic` (BDDs;
    /// models with conditional effects still search explicitly).
    #[arg(long, default_value = "explicit", value_parser = ["explicit", "symbolic"])]
    pub engine: String,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Parse and ground both models; print counts.
    Check {
        #[command(flatten)]
        pair: PairArgs,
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
        /// Which plans' final states count (SPEC §6): `all` (the paper's), `optimal` (GD*),
        /// `cost:C` (plans of cost at most C) or `slack:S` (at most the optimum plus S).
        #[arg(long, value_name = "SET", default_value = "all")]
        plans: String,
        /// Print JSON (the shapes are in docs/formats.md).
        #[arg(long)]
        json: bool,
    },
    /// Cheapest sets of modifications that bring the bounds within limits (SPEC §3).
    Design {
        #[command(flatten)]
        pair: PairArgs,
        /// Limit on MnGD (a number or `any`); default from the manifest's [search], else 0.
        #[arg(long, value_name = "L")]
        max_lower: Option<String>,
        /// Limit on MxGD (a number or `any`); default from the manifest's [search], else 0.
        #[arg(long, value_name = "K")]
        max_upper: Option<String>,
        /// `auto` (fastest exact), `main` / `main-fl` (the paper's Algorithm 1 over the
        /// compiled tasks), `naive` (every subset by cost); all give the same answer.
        #[arg(long, default_value = "auto", value_parser = ["auto", "main", "main-fl", "naive"])]
        method: String,
        /// Every cheapest design, not just one.
        #[arg(long)]
        all: bool,
        /// Which plans' final states count (SPEC §6): `all` (the paper's), `optimal` (GD*),
        /// `cost:C` (plans of cost at most C) or `slack:S` (at most the optimum plus S).
        #[arg(long, value_name = "SET", default_value = "all")]
        plans: String,
        /// Print JSON (see docs/design-search.md).
        #[arg(long)]
        json: bool,
    },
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
