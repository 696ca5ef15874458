//! No panic on any input: random and mutated PDDL texts through the reader, the parser and
//! (for pairs that still parse) the grounder.

use gsd::diag::Source;
use gsd::pddl::{parse_domain, parse_problem};
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use std::path::Path;

fn seeds() -> Vec<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples");
    let mut out = Vec::new();
    for dir in std::fs::read_dir(&root).expect("samples").flatten() {
        for f in std::fs::read_dir(dir.path())
            .into_iter()
            .flatten()
            .flatten()
        {
            if f.path().extension().is_some_and(|e| e == "pddl") {
                out.push(std::fs::read_to_string(f.path()).expect("read"));
            }
        }
    }
    assert!(out.len() >= 10, "sample PDDL files as seeds");
    out
}

#[derive(Debug, Clone)]
enum Mutation {
    Delete(usize, usize),
    Insert(usize, String),
    Duplicate(usize, usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let token = prop_oneof![
        Just("(".to_string()),
        Just(")".to_string()),
        Just("?".to_string()),
        Just(" - ".to_string()),
        Just("(not ".to_string()),
        Just("(either a b)".to_string()),
        Just("(forall (?z) (and))".to_string()),
        Just("(exists (?q - obj) (p ?q))".to_string()),
        Just(":durative-actions".to_string()),
        Just("(= ?x ?y)".to_string()),
        Just("(increase (total-cost) -3)".to_string()),
        Just("é".to_string()),
        Just(";".to_string()),
        "[a-z?():; \\-\n]{0,8}",
    ];
    prop_oneof![
        (any::<usize>(), 1usize..20).prop_map(|(a, n)| Mutation::Delete(a, n)),
        (any::<usize>(), token).prop_map(|(a, t)| Mutation::Insert(a, t)),
        (any::<usize>(), 1usize..40).prop_map(|(a, n)| Mutation::Duplicate(a, n)),
    ]
}

fn apply(text: &str, muts: &[Mutation]) -> String {
    let mut s: Vec<char> = text.chars().collect();
    for m in muts {
        let len = s.len().max(1);
        match m {
            Mutation::Delete(a, n) => {
                let a = a % len;
                let b = (a + n).min(s.len());
                if a < b {
                    s.drain(a..b);
                }
            }
            Mutation::Insert(a, t) => {
                let a = a % (s.len() + 1);
                s.splice(a..a, t.chars());
            }
            Mutation::Duplicate(a, n) => {
                let a = a % len;
                let b = (a + n).min(s.len());
                let part: Vec<char> = s.get(a..b).map(<[char]>::to_vec).unwrap_or_default();
                s.splice(a..a, part);
            }
        }
    }
    s.into_iter().collect()
}

fn parse_everything(text: &str) {
    let src = Source::new("fuzz.pddl", text);
    let d = parse_domain(&src);
    let p = parse_problem(&src);
    for e in d.as_ref().err().into_iter().chain(p.as_ref().err()) {
        // Rendering must not panic either (spans at odd places, multi-byte characters).
        let _ = e.render(false);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 90_000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_samples_never_panic(seed in 0usize..1000, muts in proptest::collection::vec(mutation(), 1..6)) {
        let seeds = SEEDS.with(|s| s.clone());
        let text = apply(&seeds[seed % seeds.len()], &muts);
        parse_everything(&text);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 10_000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn random_text_never_panics(text in "[ -~\n\t()?:;é]{0,200}") {
        parse_everything(&text);
    }
}

thread_local! {
    static SEEDS: Vec<String> = seeds();
}

/// Mutated domain and problem of one sample loaded as a pair: parse errors or a grounded
/// pair, never a panic.
#[test]
fn mutated_pairs_ground_or_fail_cleanly() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/greenhouse");
    let domain = std::fs::read_to_string(root.join("domain.pddl")).expect("domain");
    let problem = std::fs::read_to_string(root.join("robot.pddl")).expect("problem");
    let dir = tempfile::tempdir().expect("temp");
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let strat = (
        proptest::collection::vec(mutation(), 0..3),
        proptest::collection::vec(mutation(), 0..3),
    );
    let mut grounded = 0;
    for _ in 0..1500 {
        let (dm, pm) = strat.new_tree(&mut runner).expect("strategy").current();
        std::fs::write(dir.path().join("d.pddl"), apply(&domain, &dm)).expect("write");
        std::fs::write(dir.path().join("p.pddl"), apply(&problem, &pm)).expect("write");
        let files = gsd::pair::PairFiles {
            manifest: None,
            robot_domain: dir.path().join("d.pddl"),
            robot_problem: dir.path().join("p.pddl"),
            human_domain: None,
            human_problem: dir.path().join("p.pddl"),
        };
        if let Ok(pair) = gsd::pair::load_files(files, &gsd::pair::Disk) {
            grounded += 1;
            let engine = gsd::engine::ExplicitEngine::new(
                std::sync::Arc::new(pair),
                gsd::engine::Limits {
                    max_states: 10_000,
                    ..Default::default()
                },
            );
            let _ = gsd::engine::Engine::bounds(&engine, &gsd::pair::Design::empty());
        }
    }
    assert!(
        grounded > 100,
        "only {grounded} mutated pairs still parsed: the mutations are too destructive to test grounding"
    );
}
