//! The design frontier (SPEC §7) against a brute force written here: every subset by an
//! explicit bitmask loop, both bounds from `Engine::bounds` on a fresh engine, the dominance
//! filter written from the definition; and against the design search for (l, k) queries.
//! Then `gsd frontier` on the command line.

use crate::common;

use common::{load_random, random_pair};
use gsd::design::frontier::{self, Frontier, FrontierConfig};
use gsd::design::{self, Outcome, SearchConfig};
use gsd::engine::{Engine, ExplicitEngine, Limits, Status};
use gsd::pair::{Design, Limit, Pair};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use std::sync::Arc;

/// A frontier as comparable data: `(cost, lower, upper)` → the set of designs at it.
type Points = BTreeMap<(u64, usize, usize), BTreeSet<Design>>;

/// Every qualifying design's point, by enumerating all subsets on a fresh engine.
fn all_points(pair: &Arc<Pair>) -> Vec<((u64, usize, usize), Design)> {
    let engine = ExplicitEngine::new(pair.clone(), Limits::default());
    let n = pair.modifications.len() as u32;
    let mut out = Vec::new();
    for mask in 0u32..1 << n {
        let d = Design::new((0..n).filter(|i| mask >> i & 1 == 1).collect());
        let b = engine.bounds(&d).expect("small");
        if b.status != Status::Ok {
            continue;
        }
        let cost: u64 = d
            .ids()
            .iter()
            .map(|&i| pair.modifications[i as usize].cost)
            .sum();
        let point = (
            cost,
            b.lower_value().expect("ok"),
            b.upper_value().expect("ok"),
        );
        out.push((point, d));
    }
    out
}

/// The points no other qualifying design dominates, grouped (SPEC §7 written out again:
/// `q` dominates `p` when it is no worse in all three and differs, hence better in one).
fn brute_force(pair: &Arc<Pair>) -> Points {
    let all = all_points(pair);
    let mut out = Points::new();
    for (p, d) in &all {
        let dominated = all.iter().any(|(q, _)| {
            let no_worse = q.0 <= p.0 && q.1 <= p.1 && q.2 <= p.2;
            let better = q.0 < p.0 || q.1 < p.1 || q.2 < p.2;
            no_worse && better
        });
        if !dominated {
            out.entry(*p).or_default().insert(d.clone());
        }
    }
    out
}

fn as_points(f: &Frontier) -> Points {
    f.points
        .iter()
        .map(|p| {
            (
                (p.cost, p.lower, p.upper),
                p.designs.iter().cloned().collect(),
            )
        })
        .collect()
}

fn run_frontier(pair: &Arc<Pair>) -> Frontier {
    let engine = ExplicitEngine::new(pair.clone(), Limits::default());
    frontier::frontier(&engine, &FrontierConfig::default(), &mut |_| {}).expect("frontier")
}

/// The library's own order: by cost, then bounds; designs inside a point by their names.
fn check_order(pair: &Pair, f: &Frontier) {
    let keys: Vec<_> = f
        .points
        .iter()
        .map(|p| (p.cost, p.lower, p.upper))
        .collect();
    let mut sorted = keys.clone();
    sorted.sort();
    sorted.dedup();
    assert_eq!(keys, sorted, "points not sorted or not distinct");
    for p in &f.points {
        let names: Vec<Vec<String>> = p.designs.iter().map(|d| pair.design_names(d)).collect();
        let mut s = names.clone();
        s.sort();
        assert_eq!(names, s, "designs at a point not sorted by name");
    }
}

#[test]
fn frontier_matches_brute_force_on_random_design_problems() {
    let (mut problems, mut unsolvable, mut ties, mut multi) = (0, 0, 0, 0);
    let (mut pruned, mut skipped) = (0, 0);
    common::for_random_cases(300, |rng| {
        let pair = load_random(&random_pair(rng, None));
        if pair.modifications.is_empty() {
            return;
        }
        let pair = Arc::new(pair);
        let want = brute_force(&pair);
        let got = run_frontier(&pair);
        problems += 1;
        assert_eq!(as_points(&got), want, "{:?}", pair.modifications);
        check_order(&pair, &got);
        let any_solvable = !all_points(&pair).is_empty();
        assert_eq!(got.solvable, any_solvable);
        unsolvable += usize::from(!any_solvable);
        ties += usize::from(want.values().any(|s| s.len() > 1));
        multi += usize::from(want.len() > 1);
        pruned += usize::from(got.pruned);
        skipped += got.skipped_upper;
    });
    assert!(problems >= 200, "{problems} design problems");
    // The cases must cover what the frontier is about.
    assert!(
        unsolvable >= 5 && ties >= 10 && multi >= 20,
        "unsolvable {unsolvable}, ties {ties}, several points {multi}"
    );
    // Both prunings were taken on some cases, and the frontiers still matched.
    assert!(
        pruned >= 10 && skipped >= 10,
        "walks pruned {pruned}, MxGD skipped {skipped}"
    );
}

/// The frontier computed on the diagrams of the symbolic fixpoint (no walk over designs)
/// against the same brute force, on the random problems it covers (no conditional effects).
#[test]
fn the_frontier_on_the_diagrams_matches_brute_force() {
    let (mut problems, mut covered, mut multi) = (0, 0, 0);
    common::for_random_cases(300, |rng| {
        let pair = load_random(&random_pair(rng, None));
        if pair.modifications.is_empty() {
            return;
        }
        let pair = Arc::new(pair);
        problems += 1;
        let engine = ExplicitEngine::new(pair.clone(), Limits::default());
        let got = match frontier::on_diagram(&engine, &FrontierConfig::default()) {
            Ok(f) => f,
            Err(design::SearchError::Compile(m)) => {
                assert!(m.contains("conditional effects"), "{m}");
                return;
            }
            Err(e) => panic!("{e}"),
        };
        let want = brute_force(&pair);
        assert_eq!(as_points(&got), want, "{:?}", pair.modifications);
        check_order(&pair, &got);
        assert_eq!(got.solvable, !all_points(&pair).is_empty());
        covered += 1;
        multi += usize::from(want.len() > 1);
    });
    println!("{problems} problems; {covered} on the diagrams, {multi} with several points");
    assert!(
        covered * 10 >= problems * 4 && multi >= 20,
        "{covered} of {problems}, {multi} with several points"
    );
}

#[test]
fn frontier_matches_brute_force_on_every_sample() {
    for name in [
        "greenhouse",
        "locked-stockroom",
        "many-finals",
        "phantom-action",
        "static-difference",
    ] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("samples")
            .join(name)
            .join("pair.toml");
        let pair = Arc::new(gsd::pair::load_manifest(&path, &gsd::pair::Disk).expect("sample"));
        let got = run_frontier(&pair);
        assert_eq!(as_points(&got), brute_force(&pair), "{name}");
        check_order(&pair, &got);
    }
}

#[test]
fn cheapest_frontier_point_answers_every_query() {
    let queries = [
        (Limit::AtMost(0), Limit::AtMost(0)),
        (Limit::AtMost(0), Limit::Any),
        (Limit::AtMost(1), Limit::AtMost(1)),
        (Limit::AtMost(1), Limit::AtMost(2)),
        (Limit::Any, Limit::AtMost(1)),
        (Limit::Any, Limit::Any),
    ];
    let (mut found, mut none) = (0, 0);
    common::for_random_cases(200, |rng| {
        let pair = load_random(&random_pair(rng, None));
        if pair.modifications.is_empty() {
            return;
        }
        let pair = Arc::new(pair);
        let f = run_frontier(&pair);
        for (l, k) in queries {
            let engine = ExplicitEngine::new(pair.clone(), Limits::default());
            let cfg = SearchConfig {
                max_lower: l,
                max_upper: k,
                all: true,
                ..Default::default()
            };
            let r = design::search(&engine, &cfg, &mut |_| {}).expect("search");
            // Written out rather than through `Frontier::cheapest_within`.
            let point = f
                .points
                .iter()
                .filter(|p| l.allows(p.lower) && k.allows(p.upper))
                .min_by_key(|p| p.cost);
            match (&r.outcome, point) {
                (Outcome::Found { cost, designs }, Some(p)) => {
                    found += 1;
                    assert_eq!(p.cost, *cost, "(l {l}, k {k})");
                    let searched: BTreeSet<&Design> = designs.iter().map(|d| &d.design).collect();
                    for d in &p.designs {
                        assert!(searched.contains(d), "(l {l}, k {k}) {d:?}");
                    }
                    assert_eq!(f.cheapest_within(l, k).map(|q| q.cost), Some(*cost));
                }
                (Outcome::None(_), None) => none += 1,
                (o, p) => panic!("(l {l}, k {k}): search {o:?}, frontier {p:?}"),
            }
        }
    });
    assert!(found >= 200 && none >= 50, "found {found}, none {none}");
}

// ----- the command line -----

fn sample(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("samples")
        .join(name)
}

/// Greenhouse, from samples/EXPECTED.md (derived by hand): {} (0,1,5); remove-hose (1,1,1);
/// cover-lamps (1,1,2) — dominated by remove-hose; move-pail (1,0,3); remove-hose +
/// cover-lamps (2,1,1) — dominated; remove-hose + move-pail and cover-lamps + move-pail
/// (2,0,0); all three (3,0,0) — dominated.
#[test]
fn cli_json_on_greenhouse() {
    let v = common::gsd_json([
        "frontier".as_ref(),
        sample("greenhouse").as_os_str(),
        "--json".as_ref(),
    ]);
    let want = serde_json::json!([
        {"cost": 0, "lower": 1, "upper": 5, "designs": [[]]},
        {"cost": 1, "lower": 0, "upper": 3, "designs": [["move-pail"]]},
        {"cost": 1, "lower": 1, "upper": 1, "designs": [["remove-hose"]]},
        {"cost": 2, "lower": 0, "upper": 0,
         "designs": [["cover-lamps", "move-pail"], ["move-pail", "remove-hose"]]},
    ]);
    assert_eq!(v["points"], want, "{v}");
    // (2, 0, 0) dominates every design of cost 3, so only the 1 + 3 + 3 designs of cost ≤ 2
    // are checked.
    assert_eq!(v["designs_checked"], 7, "{v}");
    assert_eq!(v["pruned"], true, "{v}");
    // remove-hose + cover-lamps has MnGD 1 at cost 2: remove-hose's (1, 1, 1) dominates it
    // whatever its MxGD. cover-lamps (1, 1, ?) is not skipped: it might have tied (1, 1, 1).
    assert_eq!(v["upper_skipped"], 1, "{v}");
    assert_eq!(v["solvable"], true, "{v}");
}

/// locked-stockroom's human has no plan without the keycard; with the keycard candidates
/// removed, no subset of the rest gives both models a plan.
#[test]
fn no_solvable_design_gives_an_empty_frontier_that_says_so() {
    let path = sample("locked-stockroom").join("pair.toml");
    let mut pair = gsd::pair::load_manifest(&path, &gsd::pair::Disk).expect("sample");
    let keep: Vec<_> = pair
        .modifications
        .iter()
        .filter(|m| !m.name.contains("keycard"))
        .cloned()
        .collect();
    assert!(!keep.is_empty() && keep.len() < pair.modifications.len());
    pair.set_modifications(keep);
    let pair = Arc::new(pair);
    assert!(
        all_points(&pair).is_empty(),
        "brute force: nothing solvable"
    );
    let f = run_frontier(&pair);
    assert!(f.points.is_empty() && !f.solvable);
    assert_eq!(f.designs_checked, 1 << pair.modifications.len());
}

#[test]
fn cli_plot_writes_an_svg() {
    let dir = tempfile::tempdir().expect("tmp");
    let svg = dir.path().join("frontier.svg");
    let out = assert_cmd::Command::cargo_bin("gsd")
        .expect("binary")
        .arg("frontier")
        .arg(sample("greenhouse"))
        .arg("--plot")
        .arg(&svg)
        .output()
        .expect("runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains(&svg.display().to_string()), "{stdout}");
    let text = std::fs::read_to_string(&svg).expect("svg written");
    assert!(text.contains("<svg"), "{text}");
    assert!(text.contains("MnGD") && text.contains("MxGD"), "legend");
    // Nothing but the plot is left in the folder (the temporary file was renamed).
    let files: Vec<_> = std::fs::read_dir(dir.path()).expect("dir").collect();
    assert_eq!(files.len(), 1);
}

#[test]
fn cli_text_lists_points_cheapest_first() {
    let out = assert_cmd::Command::cargo_bin("gsd")
        .expect("binary")
        .arg("frontier")
        .arg(sample("greenhouse"))
        .output()
        .expect("runs");
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    let first = text.find("{}").expect("the empty design");
    let last = text
        .find("{cover-lamps, move-pail}")
        .expect("a cost-2 design");
    assert!(first < last, "{text}");
}

#[test]
fn cli_designs_limit_exits_3_and_names_the_flag() {
    let out = assert_cmd::Command::cargo_bin("gsd")
        .expect("binary")
        .arg("frontier")
        .arg(sample("greenhouse"))
        .args(["--max-designs", "1"])
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(3));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--max-designs"), "{err}");
}

#[test]
fn cli_bad_input_exits_2() {
    let out = assert_cmd::Command::cargo_bin("gsd")
        .expect("binary")
        .arg("frontier")
        .arg(sample("no-such-sample"))
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(2));
}
