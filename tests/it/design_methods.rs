//! The four design methods return the same cheapest cost and the same set of cheapest
//! designs, on every sample and on random small design problems (costs 0–2, every target,
//! several limits including l > 0). A brute force over all subsets, written here from the
//! definition with the engine's bounds, is the reference.

use crate::common;

use common::{load_random, random_pair};
use gsd::design::{self, Method, NoneReason, Outcome, SearchConfig};
use gsd::engine::{Engine, ExplicitEngine, Limits, Status};
use gsd::pair::{Design, Limit};
use std::collections::BTreeSet;
use std::sync::Arc;

/// Cheapest qualifying designs by enumerating all subsets, or why none.
fn brute_force(
    engine: &ExplicitEngine,
    l: Limit,
    k: Limit,
) -> Result<(u64, BTreeSet<Design>), NoneReason> {
    let pair = engine.pair();
    let n = pair.modifications.len() as u32;
    let mut best: Option<(u64, BTreeSet<Design>)> = None;
    let mut solvable = false;
    for mask in 0u32..1 << n {
        let d = Design::new((0..n).filter(|i| mask >> i & 1 == 1).collect());
        let b = engine.bounds(&d).expect("small");
        if b.status != Status::Ok {
            continue;
        }
        solvable = true;
        let (lo, hi) = (b.lower_value().expect("ok"), b.upper_value().expect("ok"));
        if !(l.allows(lo) && k.allows(hi)) {
            continue;
        }
        let c = pair.design_cost(&d);
        match &mut best {
            Some((bc, set)) if *bc == c => {
                set.insert(d);
            }
            Some((bc, _)) if *bc < c => {}
            _ => best = Some((c, BTreeSet::from([d]))),
        }
    }
    best.ok_or(if solvable {
        NoneReason::Bounds
    } else {
        NoneReason::Unsolvable
    })
}

#[test]
fn all_methods_agree_with_brute_force_on_random_design_problems() {
    let limits = [
        (Limit::AtMost(0), Limit::AtMost(0)),
        (Limit::AtMost(0), Limit::Any),
        (Limit::AtMost(1), Limit::AtMost(2)),
        (Limit::Any, Limit::AtMost(1)),
    ];
    let (mut problems, mut found, mut none_bounds, mut none_unsolvable, mut ties) = (0, 0, 0, 0, 0);
    let mut on_diagram = 0;
    let mut seed = 0;
    common::for_random_cases(300, |rng| {
        seed += 1;
        let pair = load_random(&random_pair(rng, None));
        if pair.modifications.is_empty() {
            return;
        }
        let pair = Arc::new(pair);
        let (l, k) = limits[seed as usize % limits.len()];
        let want = brute_force(&ExplicitEngine::new(pair.clone(), Limits::default()), l, k);
        problems += 1;
        match &want {
            Ok((_, set)) => {
                found += 1;
                ties += usize::from(set.len() > 1);
            }
            Err(NoneReason::Bounds) => none_bounds += 1,
            Err(NoneReason::Unsolvable) => none_unsolvable += 1,
        }
        // `main` twice: as configured, and with every upper-bound task first searched within
        // its bound (by default only once its optimal search passes 2,000 states, which these
        // small pairs never reach). For l = 0 both runs take designs from the priced design
        // task, whose plans must come in order of cost and end exactly where no design is
        // left.
        let runs = Method::ALL
            .into_iter()
            .map(|m| (m, SearchConfig::default().bounded_upper_after))
            .chain([(Method::Main, 0), (Method::MainFl, 0)]);
        for (method, bounded_upper_after) in runs {
            // A fresh engine per method: a cache filled by another method would hide how
            // this one searches (auto's searches that stop early are never cached).
            let engine = ExplicitEngine::new(pair.clone(), Limits::default());
            let cfg = SearchConfig {
                max_lower: l,
                max_upper: k,
                method,
                all: true,
                bounded_upper_after,
                ..Default::default()
            };
            let r = match design::search(&engine, &cfg, &mut |_| {}) {
                Ok(r) => r,
                // The diagrams need a STRIPS pair (these may have conditional effects).
                Err(design::SearchError::Compile(m)) if method == Method::Symbolic => {
                    assert!(m.contains("conditional effects"), "seed {seed}: {m}");
                    continue;
                }
                Err(e) => panic!("seed {seed} {}: {e}", method.name()),
            };
            on_diagram += usize::from(method == Method::Symbolic);
            assert_eq!(
                common::outcome_set(&r.outcome),
                want,
                "seed {seed} {} (l {l}, k {k})",
                method.name()
            );
            // The bounds each design is reported with are its own, as the engine computes
            // them for it alone.
            if let Outcome::Found { designs, .. } = &r.outcome {
                for f in designs {
                    let b = engine.bounds(&f.design).expect("small");
                    assert_eq!(
                        (Some(f.lower), Some(f.upper)),
                        (b.lower_value(), b.upper_value()),
                        "seed {seed} {} (l {l}, k {k}): {:?}",
                        method.name(),
                        pair.design_names(&f.design)
                    );
                }
            }
            // Without --all: one design, of the cheapest cost, among the cheapest.
            let one = design::search(&engine, &SearchConfig { all: false, ..cfg }, &mut |_| {})
                .expect("search");
            if let (Outcome::Found { cost, designs }, Ok((c, set))) = (&one.outcome, &want) {
                assert_eq!(
                    (cost, designs.len()),
                    (c, 1),
                    "seed {seed} {}",
                    method.name()
                );
                assert!(
                    set.contains(&designs[0].design),
                    "seed {seed} {}",
                    method.name()
                );
            }
        }
    });
    assert!(problems >= 200, "{problems} design problems");
    println!("{problems} design problems; {on_diagram} answered by --method symbolic");
    // About half the generated pairs have conditional effects, which the diagrams refuse.
    assert!(
        on_diagram * 10 >= problems * 4,
        "symbolic on {on_diagram} of {problems}"
    );
    assert!(
        found >= 40 && ties >= 10 && none_bounds >= 5 && none_unsolvable >= 5,
        "found {found}, ties {ties}, none: bounds {none_bounds}, unsolvable {none_unsolvable}"
    );
}

/// The search stops when its cancellation flag is set, also inside a model's search: a
/// Logistics pair of the paper's set where no design qualifies (every subset is searched,
/// several seconds of work when every reachable state is stored: the targeted search, which
/// answers it in tens of milliseconds, is off, for the engine and for `main`'s closures,
/// which follow it) is cancelled shortly after it starts.
#[test]
#[ignore = "needs ../shared"]
fn a_running_search_stops_when_cancelled() {
    use std::sync::atomic::{AtomicBool, Ordering};
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/paper-benchmarks/Logistics");
    if !dir.is_dir() {
        common::say_skipped(&format!("{} not found", dir.display()));
        return;
    }
    let mut pair = gsd::pair::load_files(gsd::pair::paper_pair_files(&dir, 1, 2), &gsd::pair::Disk)
        .expect("loads");
    let restore = gsd::pair::restore_human_candidates(&pair.grounding);
    pair.set_modifications(restore);
    for method in [Method::Auto, Method::Main] {
        let cancel = Arc::new(AtomicBool::new(false));
        let engine = ExplicitEngine::new(
            Arc::new(pair.clone()),
            Limits {
                cancel: Some(cancel.clone()),
                targeted_after: usize::MAX,
                ..Limits::default()
            },
        );
        let cfg = SearchConfig {
            method,
            cancel: Some(cancel.clone()),
            ..Default::default()
        };
        let setter = {
            let cancel = cancel.clone();
            std::thread::spawn(move || {
                std::thread::sleep(std::time::Duration::from_millis(50));
                cancel.store(true, Ordering::Relaxed);
            })
        };
        let r = design::search(&engine, &cfg, &mut |_| {});
        setter.join().expect("setter");
        assert!(
            matches!(
                r,
                Err(design::SearchError::Engine(
                    gsd::engine::EngineError::Cancelled
                ))
            ),
            "{}: {:?}",
            method.name(),
            r.map(|r| r.outcome)
        );
    }
}
