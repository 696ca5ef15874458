//! `gsd bench`: times the bound computations and the design methods on the samples and on
//! the paper's 125 pairs, per instance, and summarises per domain (median, max).

use super::args::{MethodArg, SearchLimits};
use super::commands::Failure;
use clap::Args;
use gsd::design::{self, Method, Outcome, SearchConfig, SearchError};
use gsd::engine::{Engine, EngineError, ExplicitEngine, Limits, Reachability, divergence};
use gsd::ground::Side;
use gsd::limits::MemoryLimit;
use gsd::pair::{
    Design, Disk, PAPER_DOMAINS, Pair, load_files, load_manifest, paper_pair_files,
    restore_human_candidates,
};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Folder of samples (each with pair.toml).
    #[arg(long, default_value = "samples")]
    pub samples: PathBuf,
    /// The paper's benchmark folder; skipped when absent.
    #[arg(long, default_value = "../shared/paper-benchmarks")]
    pub paper: PathBuf,
    /// Methods to time (comma-separated).
    #[arg(
        long,
        value_enum,
        default_value = "auto,main,main-fl,naive",
        value_delimiter = ','
    )]
    pub methods: Vec<MethodArg>,
    /// Only the first N pairs of each paper domain.
    #[arg(long)]
    pub per_domain: Option<usize>,
    /// Print one row per instance, not only the per-domain summary.
    #[arg(long)]
    pub instances: bool,
    /// Stop a design method after this many seconds on one instance (reported as `>N s`).
    #[arg(long, default_value_t = 20.0)]
    pub limit_s: f64,
    /// Design methods on an instance whose first run of every method takes under 250 ms in
    /// all: run them this many times, interleaved, and report each one's median (1: one run).
    #[arg(long, default_value_t = 5, value_name = "N")]
    pub runs: usize,
    /// Instead of the samples and the paper's pairs: time `auto` and `main` side by side on
    /// pairs generated from the IPC problems (depot p01–p03, logistics, zenotravel p01–p05;
    /// see `gsd::pair::generate`), one table row per pair.
    #[arg(long)]
    pub ipc_pairs: bool,
    /// The IPC folder `--ipc-pairs` reads (one subfolder per domain).
    #[arg(long, default_value = "../shared/ipc")]
    pub ipc: PathBuf,
    /// `--ipc-pairs`: seeds 1..=N per problem.
    #[arg(long, default_value_t = 2)]
    pub seeds: u64,
    /// `--ipc-pairs`: only the pairs whose name (e.g. `depot/p01/s1`) contains this.
    #[arg(long, value_name = "TEXT")]
    pub only: Option<String>,
    /// Instead: `auto` against `--method symbolic` on generated IPC pairs with 10, 20, 30
    /// and 40 candidates (`gsd::pair::generate::ipc_pair_scaled`).
    #[arg(long)]
    pub candidates_scale: bool,
    /// The reachability search every measurement uses.
    #[arg(long, value_enum, default_value_t = super::args::EngineArg::Explicit)]
    pub engine: super::args::EngineArg,
    /// Every measurement stores every reachable state (no targeted search; see
    /// `gsd bounds --exhaustive`).
    #[arg(long)]
    pub exhaustive: bool,
    /// Instead of the samples and the paper's pairs: the explorer's toggle→redraw time on a
    /// Logistics-sized pair whose candidates move the robot's vehicles
    /// (`gsd::pair::generate::vehicle_moves_pair`), per engine.
    #[arg(long)]
    pub toggles: bool,
    /// `--toggles`: the problem on both sides.
    #[arg(
        long,
        value_name = "P",
        default_value = "../shared/paper-benchmarks/Logistics/prob1.pddl"
    )]
    pub toggle_problem: PathBuf,
    /// `--toggles`: its domain [default: dom.pddl beside the problem].
    #[arg(long, value_name = "D")]
    pub toggle_domain: Option<PathBuf>,
    /// `--toggles`: the generator's and the toggle walk's seed.
    #[arg(long, default_value_t = 1)]
    pub toggle_seed: u64,
    /// `--toggles`: candidates (5–8).
    #[arg(long, default_value_t = 8)]
    pub moves: usize,
    /// `--toggles`: toggles timed, each to a design not seen before.
    #[arg(long, default_value_t = 20)]
    pub toggle_count: usize,
    /// `--toggles`: the engines compared (comma-separated).
    #[arg(
        long,
        value_enum,
        default_value = "explicit,symbolic,auto",
        value_delimiter = ','
    )]
    pub toggle_engines: Vec<super::args::EngineArg>,
}

/// Instances whose first round of the design methods takes less than this are run
/// `--runs` times: a run of a millisecond or two is mostly the machine's noise.
const REPEAT_UNDER: Duration = Duration::from_millis(250);

const COLUMNS: [&str; 4] = ["MnGD", "MnGD+design", "MxGD", "toggle→redraw"];

/// One measurement: a time, a time limit hit, or a failure (e.g. a state cap).
#[derive(Clone, Copy)]
enum Cell {
    Took(Duration),
    OverLimit,
    Failed,
}

struct Row {
    group: String,
    name: String,
    /// Per method, then the three bound columns.
    times: Vec<Cell>,
    /// The reachability searches of both models without a design.
    reach: Option<ReachRate>,
    note: String,
}

/// The two explicit searches (human, robot; fresh engine each) under the empty design: states
/// stored, seconds searching, and the bytes their state stores hold.
#[derive(Clone, Copy, Default)]
struct ReachRate {
    states: usize,
    secs: f64,
    bytes: usize,
}

impl ReachRate {
    fn add(self, o: ReachRate) -> ReachRate {
        ReachRate {
            states: self.states + o.states,
            secs: self.secs + o.secs,
            bytes: self.bytes + o.bytes,
        }
    }
    /// `states/s` and `bytes/state`.
    fn cells(self) -> [String; 2] {
        if self.states == 0 {
            return ["–".into(), "–".into()];
        }
        let rate = if self.secs > 0.0 {
            format!("{:.0}", self.states as f64 / self.secs)
        } else {
            "–".into()
        };
        [
            rate,
            format!("{:.1}", self.bytes as f64 / self.states as f64),
        ]
    }
}

fn reach_rate(pair: &Arc<Pair>) -> Option<ReachRate> {
    [Side::Human, Side::Robot]
        .into_iter()
        .map(|side| {
            // The rate of breadth-first search over every reachable state.
            let e = fresh(
                pair,
                Search {
                    reachability: Reachability::Explicit,
                    targeted_after: usize::MAX,
                    max_states: gsd::engine::DEFAULT_MAX_STATES,
                },
            );
            let (f, t) = time(|| e.final_states(side, &Design::empty()));
            let f = f.ok()?;
            Some(ReachRate {
                states: f.explored(),
                secs: t.as_secs_f64(),
                bytes: f.store_bytes()?,
            })
        })
        .try_fold(ReachRate::default(), |acc, r| Some(acc.add(r?)))
}

fn time<T>(f: impl FnOnce() -> T) -> (T, Duration) {
    let t = Instant::now();
    let v = f();
    (v, t.elapsed())
}

/// What every measurement's engine runs: `--engine`, and `--exhaustive`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Search {
    pub reachability: Reachability,
    pub targeted_after: usize,
    /// `--max-states`: per model search, and per search of `main`'s planner.
    pub max_states: usize,
}

impl Search {
    pub fn of(args: &BenchArgs, limits: &SearchLimits) -> Search {
        Search {
            max_states: limits.states(),
            reachability: args.engine.into(),
            targeted_after: if args.exhaustive {
                usize::MAX
            } else {
                gsd::engine::TARGETED_AFTER
            },
        }
    }
    fn limits(self) -> Limits {
        Limits {
            reachability: self.reachability,
            targeted_after: self.targeted_after,
            max_states: self.max_states,
            ..Limits::default()
        }
    }
}

fn fresh(pair: &Arc<Pair>, search: Search) -> ExplicitEngine {
    ExplicitEngine::new(pair.clone(), search.limits())
}

fn lower_only(pair: &Arc<Pair>, d: &Design, reach: Search) -> Option<Duration> {
    let e = fresh(pair, reach);
    let (r, t) = time(|| -> Option<()> {
        let h = e.final_states(Side::Human, d).ok()?;
        let r = e.final_states(Side::Robot, d).ok()?;
        let _ = divergence::min_divergence(&h.set, &r.set);
        Some(())
    });
    r.map(|_| t)
}

fn upper_only(pair: &Arc<Pair>, d: &Design, reach: Search) -> Option<Duration> {
    let e = fresh(pair, reach);
    let f = pair.grounding.table.num_visible() as u32;
    let (r, t) = time(|| -> Option<()> {
        let h = e.final_states(Side::Human, d).ok()?;
        let r = e.final_states(Side::Robot, d).ok()?;
        let _ = divergence::max_divergence(&h.set, &r.set, f);
        Some(())
    });
    r.map(|_| t)
}

/// One design search on a fresh engine, cancelled by a watchdog once `limit` passes (the
/// search then ends with [`EngineError::Cancelled`]), with its wall time.
pub(super) fn timed_search(
    pair: &Arc<Pair>,
    m: Method,
    limit: Duration,
    memory: MemoryLimit,
    search: Search,
) -> (Result<design::SearchResult, SearchError>, Duration) {
    let cancel = Arc::new(AtomicBool::new(false));
    let e = ExplicitEngine::new(
        pair.clone(),
        Limits {
            cancel: Some(cancel.clone()),
            memory,
            ..search.limits()
        },
    );
    let cfg = SearchConfig {
        method: m,
        max_lower: pair.max_lower.unwrap_or(gsd::pair::Limit::AtMost(0)),
        max_upper: pair.max_upper.unwrap_or(gsd::pair::Limit::AtMost(0)),
        cancel: Some(cancel.clone()),
        memory,
        max_states: search.max_states,
        ..Default::default()
    };
    let done = Arc::new(AtomicBool::new(false));
    let timer = {
        let (cancel, done) = (cancel.clone(), done.clone());
        std::thread::spawn(move || {
            let start = Instant::now();
            while !done.load(Ordering::Relaxed) && start.elapsed() < limit {
                std::thread::sleep(Duration::from_millis(2));
            }
            cancel.store(true, Ordering::Relaxed);
        })
    };
    let (r, t) = time(|| design::search(&e, &cfg, &mut |_| {}));
    done.store(true, Ordering::Relaxed);
    let _ = timer.join();
    (r, t)
}

/// How the design methods are timed on one instance ([`measure`]).
#[derive(Clone, Copy)]
struct Timing {
    limit: Duration,
    memory: MemoryLimit,
    /// `--runs`.
    runs: usize,
}

/// Each of `times` (one run of each of `methods`, all finished) replaced by the median of
/// `timing.runs` runs, where the round took under [`REPEAT_UNDER`]: the methods take turns,
/// so that each sees the same noise. A repeat that does not finish (the same search as the
/// first run, so only a time limit reached by noise can stop it) is left out of its median.
/// Returns whether it repeated them.
fn medians(
    pair: &Arc<Pair>,
    methods: &[Method],
    times: &mut [Cell],
    timing: Timing,
    reach: Search,
) -> bool {
    let firsts: Vec<Duration> = times
        .iter()
        .filter_map(|c| match c {
            Cell::Took(d) => Some(*d),
            _ => None,
        })
        .collect();
    if timing.runs <= 1
        || firsts.len() != methods.len()
        || firsts.iter().sum::<Duration>() >= REPEAT_UNDER
    {
        return false;
    }
    let mut runs: Vec<Vec<Duration>> = firsts.iter().map(|&d| vec![d]).collect();
    for _ in 1..timing.runs {
        for (&m, r) in methods.iter().zip(&mut runs) {
            let (res, t) = timed_search(pair, m, timing.limit, timing.memory, reach);
            if res.is_ok() {
                r.push(t);
            }
        }
    }
    for (cell, mut r) in times.iter_mut().zip(runs) {
        r.sort();
        *cell = Cell::Took(r[r.len() / 2]);
    }
    true
}

fn measure(
    group: &str,
    name: &str,
    pair: Pair,
    methods: &[Method],
    timing: Timing,
    reach: Search,
) -> Row {
    let Timing { limit, memory, .. } = timing;
    let pair = Arc::new(pair);
    let mut times = Vec::new();
    let mut cheapest = Design::empty();
    let mut outcome = String::new();
    let mut notes: Vec<String> = Vec::new();
    for &m in methods {
        let (r, t) = timed_search(&pair, m, limit, memory, reach);
        match r {
            Ok(res) => {
                // The note tells the outcome of the first method that finished.
                if outcome.is_empty() {
                    outcome = match &res.outcome {
                        Outcome::Found { cost, designs } => {
                            cheapest = designs[0].design.clone();
                            format!(
                                "cost {cost}, {} checked by {}",
                                res.designs_checked,
                                m.name()
                            )
                        }
                        Outcome::None(reason) => format!("no design ({})", reason.name()),
                    };
                }
                times.push(Cell::Took(t));
            }
            Err(SearchError::Engine(EngineError::Cancelled)) => times.push(Cell::OverLimit),
            Err(err) => {
                notes.push(format!("{}: {err}", m.name()));
                times.push(Cell::Failed);
            }
        }
    }
    if medians(&pair, methods, &mut times, timing, reach) {
        notes.push(format!("median of {} runs", timing.runs));
    }
    for t in [
        lower_only(&pair, &Design::empty(), reach),
        lower_only(&pair, &cheapest, reach),
        upper_only(&pair, &Design::empty(), reach),
    ] {
        times.push(t.map_or(Cell::Failed, Cell::Took));
    }
    // The explorer: a toggle of the first modification to the redrawn bounds (120×40).
    times.push(toggle_cell(&pair, reach.reachability));

    Row {
        group: group.into(),
        name: name.into(),
        times,
        reach: reach_rate(&pair),
        note: std::iter::once(outcome)
            .chain(notes)
            .filter(|s| !s.is_empty())
            .collect::<Vec<_>>()
            .join("; "),
    }
}

fn ms(d: Duration) -> String {
    format!("{:.1}", d.as_secs_f64() * 1e3)
}

fn cell(c: Cell, limit: Duration) -> String {
    match c {
        Cell::Took(d) => ms(d),
        Cell::OverLimit => format!(">{:.0} s", limit.as_secs_f64()),
        Cell::Failed => "failed".into(),
    }
}

pub fn run(out: &mut dyn Write, args: &BenchArgs, limits: &SearchLimits) -> Result<(), Failure> {
    let methods: Vec<Method> = args.methods.iter().map(|&m| m.into()).collect();
    let memory = limits.memory();
    let limit = Duration::from_secs_f64(args.limit_s.max(0.001));
    let search = Search::of(args, limits);
    if args.ipc_pairs {
        return super::bench_ipc::run(out, args, limit, memory, search);
    }
    if args.candidates_scale {
        return super::bench_ipc::run_scale(out, args, limit, memory, search);
    }
    if args.toggles {
        return super::bench_toggles::run(out, args, memory);
    }
    let timing = Timing {
        limit,
        memory,
        runs: args.runs,
    };
    let mut rows = Vec::new();
    let mut samples: Vec<PathBuf> = std::fs::read_dir(&args.samples)
        .map(|rd| {
            rd.flatten()
                .map(|e| e.path())
                .filter(|p| p.join("pair.toml").is_file())
                .collect()
        })
        .unwrap_or_default();
    samples.sort();
    for s in samples {
        let pair = load_manifest(&s, &Disk)?;
        let name = pair.name.clone();
        rows.push(measure("samples", &name, pair, &methods, timing, search));
    }
    if args.paper.is_dir() {
        for domain in PAPER_DOMAINS {
            let d = args.paper.join(domain);
            let mut n = 0;
            for i in 1..=5 {
                for k in 1..=5 {
                    if args.per_domain.is_some_and(|m| n >= m) {
                        continue;
                    }
                    n += 1;
                    let pair = paper_pair(&d, i, k)?;
                    rows.push(measure(
                        domain,
                        &format!("prob{i}_copy{k}"),
                        pair,
                        &methods,
                        timing,
                        search,
                    ));
                }
            }
        }
    } else {
        eprintln!(
            "paper benchmarks not found at {}: timing the samples only",
            args.paper.display()
        );
    }
    let mut header: Vec<String> = methods.iter().map(|m| m.name().to_string()).collect();
    header.extend(COLUMNS.iter().map(|s| s.to_string()));
    if args.instances {
        writeln!(
            out,
            "| group | instance | {} | states | states/s | bytes/state | note |",
            header.join(" | ")
        )?;
        writeln!(out, "|---|---|{}---|", "---:|".repeat(header.len() + 3))?;
        for r in &rows {
            let [rate, bytes] = r.reach.unwrap_or_default().cells();
            writeln!(
                out,
                "| {} | {} | {} | {} | {rate} | {bytes} | {} |",
                r.group,
                r.name,
                r.times
                    .iter()
                    .map(|t| cell(*t, limit))
                    .collect::<Vec<_>>()
                    .join(" | "),
                r.reach.map_or("–".into(), |x| x.states.to_string()),
                r.note
            )?;
        }
        writeln!(out)?;
    }
    writeln!(
        out,
        "Milliseconds per instance, median / max over each group (fresh engine per measurement)."
    )?;
    if args.runs > 1 {
        writeln!(
            out,
            "Design methods: each instance's time is the median of {} runs, the methods taking \
             turns, where one run of each took under {} ms in all; else one run.",
            args.runs,
            REPEAT_UNDER.as_millis()
        )?;
    }
    writeln!(out)?;
    writeln!(
        out,
        "| group | n | {} | states/s | bytes/state |",
        header.join(" | ")
    )?;
    writeln!(out, "|---|---:|{}", "---:|".repeat(header.len() + 2))?;
    let mut groups: Vec<&str> = rows.iter().map(|r| r.group.as_str()).collect();
    groups.dedup();
    for g in groups {
        let rs: Vec<&Row> = rows.iter().filter(|r| r.group == g).collect();
        let cells: Vec<String> = (0..header.len())
            .map(|c| {
                let mut v: Vec<Duration> = rs
                    .iter()
                    .filter_map(|r| {
                        if let Cell::Took(d) = r.times[c] {
                            Some(d)
                        } else {
                            None
                        }
                    })
                    .collect();
                let over = rs
                    .iter()
                    .filter(|r| matches!(r.times[c], Cell::OverLimit))
                    .count();
                let failed = rs
                    .iter()
                    .filter(|r| matches!(r.times[c], Cell::Failed))
                    .count();
                v.sort();
                let mut text = match v.last() {
                    Some(max) => format!("{} / {}", ms(v[v.len() / 2]), ms(*max)),
                    None => "–".into(),
                };
                if over > 0 {
                    text += &format!(" ({over} >{:.0} s)", limit.as_secs_f64());
                }
                if failed > 0 {
                    text += &format!(" ({failed} failed)");
                }
                text
            })
            .collect();
        // Over the group: all states stored over all seconds, all bytes over all states.
        let [rate, bytes] = rs
            .iter()
            .filter_map(|r| r.reach)
            .fold(ReachRate::default(), ReachRate::add)
            .cells();
        writeln!(
            out,
            "| {g} | {} | {} | {rate} | {bytes} |",
            rs.len(),
            cells.join(" | ")
        )?;
    }
    if gsd::limits::counting() {
        writeln!(out)?;
        writeln!(
            out,
            "Peak heap over the whole run: {} (limit {memory}).",
            gsd::limits::human_bytes(gsd::limits::peak_bytes() as u64)
        )?;
    }
    Ok(())
}

/// A paper pair with the paper's candidates: restore to the human each atom it lacks.
pub fn paper_pair(domain_dir: &Path, i: usize, k: usize) -> Result<Pair, Failure> {
    let mut pair = load_files(paper_pair_files(domain_dir, i, k), &Disk)?;
    let restore = restore_human_candidates(&pair.grounding);
    pair.set_modifications(restore);
    pair.name = format!(
        "{}/prob{i}_copy{k}",
        domain_dir
            .file_name()
            .map_or(String::new(), |n| n.to_string_lossy().into_owned())
    );
    Ok(pair)
}

#[cfg(feature = "tui")]
fn toggle_cell(pair: &Pair, reach: Reachability) -> Cell {
    bench_toggle(pair, reach).map_or(Cell::Failed, Cell::Took)
}

#[cfg(not(feature = "tui"))]
fn toggle_cell(_pair: &Pair, _reach: Reachability) -> Cell {
    Cell::Failed
}

/// The time from a toggle of the pair's first modification to its bounds drawn on a 120×40
/// screen (recomputation on the worker, the event round trip, and the redraw into a
/// `TestBackend`), as a user's first toggle after start-up sees it, with the explorer on
/// `reachability` (`--engine`). The start-up computation (and a symbolic engine's
/// preparation after it) is not timed.
#[cfg(feature = "tui")]
fn bench_toggle(pair: &Pair, reachability: Reachability) -> Result<Duration, String> {
    use crossterm::event::KeyCode;
    use gsd::tui::{App, Options, PairSource, Theme, source::Snapshot, ui};
    use ratatui::{Terminal, backend::TestBackend};
    const LIMIT: Duration = Duration::from_secs(3600);
    if pair.modifications.is_empty() {
        return Err("the pair has no modification to toggle".into());
    }
    let mut app = App::new(
        PairSource::of(pair),
        pair.clone(),
        Snapshot::new(),
        vec![Theme::default_theme()],
        Options {
            watch: false,
            size: (120, 40),
            reachability,
            ..Options::default()
        },
    );
    let mut term = Terminal::new(TestBackend::new(120, 40)).map_err(|e| e.to_string())?;
    if !app.settle(LIMIT) {
        return Err("the start-up computation did not finish".into());
    }
    let start = Instant::now();
    app.key(KeyCode::Char('1'));
    if !app.wait_until(LIMIT, |a| {
        !a.is_computing_bounds() && a.computed().is_some_and(|c| &c.design == a.design())
    }) {
        return Err("the recomputation did not finish".into());
    }
    term.draw(|f| ui::draw(f, &app))
        .map_err(|e| e.to_string())?;
    let took = start.elapsed();
    match app.computed().map(|c| &c.result) {
        Some(Err(e)) => Err(e.to_string()),
        _ => Ok(took),
    }
}
