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

/// [`compare`] on `cases` random pairs from `make`; fails if the squeeze answers some design
/// of fewer than a quarter of them (a squeeze that never answers would make it vacuous).
fn compare_random(cases: u32, what: &str, mut make: impl FnMut(&mut Rng) -> common::Mem) {
    let (mut seen, mut squeezed) = (0, 0);
    common::for_random_cases(cases, |rng: &mut Rng| {
        let mem = make(rng);
        let pair = common::load_random(&mem);
        squeezed += usize::from(compare(pair, &format!("{:?}", mem.0)) > 0);
        seen += 1;
    });
    println!("{seen} {what}; the squeeze answered some design of {squeezed}");
    assert!(
        squeezed * 4 >= seen,
        "squeezed in only {squeezed} of {seen}"
    );
}

/// One model on both sides, which the squeeze must answer with MnGD 0 and MxGD `upper`
/// without counting final states, where the search of every state counts `finals`.
fn squeezed_by_hand(
    name: &str,
    domain: &str,
    problem: &str,
    upper: usize,
    finals: usize,
) -> (Arc<Pair>, Bounds) {
    let manifest = format!(
        "name = \"{name}\"\n[robot]\ndomain = \"d.pddl\"\nproblem = \"r.pddl\"\n[human]\nproblem = \"h.pddl\"\n"
    );
    let mem = common::mem_pair(
        manifest,
        domain.into(),
        None,
        problem.into(),
        problem.into(),
    );
    let pair = Arc::new(common::load_random(&mem));
    let b = engine(&pair, 0).bounds(&Design::default()).expect("small");
    assert_eq!((b.lower_value(), b.upper_value()), (Some(0), Some(upper)));
    assert_eq!(
        (b.human_final_states, b.robot_final_states),
        (None, None),
        "the squeeze should answer"
    );
    let full = engine(&pair, usize::MAX)
        .bounds(&Design::default())
        .expect("small");
    assert_eq!(full.upper_value(), Some(upper));
    assert_eq!(
        (full.human_final_states, full.robot_final_states),
        (Some(finals), Some(finals))
    );
    (pair, b)
}

#[test]
fn squeezed_bounds_equal_the_bounds_from_every_final_state() {
    compare_random(400, "pairs", |rng| match rng.below(3) {
        0 => common::random_pair(rng, None),
        1 => blocks_pair(rng),
        _ => mover_pair(rng),
    });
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
    let (pair, b) = squeezed_by_hand("free", domain, problem, 2, 3);
    let w = b.upper.expect("witness");
    let names = |v: &[u32]| -> Vec<String> {
        v.iter()
            .map(|&a| pair.grounding.table.name(a).to_string())
            .collect()
    };
    let (hs, rs) = (names(&w.human_only), names(&w.robot_only));
    assert!(hs.len() == 1 && hs[0].starts_with("(robot-at"), "{hs:?}");
    assert!(rs.len() == 1 && rs[0].starts_with("(robot-at"), "{rs:?}");
}

/// One lift over floors, a load counter, passengers: with `all_goal` every passenger has a
/// goal floor, so every final state has the lift empty, which the delete relaxation cannot
/// see and the potential (the load less the passengers aboard never changes) proves.
fn lift_files(
    floors: usize,
    passengers: &[(usize, Option<usize>)],
    lift_at: usize,
) -> (String, String) {
    let domain = "(define (domain lift) (:requirements :strips :typing)\n(:types pass floor count)\n(:predicates (lift-at ?f - floor) (at ?p - pass ?f - floor) (in ?p - pass) (load ?n - count) (next ?n ?m - count))\n(:action move :parameters (?f ?g - floor) :precondition (lift-at ?f) :effect (and (not (lift-at ?f)) (lift-at ?g)))\n(:action board :parameters (?p - pass ?f - floor ?n ?m - count) :precondition (and (at ?p ?f) (lift-at ?f) (load ?n) (next ?n ?m)) :effect (and (not (at ?p ?f)) (in ?p) (not (load ?n)) (load ?m)))\n(:action leave :parameters (?p - pass ?f - floor ?n ?m - count) :precondition (and (in ?p) (lift-at ?f) (load ?m) (next ?n ?m)) :effect (and (at ?p ?f) (not (in ?p)) (not (load ?m)) (load ?n))))\n";
    let fl: Vec<String> = (1..=floors).map(|i| format!("f{i}")).collect();
    let ps: Vec<String> = (1..=passengers.len()).map(|i| format!("p{i}")).collect();
    let counts: Vec<String> = (0..=passengers.len()).map(|i| format!("c{i}")).collect();
    let mut init = vec![format!("(lift-at f{lift_at})"), "(load c0)".to_string()];
    for i in 0..passengers.len() {
        init.push(format!("(next c{i} c{})", i + 1));
    }
    let mut goal = Vec::new();
    for (p, &(from, to)) in ps.iter().zip(passengers) {
        init.push(format!("(at {p} f{from})"));
        if let Some(to) = to {
            goal.push(format!("(at {p} f{to})"));
        }
    }
    let problem = format!(
        "(define (problem p) (:domain lift)\n(:objects {} - pass {} - floor {} - count)\n(:init {})\n(:goal (and {})))\n",
        ps.join(" "),
        fl.join(" "),
        counts.join(" "),
        init.join(" "),
        goal.join(" ")
    );
    (domain.to_string(), problem)
}

/// By hand: both passengers must end on f2, so the lift ends empty, anywhere of three floors;
/// MnGD = 0 and MxGD = 2 (two `lift-at` atoms). The relaxation alone lets the load end at 1
/// or 2 as well (bound 4, which no pair attains), so without the potential the squeeze gives
/// up and every final state is counted.
#[test]
fn a_delivered_lift_is_empty_by_its_counter() {
    let (domain, problem) = lift_files(3, &[(1, Some(2)), (3, Some(2))], 1);
    squeezed_by_hand("lift", &domain, &problem, 2, 3);
}

/// Random lift pairs (some passengers without a goal floor, so loads above 0 stay possible
/// in some final states; human copies with passengers or the lift elsewhere; candidates
/// that move them), compared design by design with the bounds from every final state.
#[test]
fn squeezed_lift_bounds_equal_the_bounds_from_every_final_state() {
    compare_random(120, "lift pairs", |rng| {
        let floors = 2 + rng.below(2);
        let n = 1 + rng.below(3);
        let mut passengers: Vec<(usize, Option<usize>)> = (0..n)
            .map(|_| {
                let to = if rng.chance(75) {
                    Some(1 + rng.below(floors))
                } else {
                    None
                };
                (1 + rng.below(floors), to)
            })
            .collect();
        if passengers.iter().all(|p| p.1.is_none()) {
            passengers[0].1 = Some(1);
        }
        let lift = 1 + rng.below(floors);
        let (domain, r_problem) = lift_files(floors, &passengers, lift);
        let h_problem = if rng.chance(50) {
            r_problem.clone()
        } else {
            let mut moved = passengers.clone();
            let k = rng.below(n);
            moved[k].0 = 1 + rng.below(floors);
            lift_files(floors, &moved, 1 + rng.below(floors)).1
        };
        let mut manifest = String::from(
            "name = \"lift\"\n[robot]\ndomain = \"d.pddl\"\nproblem = \"r.pddl\"\n[human]\nproblem = \"h.pddl\"\n",
        );
        for m in 0..rng.below(3) {
            let f = 1 + rng.below(floors);
            let (add, remove) = if rng.chance(50) {
                (
                    format!("\"(at p1 f{f})\""),
                    format!("\"(at p1 f{})\"", passengers[0].0),
                )
            } else {
                (
                    format!("\"(lift-at f{f})\""),
                    format!("\"(lift-at f{lift})\""),
                )
            };
            let target = ["both", "robot", "human"][rng.below(3)];
            manifest.push_str(&format!(
                "[[modification]]\nname = \"m{m}\"\ncost = 1\nadd = [{add}]\nremove = [{remove}]\ntarget = \"{target}\"\n"
            ));
        }
        common::mem_pair(manifest, domain, None, r_problem, h_problem)
    });
}

/// By hand: shipping needs both products made, and nothing unmakes a product, so every final
/// state has both made (and shipped), with the robot in any of three rooms: MnGD = 0, MxGD = 2.
/// The relaxation alone keeps "not made" possible at the end (`(made p)` is false initially),
/// so each product's atom counts one and the bound is 4; h^2 cannot help (it pairs true
/// atoms, and here the product's atom would have to be false). The landmark test (no plan
/// without `(made p)`, and no action deletes it) brings the bound to 2.
#[test]
fn products_every_plan_makes_stay_made() {
    let domain = "(define (domain factory) (:requirements :strips :typing :negative-preconditions)\n(:types prod loc)\n(:constants p1 p2 - prod l1 - loc)\n(:predicates (made ?p - prod) (shipped) (robot-at ?l - loc))\n(:action go :parameters (?a ?b - loc) :precondition (robot-at ?a) :effect (and (not (robot-at ?a)) (robot-at ?b)))\n(:action make :parameters (?p - prod) :precondition (and (not (made ?p)) (robot-at l1)) :effect (made ?p))\n(:action ship :parameters () :precondition (and (made p1) (made p2)) :effect (shipped)))\n";
    let problem = "(define (problem p) (:domain factory)\n(:objects l2 l3 - loc)\n(:init (robot-at l1))\n(:goal (shipped)))\n";
    squeezed_by_hand("factory", domain, problem, 2, 3);
}
