//! Pairs generated from IPC problems (`gsd::pair::generate`): the same seed gives the same
//! pair, and on small generated pairs the paper's `main` gives `auto`'s answer.

use crate::common;

use gsd::design::{self, Method, SearchConfig};
use gsd::engine::{ExplicitEngine, Limits};
use gsd::ground::Side;
use gsd::pair::Pair;
use gsd::pair::generate::{CANDIDATES, ipc_pair};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// What a pair is, for comparing two: the human's initial state and every candidate.
fn fingerprint(p: &Pair) -> (Vec<String>, Vec<String>) {
    let t = &p.grounding.table;
    let init = p
        .model_init(Side::Human)
        .iter()
        .map(|&a| t.name(a).to_string())
        .collect();
    let mods = p
        .modifications
        .iter()
        .map(|m| format!("{} {} {:?} {:?}", m.name, m.cost, m.add, m.remove))
        .collect();
    (init, mods)
}

#[test]
fn the_same_seed_gives_the_same_pair() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/locked-stockroom");
    let (d, p) = (dir.join("domain.pddl"), dir.join("robot.pddl"));
    let mut seen = BTreeSet::new();
    for seed in 1..=5 {
        let a = ipc_pair(&d, &p, seed, 7).unwrap();
        let b = ipc_pair(&d, &p, seed, 7).unwrap();
        assert_eq!(fingerprint(&a), fingerprint(&b), "seed {seed}");
        assert!(a.modifications.len() <= *CANDIDATES.end());
        // The human's copy differs from the robot's initial state, both ways.
        let (r, h) = (a.model_init(Side::Robot), a.model_init(Side::Human));
        assert!(
            r.iter().any(|x| !h.contains(x)),
            "seed {seed}: nothing lacked"
        );
        assert!(
            h.iter().any(|x| !r.contains(x)),
            "seed {seed}: nothing gained"
        );
        seen.insert(fingerprint(&a));
    }
    assert!(seen.len() > 1, "five seeds gave one pair");
}

fn ipc() -> Option<PathBuf> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/ipc");
    if p.is_dir() {
        Some(p)
    } else {
        common::say_skipped(&format!("{} not found", p.display()));
        None
    }
}

#[test]
#[ignore = "needs ../shared"]
fn main_agrees_with_auto_on_small_generated_ipc_pairs() {
    let Some(ipc) = ipc() else { return };
    // Logistics 4-0 is left out: there `main` does not finish within 10 s in a release
    // build (`gsd bench --ipc-pairs --only probLOGISTICS-4-0`), far too slow for a test.
    for (dom, prob) in [("depot", "p01.pddl"), ("zenotravel", "p01.pddl")] {
        let d = ipc.join(dom);
        for seed in 1..=2 {
            let pair = ipc_pair(
                &d.join("domain.pddl"),
                &d.join(prob),
                seed,
                5 + seed as usize,
            )
            .unwrap();
            let pair = Arc::new(pair);
            let mut got = Vec::new();
            for method in [Method::Auto, Method::Main] {
                let engine = ExplicitEngine::new(pair.clone(), Limits::default());
                let cfg = SearchConfig {
                    method,
                    all: true,
                    ..Default::default()
                };
                let r = design::search(&engine, &cfg, &mut |_| {})
                    .unwrap_or_else(|e| panic!("{dom}/{prob} seed {seed} {}: {e}", method.name()));
                got.push(common::outcome_set(&r.outcome));
            }
            assert_eq!(got[0], got[1], "{dom}/{prob} seed {seed}: auto, then main");
        }
    }
}

/// `vehicle_moves_pair` on the paper's Logistics prob1: the same seed gives the same pair;
/// every candidate moves one object (one `at` atom out, another in) for the robot or for
/// both; and under every design, in both initial states, each object is at exactly one
/// place or in exactly one vehicle (checked over all 2^n designs, from the atoms' names).
#[test]
fn vehicle_moves_keep_one_place_per_object_under_every_design() {
    use gsd::pair::generate::{MOVES, vehicle_moves_pair};
    use gsd::pair::{Design, Target};
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/paper-benchmarks/Logistics");
    if !dir.is_dir() {
        common::say_skipped(&format!("{} not found", dir.display()));
        return;
    }
    let (domain, problem) = (dir.join("dom.pddl"), dir.join("prob1.pddl"));
    for seed in 1..=3 {
        for n in [MOVES.start() - 1, 6, MOVES.end() + 3] {
            let p = vehicle_moves_pair(&domain, &problem, seed, n).expect("pair");
            let again = vehicle_moves_pair(&domain, &problem, seed, n).expect("pair");
            assert_eq!(fingerprint(&p), fingerprint(&again), "seed {seed}");
            assert_eq!(p.modifications.len(), n.clamp(*MOVES.start(), *MOVES.end()));
            let t = &p.grounding.table;
            let init = p.model_init(Side::Robot);
            // Both sides start from the same problem.
            assert_eq!(init, p.model_init(Side::Human));
            for m in &p.modifications {
                assert!(
                    matches!(m.target, Target::Robot | Target::Both),
                    "{}",
                    m.name
                );
                assert_eq!((m.add.len(), m.remove.len()), (1, 1), "{}", m.name);
                let (a, r) = (t.name(m.add[0]), t.name(m.remove[0]));
                assert!(a.starts_with("(at ") && r.starts_with("(at "), "{}", m.name);
                assert!(init.contains(&m.remove[0]) && !init.contains(&m.add[0]));
            }
            // Objects that are somewhere: the first argument of every `at` and `in` atom.
            let objects: BTreeSet<String> = t
                .names
                .iter()
                .filter(|n| n.starts_with("(at ") || n.starts_with("(in "))
                .filter_map(|n| n.split_whitespace().nth(1).map(str::to_string))
                .collect();
            let m = p.modifications.len() as u32;
            for bits in 0..(1u32 << m) {
                let d = Design::new((0..m).filter(|i| bits >> i & 1 == 1).collect());
                for side in [Side::Robot, Side::Human] {
                    let s = p.initial_state(side, &d);
                    for o in &objects {
                        let places = s
                            .iter()
                            .map(|&a| t.name(a))
                            .filter(|n| n.starts_with("(at ") || n.starts_with("(in "))
                            .filter(|n| n.split_whitespace().nth(1) == Some(o.as_str()))
                            .count();
                        assert_eq!(places, 1, "{o} under {:?} ({side:?})", p.design_names(&d));
                    }
                }
            }
        }
    }
}
