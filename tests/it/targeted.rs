//! The targeted search (docs/concepts.md §12) against breadth-first search over every
//! reachable state: the same final states, a plan of the same length to each, the same
//! bounds and the same cheapest designs, on random Blocksworld and mover pairs whose goals
//! pin their final states down (or nearly: some leave a few atoms free, some name a state no
//! plan reaches), and on every sample.

use crate::common::{self, Mem, Rng};
use gsd::design::{self, SearchConfig};
use gsd::engine::{Engine, ExplicitEngine, Limits};
use gsd::ground::Side;
use gsd::pair::{Design, Pair};
use std::collections::HashMap;
use std::sync::Arc;

/// Blocksworld (`tests/data/blocksworld.pddl`) over 3–5 blocks. The goal names every block's place, as the paper's do, or leaves one
/// block free; the human's initial state lacks an atom or two of the robot's, and the
/// candidates restore them or move a block.
pub fn blocks_pair(rng: &mut Rng) -> Mem {
    let n = 3 + rng.below(3);
    let blocks: Vec<String> = (0..n).map(|i| format!("b{i}")).collect();
    let domain = include_str!("../data/blocksworld.pddl");
    // A random arrangement as towers: each block on the table or on an earlier block that
    // is still clear.
    let towers = |rng: &mut Rng| -> Vec<(String, Option<String>)> {
        let mut order = blocks.clone();
        for i in (1..order.len()).rev() {
            order.swap(i, rng.below(i + 1));
        }
        let mut clear: Vec<String> = Vec::new();
        let mut placed = Vec::new();
        for b in order {
            let under = (!clear.is_empty() && rng.chance(60)).then(|| {
                let k = rng.below(clear.len());
                clear.remove(k)
            });
            placed.push((b.clone(), under));
            clear.push(b);
        }
        placed
    };
    let state = |t: &[(String, Option<String>)]| -> Vec<String> {
        let mut s = vec!["(handempty)".to_string()];
        for (b, under) in t {
            s.push(match under {
                Some(u) => format!("(on {b} {u})"),
                None => format!("(ontable {b})"),
            });
            if !t.iter().any(|(_, u)| u.as_deref() == Some(b)) {
                s.push(format!("(clear {b})"));
            }
        }
        s.sort();
        s
    };
    let r_init = state(&towers(rng));
    let mut h_init = r_init.clone();
    for _ in 0..rng.below(3) {
        if h_init.len() > 1 {
            let k = rng.below(h_init.len());
            h_init.remove(k);
        }
    }
    let goal_towers = towers(rng);
    let free = rng.chance(30).then(|| rng.below(n));
    let goal: Vec<String> = goal_towers
        .iter()
        .enumerate()
        .filter(|(i, _)| Some(*i) != free)
        .map(|(_, (b, under))| match under {
            Some(u) => format!("(on {b} {u})"),
            None => format!("(ontable {b})"),
        })
        .collect();
    let mut manifest = String::from(
        "name = \"blocks\"\n[robot]\ndomain = \"d.pddl\"\nproblem = \"r.pddl\"\n[human]\nproblem = \"h.pddl\"\n",
    );
    let lacking: Vec<&String> = r_init.iter().filter(|a| !h_init.contains(a)).collect();
    let mut m = 0;
    for a in &lacking {
        manifest.push_str(&format!(
            "[[modification]]\nname = \"m{m}\"\ncost = 1\nadd = [\"{a}\"]\nremove = []\ntarget = \"human\"\n"
        ));
        m += 1;
    }
    for _ in 0..1 + rng.below(2) {
        let b = &blocks[rng.below(n)];
        let target = ["both", "robot", "human"][rng.below(3)];
        let (add, remove) = if rng.chance(50) {
            (format!("\"(ontable {b})\""), String::new())
        } else {
            (String::new(), format!("\"(clear {b})\""))
        };
        manifest.push_str(&format!(
            "[[modification]]\nname = \"m{m}\"\ncost = {}\nadd = [{add}]\nremove = [{remove}]\ntarget = \"{target}\"\n",
            1 + rng.below(2)
        ));
        m += 1;
    }
    let problem = |init: &[String]| {
        format!(
            "(define (problem p) (:domain bw)\n(:objects {})\n(:init {})\n(:goal (and {})))\n",
            blocks.join(" "),
            init.join(" "),
            goal.join(" ")
        )
    };
    common::mem_pair(
        manifest,
        domain.to_string(),
        None,
        problem(&r_init),
        problem(&h_init),
    )
}

/// A robot that moves objects between 2–3 places, one at a time; the human's domain may lack
/// `drop` (so a goal it names is unreachable there) or let it carry two objects. The goal
/// names the robot's place and every object's, or leaves the robot's free.
pub fn mover_pair(rng: &mut Rng) -> Mem {
    let objs: Vec<String> = (1..=1 + rng.below(3)).map(|i| format!("o{i}")).collect();
    let locs: Vec<String> = (1..=2 + rng.below(2)).map(|i| format!("l{i}")).collect();
    let go = "(:action go :parameters (?a ?b - loc) :precondition (robot-at ?a) :effect (and (not (robot-at ?a)) (robot-at ?b)))";
    let pick = |hand: bool| {
        format!(
            "(:action pick :parameters (?o - obj ?l - loc) :precondition (and (at ?o ?l) (robot-at ?l){}) :effect (and (not (at ?o ?l)) (held ?o) (not (handfree))))",
            if hand { " (handfree)" } else { "" }
        )
    };
    let drop = "(:action drop :parameters (?o - obj ?l - loc) :precondition (and (held ?o) (robot-at ?l)) :effect (and (at ?o ?l) (not (held ?o)) (handfree)))";
    let robot = vec![go.to_string(), pick(true), drop.to_string()];
    let human = match rng.below(4) {
        0 => Some(vec![go.to_string(), pick(true)]),
        1 => Some(vec![go.to_string(), pick(false), drop.to_string()]),
        _ => None,
    };
    let domain = |acts: &[String]| {
        format!(
            "(define (domain mover) (:requirements :strips :typing)\n(:types obj loc)\n(:predicates (at ?o - obj ?l - loc) (held ?o - obj) (handfree) (robot-at ?l - loc))\n{})\n",
            acts.join("\n")
        )
    };
    let pick_one = |rng: &mut Rng, v: &[String]| v[rng.below(v.len())].clone();
    let init = |rng: &mut Rng| {
        let mut s = vec![
            format!("(robot-at {})", pick_one(rng, &locs)),
            "(handfree)".to_string(),
        ];
        for o in &objs {
            s.push(format!("(at {o} {})", pick_one(rng, &locs)));
        }
        s.sort();
        s
    };
    let r_init = init(rng);
    let h_init = if rng.chance(50) {
        r_init.clone()
    } else {
        init(rng)
    };
    let mut goal: Vec<String> = objs
        .iter()
        .map(|o| format!("(at {o} {})", pick_one(rng, &locs)))
        .collect();
    if rng.chance(60) {
        goal.push(format!("(robot-at {})", pick_one(rng, &locs)));
    }
    let mut manifest = String::from(
        "name = \"mover\"\n[robot]\ndomain = \"d.pddl\"\nproblem = \"r.pddl\"\n[human]\nproblem = \"h.pddl\"\n",
    );
    if human.is_some() {
        manifest.push_str("domain = \"hd.pddl\"\n");
    }
    for m in 0..1 + rng.below(3) {
        let (o, l) = (pick_one(rng, &objs), pick_one(rng, &locs));
        let (add, remove) = match rng.below(3) {
            0 => (format!("\"(at {o} {l})\""), String::new()),
            1 => (String::new(), format!("\"(at {o} {l})\"")),
            _ => (format!("\"(robot-at {l})\""), String::new()),
        };
        let target = ["both", "robot", "human"][rng.below(3)];
        manifest.push_str(&format!(
            "[[modification]]\nname = \"m{m}\"\ncost = 1\nadd = [{add}]\nremove = [{remove}]\ntarget = \"{target}\"\n"
        ));
    }
    let problem = |init: &[String]| {
        format!(
            "(define (problem p) (:domain mover)\n(:objects {} - obj {} - loc)\n(:init {})\n(:goal (and {})))\n",
            objs.join(" "),
            locs.join(" "),
            init.join(" "),
            goal.join(" ")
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

fn engine(pair: &Arc<Pair>, targeted_after: usize) -> ExplicitEngine {
    ExplicitEngine::new(
        pair.clone(),
        Limits {
            targeted_after,
            ..Limits::default()
        },
    )
}

/// What [`compare`] saw: model searches that were targeted, that stopped before storing every
/// reachable state, and that found more than one final state.
#[derive(Default)]
struct Seen {
    targeted: usize,
    early: usize,
    several: usize,
}

/// Every design of `pair` with the targeted search tried at once against breadth-first
/// search over every state.
fn compare(pair: Pair, what: &str) -> Seen {
    let pair = Arc::new(pair);
    let full = engine(&pair, usize::MAX);
    let targeted = engine(&pair, 0);
    // `auto` whose explicit probe (50 states) answers with the targeted search: the plans'
    // searches that follow must get the engine's cap, not the probe's.
    let auto = ExplicitEngine::new(
        pair.clone(),
        Limits {
            reachability: gsd::engine::Reachability::Auto,
            auto_probe_states: 50,
            auto_joint_probes: 0,
            targeted_after: 0,
            ..Limits::default()
        },
    );
    let n = pair.modifications.len() as u32;
    let mut seen = Seen::default();
    for m in 0..1u32 << n {
        let d = Design::new((0..n).filter(|i| m >> i & 1 == 1).collect());
        let (want, got) = (
            full.bounds(&d).expect("small"),
            targeted.bounds(&d).expect("small"),
        );
        let key = |b: &gsd::engine::Bounds| {
            (
                b.status,
                b.lower_value(),
                b.upper_value(),
                b.human_final_states,
                b.robot_final_states,
            )
        };
        assert_eq!(key(&got), key(&want), "{what}, design {d:?}");
        let by_auto = auto
            .bounds(&d)
            .unwrap_or_else(|e| panic!("{what}, auto: {e}"));
        assert_eq!(key(&by_auto), key(&want), "{what}, design {d:?}: auto");
        for side in Side::BOTH {
            let (a, t) = (
                full.final_states(side, &d).expect("small"),
                targeted.final_states(side, &d).expect("small"),
            );
            assert!(!a.targeted(), "{what}: the reference searched every state");
            seen.targeted += usize::from(t.targeted());
            seen.early += usize::from(t.explored() < a.explored());
            seen.several += usize::from(t.targeted() && t.len() > 1);
            assert!(t.explored() <= a.explored(), "{what}: more states stored");
            let index: HashMap<Vec<u32>, usize> = (0..a.len()).map(|i| (a.atoms(i), i)).collect();
            for i in 0..t.len() {
                let j = *index.get(&t.atoms(i)).unwrap_or_else(|| {
                    panic!("{what}, design {d:?}, {side:?}: final state {i} not reachable")
                });
                let (pt, pa) = (t.plan(i).expect("small"), a.plan(j).expect("small"));
                assert_eq!(
                    pt.len(),
                    pa.len(),
                    "{what}, design {d:?}, {side:?}: plan {i}"
                );
                // The plan is a plan: replayed in the model, it ends in the final state.
                let model = pair.grounding.model(side);
                let mut s: std::collections::BTreeSet<u32> =
                    pair.initial_state(side, &d).into_iter().collect();
                for &ai in &pt {
                    s = common::naive_successor(&model.actions[ai as usize], &s)
                        .unwrap_or_else(|| panic!("{what}: plan {i} not applicable"));
                }
                let end: Vec<u32> = s
                    .into_iter()
                    .filter(|&x| !pair.grounding.table.hidden[x as usize])
                    .collect();
                assert_eq!(
                    end,
                    t.atoms(i),
                    "{what}, design {d:?}, {side:?}: plan {i} ends"
                );
            }
        }
    }
    let cfg = SearchConfig::default();
    let want = design::search(&full, &cfg, &mut |_| {}).map(|r| r.outcome);
    let got = design::search(&engine(&pair, 0), &cfg, &mut |_| {}).map(|r| r.outcome);
    assert_eq!(got, want, "{what}: cheapest designs");
    seen
}

#[test]
fn targeted_search_gives_breadth_first_answers_on_random_pinned_goals() {
    let (mut cases, mut used, mut early, mut several) = (0, 0, 0, 0);
    common::for_random_cases(300, |rng| {
        let mem = if rng.chance(50) {
            blocks_pair(rng)
        } else {
            mover_pair(rng)
        };
        let pair = common::load_random(&mem);
        let seen = compare(pair, &format!("{:?}", mem.0));
        used += usize::from(seen.targeted > 0);
        early += usize::from(seen.early > 0);
        several += usize::from(seen.several > 0);
        cases += 1;
    });
    println!(
        "{cases} pairs; the targeted search answered in {used}, stopped early in {early}, found several final states in {several}"
    );
    // The generators are built for these: a change that lost one would make this test weak.
    assert!(used * 10 >= cases * 6, "targeted in only {used} of {cases}");
    assert!(
        early * 10 >= cases * 5,
        "stopped early in only {early} of {cases}"
    );
    assert!(
        several * 20 >= cases,
        "several final states in only {several} of {cases}"
    );
}

#[test]
fn targeted_search_gives_breadth_first_answers_on_every_sample() {
    for (path, pair) in common::samples() {
        compare(pair, &path.display().to_string());
    }
}
