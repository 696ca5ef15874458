//! `gsd compile`: write the paper's compiled task (SPEC §4) as DIR/domain.pddl and
//! DIR/problem.pddl.

use super::commands::Failure;
use clap::{Args, ValueEnum};
use gsd::compile::{self, Bound, Compiled, Costs};
use gsd::diag::Diagnostic;
use gsd::pair::{Design, Pair};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Which bound a compiled task's optimal cost gives.
#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum BoundArg {
    /// MnGD.
    Lower,
    /// MxGD.
    Upper,
}

impl From<BoundArg> for Bound {
    fn from(b: BoundArg) -> Self {
        match b {
            BoundArg::Lower => Bound::Lower,
            BoundArg::Upper => Bound::Upper,
        }
    }
}

/// The compiled task's action costs.
#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum CostsArg {
    /// 0/1 costs.
    Exact,
    /// The paper's magnitudes.
    Paper,
}

impl From<CostsArg> for Costs {
    fn from(c: CostsArg) -> Self {
        match c {
            CostsArg::Exact => Costs::Exact,
            CostsArg::Paper => Costs::Paper,
        }
    }
}

/// `--design TAU` or `--design priced`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DesignArg {
    /// Modifications costing exactly τ.
    Budget(u64),
    /// No budget; each design action at its modification's cost.
    Priced,
}

fn design_arg(s: &str) -> Result<DesignArg, String> {
    if s.eq_ignore_ascii_case("priced") {
        return Ok(DesignArg::Priced);
    }
    s.parse().map(DesignArg::Budget).map_err(|_| {
        format!("expected a budget (a whole number of cost units) or `priced`, got `{s}`")
    })
}

#[derive(Args, Debug)]
pub struct CompileArgs {
    #[command(flatten)]
    pub pair: super::args::PairArgs,
    /// Which bound the optimal cost gives: `lower` (MnGD) or `upper` (MxGD). Required unless
    /// --design (the design compilation is the lower one).
    #[arg(long, value_enum)]
    pub bound: Option<BoundArg>,
    /// The flattened variant: human and robot actions interleave.
    #[arg(long)]
    pub flat: bool,
    /// The design compilation M^λ_U for this budget (in cost units); `priced`: without a
    /// budget, each design action at its modification's cost (the optimal cost is the
    /// cheapest design's, as `gsd design --method main` uses it for MnGD ≤ 0).
    #[arg(long, value_name = "TAU|priced", value_parser = design_arg)]
    pub design: Option<DesignArg>,
    /// A design already found, to exclude (with --design): modification names separated by
    /// commas; repeatable; an empty value is the empty design.
    #[arg(long, value_name = "NAME,NAME...")]
    pub exclude: Vec<String>,
    /// The compiled task's action costs.
    #[arg(long, value_enum, default_value_t = CostsArg::Exact)]
    pub costs: CostsArg,
    /// Apply a modification by name before compiling a bound (repeatable).
    #[arg(long = "apply", value_name = "NAME")]
    pub apply: Vec<String>,
    /// The folder to write domain.pddl and problem.pddl into (created if missing).
    #[arg(short = 'o', long = "out", value_name = "DIR")]
    pub out: PathBuf,
    /// Print `{"domain", "problem", "fluents", "bound", "bound_from_cost"}`.
    #[arg(long)]
    pub json: bool,
}

pub fn run(out: &mut dyn Write, args: &CompileArgs) -> Result<(), Failure> {
    let costs = args.costs.into();
    let pair = super::commands::load(&args.pair)?;
    let compiled = compiled(args, &pair, costs)?;
    let domain = args.out.join("domain.pddl");
    let problem = args.out.join("problem.pddl");
    write(&args.out, &domain, compiled.domain())?;
    write(&args.out, &problem, compiled.problem())?;
    if args.json {
        let s = |p: &Path| serde_json::to_string(&p.display().to_string()).unwrap_or_default();
        writeln!(
            out,
            "{{\"domain\": {}, \"problem\": {}, \"fluents\": {}, \"bound\": \"{}\", \"bound_from_cost\": {}}}",
            s(&domain),
            s(&problem),
            compiled.fluents,
            compiled.bound().name(),
            serde_json::to_string(&compiled.cost_formula()).unwrap_or_default()
        )?;
        return Ok(());
    }
    writeln!(out, "wrote {} and {}", domain.display(), problem.display())?;
    let what = match compiled.kind {
        compile::Kind::Design {
            budget: Some(budget),
        } => format!(
            "design compilation M^lambda_U, budget {budget}, {} design(s) excluded: a plan exists iff a design of cost {budget} gives MnGD = 0",
            args.exclude.len()
        ),
        compile::Kind::Design { budget: None } => format!(
            "design compilation M^lambda_U, priced, {} design(s) excluded: the optimal cost is the least cost of a design that gives MnGD = 0",
            args.exclude.len()
        ),
        compile::Kind::Bound(b) => format!(
            "M^lambda{} for the {} bound, {} costs: {} = {}",
            if compiled.flat { " (flattened)" } else { "" },
            b.name(),
            compiled.costs.name(),
            if b == Bound::Lower { "MnGD" } else { "MxGD" },
            compiled.cost_formula()
        ),
    };
    writeln!(out, "{what}")?;
    writeln!(out, "fluents {}", compiled.fluents)?;
    Ok(())
}

fn compiled(args: &CompileArgs, pair: &Pair, costs: Costs) -> Result<Compiled, Diagnostic> {
    let bound = args.bound.map(Bound::from);
    match args.design {
        Some(budget) => {
            if bound == Some(Bound::Upper) {
                return Err(Diagnostic::plain("the design compilation is for the lower bound: it keeps only the agreement checks (MnGD = 0)").help("drop --bound upper, or drop --design"));
            }
            if costs == Costs::Paper {
                return Err(Diagnostic::plain("--costs paper has no counted checks to weigh in the design compilation: every action costs 0 and a plan's existence is the answer").help("drop --costs paper"));
            }
            if !args.apply.is_empty() {
                return Err(Diagnostic::plain(
                    "--apply fixes a design; the design compilation chooses one",
                )
                .help("drop --apply, or drop --design"));
            }
            let excluded = args
                .exclude
                .iter()
                .map(|e| exclusion(pair, e))
                .collect::<Result<Vec<Design>, Diagnostic>>()?;
            match budget {
                DesignArg::Budget(tau) => compile::design_task(pair, tau, &excluded, args.flat),
                DesignArg::Priced => compile::design_task_priced(pair, &excluded, args.flat),
            }
        }
        None => {
            if !args.exclude.is_empty() {
                return Err(Diagnostic::plain("--exclude needs --design TAU"));
            }
            let Some(bound) = bound else {
                return Err(Diagnostic::plain(
                    "which bound? give --bound lower or --bound upper (or --design TAU for the design compilation)",
                ));
            };
            let design = pair.design_from_names(&args.apply)?;
            compile::bound_task(pair, &design, bound, args.flat, costs)
        }
    }
}

/// `NAME,NAME...` as a design; an empty string is the empty design.
fn exclusion(pair: &Pair, text: &str) -> Result<Design, Diagnostic> {
    let names: Vec<&str> = text
        .split(',')
        .map(str::trim)
        .filter(|n| !n.is_empty())
        .collect();
    pair.design_from_names(&names)
}

fn write(dir: &Path, file: &Path, text: &str) -> Result<(), Diagnostic> {
    std::fs::create_dir_all(dir)
        .and_then(|()| std::fs::write(file, text))
        .map_err(|e| Diagnostic::plain(format!("cannot write `{}`: {e}", file.display())))
}
