//! Bounds over plan subsets (SPEC §6: optimal plans only, plans up to a cost, plans up to the
//! optimum plus a slack) against a naive computation written here: Dijkstra over sets of
//! atom ids with the ground actions' own semantics, then the min and max over all pairs.

use crate::common;

use common::{Mem, Rng, Shape, load_random, naive_costed_finals};
use gsd::engine::{Engine, ExplicitEngine, Limits, PlanSet};
use gsd::ground::{AtomId, Side};
use gsd::pair::Design;
use std::collections::{BTreeSet, HashMap};
use std::path::PathBuf;
use std::sync::Arc;

type State = BTreeSet<AtomId>;

/// A random pair whose actions cost 0–3 (the shape of `common::random_pair`, with costs).
fn random_costed_pair(rng: &mut Rng) -> Mem {
    let shape = Shape {
        nullary: 2 + rng.below(3),
        unary: rng.below(2),
    };
    let action = |rng: &mut Rng, name: &str| {
        let cost = rng.below(4);
        shape.action(rng, name).replacen(
            ":effect (and ",
            &format!(":effect (and (increase (total-cost) {cost}) "),
            1,
        )
    };
    let robot: Vec<String> = (0..2 + rng.below(4))
        .map(|i| action(rng, &format!("a{i}")))
        .collect();
    let human: Vec<String> = robot
        .iter()
        .enumerate()
        .map(|(i, a)| {
            if rng.chance(25) {
                action(rng, &format!("a{i}"))
            } else {
                a.clone()
            }
        })
        .collect();
    let atoms = shape.ground_atoms();
    let (r_init, h_init) = common::random_inits(rng, &atoms);
    let goal: Vec<String> = (0..1 + rng.below(2))
        .map(|_| atoms[rng.below(atoms.len())].clone())
        .collect();
    let problem = |init: &[String]| {
        format!(
            "(define (problem rnd-p) (:domain rnd) (:objects o1 o2)\n  (:init (= (total-cost) 0) {})\n  (:goal (and {}))\n  (:metric minimize (total-cost)))\n",
            init.join(" "),
            goal.join(" ")
        )
    };
    let dir = PathBuf::from("/mem/random");
    let mut files = HashMap::new();
    files.insert(
        dir.join("pair.toml"),
        "name = \"costed\"\n[robot]\ndomain = \"d.pddl\"\nproblem = \"r.pddl\"\n[human]\ndomain = \"hd.pddl\"\nproblem = \"h.pddl\"\n".to_string(),
    );
    files.insert(dir.join("d.pddl"), shape.domain(&robot, true));
    files.insert(dir.join("hd.pddl"), shape.domain(&human, true));
    files.insert(dir.join("r.pddl"), problem(&r_init));
    files.insert(dir.join("h.pddl"), problem(&h_init));
    Mem(files)
}

fn keep(finals: &[(State, u64)], plans: PlanSet) -> Vec<State> {
    let optimum = finals.iter().map(|f| f.1).min();
    finals
        .iter()
        .filter(|(_, g)| match (plans, optimum) {
            (PlanSet::All, _) => true,
            (PlanSet::Optimal, Some(o)) => *g == o,
            (PlanSet::CostAtMost(c), _) => *g <= c,
            (PlanSet::Slack(k), Some(o)) => *g <= o + k,
            _ => false,
        })
        .map(|f| f.0.clone())
        .collect()
}

fn naive_bounds(h: &[State], r: &[State]) -> Option<(usize, usize)> {
    let d = |s: &State, t: &State| s.symmetric_difference(t).count();
    let all = h.iter().flat_map(|s| r.iter().map(move |t| d(s, t)));
    Some((all.clone().min()?, all.max()?))
}

#[test]
fn bounds_over_plan_subsets_equal_a_naive_dijkstra() {
    let sets = [
        PlanSet::All,
        PlanSet::Optimal,
        PlanSet::CostAtMost(0),
        PlanSet::CostAtMost(2),
        PlanSet::CostAtMost(4),
        PlanSet::Slack(1),
        PlanSet::Slack(3),
    ];
    let (mut compared, mut narrower, mut costed) = (0, 0, 0);
    let mut seed = 0;
    common::for_random_cases(300, |rng| {
        seed += 1;
        let pair = Arc::new(load_random(&random_costed_pair(rng)));
        let finals = [Side::Human, Side::Robot].map(|side| {
            let model = pair.grounding.model(side);
            naive_costed_finals(model, &pair.initial_state(side, &Design::empty()))
        });
        costed += usize::from(finals.iter().flatten().any(|f| f.1 > 1));
        let all = naive_bounds(
            &keep(&finals[0], PlanSet::All),
            &keep(&finals[1], PlanSet::All),
        );
        for plans in sets {
            let want = naive_bounds(&keep(&finals[0], plans), &keep(&finals[1], plans));
            let engine = ExplicitEngine::new(
                pair.clone(),
                Limits {
                    plans,
                    ..Limits::default()
                },
            );
            let b = engine.bounds(&Design::empty()).expect("engine");
            let got = b.lower_value().zip(b.upper_value());
            assert_eq!(got, want, "seed {seed}, plans {}", plans.name());
            assert_eq!(
                (b.human_final_states, b.robot_final_states),
                (
                    Some(keep(&finals[0], plans).len()),
                    Some(keep(&finals[1], plans).len())
                ),
                "seed {seed}, plans {}",
                plans.name()
            );
            compared += 1;
            narrower += usize::from(want.is_some() && want != all);
        }
    });
    eprintln!("{compared} comparisons, {narrower} narrower than all plans, {costed} costed pairs");
    // The generator must produce plan subsets that change the answer, or this proves little.
    assert!(compared >= 2000, "{compared} comparisons");
    assert!(
        narrower >= 50,
        "only {narrower} cases where a subset changes the bounds"
    );
    assert!(
        costed >= 100,
        "only {costed} pairs with a plan costing more than 1"
    );
}

/// The design search over plan subsets: `auto` (decomposed, cached) and `naive` (both bounds
/// of every subset by cost) give the same cheapest designs; the paper's compilations refuse.
#[test]
fn design_methods_agree_over_plan_subsets() {
    use gsd::design::{self, Method, SearchError};
    let mut found = 0;
    let mut seed = 0;
    common::for_random_cases(120, |rng| {
        seed += 1;
        let pair = Arc::new(load_random(&random_costed_pair(rng)));
        for plans in [PlanSet::Optimal, PlanSet::Slack(1), PlanSet::CostAtMost(3)] {
            let limits = Limits {
                plans,
                ..Limits::default()
            };
            let run = |method| common::cheapest_within_one(&pair, &limits, method);
            let auto = run(Method::Auto).expect("auto");
            assert_eq!(Ok(&auto), run(Method::Naive).as_ref(), "seed {seed}");
            found += usize::from(matches!(auto, design::Outcome::Found { .. }));
            assert!(matches!(run(Method::Main), Err(SearchError::Compile(_))));
        }
    });
    assert!(found >= 50, "only {found} searches found a design");
}

/// The greenhouse by hand (samples/greenhouse/domain.pddl): the robot's plans are spray
/// (cost 1), fetch-pail then pour or spray (cost 3), and the human's only plan is pour
/// (cost 1). Over optimal plans: the robot's spray state against the human's pour state,
/// 5 atoms apart. With a slack of 2 every robot plan is back: the all-plans bounds 1 and 5.
#[test]
fn cli_plan_subsets_on_the_greenhouse() {
    let greenhouse = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/greenhouse");
    let g = greenhouse.to_string_lossy().to_string();
    let bounds = |plans: &str| common::gsd_json(["bounds", "--json", "--plans", plans, g.as_str()]);
    let optimal = bounds("optimal");
    assert_eq!(
        (&optimal["lower"], &optimal["upper"]),
        (&5.into(), &5.into())
    );
    assert_eq!(optimal["robot_final_states"], 1);
    assert_eq!(optimal["plans"], "optimal");
    assert_eq!(
        optimal["lower_witness"]["robot_plan"][0],
        "(spray garden-hose seedlings)"
    );
    let slack = bounds("slack:2");
    assert_eq!((&slack["lower"], &slack["upper"]), (&1.into(), &5.into()));
    assert_eq!(slack["robot_final_states"], 3);
    assert_eq!(bounds("cost:0")["status"], "both-unsolvable");

    for args in [
        vec!["bounds", "--plans", "cheap"],
        vec!["design", "--plans", "optimal", "--method", "main"],
    ] {
        assert_cmd::Command::cargo_bin("gsd")
            .expect("binary")
            .args(&args)
            .arg(&greenhouse)
            .assert()
            .code(2);
    }
}
