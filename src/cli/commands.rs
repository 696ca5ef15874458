use super::args::{CandidateSet, Cli, Command, EngineArg, PairArgs, SearchLimits};
use super::{EXIT_BAD_INPUT, EXIT_IO, EXIT_LIMIT};
use gsd::diag::{Diagnostic, Diagnostics};
use gsd::engine::{Bounds, Engine, EngineError, ExplicitEngine, Limits, PlanSet, Witness};
use gsd::ground::Side;
use gsd::limits::LimitHit;
use gsd::pair::{self, Disk, Pair, PairFiles};
use serde_json::{Value, json};
use std::io::{IsTerminal, Write};
use std::process::ExitCode;
use std::sync::Arc;

/// A command's failure: what to print and the exit code.
#[derive(Debug)]
pub enum Failure {
    /// Bad input (exit 2), or a limit reached while reading or grounding (exit 3).
    Input(Diagnostics),
    /// A resource limit reached by a search (exit 3).
    Limit(LimitHit),
    /// Writing the output failed (a closed pipe ends quietly).
    Io(std::io::Error),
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
impl From<LimitHit> for Failure {
    fn from(hit: LimitHit) -> Self {
        Failure::Limit(hit)
    }
}
impl From<std::io::Error> for Failure {
    fn from(e: std::io::Error) -> Self {
        Failure::Io(e)
    }
}
impl From<EngineError> for Failure {
    fn from(e: EngineError) -> Self {
        match e {
            EngineError::Limit(hit) => Failure::Limit(hit),
            // Nothing in the CLI cancels; say what happened all the same.
            EngineError::Cancelled => {
                Failure::Input(Diagnostic::plain("the search was cancelled").into())
            }
        }
    }
}

/// Runs a command, printing to a locked stdout; the exit code says how it ended.
pub fn run(mut cli: Cli) -> ExitCode {
    // `gsd --engine X SUBCOMMAND`: the flag written before the subcommand applies to it
    // unless the subcommand names its own.
    if let (Some(engine), Some(command)) = (cli.engine, cli.command.as_mut()) {
        match command.pair_args_mut() {
            Some(pair) => {
                pair.engine.get_or_insert(engine);
            }
            None => {
                let why = if matches!(command, Command::Bench(_)) {
                    "`--engine` before `bench`: write it after, as `gsd bench --engine …`"
                } else {
                    "`gsd plan` takes no `--engine`: it runs the built-in planner (`--heuristic`)"
                };
                return exit_code(Err(Diagnostic::plain(why).into()));
            }
        }
    }
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    let limits = cli.limits;
    // Grounding and every default limit read the process's limit: set it once, here.
    limits.memory().set_process_default();
    let result = match cli.command {
        Some(Command::Check { pair, json }) => check(&mut out, &pair, json),
        Some(Command::Diff { pair, json }) => diff(&mut out, &pair, &limits, json),
        Some(Command::Bounds {
            pair,
            apply,
            plans,
            json,
        }) => bounds(&mut out, &pair, &limits, &apply, plans.plans, json),
        Some(Command::Design(a)) => super::design_cmd::run(&mut out, &a, &limits),
        Some(Command::Frontier(a)) => super::frontier_cmd::run(&mut out, &a, &limits),
        Some(Command::Compile(a)) => super::compile_cmd::run(&mut out, &a),
        Some(Command::Plan(a)) => super::plan_cmd::run(&mut out, &a, &limits),
        Some(Command::Bench(a)) => super::bench_cmd::run(&mut out, &a, &limits),
        Some(Command::Tui { pair }) => {
            let engine = ExplorerEngine {
                engine: pair.engine,
                max_joint_nodes: pair.max_joint_nodes,
            };
            explore_args(&pair, &limits, engine, cli.theme)
        }
        None => {
            let engine = ExplorerEngine {
                engine: cli.engine,
                max_joint_nodes: cli.max_joint_nodes,
            };
            explore(cli.pair, &limits, engine, cli.theme)
        }
    };
    let result = result.and_then(|()| out.flush().map_err(Failure::Io));
    exit_code(result)
}

fn exit_code(result: Result<(), Failure>) -> ExitCode {
    let styled = std::io::stderr().is_terminal();
    // Writing to stderr may fail too: there is nowhere left to report that.
    let mut err = std::io::stderr().lock();
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(d)) => {
            let _ = writeln!(err, "{}", d.render(styled));
            ExitCode::from(if d.limit().is_some() {
                EXIT_LIMIT
            } else {
                EXIT_BAD_INPUT
            })
        }
        Err(Failure::Limit(hit)) => {
            let _ = writeln!(err, "{}", Diagnostic::limit(hit).render(styled));
            ExitCode::from(EXIT_LIMIT)
        }
        // `gsd bounds | head`: the reader has what it wanted.
        Err(Failure::Io(e)) if e.kind() == std::io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
        Err(Failure::Io(e)) => {
            let _ = writeln!(err, "error: cannot write the output: {e}");
            ExitCode::from(EXIT_IO)
        }
    }
}

/// The explorer's `--engine` (unset: the explorer's default) and `--max-joint-nodes`.
#[derive(Clone, Copy, Debug)]
#[cfg_attr(not(feature = "tui"), allow(dead_code))]
pub struct ExplorerEngine {
    pub engine: Option<EngineArg>,
    pub max_joint_nodes: usize,
}

#[cfg(feature = "tui")]
/// The explorer, on a pair or (with none) on the greenhouse sample built into the binary.
fn explore(
    pair: Option<std::path::PathBuf>,
    limits: &SearchLimits,
    engine: ExplorerEngine,
    theme: Option<String>,
) -> Result<(), Failure> {
    need_terminal()?;
    gsd::tui::run(pair, theme, explorer_options(limits, engine)).map_err(tui_failure)
}

#[cfg(feature = "tui")]
pub fn explorer_options(limits: &SearchLimits, engine: ExplorerEngine) -> gsd::tui::Options {
    let defaults = gsd::tui::Options::default();
    gsd::tui::Options {
        max_states: limits.states(),
        memory: limits.memory(),
        reachability: engine
            .engine
            .map_or(defaults.reachability, gsd::engine::Reachability::from),
        max_joint_nodes: engine.max_joint_nodes,
        ..defaults
    }
}

#[cfg(feature = "tui")]
fn need_terminal() -> Result<(), Failure> {
    if std::io::stdout().is_terminal() && std::io::stdin().is_terminal() {
        return Ok(());
    }
    Err(Diagnostic::plain("the explorer needs a terminal")
        .help("run it in a terminal, or use `gsd bounds` / `gsd design` in scripts")
        .into())
}

#[cfg(feature = "tui")]
/// `gsd tui` with the files given directly or another candidate set: load here, explore there.
fn explore_args(
    args: &PairArgs,
    limits: &SearchLimits,
    engine: ExplorerEngine,
    theme: Option<String>,
) -> Result<(), Failure> {
    if !direct(args) && args.candidates == CandidateSet::Default {
        return explore(args.pair.clone(), limits, engine, theme);
    }
    need_terminal()?;
    gsd::tui::run_pair(load(args)?, theme, explorer_options(limits, engine)).map_err(tui_failure)
}

#[cfg(feature = "tui")]
fn tui_failure(e: gsd::tui::TuiError) -> Failure {
    match e {
        gsd::tui::TuiError::Load(d) => Failure::Input(d),
        other => Failure::Input(Diagnostic::plain(other.to_string()).into()),
    }
}

#[cfg(not(feature = "tui"))]
fn explore(
    _pair: Option<std::path::PathBuf>,
    _limits: &SearchLimits,
    _engine: ExplorerEngine,
    _theme: Option<String>,
) -> Result<(), Failure> {
    Err(Diagnostic::plain("this gsd was built without the explorer")
        .help("build it with the default `tui` feature, or use `gsd bounds` / `gsd design`")
        .into())
}

#[cfg(not(feature = "tui"))]
fn explore_args(
    args: &PairArgs,
    limits: &SearchLimits,
    engine: ExplorerEngine,
    theme: Option<String>,
) -> Result<(), Failure> {
    explore(args.pair.clone(), limits, engine, theme)
}

/// Whether the files are given directly (not through a manifest).
fn direct(args: &PairArgs) -> bool {
    args.robot_domain.is_some() || args.robot_problem.is_some() || args.human_problem.is_some()
}

pub fn load(args: &PairArgs) -> Result<Pair, Failure> {
    let mut pair = match (&args.pair, direct(args)) {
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
    match args.candidates {
        CandidateSet::Default => {}
        CandidateSet::RestoreHuman if pair.default_modifications => {
            let m = pair::restore_human_candidates(&pair.grounding);
            pair.set_modifications(m);
        }
        CandidateSet::RestoreHuman => {
            return Err(Diagnostic::plain("--candidates restore-human replaces the default candidates, but this pair names its own modifications").help("remove the [[modification]] entries, or drop --candidates").into());
        }
    }
    Ok(pair)
}

fn engine(args: &PairArgs, limits: &SearchLimits, pair: Pair) -> ExplicitEngine {
    ExplicitEngine::new(Arc::new(pair), engine_limits(args, limits, PlanSet::All))
}

/// The engine limits the flags ask for.
pub fn engine_limits(args: &PairArgs, limits: &SearchLimits, plans: PlanSet) -> Limits {
    Limits {
        max_states: limits.states(),
        memory: limits.memory(),
        cancel: None,
        reachability: args.engine.unwrap_or(EngineArg::Explicit).into(),
        encoding: args.encoding.into(),
        plans,
        max_joint_nodes: args.max_joint_nodes,
        targeted_after: if args.exhaustive {
            usize::MAX
        } else {
            gsd::engine::TARGETED_AFTER
        },
        squeeze_after: if args.exhaustive {
            usize::MAX
        } else {
            gsd::engine::SQUEEZE_AFTER
        },
        ..Limits::default()
    }
}

fn check(out: &mut dyn Write, args: &PairArgs, as_json: bool) -> Result<(), Failure> {
    let pair = load(args)?;
    let g = &pair.grounding;
    let origin = match (pair.default_modifications, args.candidates) {
        (true, CandidateSet::RestoreHuman) => {
            " (the paper's: restore to the human each atom it lacks)"
        }
        (true, _) => " (defaults: add or remove each differing atom)",
        _ => "",
    };
    let fdr = finite_domain_report(&pair);
    if as_json {
        let models: serde_json::Map<String, serde_json::Value> = Side::BOTH
            .iter()
            .map(|&side| {
                let m = g.model(side);
                (
                    side.name().to_string(),
                    json!({"ground_actions": m.actions.len(), "initial_atoms": m.init.len()}),
                )
            })
            .collect();
        let v = json!({
            "pair": pair.name,
            "objects": g.universe.num_objects(),
            "atoms": g.table.len(),
            "static_atoms": g.table.num_static(),
            "state_variables": g.table.num_vars(),
            "auxiliary_atoms": g.table.len() - g.table.num_visible(),
            "models": models,
            "modifications": pair.modifications.len(),
            "finite_domain": fdr.json,
        });
        return write_json(out, &v);
    }
    writeln!(out, "pair {}", pair.name)?;
    writeln!(out, "objects {}", g.universe.num_objects())?;
    writeln!(
        out,
        "atoms {} ({} static, {} state variables)",
        g.table.len(),
        g.table.num_static(),
        g.table.num_vars()
    )?;
    for side in Side::BOTH {
        let m = g.model(side);
        writeln!(
            out,
            "{} ground actions {}  initial atoms {}",
            side.name(),
            m.actions.len(),
            m.init.len()
        )?;
    }
    writeln!(out, "modifications {}{origin}", pair.modifications.len())?;
    let aux = g.table.len() - g.table.num_visible();
    if aux > 0 {
        writeln!(
            out,
            "auxiliary atoms {aux} (derived atoms for universal conditions, counted above; not atoms of F, never reported)"
        )?;
    }
    for line in fdr.lines {
        writeln!(out, "{line}")?;
    }
    Ok(())
}

fn write_json(out: &mut dyn Write, v: &serde_json::Value) -> Result<(), Failure> {
    writeln!(
        out,
        "{}",
        serde_json::to_string_pretty(v).unwrap_or_default()
    )?;
    Ok(())
}

struct FiniteDomainReport {
    lines: Vec<String>,
    json: serde_json::Value,
}

/// The mutex groups found and the finite-domain variables each model's initial state keeps
/// (SPEC §8: a group a candidate can break is dropped for the designs that break it).
fn finite_domain_report(pair: &Pair) -> FiniteDomainReport {
    use gsd::engine::codec::Codec;
    use gsd::ground::mutex::MutexGroups;
    let g = &pair.grounding;
    let t = &g.table;
    let groups = MutexGroups::find(t, &g.models);
    let mut lines = vec![format!(
        "mutex groups {} (balanced in both models, the largest {} atoms)",
        groups.groups.len(),
        groups.groups.first().map_or(0, Vec::len)
    )];
    let mut per_side = serde_json::Map::new();
    for side in Side::BOTH {
        let init = pair.model_init(side);
        let adds: Vec<u32> = pair
            .modifications
            .iter()
            .filter(|m| m.target.applies_to(side))
            .flat_map(|m| m.add.iter().copied())
            .collect();
        let vars = groups.partition(init);
        let codec = Codec::finite_domain(t, &groups, init);
        let covered: usize = vars.iter().map(Vec::len).sum();
        let all_designs = vars
            .iter()
            .filter(|v| {
                groups.groups.iter().any(|gr| {
                    v.iter().all(|a| gr.binary_search(a).is_ok())
                        && MutexGroups::holds_for_all(gr, init, &adds)
                })
            })
            .count();
        lines.push(format!(
            "{} finite-domain variables {} over {} of {} state variables ({} hold under every design); a state packs into {} bits ({} words) instead of {}",
            side.name(),
            vars.len(),
            covered,
            t.num_vars(),
            all_designs,
            codec.packed_bits,
            codec.packed_words,
            t.num_vars()
        ));
        per_side.insert(
            side.name().to_string(),
            json!({
                "variables": vars.iter().map(|v| v.iter().map(|&a| t.name(a)).collect::<Vec<_>>()).collect::<Vec<_>>(),
                "variables_for_every_design": all_designs,
                "packed_bits": codec.packed_bits,
                "packed_words": codec.packed_words,
                "state_variables": t.num_vars(),
            }),
        );
    }
    FiniteDomainReport {
        lines,
        json: json!({"mutex_groups": groups.groups.len(), "models": per_side}),
    }
}

/// Atoms whose value can differ between some state of one model and some state of the other:
/// the initial differences plus every atom either model's actions can change.
fn diff(
    out: &mut dyn Write,
    args: &PairArgs,
    limits: &SearchLimits,
    as_json: bool,
) -> Result<(), Failure> {
    let eng = engine(args, limits, load(args)?);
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
        return write_json(out, &v);
    }
    writeln!(
        out,
        "initial state: {} atoms shared",
        r.iter().filter(|a| h.contains(a)).count()
    )?;
    writeln!(out, "only the robot's model has ({}):", robot_only.len())?;
    for a in &robot_only {
        writeln!(out, "  R {a}")?;
    }
    writeln!(out, "only the human's model has ({}):", human_only.len())?;
    for a in &human_only {
        writeln!(out, "  H {a}")?;
    }
    match may_differ {
        Some(atoms) => {
            writeln!(
                out,
                "atoms on which a human final state and a robot final state can disagree ({} of {}):",
                atoms.len(),
                t.len()
            )?;
            for a in &atoms {
                writeln!(out, "  {a}")?;
            }
        }
        None => writeln!(
            out,
            "final states: a model has no plan without a design, so no final states to compare"
        )?,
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
        "states": {"human": b.human_states, "robot": b.robot_states},
        "applied": applied,
        "lower_witness": b.lower.as_ref().map(|w| witness_json(pair, w)),
        "upper_witness": b.upper.as_ref().map(|w| witness_json(pair, w)),
    })
}

fn bounds(
    out: &mut dyn Write,
    args: &PairArgs,
    limits: &SearchLimits,
    apply: &[String],
    plans: PlanSet,
    as_json: bool,
) -> Result<(), Failure> {
    let pair = load(args)?;
    let design = pair.design_from_names(apply)?;
    let applied = pair.design_names(&design);
    let eng = ExplicitEngine::new(Arc::new(pair), engine_limits(args, limits, plans));
    let b = eng.bounds(&design)?;
    let pair = eng.pair();
    if as_json {
        let mut v = bounds_json(pair, &b, &applied);
        v["engine"] = json!(eng.describe());
        // Only when asked for: the default output keeps the exact shape.
        if plans != PlanSet::All {
            v["plans"] = json!(plans.name());
        }
        writeln!(out, "{}", serde_json::to_string(&v).unwrap_or_default())?;
        return Ok(());
    }
    if plans != PlanSet::All {
        writeln!(out, "plans counted: {}", plans.name())?;
    }
    writeln!(
        out,
        "pair {}  design {}",
        pair.name,
        if applied.is_empty() {
            "(none)".to_string()
        } else {
            applied.join(", ")
        }
    )?;
    writeln!(
        out,
        "fluents {}  final states: human {}, robot {}  (states explored: human {}, robot {})",
        b.fluents,
        count_or_unknown(b.human_final_states),
        count_or_unknown(b.robot_final_states),
        b.human_states,
        b.robot_states
    )?;
    if b.human_final_states.is_none() {
        writeln!(
            out,
            "squeezed: too many states to store; a pair of final states meets the delete \
             relaxation's bound (final states not counted)"
        )?;
    }
    if eng.describe() != "explicit" {
        writeln!(out, "engine {}", eng.describe())?;
    }
    match (&b.lower, &b.upper) {
        (Some(lo), Some(hi)) => {
            writeln!(
                out,
                "MnGD (lower) {}   MxGD (upper) {}   gap {}",
                lo.value,
                hi.value,
                hi.value - lo.value
            )?;
            for (label, w) in [("lower", lo), ("upper", hi)] {
                print_witness(out, pair, label, w)?;
            }
        }
        _ => writeln!(
            out,
            "status {}: {}",
            b.status.name(),
            unsolvable_text(b.status)
        )?,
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

fn print_witness(
    out: &mut dyn Write,
    pair: &Pair,
    label: &str,
    w: &Witness,
) -> Result<(), Failure> {
    let t = &pair.grounding.table;
    writeln!(out, "{label} witness ({} atoms differ):", w.value)?;
    for &a in &w.human_only {
        writeln!(out, "  H only  {}", t.name(a))?;
    }
    for &a in &w.robot_only {
        writeln!(out, "  R only  {}", t.name(a))?;
    }
    writeln!(
        out,
        "  human plan: {}",
        if w.human_plan.is_empty() {
            "(empty)".into()
        } else {
            w.human_plan.join(" ")
        }
    )?;
    writeln!(
        out,
        "  robot plan: {}",
        if w.robot_plan.is_empty() {
            "(empty)".into()
        } else {
            w.robot_plan.join(" ")
        }
    )?;
    Ok(())
}

/// A count, or "not counted".
fn count_or_unknown(n: Option<usize>) -> String {
    n.map_or_else(|| "not counted".into(), |n| n.to_string())
}
