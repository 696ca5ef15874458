//! `gsd bench --toggles`: the explorer's toggle→redraw time on a Logistics-sized pair, per
//! engine: the start-up (first bounds), then toggles of designs not seen before, each timed
//! from the key to the redrawn 120×40 screen through the same `App`/`TestBackend` path as
//! `bench_toggle`; and, apart, the build of the joint symbolic fixpoint of each model.

use super::bench_cmd::BenchArgs;
use super::commands::Failure;
use gsd::diag::Diagnostic;
use gsd::engine::reach::Budget;
use gsd::engine::symbolic::joint::JointReach;
use gsd::engine::{JOINT_MAX_NODES, Reachability};
use gsd::ground::Side;
use gsd::ground::mutex::MutexGroups;
use gsd::limits::MemoryLimit;
use gsd::pair::generate::vehicle_moves_pair;
use gsd::pair::{Design, Pair};
use std::collections::HashSet;
use std::io::Write;
use std::time::{Duration, Instant};

/// Toggles (modification indices, in order) from the empty design, each reaching a design
/// whose pair of initial states (robot, human) no earlier design of the walk had: `count`
/// of them at most (fewer if the walk is stuck). Seeded: the same walk for every engine.
/// Beside each, whether it is *fresh*: one of its two initial states is new to the walk, so
/// an engine caching per initial state (the explicit one) must search again.
pub fn toggle_walk(pair: &Pair, seed: u64, count: usize) -> Vec<(usize, bool)> {
    let inits = |d: &Design| {
        (
            pair.initial_state(Side::Robot, d),
            pair.initial_state(Side::Human, d),
        )
    };
    let mut design = Design::empty();
    let mut seen = HashSet::from([inits(&design)]);
    let mut states: HashSet<Vec<gsd::ground::AtomId>> =
        HashSet::from([inits(&design).0, inits(&design).1]);
    let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut out = Vec::new();
    let n = pair.modifications.len();
    while out.len() < count && n > 0 {
        // xorshift64: a fresh start among the candidates for each step.
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let start = (state % n as u64) as usize;
        let next = (0..n).map(|k| (start + k) % n).find(|&i| {
            let d = design.toggled(i as u32);
            !seen.contains(&inits(&d))
        });
        let Some(i) = next else { break };
        design = design.toggled(i as u32);
        let (r, h) = inits(&design);
        let fresh = !states.contains(&r) || !states.contains(&h);
        states.insert(r.clone());
        states.insert(h.clone());
        seen.insert((r, h));
        out.push((i, fresh));
    }
    out
}

/// One engine's run: start-up, per-toggle times, and what the bounds were after each.
struct Run {
    startup: Result<Duration, String>,
    /// Until the worker was idle (a symbolic engine has built its joint fixpoints).
    ready: Duration,
    toggles: Vec<Duration>,
    bounds: Vec<Option<(usize, usize)>>,
    engine: String,
    error: Option<String>,
}

fn median_max(v: &[Duration]) -> Option<(Duration, Duration)> {
    let mut v = v.to_vec();
    v.sort();
    Some((*v.get(v.len() / 2)?, *v.last()?))
}

fn engine_name(r: Reachability) -> &'static str {
    match r {
        Reachability::Explicit => "explicit",
        Reachability::Symbolic => "symbolic",
        Reachability::Auto => "auto",
    }
}

fn ms(d: Duration) -> String {
    format!("{:.1}", d.as_secs_f64() * 1e3)
}

#[cfg(feature = "tui")]
fn run_engine(
    pair: &Pair,
    reachability: Reachability,
    walk: &[(usize, bool)],
    memory: MemoryLimit,
) -> Run {
    use crossterm::event::KeyCode;
    use gsd::tui::{App, Options, PairSource, Theme, source::Snapshot, ui};
    use ratatui::{Terminal, backend::TestBackend};
    const LIMIT: Duration = Duration::from_secs(3600);
    let mut run = Run {
        startup: Err("not started".into()),
        ready: Duration::ZERO,
        toggles: Vec::new(),
        bounds: Vec::new(),
        engine: String::new(),
        error: None,
    };
    let mut term = match Terminal::new(TestBackend::new(120, 40)) {
        Ok(t) => t,
        Err(e) => {
            run.startup = Err(e.to_string());
            return run;
        }
    };
    let start = Instant::now();
    let mut app = App::new(
        PairSource::of(pair),
        pair.clone(),
        Snapshot::new(),
        vec![Theme::default_theme()],
        Options {
            watch: false,
            size: (120, 40),
            memory,
            reachability,
            ..Options::default()
        },
    );
    if !app.wait_until(LIMIT, |a| a.computed().is_some()) {
        run.startup = Err("the start-up computation did not finish".into());
        return run;
    }
    if let Err(e) = term.draw(|f| ui::draw(f, &app)) {
        run.startup = Err(e.to_string());
        return run;
    }
    run.startup = Ok(start.elapsed());
    // The engine's preparation for fast toggles (the joint fixpoints), after the first
    // bounds are on screen.
    if !app.settle(LIMIT) {
        run.error = Some("the preparation did not finish".into());
        return run;
    }
    run.ready = start.elapsed();
    let digits = ['1', '2', '3', '4', '5', '6', '7', '8', '9'];
    for &(i, _) in walk {
        let Some(&c) = digits.get(i) else { break };
        let start = Instant::now();
        app.key(KeyCode::Char(c));
        if !app.wait_until(LIMIT, |a| {
            !a.is_computing_bounds() && a.computed().is_some_and(|c| &c.design == a.design())
        }) {
            run.error = Some("a recomputation did not finish".into());
            break;
        }
        if let Err(e) = term.draw(|f| ui::draw(f, &app)) {
            run.error = Some(e.to_string());
            break;
        }
        run.toggles.push(start.elapsed());
        match app.computed().map(|c| &c.result) {
            Some(Ok(b)) => run.bounds.push(b.lower_value().zip(b.upper_value())),
            Some(Err(e)) => {
                run.error = Some(e.to_string());
                break;
            }
            None => run.bounds.push(None),
        }
    }
    run.engine = app.engine_description().unwrap_or("").to_string();
    run
}

#[cfg(not(feature = "tui"))]
fn run_engine(_: &Pair, _: Reachability, _: &[(usize, bool)], _: MemoryLimit) -> Run {
    Run {
        startup: Err("this gsd was built without the explorer".into()),
        ready: Duration::ZERO,
        toggles: Vec::new(),
        bounds: Vec::new(),
        engine: String::new(),
        error: None,
    }
}

/// A model and its fixpoint's nodes, or why it has none.
type SideNodes = (Side, Result<usize, String>);

/// Both models' joint fixpoints (built together, over one layout): seconds, and each
/// model's BDD nodes.
fn joint_builds(pair: &Pair, memory: MemoryLimit) -> (Duration, Vec<SideNodes>) {
    let g = &pair.grounding;
    let groups = MutexGroups::find(&g.table, &g.models);
    let budget = Budget {
        max_states: usize::MAX,
        memory,
        cancel: None,
    };
    let t = Instant::now();
    let j = JointReach::explore_both(pair, &groups, &budget, JOINT_MAX_NODES, None);
    let took = t.elapsed();
    let nodes = [Side::Robot, Side::Human]
        .into_iter()
        .map(|side| {
            let n = match &j {
                Ok(Ok(j)) => Ok(j[side.index()].nodes),
                Ok(Err(why)) => Err(why.to_string()),
                Err(i) => Err(format!("{i:?}")),
            };
            (side, n)
        })
        .collect();
    (took, nodes)
}

pub fn run(out: &mut dyn Write, args: &BenchArgs, memory: MemoryLimit) -> Result<(), Failure> {
    let problem = &args.toggle_problem;
    let domain = match &args.toggle_domain {
        Some(d) => d.clone(),
        None => problem.with_file_name("dom.pddl"),
    };
    let pair = vehicle_moves_pair(&domain, problem, args.toggle_seed, args.moves)?;
    let walk = toggle_walk(&pair, args.toggle_seed, args.toggle_count);
    if walk.is_empty() {
        return Err(Diagnostic::plain("no toggle reaches a design not seen before").into());
    }
    writeln!(
        out,
        "pair {} ({} candidates: {}); {} toggles: {}",
        pair.name,
        pair.modifications.len(),
        pair.modifications
            .iter()
            .map(|m| m.name.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        walk.len(),
        walk.iter()
            .map(|(i, fresh)| format!("{}{}", i + 1, if *fresh { "*" } else { "" }))
            .collect::<Vec<_>>()
            .join(" ")
    )?;
    writeln!(
        out,
        "(* fresh: one of the design's two initial states is new to the walk, so the \
         explicit engine searches again; the other toggles reach initial states it has cached)"
    )?;
    writeln!(out)?;
    writeln!(out, "Joint symbolic fixpoint, built on its own:")?;
    writeln!(out)?;
    writeln!(out, "| model | build ms | BDD nodes |")?;
    writeln!(out, "|---|---:|---:|")?;
    let (took, sides) = joint_builds(&pair, memory);
    for (side, nodes) in sides {
        let nodes = match nodes {
            Ok(n) => n.to_string(),
            Err(e) => format!("none: {e}"),
        };
        writeln!(
            out,
            "| {} | {} (both models) | {nodes} |",
            side.name(),
            ms(took)
        )?;
    }
    writeln!(out)?;
    writeln!(
        out,
        "The explorer (120×40 TestBackend), milliseconds: start-up to the first bounds drawn, \
         to the worker idle (the engine prepared for toggles), then each toggle to its redrawn \
         bounds."
    )?;
    writeln!(out)?;
    writeln!(
        out,
        "| engine | first bounds | idle | toggles | median | max | fresh | fresh median | fresh max | answered by |"
    )?;
    writeln!(out, "|---|---:|---:|---:|---:|---:|---:|---:|---:|---|")?;
    let mut reference: Option<Vec<Option<(usize, usize)>>> = None;
    for &e in &args.toggle_engines {
        let reachability: Reachability = e.into();
        let run = run_engine(&pair, reachability, &walk, memory);
        let startup = match &run.startup {
            Ok(d) => ms(*d),
            Err(e) => format!("failed: {e}"),
        };
        let (med, max) =
            median_max(&run.toggles).map_or(("–".into(), "–".into()), |(a, b)| (ms(a), ms(b)));
        let fresh: Vec<Duration> = run
            .toggles
            .iter()
            .zip(&walk)
            .filter(|(_, (_, f))| *f)
            .map(|(d, _)| *d)
            .collect();
        let (fmed, fmax) =
            median_max(&fresh).map_or(("–".into(), "–".into()), |(a, b)| (ms(a), ms(b)));
        let mut note = run.engine.clone();
        if args.instances {
            note += &format!(
                " [each: {}]",
                run.toggles
                    .iter()
                    .map(|d| ms(*d))
                    .collect::<Vec<_>>()
                    .join(" ")
            );
        }
        if let Some(err) = &run.error {
            note += &format!(" (stopped: {err})");
        }
        match &reference {
            None => reference = Some(run.bounds.clone()),
            Some(r) if r != &run.bounds => note += " (BOUNDS DIFFER from the first engine)",
            Some(_) => {}
        }
        writeln!(
            out,
            "| {} | {startup} | {} | {} | {med} | {max} | {} | {fmed} | {fmax} | {note} |",
            engine_name(reachability),
            ms(run.ready),
            run.toggles.len(),
            fresh.len()
        )?;
    }
    Ok(())
}
