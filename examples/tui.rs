//! Try the explorer before the CLI wires it: `cargo run --example tui [PAIR] [THEME]`.
//!
//! `cargo run --release --example tui -- --bench [PAPER_DIR]` times a toggle to the redrawn
//! bounds (`gsd::tui::bench_toggle`) on every sample and, given the folder of the paper's
//! benchmarks, on its 125 pairs (with the paper's candidates).

use gsd::pair::{self, Disk, PairFiles};
use std::path::{Path, PathBuf};
use std::time::Duration;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("--bench") {
        bench(args.get(1).map(PathBuf::from));
        return;
    }
    let pair = args.first().map(PathBuf::from);
    let theme = args.get(1).cloned();
    if let Err(e) = gsd::tui::run(pair, theme) {
        eprintln!("{e}");
        std::process::exit(2);
    }
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1000.0
}

/// The best of three runs: the toggle path without the machine's noise.
fn time(p: &pair::Pair) -> Result<Duration, String> {
    let mut best = None;
    for _ in 0..3 {
        let t = gsd::tui::bench_toggle(p)?;
        best = Some(best.map_or(t, |b: Duration| b.min(t)));
    }
    best.ok_or_else(|| "no run".into())
}

fn bench(paper: Option<PathBuf>) {
    let samples = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples");
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(&samples)
        .map(|r| r.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    dirs.retain(|d| d.join("pair.toml").exists());
    dirs.sort();
    println!("| pair | toggle → redrawn bounds (ms) |\n|---|---|");
    for d in dirs {
        match pair::load_manifest(&d, &Disk).map_err(|e| e.to_string()) {
            Ok(p) => match time(&p) {
                Ok(t) => println!("| {} | {:.2} |", p.name, ms(t)),
                Err(e) => println!("| {} | error: {e} |", p.name),
            },
            Err(e) => println!("| {} | error: {e} |", d.display()),
        }
    }
    let Some(paper) = paper else { return };
    println!("\n| domain | pairs | median (ms) | max (ms) | over 16 ms |\n|---|---|---|---|---|");
    for domain in [
        "Blocksworld",
        "Depot",
        "Elevator",
        "Logistics",
        "Zenotravel",
    ] {
        let dir = paper.join(domain);
        let mut times = Vec::new();
        for n in 1..=5 {
            for k in 1..=5 {
                let files = PairFiles {
                    manifest: None,
                    robot_domain: dir.join("dom.pddl"),
                    robot_problem: dir.join(format!("prob{n}.pddl")),
                    human_domain: None,
                    human_problem: dir.join(format!("prob{n}_copy{k}.pddl")),
                };
                let Ok(mut p) = pair::load_files(files, &Disk) else {
                    eprintln!("{domain} prob{n}_copy{k}: does not load");
                    continue;
                };
                if std::env::var_os("GSD_BENCH_DEFAULT_CANDIDATES").is_none() {
                    let m = pair::restore_human_candidates(&p.grounding);
                    p.set_modifications(m);
                }
                match time(&p) {
                    Ok(t) => times.push(ms(t)),
                    Err(e) => eprintln!("{domain} prob{n}_copy{k}: {e}"),
                }
            }
        }
        times.sort_by(f64::total_cmp);
        let median = times.get(times.len() / 2).copied().unwrap_or(f64::NAN);
        let max = times.last().copied().unwrap_or(f64::NAN);
        let over = times.iter().filter(|t| **t > 16.0).count();
        println!(
            "| {domain} | {} | {median:.2} | {max:.2} | {over} |",
            times.len()
        );
    }
}
