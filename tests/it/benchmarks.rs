//! The paper's 125 pairs and the IPC problems in `../shared` (skipped, with a printed
//! reason, where that folder is absent).

use crate::common;

use gsd::design::{self, Method, Outcome, SearchConfig};
use gsd::engine::{Engine, ExplicitEngine, Limits, Status};
use gsd::pair::{
    Disk, PAPER_DOMAINS, PairFiles, load_files, paper_pair_files, restore_human_candidates,
};
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn shared() -> Option<PathBuf> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared");
    if p.join("paper-benchmarks").is_dir() {
        Some(p)
    } else {
        common::say_skipped(&format!(
            "{} not found (the shared benchmark folder is not beside this checkout)",
            p.display()
        ));
        None
    }
}

pub fn paper_pairs(shared: &Path) -> Vec<(String, PairFiles)> {
    let mut out = Vec::new();
    for domain in PAPER_DOMAINS {
        let d = shared.join("paper-benchmarks").join(domain);
        for i in 1..=5 {
            for k in 1..=5 {
                out.push((
                    format!("{domain}/prob{i}_copy{k}"),
                    paper_pair_files(&d, i, k),
                ));
            }
        }
    }
    out
}

#[test]
#[ignore = "needs ../shared"]
fn all_125_paper_pairs_get_a_status_and_restoring_everything_closes_the_gap() {
    let Some(shared) = shared() else { return };
    let pairs = paper_pairs(&shared);
    assert_eq!(pairs.len(), 125);
    let mut human_unsolvable = 0;
    let mut with_extra = 0;
    for (name, files) in pairs {
        let mut pair = load_files(files, &Disk).unwrap_or_else(|e| panic!("{name}: {e}"));
        let restore = restore_human_candidates(&pair.grounding);
        assert!(!restore.is_empty(), "{name}: the human lacks some atoms");
        let n = restore.len() as u32;
        let (r, h) = (
            &pair.grounding.models[0].init,
            &pair.grounding.models[1].init,
        );
        // A few human copies also hold an atom the robot's lacks; restoring cannot make
        // those identical.
        let human_extra = h.iter().any(|a| !r.contains(a));
        pair.set_modifications(restore);
        let engine = ExplicitEngine::new(Arc::new(pair), Limits::default());
        let b = engine
            .bounds(&Default::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(
            b.robot_final_states > Some(0),
            "{name}: the robot's IPC problem is solvable"
        );
        if b.status == Status::HumanUnsolvable {
            human_unsolvable += 1;
        }
        // Restoring every atom makes the two models identical: MnGD = 0, and MxGD = 0 iff
        // the goal leaves one final state (the paper fixed the goals so that it does).
        if human_extra {
            with_extra += 1;
            continue;
        }
        let all = gsd::pair::Design::new((0..n).collect());
        let full = engine
            .bounds(&all)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(full.status, Status::Ok, "{name}");
        assert_eq!(full.human_final_states, full.robot_final_states, "{name}");
        assert_eq!(full.lower_value(), Some(0), "{name}");
        assert_eq!(
            full.upper_value() == Some(0),
            full.robot_final_states == Some(1),
            "{name}"
        );
    }
    assert!(
        with_extra < 20,
        "{with_extra} pairs where the human has extra atoms"
    );
    assert!(
        human_unsolvable > 62,
        "most human models have no plan before a design: {human_unsolvable}"
    );
}

#[test]
#[ignore = "needs ../shared"]
fn auto_and_naive_agree_on_the_paper_pairs() {
    let Some(shared) = shared() else { return };
    for (name, files) in paper_pairs(&shared).into_iter().step_by(3) {
        let mut pair = load_files(files, &Disk).unwrap_or_else(|e| panic!("{name}: {e}"));
        let restore = restore_human_candidates(&pair.grounding);
        pair.set_modifications(restore);
        let engine = ExplicitEngine::new(Arc::new(pair), Limits::default());
        let run = |method| {
            let cfg = SearchConfig {
                method,
                all: true,
                ..Default::default()
            };
            design::search(&engine, &cfg, &mut |_| {})
                .unwrap_or_else(|e| panic!("{name}: {e}"))
                .outcome
        };
        let auto = run(Method::Auto);
        assert!(
            matches!(auto, Outcome::Found { .. }),
            "{name}: restoring everything qualifies, so some design does"
        );
        assert_eq!(auto, run(Method::Naive), "{name}");
    }
}

#[test]
#[ignore = "needs ../shared"]
fn ipc_quirks_load_unchanged() {
    let Some(shared) = shared() else { return };
    let ipc = shared.join("ipc");
    // Zenotravel writes `(aircraft?a)`: read as `(aircraft ?a)`, `refuel` must ground.
    let z = ipc.join("zenotravel");
    let files = |d: &Path, p: &str| PairFiles {
        manifest: None,
        robot_domain: d.join("domain.pddl"),
        robot_problem: d.join(p),
        human_domain: None,
        human_problem: d.join(p),
    };
    let pair =
        load_files(files(&z, "p01.pddl"), &Disk).unwrap_or_else(|e| panic!("zenotravel: {e}"));
    let refuels = pair.grounding.models[0]
        .actions
        .iter()
        .filter(|a| a.name.starts_with("(refuel "))
        .count();
    assert!(refuels > 0, "refuel grounds");
    // Logistics declares `(in ?obj ?obj)`: a binary predicate.
    let l = ipc.join("logistics");
    let pair = load_files(files(&l, "probLOGISTICS-4-0.pddl"), &Disk)
        .unwrap_or_else(|e| panic!("logistics: {e}"));
    let p = pair.grounding.universe.predicate("in").expect("in");
    assert_eq!(pair.grounding.universe.arity[p as usize], 2);
    // Every IPC problem parses and grounds.
    for dom in [
        "blocksworld",
        "depot",
        "elevator",
        "logistics",
        "zenotravel",
    ] {
        let d = ipc.join(dom);
        for f in std::fs::read_dir(&d).expect("ipc folder").flatten() {
            let name = f.file_name().to_string_lossy().into_owned();
            if name.ends_with(".pddl") && name != "domain.pddl" {
                load_files(files(&d, &name), &Disk).unwrap_or_else(|e| panic!("{dom}/{name}: {e}"));
            }
        }
    }
}
