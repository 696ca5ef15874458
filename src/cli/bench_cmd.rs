//! `gsd bench`: times the bound computations and the design methods on the samples and on
//! the paper's 125 pairs, per instance, and summarises per domain (median, max).

use super::commands::Failure;
use clap::Args;
use gsd::design::{self, Method, Outcome, SearchConfig, SearchError};
use gsd::diag::Diagnostic;
use gsd::engine::{Engine, EngineError, ExplicitEngine, Limits, divergence};
use gsd::ground::Side;
use gsd::pair::{
    Design, Disk, PAPER_DOMAINS, Pair, load_files, load_manifest, paper_pair_files,
    restore_human_candidates,
};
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
    /// Methods to time (comma-separated): auto, main, main-fl, naive.
    #[arg(long, default_value = "auto,main,main-fl,naive", value_delimiter = ',')]
    pub methods: Vec<String>,
    /// Only the first N pairs of each paper domain.
    #[arg(long)]
    pub per_domain: Option<usize>,
    /// Print one row per instance, not only the per-domain summary.
    #[arg(long)]
    pub instances: bool,
    /// Stop a design method after this many seconds on one instance (reported as `>N s`).
    #[arg(long, default_value_t = 20.0)]
    pub limit_s: f64,
}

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
    note: String,
}

fn time<T>(f: impl FnOnce() -> T) -> (T, Duration) {
    let t = Instant::now();
    let v = f();
    (v, t.elapsed())
}

fn fresh(pair: &Arc<Pair>) -> ExplicitEngine {
    ExplicitEngine::new(pair.clone(), Limits::default())
}

fn lower_only(pair: &Arc<Pair>, d: &Design) -> Option<Duration> {
    let e = fresh(pair);
    let (r, t) = time(|| -> Option<()> {
        let h = e.final_states(Side::Human, d).ok()?;
        let r = e.final_states(Side::Robot, d).ok()?;
        let _ = divergence::min_divergence(&h.set, &r.set);
        Some(())
    });
    r.map(|_| t)
}

fn upper_only(pair: &Arc<Pair>, d: &Design) -> Option<Duration> {
    let e = fresh(pair);
    let f = pair.grounding.table.len() as u32;
    let (r, t) = time(|| -> Option<()> {
        let h = e.final_states(Side::Human, d).ok()?;
        let r = e.final_states(Side::Robot, d).ok()?;
        let _ = divergence::max_divergence(&h.set, &r.set, f);
        Some(())
    });
    r.map(|_| t)
}

fn measure(group: &str, name: &str, pair: Pair, methods: &[Method], limit: Duration) -> Row {
    let pair = Arc::new(pair);
    let mut times = Vec::new();
    let mut cheapest = Design::empty();
    let mut outcome = String::new();
    let mut failures: Vec<String> = Vec::new();
    for &m in methods {
        let cancel = Arc::new(AtomicBool::new(false));
        let e = ExplicitEngine::new(
            pair.clone(),
            Limits {
                cancel: Some(cancel.clone()),
                ..Limits::default()
            },
        );
        let cfg = SearchConfig {
            method: m,
            max_lower: pair.max_lower.unwrap_or(gsd::pair::Limit::AtMost(0)),
            max_upper: pair.max_upper.unwrap_or(gsd::pair::Limit::AtMost(0)),
            cancel: Some(cancel.clone()),
            ..Default::default()
        };
        // A watchdog sets the cancel flag once the limit passes.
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
                failures.push(format!("{}: {err}", m.name()));
                times.push(Cell::Failed);
            }
        }
    }
    for t in [
        lower_only(&pair, &Design::empty()),
        lower_only(&pair, &cheapest),
        upper_only(&pair, &Design::empty()),
    ] {
        times.push(t.map_or(Cell::Failed, Cell::Took));
    }
    // The explorer: a toggle of the first modification to the redrawn bounds (120×40).
    times.push(gsd::tui::bench_toggle(&pair).map_or(Cell::Failed, Cell::Took));

    Row {
        group: group.into(),
        name: name.into(),
        times,
        note: std::iter::once(outcome)
            .chain(failures)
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

pub fn run(args: &BenchArgs) -> Result<(), Failure> {
    let methods: Vec<Method> = args
        .methods
        .iter()
        .map(|m| Method::parse(m).ok_or_else(|| Diagnostic::plain(format!("unknown method `{m}`"))))
        .collect::<Result<_, _>>()?;
    let limit = Duration::from_secs_f64(args.limit_s.max(0.001));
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
        rows.push(measure("samples", &name, pair, &methods, limit));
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
                        limit,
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
        println!("| group | instance | {} | note |", header.join(" | "));
        println!("|---|---|{}---|", "---:|".repeat(header.len()));
        for r in &rows {
            println!(
                "| {} | {} | {} | {} |",
                r.group,
                r.name,
                r.times
                    .iter()
                    .map(|t| cell(*t, limit))
                    .collect::<Vec<_>>()
                    .join(" | "),
                r.note
            );
        }
        println!();
    }
    println!(
        "Milliseconds per instance, median / max over each group (fresh engine per measurement)."
    );
    println!();
    println!("| group | n | {} |", header.join(" | "));
    println!("|---|---:|{}", "---:|".repeat(header.len()));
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
        println!("| {g} | {} | {} |", rs.len(), cells.join(" | "));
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
