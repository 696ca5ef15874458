//! Squeezed bounds (docs/concepts.md §13) against the bounds from every final state: where the
//! squeeze answers, the same MnGD and MxGD, witnesses that are final states at that distance,
//! and plans that reach them with as few actions as breadth-first search needs. On random
//! pairs (their goals leave atoms free, the models and initial states differ) and on random
//! Blocksworld and mover pairs, every design.

use crate::common::{self, Rng};
use crate::targeted::{blocks_pair, mover_pair};
use gsd::engine::{Bounds, Engine, ExplicitEngine, Limits, Witness};
use gsd::ground::Side;
use gsd::pair::{Design, Pair};
use std::collections::{BTreeSet, HashMap};
use std::sync::Arc;

fn engine(pair: &Arc<Pair>, squeeze_after: usize) -> ExplicitEngine {
    ExplicitEngine::new(
        pair.clone(),
        Limits {
            squeeze_after,
            // Every final state stored, so that the reference's plans are breadth-first.
            targeted_after: usize::MAX,
            ..Limits::default()
        },
    )
}

/// The witness's plan, replayed with the naive semantics from the design's initial state,
/// ends in the witness's state.
fn replays(pair: &Pair, side: Side, d: &Design, w: &Witness, what: &str) {
    let model = pair.grounding.model(side);
    let (plan, want) = match side {
        Side::Human => (&w.human_plan, &w.human_state),
        Side::Robot => (&w.robot_plan, &w.robot_state),
    };
    let by_name: HashMap<&str, usize> = model
        .actions
        .iter()
        .enumerate()
        .map(|(i, a)| (a.name.as_str(), i))
        .collect();
    let mut s: BTreeSet<u32> = pair.initial_state(side, d).into_iter().collect();
    for name in plan {
        let a = &model.actions[by_name[name.as_str()]];
        s = common::naive_successor(a, &s).unwrap_or_else(|| panic!("{what}: {name} blocked"));
    }
    let end: Vec<u32> = s
        .into_iter()
        .filter(|&x| !pair.grounding.table.hidden[x as usize])
        .collect();
    assert_eq!(&end, want, "{what}: {side:?} plan's end");
}

/// Every design of `pair`: returns how many the squeeze answered.
fn compare(pair: Pair, what: &str) -> usize {
    let pair = Arc::new(pair);
    let full = engine(&pair, usize::MAX);
    let squeezing = engine(&pair, 0);
    let n = pair.modifications.len() as u32;
    let mut squeezed = 0;
    for m in 0..1u32 << n {
        let d = Design::new((0..n).filter(|i| m >> i & 1 == 1).collect());
        let want = full.bounds(&d).expect("small");
        let got = squeezing.bounds(&d).expect("small");
        let what = format!("{what}, design {d:?}");
        let values = |b: &Bounds| (b.status, b.lower_value(), b.upper_value());
        assert_eq!(values(&got), values(&want), "{what}");
        if got.human_final_states.is_some() {
            assert_eq!(got, want, "{what}: not squeezed, so the same answer");
            continue;
        }
        squeezed += 1;
        for w in got.lower.iter().chain(&got.upper) {
            let (hs, rs): (BTreeSet<u32>, BTreeSet<u32>) = (
                w.human_state.iter().copied().collect(),
                w.robot_state.iter().copied().collect(),
            );
            assert_eq!(hs.symmetric_difference(&rs).count(), w.value, "{what}");
            for (side, state, plan) in [
                (Side::Human, &w.human_state, &w.human_plan),
                (Side::Robot, &w.robot_state, &w.robot_plan),
            ] {
                let finals = full.final_states(side, &d).expect("small");
                let i = (0..finals.len())
                    .find(|&i| &finals.atoms(i) == state)
                    .unwrap_or_else(|| panic!("{what}: {side:?} witness is no final state"));
                let shortest = finals.plan(i).expect("small").len();
                assert_eq!(plan.len(), shortest, "{what}: {side:?} plan not shortest");
                replays(&pair, side, &d, w, &what);
            }
        }
    }
    squeezed
}

#[test]
fn squeezed_bounds_equal_the_bounds_from_every_final_state() {
    let (mut cases, mut squeezed) = (0, 0);
    common::for_random_cases(400, |rng: &mut Rng| {
        let mem = match rng.below(3) {
            0 => common::random_pair(rng, None),
            1 => blocks_pair(rng),
            _ => mover_pair(rng),
        };
        let pair = common::load_random(&mem);
        squeezed += usize::from(compare(pair, &format!("{:?}", mem.0)) > 0);
        cases += 1;
    });
    println!("{cases} pairs; the squeeze answered some design of {squeezed}");
    // A squeeze that never answers would make this test vacuous.
    assert!(
        squeezed * 4 >= cases,
        "squeezed in only {squeezed} of {cases}"
    );
}

/// A robot in three rooms must leave two boxes in the second; where the robot ends is free.
/// By hand: the final states are the robot in each room (both boxes down, the hand free), so
/// MnGD = 0 and MxGD = 2 (`(robot-at l1)` against `(robot-at l3)`, say), and the squeeze
/// proves both without counting final states. (Two boxes, not one: the hand's group
/// `{handfree, held o1, held o2}` comes from the family `held ?o`, and with one box that
/// family is a single atom, which the invariant synthesis does not start from.)
#[test]
fn a_free_robot_is_two_atoms_apart() {
    let domain = "(define (domain mover) (:requirements :strips :typing)\n(:types obj loc)\n(:predicates (at ?o - obj ?l - loc) (held ?o - obj) (handfree) (robot-at ?l - loc))\n(:action go :parameters (?a ?b - loc) :precondition (robot-at ?a) :effect (and (not (robot-at ?a)) (robot-at ?b)))\n(:action pick :parameters (?o - obj ?l - loc) :precondition (and (at ?o ?l) (robot-at ?l) (handfree)) :effect (and (not (at ?o ?l)) (held ?o) (not (handfree))))\n(:action drop :parameters (?o - obj ?l - loc) :precondition (and (held ?o) (robot-at ?l)) :effect (and (at ?o ?l) (not (held ?o)) (handfree))))\n";
    let problem = "(define (problem p) (:domain mover)\n(:objects o1 o2 - obj l1 l2 l3 - loc)\n(:init (robot-at l1) (handfree) (at o1 l1) (at o2 l3))\n(:goal (and (at o1 l2) (at o2 l2))))\n";
    let manifest = "name = \"free\"\n[robot]\ndomain = \"d.pddl\"\nproblem = \"r.pddl\"\n[human]\nproblem = \"h.pddl\"\n";
    let mem = common::mem_pair(
        manifest.into(),
        domain.into(),
        None,
        problem.into(),
        problem.into(),
    );
    let pair = Arc::new(common::load_random(&mem));
    let b = engine(&pair, 0).bounds(&Design::default()).expect("small");
    assert_eq!((b.lower_value(), b.upper_value()), (Some(0), Some(2)));
    assert_eq!((b.human_final_states, b.robot_final_states), (None, None));
    let w = b.upper.expect("witness");
    let names = |v: &[u32]| -> Vec<String> {
        v.iter()
            .map(|&a| pair.grounding.table.name(a).to_string())
            .collect()
    };
    let (hs, rs) = (names(&w.human_only), names(&w.robot_only));
    assert!(hs.len() == 1 && hs[0].starts_with("(robot-at"), "{hs:?}");
    assert!(rs.len() == 1 && rs[0].starts_with("(robot-at"), "{rs:?}");
    let full = engine(&pair, usize::MAX)
        .bounds(&Design::default())
        .expect("small");
    assert_eq!(
        (full.human_final_states, full.robot_final_states),
        (Some(3), Some(3))
    );
}
