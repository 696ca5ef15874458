//! Every sample against `samples/EXPECTED.md`: numbers derived by hand (each sample's README
//! explains them) and re-checked by a separate brute-force simulation, not by this program.

use gsd::design::{self, Method, Outcome, SearchConfig};
use gsd::engine::{Engine, ExplicitEngine, Limits};
use gsd::ground::Side;
use gsd::pair::{Disk, Limit, Pair, load_manifest};
use std::path::Path;
use std::sync::Arc;

struct Row {
    design: Vec<String>,
    human_states: usize,
    robot_states: usize,
    human_final: usize,
    robot_final: usize,
    fluents: usize,
    lower: Option<usize>,
    upper: Option<usize>,
    status: String,
}

struct Section {
    sample: String,
    rows: Vec<Row>,
    cheapest: Option<(u64, Vec<Vec<String>>)>,
}

/// EXPECTED.md writes the default candidates as `add-both (atom)`; gsd names them `add (atom)`.
fn tool_name(n: &str) -> String {
    n.trim()
        .replacen("add-both ", "add ", 1)
        .replacen("remove-both ", "remove ", 1)
}

fn names(list: &str) -> Vec<String> {
    let list = list.trim();
    if list == "none" {
        return Vec::new();
    }
    // Names may contain `(atom)` with spaces but never commas.
    let mut v: Vec<String> = list.split(',').map(tool_name).collect();
    v.sort();
    v
}

fn parse_expected(text: &str) -> Vec<Section> {
    let mut out: Vec<Section> = Vec::new();
    for line in text.lines() {
        if let Some(name) = line.strip_prefix("## ") {
            if name.starts_with("Other") || name.starts_with("Columns") {
                out.push(Section {
                    sample: String::new(),
                    rows: Vec::new(),
                    cheapest: None,
                });
                continue;
            }
            out.push(Section {
                sample: name.trim().to_string(),
                rows: Vec::new(),
                cheapest: None,
            });
            continue;
        }
        let Some(sec) = out.last_mut() else { continue };
        if sec.sample.is_empty() {
            continue;
        }
        if line.starts_with("| ") && !line.starts_with("| design") {
            let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
            if cells.len() != 11 {
                continue;
            }
            let num = |s: &str| s.parse::<usize>().ok();
            sec.rows.push(Row {
                design: names(cells[0]),
                human_states: num(cells[2]).expect("human_states"),
                robot_states: num(cells[3]).expect("robot_states"),
                human_final: num(cells[4]).expect("human_final"),
                robot_final: num(cells[5]).expect("robot_final"),
                fluents: num(cells[6]).expect("fluents"),
                lower: num(cells[8]),
                upper: num(cells[9]),
                status: cells[10].to_string(),
            });
        } else if let Some(rest) = line.strip_prefix("cheapest ") {
            // cheapest (0, 0): cost 2: [a, b] | [c, d]
            let after = rest.split_once("cost ").map(|x| x.1);
            if let Some(after) = after {
                let (cost, designs) = after.split_once(':').expect("cost: designs");
                let designs = designs
                    .split('|')
                    .map(|d| names(d.trim().trim_start_matches('[').trim_end_matches(']')))
                    .collect();
                sec.cheapest = Some((cost.trim().parse().expect("cost"), designs));
            }
        }
    }
    out.retain(|s| !s.sample.is_empty());
    out
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn load(sample: &str) -> Pair {
    load_manifest(&root().join("samples").join(sample), &Disk)
        .unwrap_or_else(|e| panic!("{sample}: {e}"))
}

#[test]
fn every_design_of_every_sample_matches_the_hand_derived_table() {
    let text = std::fs::read_to_string(root().join("samples/EXPECTED.md")).expect("EXPECTED.md");
    let sections = parse_expected(&text);
    assert_eq!(sections.len(), 5, "five samples in EXPECTED.md");
    let mut rows = 0;
    for sec in &sections {
        let pair = load(&sec.sample);
        let n = pair.modifications.len();
        assert_eq!(
            sec.rows.len(),
            1 << n,
            "{}: every subset listed",
            sec.sample
        );
        let engine = ExplicitEngine::new(Arc::new(pair), Limits::default());
        for row in &sec.rows {
            let design = engine
                .pair()
                .design_from_names(&row.design)
                .unwrap_or_else(|e| panic!("{}: {e}", sec.sample));
            let b = engine.bounds(&design).expect("small");
            let what = format!("{} {:?}", sec.sample, row.design);
            assert_eq!(b.fluents, row.fluents, "{what}: |F|");
            assert_eq!(
                (b.human_final_states, b.robot_final_states),
                (Some(row.human_final), Some(row.robot_final)),
                "{what}: final states"
            );
            assert_eq!(
                (b.lower_value(), b.upper_value()),
                (row.lower, row.upper),
                "{what}: bounds"
            );
            assert_eq!(b.status.name(), row.status, "{what}: status");
            let explored = |side| {
                engine
                    .final_states(side, &design)
                    .expect("small")
                    .explored()
            };
            assert_eq!(
                (explored(Side::Human), explored(Side::Robot)),
                (row.human_states, row.robot_states),
                "{what}: reachable states"
            );
            rows += 1;
        }
    }
    assert!(rows >= 40, "{rows} rows checked");
}

#[test]
fn design_search_finds_the_hand_derived_cheapest_designs_with_every_method() {
    let text = std::fs::read_to_string(root().join("samples/EXPECTED.md")).expect("EXPECTED.md");
    for sec in parse_expected(&text) {
        let (cost, designs) = sec
            .cheapest
            .clone()
            .unwrap_or_else(|| panic!("{}: no cheapest line", sec.sample));
        let pair = load(&sec.sample);
        let cfg0 = SearchConfig {
            max_lower: pair.max_lower.unwrap_or(Limit::AtMost(0)),
            max_upper: pair.max_upper.unwrap_or(Limit::AtMost(0)),
            all: true,
            ..Default::default()
        };
        let engine = ExplicitEngine::new(Arc::new(pair), Limits::default());
        for method in Method::ALL {
            let cfg = SearchConfig {
                method,
                ..cfg0.clone()
            };
            let r = match design::search(&engine, &cfg, &mut |_| {}) {
                Ok(r) => r,
                Err(design::SearchError::Compile(m))
                    if matches!(method, Method::Main | Method::MainFl | Method::Symbolic) =>
                {
                    eprintln!("{}: {} skipped: {m}", sec.sample, method.name());
                    continue;
                }
                Err(e) => panic!("{} {}: {e}", sec.sample, method.name()),
            };
            match r.outcome {
                Outcome::Found {
                    cost: c,
                    designs: found,
                } => {
                    let mut got: Vec<Vec<String>> = found
                        .iter()
                        .map(|f| engine.pair().design_names(&f.design))
                        .collect();
                    got.sort();
                    let mut want = designs.clone();
                    want.sort();
                    assert_eq!((c, got), (cost, want), "{} {}", sec.sample, method.name());
                }
                Outcome::None(reason) => {
                    panic!("{} {}: none ({reason:?})", sec.sample, method.name())
                }
            }
        }
    }
}

/// `gsd bench --runs N` times each sample's design methods N times and says so; `--runs 1`
/// keeps one run and does not claim medians. Every sample's row has a time for both methods.
#[test]
fn bench_times_the_samples_with_the_runs_asked_for() {
    for runs in [1, 3] {
        let runs_arg = runs.to_string();
        let out = crate::common::gsd_stdout([
            "bench",
            "--paper",
            "no-such-folder",
            "--methods",
            "auto,main",
            "--instances",
            "--runs",
            &runs_arg,
        ]);
        let text = String::from_utf8_lossy(&out);
        let claims = text.contains(&format!("the median of {runs} runs"));
        assert_eq!(claims, runs > 1, "{text}");
        for sample in ["greenhouse", "locked-stockroom", "many-finals"] {
            let row = text
                .lines()
                .find(|l| l.starts_with(&format!("| samples | {sample} |")))
                .unwrap_or_else(|| panic!("no row for {sample}:\n{text}"));
            let cells: Vec<&str> = row.split('|').map(str::trim).collect();
            for c in &cells[3..5] {
                assert!(c.parse::<f64>().is_ok(), "{sample}: {c:?} in {row}");
            }
            // A sample's methods take well under the 250 ms that a round may take to be
            // repeated, so each row says it was.
            let note = cells[cells.len() - 2];
            assert_eq!(note.contains("median of 3 runs"), runs > 1, "{row}");
        }
    }
}
