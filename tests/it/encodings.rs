//! The finite-domain encoding against the per-atom reference (SPEC §8): same bounds,
//! witnesses (states and plans), final-state and stored-state counts, and cheapest designs, on
//! random pairs built to have mutex groups and candidates that break them, and on the samples.

use crate::common::{self, Mem, Rng};
use gsd::design::{self, SearchConfig, frontier};
use gsd::engine::{Encoding, Engine, ExplicitEngine, Limits, Reachability};
use gsd::ground::Side;
use gsd::ground::mutex::MutexGroups;
use gsd::pair::{Design, Pair};
use std::collections::HashMap;
use std::sync::Arc;

/// A robot that walks between locations, picks up and drops objects (one at a time), and may
/// push an object along (moving itself when `(p0)` holds, a conditional effect); groups:
/// each object's place (`at`/`held`), the robot's place, the hand. Variants break them: a
/// `spawn` action that adds an `at` without deleting, a human `pick` that ignores the hand.
/// Candidates add a second place, remove the only one, fill or free the hand.
fn mover_pair(rng: &mut Rng) -> Mem {
    mover_pair_with(rng, 1..=4, false)
}

/// [`mover_pair`] with `candidates` modifications, and without conditional effects when
/// `strips` (so that the symbolic engine covers both models).
fn mover_pair_with(
    rng: &mut Rng,
    candidates: std::ops::RangeInclusive<usize>,
    strips: bool,
) -> Mem {
    let objs: Vec<String> = (1..=1 + rng.below(2)).map(|i| format!("o{i}")).collect();
    let locs: Vec<String> = (1..=2 + rng.below(2)).map(|i| format!("l{i}")).collect();
    let pick = |hand: bool| {
        format!(
            "(:action pick :parameters (?o - obj ?l - loc) :precondition (and (at ?o ?l) (robot-at ?l){}) :effect (and (not (at ?o ?l)) (held ?o) (not (handfree))))",
            if hand { " (handfree)" } else { "" }
        )
    };
    let mut robot = vec![
        "(:action go :parameters (?a ?b - loc) :precondition (robot-at ?a) :effect (and (not (robot-at ?a)) (robot-at ?b)))".to_string(),
        pick(true),
        "(:action drop :parameters (?o - obj ?l - loc) :precondition (and (held ?o) (robot-at ?l)) :effect (and (at ?o ?l) (not (held ?o)) (handfree)))".to_string(),
    ];
    if !strips && rng.chance(50) {
        robot.push(format!(
            "(:action push :parameters (?o - obj ?a ?b - loc) :precondition (and (at ?o ?a) (robot-at ?a){}) :effect (and (not (at ?o ?a)) (at ?o ?b) (when (p0) (and (not (robot-at ?a)) (robot-at ?b)))))",
            if rng.chance(50) { " (not (at ?o ?b))" } else { "" }
        ));
    }
    if rng.chance(40) {
        robot.push("(:action flip :parameters () :precondition (not (p0)) :effect (p0))".into());
    }
    if rng.chance(15) {
        robot.push(
            "(:action spawn :parameters (?o - obj ?l - loc) :precondition (p1) :effect (at ?o ?l))"
                .into(),
        );
    }
    let human: Option<Vec<String>> = rng.chance(50).then(|| {
        let mut h = robot.clone();
        match rng.below(3) {
            0 => h[1] = pick(false),
            1 => {
                h.remove(2);
            }
            _ => h.push(
                "(:action unflip :parameters () :precondition (p0) :effect (not (p0)))".into(),
            ),
        }
        h
    });
    let domain = |acts: &[String]| {
        format!(
            "(define (domain mover) (:requirements :strips :typing :negative-preconditions :conditional-effects)\n(:types obj loc)\n(:predicates (at ?o - obj ?l - loc) (held ?o - obj) (handfree) (robot-at ?l - loc) (p0) (p1))\n{})\n",
            acts.join("\n")
        )
    };
    let pick_one = |rng: &mut Rng, v: &[String]| v[rng.below(v.len())].clone();
    let init = |rng: &mut Rng| {
        let mut s = vec![format!("(robot-at {})", pick_one(rng, &locs))];
        if rng.chance(10) {
            s.push(format!("(robot-at {})", pick_one(rng, &locs)));
        }
        let mut hand = true;
        for o in &objs {
            if hand && rng.chance(20) {
                s.push(format!("(held {o})"));
                hand = false;
            } else {
                s.push(format!("(at {o} {})", pick_one(rng, &locs)));
            }
        }
        if hand {
            s.push("(handfree)".into());
        }
        if rng.chance(30) {
            s.push("(p0)".into());
        }
        if rng.chance(30) {
            s.push("(p1)".into());
        }
        s.sort();
        s.dedup();
        s
    };
    let r_init = init(rng);
    let h_init = if rng.chance(40) {
        r_init.clone()
    } else {
        init(rng)
    };
    let goal_atoms: Vec<String> = (0..1 + rng.below(2))
        .map(|_| match rng.below(4) {
            0 => format!("(robot-at {})", pick_one(rng, &locs)),
            1 => format!("(held {})", pick_one(rng, &objs)),
            2 => "(not (handfree))".to_string(),
            _ => format!("(at {} {})", pick_one(rng, &objs), pick_one(rng, &locs)),
        })
        .collect();
    let goal = format!("(and {})", goal_atoms.join(" "));
    let mut manifest = String::from(
        "name = \"mover\"\n[robot]\ndomain = \"d.pddl\"\nproblem = \"r.pddl\"\n[human]\nproblem = \"h.pddl\"\n",
    );
    if human.is_some() {
        manifest.push_str("domain = \"hd.pddl\"\n");
    }
    let span = candidates.end() - candidates.start() + 1;
    for m in 0..candidates.start() + rng.below(span) {
        let o = pick_one(rng, &objs);
        let l = pick_one(rng, &locs);
        let (add, remove) = match rng.below(7) {
            // (p1) is static: only `spawn` reads it, no action changes it.
            6 if rng.chance(50) => ("\"(p1)\"".to_string(), String::new()),
            6 => (String::new(), "\"(p1)\"".to_string()),
            0 => (format!("\"(at {o} {l})\""), String::new()),
            1 => (String::new(), format!("\"(at {o} {l})\"")),
            2 => (format!("\"(robot-at {l})\""), String::new()),
            3 => (String::new(), format!("\"(robot-at {l})\"")),
            4 => (format!("\"(held {o})\""), String::new()),
            _ => (String::new(), "\"(handfree)\"".to_string()),
        };
        let target = ["both", "robot", "human"][rng.below(3)];
        let cost = [0, 1, 1, 2][rng.below(4)];
        manifest.push_str(&format!(
            "[[modification]]\nname = \"m{m}\"\ncost = {cost}\nadd = [{add}]\nremove = [{remove}]\ntarget = \"{target}\"\n"
        ));
    }
    let problem = |init: &[String]| {
        format!(
            "(define (problem p) (:domain mover)\n(:objects {} - obj {} - loc)\n(:init {})\n(:goal {goal}))\n",
            objs.join(" "),
            locs.join(" "),
            init.join(" ")
        )
    };
    common::mem_pair(
        manifest,
        domain(&robot),
        human.as_deref().map(&domain),
        problem(&r_init),
        problem(&h_init),
    )
}

fn engine(pair: &Arc<Pair>, encoding: Encoding) -> ExplicitEngine {
    ExplicitEngine::new(
        pair.clone(),
        Limits {
            encoding,
            ..Limits::default()
        },
    )
}

fn symbolic_engine(pair: &Arc<Pair>) -> ExplicitEngine {
    ExplicitEngine::new(
        pair.clone(),
        Limits {
            reachability: Reachability::Symbolic,
            ..Limits::default()
        },
    )
}

/// The automatic choice, made to turn symbolic past 3 states (these pairs have a few dozen)
/// so that both of its branches run, with no time limit on the fixpoint (which would make
/// the choice depend on the machine's speed).
fn auto_engine(pair: &Arc<Pair>) -> ExplicitEngine {
    ExplicitEngine::new(
        pair.clone(),
        Limits {
            reachability: Reachability::Auto,
            auto_probe_states: 3,
            auto_joint_probes: 0,
            ..Limits::default()
        },
    )
}

/// The symbolic search against the per-atom reference for one design: the same bounds,
/// final-state and stored-state counts, the same final states, and a plan to each of the
/// same length (both are shortest; ties may be broken differently, and so the witnesses).
/// Returns how many of the two models' searches were symbolic.
fn compare_symbolic(
    atoms: &ExplicitEngine,
    symbolic: &ExplicitEngine,
    d: &Design,
    what: &str,
) -> usize {
    let want = atoms.bounds(d).expect("small");
    let got = symbolic.bounds(d).expect("small");
    let key = |b: &gsd::engine::Bounds| {
        (
            b.status,
            b.lower_value(),
            b.upper_value(),
            b.human_final_states,
            b.robot_final_states,
            b.human_states,
            b.robot_states,
        )
    };
    assert_eq!(key(&got), key(&want), "{what}, design {d:?}: symbolic");
    let mut searched = 0;
    for side in Side::BOTH {
        let (a, s) = (
            atoms.final_states(side, d).expect("small"),
            symbolic.final_states(side, d).expect("small"),
        );
        searched += usize::from(s.symbolic());
        let index: HashMap<Vec<u32>, usize> = (0..a.len()).map(|i| (a.atoms(i), i)).collect();
        for i in 0..s.len() {
            let j = *index.get(&s.atoms(i)).unwrap_or_else(|| {
                panic!("{what}, design {d:?}: symbolic final state {i} not explicit's")
            });
            assert_eq!(
                s.plan(i).expect("small").len(),
                a.plan(j).expect("small").len(),
                "{what}, design {d:?}, {side:?}: plan length to final state {i}"
            );
        }
    }
    searched
}

/// Every subset of the candidates.
fn all_designs(pair: &Pair) -> Vec<Design> {
    let n = pair.modifications.len() as u32;
    (0..1u32 << n)
        .map(|m| Design::new((0..n).filter(|i| m >> i & 1 == 1).collect()))
        .collect()
}

/// What the three encodings must agree on, for every design of `pair`: the whole of
/// `bounds` (values, witness states and plans, final-state and stored-state counts) and the
/// cheapest designs; and the symbolic engine as [`compare_symbolic`] says.
/// What [`compare`] saw on one pair.
struct Counts {
    /// Designs whose search packed at least one group.
    used: usize,
    /// Designs whose initial state breaks a group that holds from the model's own.
    broken: usize,
    /// Model searches the symbolic engine ran.
    symbolic: usize,
    /// Sides answered from the joint fixpoint over every design.
    joint: usize,
    /// Whether some design leaves the two initial states with different static atoms.
    static_differ: bool,
}

fn compare(pair: Pair, what: &str) -> Counts {
    let pair = Arc::new(pair);
    let atoms = engine(&pair, Encoding::Atoms);
    let packed = engine(&pair, Encoding::Packed);
    let fdr = engine(&pair, Encoding::FiniteDomain);
    let symbolic = symbolic_engine(&pair);
    let auto = auto_engine(&pair);
    let g = &pair.grounding;
    let groups = MutexGroups::find(&g.table, &g.models);
    let (mut used, mut broken, mut sym) = (0, 0, 0);
    let mut static_differ = false;
    for d in all_designs(&pair) {
        let want = atoms.bounds(&d).expect("small");
        let statics = |side| -> Vec<u32> {
            pair.initial_state(side, &d)
                .into_iter()
                .filter(|&a| g.table.is_static[a as usize])
                .collect()
        };
        static_differ |= statics(Side::Human) != statics(Side::Robot);
        assert_eq!(
            packed.bounds(&d).expect("small"),
            want,
            "{what}, design {d:?}"
        );
        assert_eq!(fdr.bounds(&d).expect("small"), want, "{what}, design {d:?}");
        sym += compare_symbolic(&atoms, &symbolic, &d, what);
        compare_symbolic(&atoms, &auto, &d, &format!("{what} (auto)"));
        for side in Side::BOTH {
            let init = pair.initial_state(side, &d);
            used += usize::from(!groups.partition(&init).is_empty());
            let own = pair.model_init(side);
            broken += usize::from(groups.groups.iter().any(|gr| {
                let count = |s: &[u32]| gr.iter().filter(|a| s.binary_search(a).is_ok()).count();
                count(own) <= 1 && count(&init) >= 2
            }));
        }
    }
    let cfg = SearchConfig::default();
    let want = design::search(&atoms, &cfg, &mut |_| {}).map(|r| r.outcome);
    let got = design::search(&packed, &cfg, &mut |_| {}).map(|r| r.outcome);
    assert_eq!(got, want, "{what}: cheapest designs");
    let got = design::search(&symbolic, &cfg, &mut |_| {}).map(|r| r.outcome);
    assert_eq!(got, want, "{what}: cheapest designs, symbolic");
    let got = design::search(&auto_engine(&pair), &cfg, &mut |_| {}).map(|r| r.outcome);
    assert_eq!(got, want, "{what}: cheapest designs, auto");
    let on_diagram = SearchConfig {
        method: design::Method::Symbolic,
        ..SearchConfig::default()
    };
    match design::search(&atoms, &on_diagram, &mut |_| {}) {
        Ok(r) => assert_eq!(
            Ok(r.outcome),
            want,
            "{what}: cheapest designs, --method symbolic"
        ),
        Err(design::SearchError::Compile(m)) => assert!(m.contains("conditional"), "{what}: {m}"),
        Err(e) => panic!("{what}: --method symbolic: {e}"),
    }
    // The frontier: walked with the per-atom engine, and on the diagrams.
    let fcfg = frontier::FrontierConfig::default();
    let walked = frontier::frontier(&atoms, &fcfg, &mut |_| {}).expect("small");
    match frontier::on_diagram(&symbolic, &fcfg) {
        Ok(f) => {
            let points = |f: &frontier::Frontier| -> Vec<_> {
                f.points
                    .iter()
                    .map(|p| (p.cost, p.lower, p.upper, p.designs.clone()))
                    .collect()
            };
            assert_eq!(points(&f), points(&walked), "{what}: frontier");
            assert_eq!(f.solvable, walked.solvable, "{what}: frontier");
        }
        Err(design::SearchError::Compile(m)) => assert!(m.contains("conditional"), "{what}: {m}"),
        Err(e) => panic!("{what}: frontier on the diagrams: {e}"),
    }
    // Counted as joint when a side's answers came from the fixpoint over every design.
    let joint = Side::BOTH
        .iter()
        .filter(|&&s| symbolic.joint_status(s).is_some_and(|j| j.is_ok()))
        .count();
    Counts {
        used,
        broken,
        symbolic: sym,
        joint,
        static_differ,
    }
}

#[test]
fn finite_domain_states_give_the_per_atom_answers_on_random_pairs_that_break_groups() {
    let (mut cases, mut used, mut broken, mut sym, mut joint, mut statics) = (0, 0, 0, 0, 0, 0);
    common::for_random_cases(500, |rng| {
        let mem = mover_pair(rng);
        let pair = common::load_random(&mem);
        let c = compare(pair, &format!("{:?}", mem.0));
        cases += 1;
        used += usize::from(c.used > 0);
        broken += usize::from(c.broken > 0);
        sym += usize::from(c.symbolic > 0);
        joint += usize::from(c.joint > 0);
        // Static atoms that differ between the two initial states ride along in the joint
        // fixpoint as extra variables: counted where the joint answered.
        statics += usize::from(c.joint > 0 && c.static_differ);
    });
    println!(
        "{cases} pairs; groups packed in {used}; a candidate broke a group in {broken}; symbolic searches in {sym}, from the joint fixpoint in {joint} ({statics} with static atoms that differ)"
    );
    assert!(
        statics * 10 >= cases,
        "differing static atoms in only {statics} of {cases}"
    );
    assert!(
        joint * 10 >= cases * 4,
        "joint fixpoint in only {joint} of {cases}"
    );
    assert!(
        sym * 10 >= cases * 4,
        "symbolic searches in only {sym} of {cases}"
    );
    // The generator is built for both; a change that lost them would make this test weak.
    assert!(
        used * 10 >= cases * 8,
        "groups packed in only {used} of {cases}"
    );
    assert!(
        broken * 10 >= cases * 3,
        "groups broken in only {broken} of {cases}"
    );
}

#[test]
fn finite_domain_states_give_the_per_atom_answers_on_every_sample() {
    for (path, pair) in common::samples() {
        compare(pair, &path.display().to_string());
    }
}

/// More candidates (5–8, so 32–256 designs, several touching the robot), STRIPS only: the
/// joint fixpoint, `auto` and `--method symbolic` against the per-atom engine on every design.
#[test]
fn the_symbolic_engine_gives_the_per_atom_answers_with_up_to_eight_candidates() {
    let (mut cases, mut joint, mut robot_touched) = (0, 0, 0);
    common::for_random_cases(200, |rng| {
        let mem = mover_pair_with(rng, 5..=8, true);
        let pair = common::load_random(&mem);
        robot_touched += usize::from(
            pair.modifications
                .iter()
                .filter(|m| m.target.applies_to(Side::Robot))
                .count()
                >= 2,
        );
        let c = compare(pair, &format!("{:?}", mem.0));
        cases += 1;
        joint += usize::from(c.joint == 2);
    });
    println!(
        "{cases} pairs; both models from the joint fixpoint in {joint}; {robot_touched} with 2+ candidates for the robot"
    );
    assert!(joint * 10 >= cases * 9, "joint in only {joint} of {cases}");
    assert!(
        robot_touched * 2 >= cases,
        "robot touched in only {robot_touched} of {cases}"
    );
}
