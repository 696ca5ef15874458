//! Differential test: on random small pairs, the engine's bounds equal a naive all-pairs
//! computation written here from the definitions (SPEC §1–§3), independent of the library's
//! grounder and engine: this side grounds by substituting every object, explores with sets
//! of atom names, and compares every pair of final states. Both reachability searches
//! (explicit and symbolic) are checked, and every witness plan is replayed.

use gsd::engine::{Engine, ExplicitEngine, Limits, Reachability, Status};
use gsd::pair::{Disk, load_manifest};
use std::collections::{BTreeSet, HashSet, VecDeque};
use std::sync::Arc;

use crate::common::{self, Rng};

/// A literal over a predicate: `(pred ?x)` / `(pred)`, positive or not.
#[derive(Clone, Debug)]
struct Lit {
    pred: &'static str,
    unary: bool,
    positive: bool,
}

#[derive(Clone, Debug)]
struct Action {
    name: String,
    has_param: bool,
    pre: Vec<Lit>,
    add: Vec<Lit>,
    del: Vec<Lit>,
}

const FLUENT_PREDS: [(&str, bool); 4] = [("a", true), ("b", true), ("c", false), ("d", false)];
const STATIC_PRED: &str = "st";

fn random_lit(rng: &mut Rng, allow_static: bool, has_param: bool) -> Lit {
    // Choose among the predicates that fit, so that no choice sequence (all zeros included)
    // makes this loop.
    let fitting: Vec<(&'static str, bool)> = FLUENT_PREDS
        .into_iter()
        .filter(|&(_, unary)| has_param || !unary)
        .collect();
    let (pred, unary) = if allow_static && has_param && rng.chance(20) {
        (STATIC_PRED, true)
    } else {
        fitting[rng.below(fitting.len())]
    };
    Lit {
        pred,
        unary,
        positive: rng.chance(65),
    }
}

fn random_action(rng: &mut Rng, i: usize) -> Action {
    let has_param = rng.chance(70);
    let pre = (0..rng.below(3))
        .map(|_| random_lit(rng, true, has_param))
        .collect();
    let mut add = Vec::new();
    let mut del = Vec::new();
    for _ in 0..1 + rng.below(2) {
        let l = random_lit(rng, false, has_param);
        if rng.chance(60) {
            add.push(l)
        } else {
            del.push(l)
        }
    }
    Action {
        name: format!("act{i}"),
        has_param,
        pre,
        add,
        del,
    }
}

fn lit_text(l: &Lit, arg: &str) -> String {
    let atom = if l.unary {
        format!("({} {arg})", l.pred)
    } else {
        format!("({})", l.pred)
    };
    if l.positive {
        atom
    } else {
        format!("(not {atom})")
    }
}

fn domain_text(actions: &[Action]) -> String {
    let mut s = String::from(
        "(define (domain rnd)\n (:requirements :strips :typing :negative-preconditions)\n (:types obj)\n (:predicates (a ?x - obj) (b ?x - obj) (c) (d) (st ?x - obj))\n",
    );
    for a in actions {
        let params = if a.has_param { "?x - obj" } else { "" };
        let pre: Vec<String> = a.pre.iter().map(|l| lit_text(l, "?x")).collect();
        let mut eff: Vec<String> = a
            .add
            .iter()
            .map(|l| {
                lit_text(
                    &Lit {
                        positive: true,
                        ..l.clone()
                    },
                    "?x",
                )
            })
            .collect();
        eff.extend(a.del.iter().map(|l| {
            lit_text(
                &Lit {
                    positive: false,
                    ..l.clone()
                },
                "?x",
            )
        }));
        s += &format!(
            " (:action {}\n  :parameters ({params})\n  :precondition (and {})\n  :effect (and {}))\n",
            a.name,
            pre.join(" "),
            eff.join(" ")
        );
    }
    s + ")\n"
}

fn problem_text(objects: &[String], init: &BTreeSet<String>, goal: &[(String, bool)]) -> String {
    let g: Vec<String> = goal
        .iter()
        .map(|(a, p)| if *p { a.clone() } else { format!("(not {a})") })
        .collect();
    format!(
        "(define (problem p) (:domain rnd)\n (:objects {} - obj)\n (:init {})\n (:goal (and {})))\n",
        objects.join(" "),
        init.iter().cloned().collect::<Vec<_>>().join(" "),
        g.join(" ")
    )
}

type State = BTreeSet<String>;

/// A ground action of the naive side: preconditions (atom, polarity), adds, deletes.
type NaiveAction = (Vec<(String, bool)>, Vec<String>, Vec<String>);

/// Ground by substitution over every object of the pair, then explore exhaustively.
fn naive_finals(
    actions: &[Action],
    objects: &[String],
    init: &State,
    goal: &[(String, bool)],
) -> Vec<State> {
    let mut ground: Vec<NaiveAction> = Vec::new();
    let inst = |l: &Lit, o: &str| {
        if l.unary {
            format!("({} {o})", l.pred)
        } else {
            format!("({})", l.pred)
        }
    };
    for a in actions {
        let args: Vec<&str> = if a.has_param {
            objects.iter().map(String::as_str).collect()
        } else {
            vec![""]
        };
        for o in args {
            ground.push((
                a.pre.iter().map(|l| (inst(l, o), l.positive)).collect(),
                a.add.iter().map(|l| inst(l, o)).collect(),
                a.del.iter().map(|l| inst(l, o)).collect(),
            ));
        }
    }
    let mut seen: HashSet<State> = HashSet::new();
    let mut queue = VecDeque::new();
    seen.insert(init.clone());
    queue.push_back(init.clone());
    let mut finals = Vec::new();
    while let Some(s) = queue.pop_front() {
        if goal.iter().all(|(a, p)| s.contains(a) == *p) {
            finals.push(s.clone());
        }
        for (pre, add, del) in &ground {
            if pre.iter().all(|(a, p)| s.contains(a) == *p) {
                let mut t = s.clone();
                for d in del {
                    t.remove(d);
                }
                for a in add {
                    t.insert(a.clone());
                }
                if seen.insert(t.clone()) {
                    queue.push_back(t);
                }
            }
        }
    }
    finals
}

/// Replay a plan (`(actN o)` names) from `init` with the naive semantics; `None` if a step
/// is not applicable.
fn replay(actions: &[Action], init: &State, plan: &[String]) -> Option<State> {
    let mut s = init.clone();
    for step in plan {
        let inner = step.trim_start_matches('(').trim_end_matches(')');
        let mut parts = inner.split(' ');
        let name = parts.next()?;
        let arg = parts.next().unwrap_or("");
        let a = actions.iter().find(|a| a.name == name)?;
        let inst = |l: &Lit| {
            if l.unary {
                format!("({} {arg})", l.pred)
            } else {
                format!("({})", l.pred)
            }
        };
        if !a.pre.iter().all(|l| s.contains(&inst(l)) == l.positive) {
            return None;
        }
        for l in &a.del {
            s.remove(&inst(l));
        }
        for l in &a.add {
            s.insert(inst(l));
        }
    }
    Some(s)
}

fn naive_bounds(h: &[State], r: &[State]) -> Option<(usize, usize)> {
    if h.is_empty() || r.is_empty() {
        return None;
    }
    let mut lo = usize::MAX;
    let mut hi = 0;
    for s in h {
        for t in r {
            let d = s.symmetric_difference(t).count();
            lo = lo.min(d);
            hi = hi.max(d);
        }
    }
    Some((lo, hi))
}

fn random_init(rng: &mut Rng, objects: &[String]) -> State {
    let mut s = State::new();
    for o in objects {
        for p in ["a", "b", STATIC_PRED] {
            if rng.chance(40) {
                s.insert(format!("({p} {o})"));
            }
        }
    }
    for p in ["c", "d"] {
        if rng.chance(40) {
            s.insert(format!("({p})"));
        }
    }
    s
}

struct Case {
    robot_actions: Vec<Action>,
    human_actions: Vec<Action>,
    robot_objects: Vec<String>,
    human_objects: Vec<String>,
    robot_init: State,
    human_init: State,
    goal: Vec<(String, bool)>,
    /// One candidate modification: atoms to add and remove, its target.
    modification: (Vec<String>, Vec<String>, &'static str),
    apply: bool,
}

fn random_case(rng: &mut Rng) -> Case {
    let robot_actions: Vec<Action> = (0..2 + rng.below(3))
        .map(|i| random_action(rng, i))
        .collect();
    let mut human_actions = robot_actions.clone();
    match rng.below(4) {
        0 if human_actions.len() > 1 => {
            human_actions.remove(rng.below(human_actions.len()));
        }
        1 => {
            let i = rng.below(human_actions.len());
            let has = human_actions[i].has_param;
            human_actions[i].pre = (0..rng.below(3))
                .map(|_| random_lit(rng, true, has))
                .collect();
        }
        2 => human_actions.push(random_action(rng, 9)),
        _ => {}
    }
    let robot_objects: Vec<String> = (1..=1 + rng.below(3)).map(|i| format!("o{i}")).collect();
    let mut human_objects = vec!["o1".to_string()];
    if rng.chance(50) {
        human_objects.extend(robot_objects.iter().skip(1).cloned());
    }
    if rng.chance(30) {
        human_objects.push("o9".into());
    }
    let union: Vec<String> = robot_objects
        .iter()
        .chain(&human_objects)
        .cloned()
        .collect::<BTreeSet<_>>()
        .into_iter()
        .collect();
    let robot_init = random_init(rng, &robot_objects);
    let mut human_init = robot_init.clone();
    for a in random_init(rng, &human_objects) {
        if rng.chance(40) {
            human_init.insert(a);
        }
    }
    human_init.retain(|a| {
        human_objects
            .iter()
            .any(|o| !a.contains(' ') || a.ends_with(&format!(" {o})")))
            && rng.chance(85)
    });
    let pool = ["(c)", "(d)", "(a o1)", "(b o1)"];
    let goal: Vec<(String, bool)> = (0..1 + rng.below(2))
        .map(|_| (pool[rng.below(4)].to_string(), rng.chance(75)))
        .collect::<BTreeSet<_>>()
        .into_iter()
        .collect();
    let atom = |rng: &mut Rng| {
        let o = &union[rng.below(union.len())];
        match rng.below(4) {
            0 => format!("(a {o})"),
            1 => format!("(b {o})"),
            2 => format!("(st {o})"),
            _ => "(c)".to_string(),
        }
    };
    let add = (0..rng.below(2)).map(|_| atom(rng)).collect();
    let remove = (0..rng.below(2)).map(|_| atom(rng)).collect();
    let target = ["both", "robot", "human"][rng.below(3)];
    Case {
        robot_actions,
        human_actions,
        robot_objects,
        human_objects,
        robot_init,
        human_init,
        goal,
        modification: (add, remove, target),
        apply: rng.chance(50),
    }
}

/// `Λ` written from SPEC §3: removes first, then adds (adds win).
fn apply(init: &State, c: &Case, side: &str) -> State {
    let mut s = init.clone();
    let (add, remove, target) = &c.modification;
    if c.apply && (*target == "both" || *target == side) {
        for a in remove {
            s.remove(a);
        }
        for a in add {
            s.insert(a.clone());
        }
    }
    s
}

fn quoted(v: &[String]) -> String {
    v.iter()
        .map(|a| format!("\"{a}\""))
        .collect::<Vec<_>>()
        .join(", ")
}

#[test]
fn engine_bounds_equal_naive_all_pairs_on_random_pairs() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut solvable = 0;
    let mut nonzero_gap = 0;
    let mut case_no = 0;
    common::for_random_cases(600, |rng| {
        case_no += 1;
        let c = random_case(rng);
        let d = dir.path();
        std::fs::write(d.join("robot-domain.pddl"), domain_text(&c.robot_actions)).expect("write");
        std::fs::write(d.join("human-domain.pddl"), domain_text(&c.human_actions)).expect("write");
        std::fs::write(
            d.join("robot.pddl"),
            problem_text(&c.robot_objects, &c.robot_init, &c.goal),
        )
        .expect("write");
        std::fs::write(
            d.join("human.pddl"),
            problem_text(&c.human_objects, &c.human_init, &c.goal),
        )
        .expect("write");
        let (add, remove, target) = &c.modification;
        std::fs::write(
            d.join("pair.toml"),
            format!(
                "name = \"rnd\"\n[robot]\ndomain = \"robot-domain.pddl\"\nproblem = \"robot.pddl\"\n[human]\ndomain = \"human-domain.pddl\"\nproblem = \"human.pddl\"\n[[modification]]\nname = \"m\"\nadd = [{}]\nremove = [{}]\ntarget = \"{target}\"\n",
                quoted(add),
                quoted(remove)
            ),
        )
        .expect("write");
        let pair = load_manifest(&d.join("pair.toml"), &Disk)
            .unwrap_or_else(|e| panic!("case {case_no}: {e}"));
        let design = if c.apply {
            pair.design_from_names(&["m"]).expect("m exists")
        } else {
            Default::default()
        };
        let pair = Arc::new(pair);
        let engine = ExplicitEngine::new(pair.clone(), Limits::default());
        let b = engine.bounds(&design).expect("small");
        let symbolic = ExplicitEngine::new(
            pair.clone(),
            // The search per design; the joint fixpoint over every design is compared in
            // `encodings`.
            Limits {
                reachability: Reachability::Symbolic,
                max_joint_nodes: 0,
                ..Limits::default()
            },
        );
        let sb = symbolic.bounds(&design).expect("small");

        let union: Vec<String> = c
            .robot_objects
            .iter()
            .chain(&c.human_objects)
            .cloned()
            .collect::<BTreeSet<_>>()
            .into_iter()
            .collect();
        let h = naive_finals(
            &c.human_actions,
            &union,
            &apply(&c.human_init, &c, "human"),
            &c.goal,
        );
        let r = naive_finals(
            &c.robot_actions,
            &union,
            &apply(&c.robot_init, &c, "robot"),
            &c.goal,
        );
        let expected = naive_bounds(&h, &r);
        let got = match b.status {
            Status::Ok => Some((b.lower_value().expect("ok"), b.upper_value().expect("ok"))),
            _ => None,
        };
        assert_eq!(
            got,
            expected,
            "case {case_no}: bounds differ\n{}\n{}",
            domain_text(&c.robot_actions),
            problem_text(&c.robot_objects, &c.robot_init, &c.goal)
        );
        assert_eq!(
            (b.human_final_states, b.robot_final_states),
            (Some(h.len()), Some(r.len())),
            "case {case_no}: final-state counts"
        );
        assert_eq!(
            b.status == Status::HumanUnsolvable || b.status == Status::BothUnsolvable,
            h.is_empty(),
            "case {case_no}"
        );
        assert_eq!(
            (sb.status, sb.lower_value(), sb.upper_value()),
            (b.status, b.lower_value(), b.upper_value()),
            "case {case_no}: symbolic\n{}\n{}\n{}\n{:?}",
            domain_text(&c.robot_actions),
            problem_text(
                &c.robot_objects,
                &apply(&c.robot_init, &c, "robot"),
                &c.goal
            ),
            problem_text(&c.human_objects, &c.human_init, &c.goal),
            c.modification
        );
        assert_eq!(
            (sb.human_final_states, sb.robot_final_states),
            (Some(h.len()), Some(r.len())),
            "case {case_no}: symbolic final states"
        );
        // Witness plans of both engines replay, with the naive semantics, to the witness states.
        let names = |v: &[u32]| -> State {
            v.iter()
                .map(|&a| pair.grounding.table.name(a).to_string())
                .collect()
        };
        for bounds in [&b, &sb] {
            for w in bounds.lower.iter().chain(&bounds.upper) {
                let hs = replay(
                    &c.human_actions,
                    &apply(&c.human_init, &c, "human"),
                    &w.human_plan,
                );
                let rs = replay(
                    &c.robot_actions,
                    &apply(&c.robot_init, &c, "robot"),
                    &w.robot_plan,
                );
                assert_eq!(
                    hs,
                    Some(names(&w.human_state)),
                    "case {case_no}: human witness plan"
                );
                assert_eq!(
                    rs,
                    Some(names(&w.robot_state)),
                    "case {case_no}: robot witness plan"
                );
            }
        }
        if let (Some(lo), Some(hi)) = (&b.lower, &b.upper) {
            solvable += 1;
            nonzero_gap += usize::from(hi.value > lo.value);
            // The witness is a real pair of final states at the stated distance.
            assert_eq!(
                lo.human_only.len() + lo.robot_only.len(),
                lo.value,
                "case {case_no}"
            );
            assert_eq!(
                hi.human_only.len() + hi.robot_only.len(),
                hi.value,
                "case {case_no}"
            );
        }
    });
    // The generator must exercise the interesting cases, or the test proves little.
    assert!(solvable >= 150, "only {solvable} solvable cases");
    assert!(nonzero_gap >= 30, "only {nonzero_gap} cases with a gap");
}
