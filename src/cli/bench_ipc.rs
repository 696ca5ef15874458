//! `gsd bench --ipc-pairs`: `auto` against `main` on pairs generated from IPC problems
//! ([`gsd::pair::generate::ipc_pair`]), one row per pair, so that the paper's method can be
//! compared with the explicit walk on state spaces larger than the paper's.

use super::bench_cmd::{BenchArgs, Search, timed_search};
use super::commands::Failure;
use gsd::design::{Method, Outcome, SearchError, SearchResult};
use gsd::engine::EngineError;
use gsd::limits::MemoryLimit;
use gsd::pair::generate::{CANDIDATES, ipc_pair, ipc_pair_scaled};
use std::io::Write;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

/// The problems timed: the small end of each domain, where `auto` answers in seconds.
fn problems(ipc: &std::path::Path) -> Vec<(PathBuf, PathBuf)> {
    let mut out = Vec::new();
    let mut add = |dom: &str, names: Vec<String>| {
        let d = ipc.join(dom);
        for n in names {
            out.push((d.join("domain.pddl"), d.join(n)));
        }
    };
    add("depot", (1..=3).map(|i| format!("p{i:02}.pddl")).collect());
    let mut logistics: Vec<String> = std::fs::read_dir(ipc.join("logistics"))
        .map(|rd| {
            rd.flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.starts_with("probLOGISTICS") && n.ends_with(".pddl"))
                .collect()
        })
        .unwrap_or_default();
    logistics.sort();
    add("logistics", logistics);
    add(
        "zenotravel",
        (1..=5).map(|i| format!("p{i:02}.pddl")).collect(),
    );
    out
}

/// How one run ended, as the table shows it.
fn outcome(r: &Result<SearchResult, SearchError>) -> String {
    match r {
        Ok(res) => match &res.outcome {
            Outcome::Found { cost, .. } => format!("cost {cost}"),
            Outcome::None(reason) => format!("none ({})", reason.name()),
        },
        Err(SearchError::Engine(EngineError::Cancelled)) => "limit (time)".into(),
        Err(SearchError::Limit(hit)) => format!("limit ({hit})"),
        Err(SearchError::Engine(e)) => format!("limit ({e})"),
        Err(e) => format!("failed ({e:?})"),
    }
}

/// Whether the IPC folder is there (else says so on standard error).
fn ipc_present(args: &BenchArgs) -> bool {
    let there = args.ipc.is_dir();
    if !there {
        eprintln!("IPC problems not found at {}", args.ipc.display());
    }
    there
}

/// A run's time, or `>time` for one that stopped without an answer.
fn cell(r: &Result<SearchResult, SearchError>, t: Duration) -> String {
    match r {
        Ok(_) => ms(t),
        Err(_) => format!(">{}", ms(t)),
    }
}

/// One outcome for two runs that agree, both where they differ.
fn said(a: (&str, String), b: (&str, String)) -> String {
    if a.1 == b.1 {
        a.1
    } else {
        format!("{}: {}; {}: {}", a.0, a.1, b.0, b.1)
    }
}

fn ms(d: Duration) -> String {
    format!("{:.1}", d.as_secs_f64() * 1e3)
}

pub fn run(
    out: &mut dyn Write,
    args: &BenchArgs,
    limit: Duration,
    memory: MemoryLimit,
    search: Search,
) -> Result<(), Failure> {
    if !ipc_present(args) {
        return Ok(());
    }
    writeln!(
        out,
        "Generated IPC pairs (`gsd::pair::generate`), milliseconds per run, limit {:.0} s per run; ratio = main / auto.",
        limit.as_secs_f64()
    )?;
    writeln!(out)?;
    writeln!(
        out,
        "| pair | candidates | auto ms | main ms | ratio | outcome |"
    )?;
    writeln!(out, "|---|---:|---:|---:|---:|---|")?;
    let span = CANDIDATES.end() - CANDIDATES.start() + 1;
    for (i, (domain, problem)) in problems(&args.ipc).iter().enumerate() {
        if !problem.is_file() {
            continue;
        }
        let dom = domain
            .parent()
            .and_then(|d| d.file_name())
            .map_or(String::new(), |d| d.to_string_lossy().into_owned());
        let stem = problem
            .file_stem()
            .map_or(String::new(), |n| n.to_string_lossy().into_owned());
        for seed in 1..=args.seeds {
            if let Some(only) = &args.only
                && !format!("{dom}/{stem}/s{seed}").contains(only.as_str())
            {
                continue;
            }
            let n = CANDIDATES.start() + (i + seed as usize) % span;
            let pair = Arc::new(ipc_pair(domain, problem, seed, n)?);
            let (a, ta) = timed_search(&pair, Method::Auto, limit, memory, search);
            let (m, tm) = timed_search(&pair, Method::Main, limit, memory, search);
            let ratio = match (&a, &m) {
                (Ok(_), Ok(_)) if ta.as_secs_f64() > 0.0 => {
                    format!("{:.1}", tm.as_secs_f64() / ta.as_secs_f64())
                }
                _ => "–".into(),
            };
            let said = said(("auto", outcome(&a)), ("main", outcome(&m)));
            writeln!(
                out,
                "| {dom}/{} | {} | {} | {} | {ratio} | {said} |",
                pair.name,
                pair.modifications.len(),
                cell(&a, ta),
                cell(&m, tm),
            )?;
            out.flush()?;
        }
    }
    Ok(())
}

/// `gsd bench --candidates-scale`: `auto` (the cost-ordered walk) against `--method
/// symbolic` (the design diagram) as the candidates grow, one row per pair and count.
pub fn run_scale(
    out: &mut dyn Write,
    args: &BenchArgs,
    limit: Duration,
    memory: MemoryLimit,
    search: Search,
) -> Result<(), Failure> {
    if !ipc_present(args) {
        return Ok(());
    }
    writeln!(
        out,
        "Generated IPC pairs with many candidates, milliseconds per run, limit {:.0} s per run; engine {}.",
        limit.as_secs_f64(),
        gsd::engine::Reachability::from(args.engine).name()
    )?;
    writeln!(out)?;
    writeln!(
        out,
        "| pair | candidates | auto ms | auto designs checked | symbolic ms | outcome |"
    )?;
    writeln!(out, "|---|---:|---:|---:|---:|---|")?;
    // Small state spaces, so that what grows is the number of designs.
    let picks = [
        ("zenotravel", "p01.pddl"),
        ("zenotravel", "p03.pddl"),
        ("depot", "p01.pddl"),
    ];
    for (dom, file) in picks {
        let (domain, problem) = (
            args.ipc.join(dom).join("domain.pddl"),
            args.ipc.join(dom).join(file),
        );
        if !problem.is_file() {
            continue;
        }
        for n in [10, 20, 30, 40] {
            for seed in 1..=args.seeds {
                let name = format!("{dom}/{}/s{seed}", file.trim_end_matches(".pddl"));
                if args
                    .only
                    .as_ref()
                    .is_some_and(|o| !name.contains(o.as_str()))
                {
                    continue;
                }
                let pair = Arc::new(ipc_pair_scaled(&domain, &problem, seed, n)?);
                let (a, ta) = timed_search(&pair, Method::Auto, limit, memory, search);
                let (s, ts) = timed_search(&pair, Method::Symbolic, limit, memory, search);
                let checked = a
                    .as_ref()
                    .map_or("–".into(), |r| r.designs_checked.to_string());
                let said = said(("auto", outcome(&a)), ("symbolic", outcome(&s)));
                writeln!(
                    out,
                    "| {name} | {} | {} | {checked} | {} | {said} |",
                    pair.modifications.len(),
                    cell(&a, ta),
                    cell(&s, ts),
                )?;
                out.flush()?;
            }
        }
    }
    Ok(())
}
