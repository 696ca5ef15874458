use super::args::{Cli, Command, PairArgs};
use super::{EXIT_BAD_INPUT, EXIT_LIMIT};
use gsd::diag::{Diagnostic, Diagnostics};
use gsd::engine::{
    Bounds, Engine, EngineError, ExplicitEngine, Limits, PlanSet, Reachability, Witness,
};
use gsd::ground::Side;
use gsd::pair::{self, Disk, Pair, PairFiles};
use serde_json::{Value, json};
use std::io::IsTerminal;
use std::sync::Arc;

/// A command's failure: what to print and the exit code.
pub enum Failure {
    Input(Diagnostics),
    Limit(String),
}

impl From<Diagnostics> for Failure {
    fn from(d: Diagnostics) -> Self {
        Failure::Input(d)
    }
}
impl From<Diagnostic> for Failure {
    fn from(d: Diagnostic) -> Self {
        Failure::Input(d.into())
    }
}
impl From<EngineError> for Failure {
    fn from(e: EngineError) -> Self {
        Failure::Limit(e.to_string())
    }
}

pub fn run(cli: Cli) -> i32 {
    let result = match cli.command {
        Some(Command::Check { pair }) => check(&pair),
        Some(Command::Diff { pair, json }) => diff(&pair, json),
        Some(Command::Bounds {
            pair,
            apply,
            plans,
            json,
        }) => bounds(&pair, &apply, &plans, json),
        Some(Command::Design {
            pair,
            max_lower,
            max_upper,
            method,
            all,
            plans,
            json,
        }) => super::design_cmd::run(
            &pair,
            max_lower.as_deref(),
            max_upper.as_deref(),
            &method,
            all,
            &plans,
            json,
        ),
        Some(Command::Compile(a)) => super::compile_cmd::run(&a),
        Some(Command::Plan(a)) => super::plan_cmd::run(&a),
        Some(Command::Bench(a)) => super::bench_cmd::run(&a),
        Some(Command::Tui { pair }) => explore_args(&pair, cli.theme),
        None => explore(cli.pair, cli.theme),
    };
    match result {
        Ok(()) => 0,
        Err(Failure::Input(d)) => {
            eprintln!("{}", d.render(std::io::stderr().is_terminal()));
            if d.limit().is_some() {
                EXIT_LIMIT
            } else {
                EXIT_BAD_INPUT
            }
        }
        Err(Failure::Limit(msg)) => {
            eprintln!("error: {msg}");
            EXIT_LIMIT
        }
    }
}

/// The explorer, on a pair or (with none) on the greenhouse sample built into the binary.
fn explore(pair: Option<std::path::PathBuf>, theme: Option<String>) -> Result<(), Failure> {
    need_terminal()?;
    gsd::tui::run(pair, theme).map_err(tui_failure)
}

fn need_terminal() -> Result<(), Failure> {
    if std::io::stdout().is_terminal() && std::io::stdin().is_terminal() {
        return Ok(());
    }
    Err(Diagnostic::plain("the explorer needs a terminal")
        .help("run it in a terminal, or use `gsd bounds` / `gsd design` in scripts")
        .into())
}

/// `gsd tui` with the files given directly or another candidate set: load here, explore there.
fn explore_args(args: &PairArgs, theme: Option<String>) -> Result<(), Failure> {
    let direct =
        args.robot_domain.is_some() || args.robot_problem.is_some() || args.human_problem.is_some();
    if !direct && args.candidates == "default" {
        return explore(args.pair.clone(), theme);
    }
    need_terminal()?;
    gsd::tui::run_pair(load(args)?, theme).map_err(tui_failure)
}

fn tui_failure(e: gsd::tui::TuiError) -> Failure {
    match e {
        gsd::tui::TuiError::Load(d) => Failure::Input(d),
        other => Failure::Input(Diagnostic::plain(other.to_string()).into()),
    }
}

pub fn load(args: &PairArgs) -> Result<Pair, Failure> {
    let direct =
        args.robot_domain.is_some() || args.robot_problem.is_some() || args.human_problem.is_some();
    let mut pair = match (&args.pair, direct) {
        (Some(_), true) => return Err(Diagnostic::plain("give either a pair manifest or the files (--robot-domain ...), not both").into()),
        (Some(p), false) => pair::load_manifest(p, &Disk)?,
        (None, true) => {
            let need = |o: &Option<std::path::PathBuf>, flag: &str| o.clone().ok_or_else(|| Diagnostic::plain(format!("missing {flag}")));
            let files = PairFiles {
                manifest: None,
                robot_domain: need(&args.robot_domain, "--robot-domain")?,
                robot_problem: need(&args.robot_problem, "--robot-problem")?,
                human_domain: args.human_domain.clone(),
                human_problem: need(&args.human_problem, "--human-problem")?,
            };
            pair::load_files(files, &Disk)?
        }
        (None, false) => return Err(Diagnostic::plain("no pair given: pass a pair.toml (or its folder), or --robot-domain D --robot-problem P --human-problem P2").into()),
    };
    match args.candidates.as_str() {
        "default" => {}
        "restore-human" if pair.default_modifications => {
            let m = pair::restore_human_candidates(&pair.grounding);
            pair.set_modifications(m);
        }
        "restore-human" => {
            return Err(Diagnostic::plain("--candidates restore-human replaces the default candidates, but this pair names its own modifications").help("remove the [[modification]] entries, or drop --candidates").into());
        }
        other => {
            return Err(
                Diagnostic::plain(format!("unknown candidate set `{other}`"))
                    .help("expected `default` or `restore-human`")
                    .into(),
            );
        }
    }
    Ok(pair)
}

fn engine(args: &PairArgs, pair: Pair) -> ExplicitEngine {
    ExplicitEngine::new(Arc::new(pair), limits(args))
}

/// The engine limits the pair arguments ask for.
pub fn limits(args: &PairArgs) -> Limits {
    let reachability = match args.engine.as_str() {
        "symbolic" => Reachability::Symbolic,
        _ => Reachability::Explicit,
    };
    Limits {
        max_states: args.max_states,
        cancel: None,
        reachability,
        plans: PlanSet::All,
    }
}

/// `--plans`: which plans' final states count.
pub fn plan_set(flag: &str) -> Result<PlanSet, Failure> {
    PlanSet::parse(flag).ok_or_else(|| {
        Diagnostic::plain(format!(
            "--plans expects `all`, `optimal`, `cost:N` or `slack:N` (N a non-negative integer), found `{flag}`"
        ))
        .into()
    })
}

fn check(args: &PairArgs) -> Result<(), Failure> {
    let pair = load(args)?;
    let g = &pair.grounding;
    println!("pair {}", pair.name);
    println!("objects {}", g.universe.num_objects());
    println!(
        "atoms {} ({} static, {} state variables)",
        g.table.len(),
        g.table.num_static(),
        g.table.num_vars()
    );
    for side in Side::BOTH {
        let m = g.model(side);
        println!(
            "{} ground actions {}  initial atoms {}",
            side.name(),
            m.actions.len(),
            m.init.len()
        );
    }
    let origin = match (pair.default_modifications, args.candidates.as_str()) {
        (true, "restore-human") => " (the paper's: restore to the human each atom it lacks)",
        (true, _) => " (defaults: add or remove each differing atom)",
        _ => "",
    };
    println!("modifications {}{origin}", pair.modifications.len());
    Ok(())
}

/// Atoms whose value can differ between some state of one model and some state of the other:
/// the initial differences plus every atom either model's actions can change.
fn diff(args: &PairArgs, as_json: bool) -> Result<(), Failure> {
    let eng = engine(args, load(args)?);
    let pair = eng.pair();
    let g = &pair.grounding;
    let t = &g.table;
    let (r, h) = (pair.model_init(Side::Robot), pair.model_init(Side::Human));
    let robot_only: Vec<&str> = r
        .iter()
        .filter(|a| !h.contains(a))
        .map(|&a| t.name(a))
        .collect();
    let human_only: Vec<&str> = h
        .iter()
        .filter(|a| !r.contains(a))
        .map(|&a| t.name(a))
        .collect();
    // Exact: an atom can differ between a human final state and a robot final state iff it
    // is true in some final state of one model and false in some final state of the other.
    let design = gsd::pair::Design::empty();
    let finals = [Side::Human, Side::Robot].map(|side| eng.final_states(side, &design));
    let finals = match finals {
        [Ok(h), Ok(r)] if !h.is_empty() && !r.is_empty() => Some((h, r)),
        [Err(e), _] | [_, Err(e)] => return Err(e.into()),
        _ => None,
    };
    let may_differ: Option<Vec<&str>> = finals.as_ref().map(|(hf, rf)| {
        let seen = |f: &gsd::engine::FinalStates, a: usize, v: bool| {
            (0..f.len()).any(|i| gsd::engine::bits::get(f.set.get(i), a) == v)
        };
        (0..t.len())
            .filter(|&a| {
                (seen(hf, a, true) && seen(rf, a, false))
                    || (seen(hf, a, false) && seen(rf, a, true))
            })
            .map(|a| t.name(a as u32))
            .collect()
    });
    if as_json {
        let v = json!({"robot_only": robot_only, "human_only": human_only, "shared": r.iter().filter(|a| h.contains(a)).count(), "may_differ": may_differ});
        println!("{}", serde_json::to_string_pretty(&v).unwrap_or_default());
        return Ok(());
    }
    println!(
        "initial state: {} atoms shared",
        r.iter().filter(|a| h.contains(a)).count()
    );
    println!("only the robot's model has ({}):", robot_only.len());
    for a in &robot_only {
        println!("  R {a}");
    }
    println!("only the human's model has ({}):", human_only.len());
    for a in &human_only {
        println!("  H {a}");
    }
    match may_differ {
        Some(atoms) => {
            println!(
                "atoms on which a human final state and a robot final state can disagree ({} of {}):",
                atoms.len(),
                t.len()
            );
            for a in &atoms {
                println!("  {a}");
            }
        }
        None => println!(
            "final states: a model has no plan without a design, so no final states to compare"
        ),
    }
    Ok(())
}

pub fn witness_json(pair: &Pair, w: &Witness) -> Value {
    let names =
        |v: &[u32]| -> Vec<&str> { v.iter().map(|&a| pair.grounding.table.name(a)).collect() };
    json!({"human_only": names(&w.human_only), "robot_only": names(&w.robot_only), "human_plan": w.human_plan, "robot_plan": w.robot_plan})
}

pub fn bounds_json(pair: &Pair, b: &Bounds, applied: &[String]) -> Value {
    json!({
        "status": b.status.name(),
        "lower": b.lower_value(),
        "upper": b.upper_value(),
        "fluents": b.fluents,
        "human_final_states": b.human_final_states,
        "robot_final_states": b.robot_final_states,
        "applied": applied,
        "lower_witness": b.lower.as_ref().map(|w| witness_json(pair, w)),
        "upper_witness": b.upper.as_ref().map(|w| witness_json(pair, w)),
    })
}

fn bounds(args: &PairArgs, apply: &[String], plans: &str, as_json: bool) -> Result<(), Failure> {
    let plans = plan_set(plans)?;
    let pair = load(args)?;
    let design = pair.design_from_names(apply)?;
    let applied = pair.design_names(&design);
    let eng = ExplicitEngine::new(
        Arc::new(pair),
        Limits {
            plans,
            ..limits(args)
        },
    );
    let b = eng.bounds(&design)?;
    let pair = eng.pair();
    if as_json {
        let mut v = bounds_json(pair, &b, &applied);
        // Only when asked for: the default output keeps the exact shape.
        if plans != PlanSet::All {
            v["plans"] = json!(plans.name());
        }
        println!("{}", serde_json::to_string(&v).unwrap_or_default());
        return Ok(());
    }
    if plans != PlanSet::All {
        println!("plans counted: {}", plans.name());
    }
    println!(
        "pair {}  design {}",
        pair.name,
        if applied.is_empty() {
            "(none)".to_string()
        } else {
            applied.join(", ")
        }
    );
    let explored = |side| {
        eng.final_states(side, &design)
            .map(|f| f.explored())
            .unwrap_or(0)
    };
    println!(
        "fluents {}  final states: human {}, robot {}  (states explored: human {}, robot {})",
        b.fluents,
        b.human_final_states,
        b.robot_final_states,
        explored(Side::Human),
        explored(Side::Robot)
    );
    match (&b.lower, &b.upper) {
        (Some(lo), Some(hi)) => {
            println!(
                "MnGD (lower) {}   MxGD (upper) {}   gap {}",
                lo.value,
                hi.value,
                hi.value - lo.value
            );
            for (label, w) in [("lower", lo), ("upper", hi)] {
                print_witness(pair, label, w);
            }
        }
        _ => println!("status {}: {}", b.status.name(), unsolvable_text(b.status)),
    }
    Ok(())
}

pub fn unsolvable_text(s: gsd::engine::Status) -> &'static str {
    use gsd::engine::Status::*;
    match s {
        Ok => "both models have a plan",
        HumanUnsolvable => {
            "the human's model has no plan, so the bounds are undefined (a design may restore what the human does not know)"
        }
        RobotUnsolvable => "the robot's model has no plan, so the bounds are undefined",
        BothUnsolvable => "neither model has a plan, so the bounds are undefined",
    }
}

fn print_witness(pair: &Pair, label: &str, w: &Witness) {
    let t = &pair.grounding.table;
    println!("{label} witness ({} atoms differ):", w.value);
    for &a in &w.human_only {
        println!("  H only  {}", t.name(a));
    }
    for &a in &w.robot_only {
        println!("  R only  {}", t.name(a));
    }
    println!(
        "  human plan: {}",
        if w.human_plan.is_empty() {
            "(empty)".into()
        } else {
            w.human_plan.join(" ")
        }
    );
    println!(
        "  robot plan: {}",
        if w.robot_plan.is_empty() {
            "(empty)".into()
        } else {
            w.robot_plan.join(" ")
        }
    );
}
