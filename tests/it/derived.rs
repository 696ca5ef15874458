//! Derived predicates (`:derived`, stratified axioms): the engine's bounds against a naive
//! search written here, which evaluates the generated rules itself (not the grounder's), on
//! random pairs whose rules use negation across strata and recursion.

use crate::common::{self, Mem, Rng};
use gsd::engine::{Encoding, Engine, ExplicitEngine, Limits, Status};
use gsd::pair::Design;
use std::collections::{BTreeSet, HashMap, VecDeque};
use std::path::PathBuf;
use std::sync::Arc;

/// A literal over `p0..` (basic) or `d0`, `d1` (derived).
#[derive(Clone, Debug)]
struct Lit {
    atom: String,
    pos: bool,
}

#[derive(Clone, Debug)]
struct Act {
    pre: Vec<Lit>,
    eff: Vec<Lit>,
}

/// A model: rules for `d0` (over basic atoms), rules for `d1` (over basic atoms, `d0` either
/// way, and `d1` itself positively), actions over anything, effects on basic atoms.
#[derive(Clone, Debug)]
struct Model {
    d0: Vec<Vec<Lit>>,
    d1: Vec<Vec<Lit>>,
    acts: Vec<Act>,
}

fn lit(rng: &mut Rng, atoms: &[String], neg_percent: u64) -> Lit {
    Lit {
        atom: atoms[rng.below(atoms.len())].clone(),
        pos: !rng.chance(neg_percent),
    }
}

fn random_model(rng: &mut Rng, basic: &[String]) -> Model {
    let rules = |rng: &mut Rng, over: &[String]| -> Vec<Vec<Lit>> {
        (0..1 + rng.below(2))
            .map(|_| (0..1 + rng.below(2)).map(|_| lit(rng, over, 40)).collect())
            .collect()
    };
    let d0 = rules(rng, basic);
    let mut over1: Vec<String> = basic.to_vec();
    over1.push("d0".into());
    let mut d1 = rules(rng, &over1);
    if rng.chance(30) {
        d1.push(vec![
            Lit {
                atom: "d1".into(),
                pos: true,
            },
            lit(rng, basic, 30),
        ]);
    }
    let mut any: Vec<String> = over1.clone();
    any.push("d1".into());
    let acts = (0..2 + rng.below(3))
        .map(|_| Act {
            pre: (0..rng.below(3)).map(|_| lit(rng, &any, 30)).collect(),
            eff: (0..1 + rng.below(2)).map(|_| lit(rng, basic, 40)).collect(),
        })
        .collect();
    Model { d0, d1, acts }
}

fn pddl_lit(l: &Lit) -> String {
    if l.pos {
        format!("({})", l.atom)
    } else {
        format!("(not ({}))", l.atom)
    }
}

fn conj(ls: &[Lit]) -> String {
    format!(
        "(and {})",
        ls.iter().map(pddl_lit).collect::<Vec<_>>().join(" ")
    )
}

fn domain(m: &Model, basic: &[String]) -> String {
    let mut s = String::from(
        "(define (domain dp) (:requirements :strips :negative-preconditions :derived-predicates)\n(:predicates",
    );
    for b in basic {
        s.push_str(&format!(" ({b})"));
    }
    s.push_str(" (d0) (d1))\n");
    for (head, rules) in [("d0", &m.d0), ("d1", &m.d1)] {
        for r in rules {
            s.push_str(&format!("(:derived ({head}) {})\n", conj(r)));
        }
    }
    for (i, a) in m.acts.iter().enumerate() {
        s.push_str(&format!(
            "(:action a{i} :parameters () :precondition {} :effect {})\n",
            conj(&a.pre),
            conj(&a.eff)
        ));
    }
    s.push(')');
    s
}

type State = BTreeSet<String>;

fn holds(s: &State, ls: &[Lit]) -> bool {
    ls.iter().all(|l| s.contains(&l.atom) == l.pos)
}

/// The basic atoms of `s` with `d0` and then `d1` evaluated: `d0` from basic atoms, `d1` to
/// its least fixpoint with `d0` fixed.
fn close(m: &Model, s: &State) -> State {
    let mut out: State = s.iter().filter(|a| a.starts_with('p')).cloned().collect();
    if m.d0.iter().any(|r| holds(&out, r)) {
        out.insert("d0".into());
    }
    loop {
        if out.contains("d1") || !m.d1.iter().any(|r| holds(&out, r)) {
            break;
        }
        out.insert("d1".into());
    }
    out
}

/// Every final state (closed) reachable from `init`.
fn finals(m: &Model, init: &State, goal: &Lit) -> BTreeSet<State> {
    let start = close(m, init);
    let mut seen = BTreeSet::from([start.clone()]);
    let mut queue = VecDeque::from([start]);
    let mut out = BTreeSet::new();
    while let Some(s) = queue.pop_front() {
        if s.contains(&goal.atom) == goal.pos {
            out.insert(s.clone());
        }
        for a in m.acts.iter().filter(|a| holds(&s, &a.pre)) {
            let mut n = s.clone();
            for e in a.eff.iter().filter(|e| !e.pos) {
                n.remove(&e.atom);
            }
            for e in a.eff.iter().filter(|e| e.pos) {
                n.insert(e.atom.clone());
            }
            let n = close(m, &n);
            if seen.insert(n.clone()) {
                queue.push_back(n);
            }
        }
    }
    out
}

#[test]
fn derived_predicates_give_the_bounds_of_a_naive_search() {
    let (mut cases, mut with_derived_goal, mut solved) = (0, 0, 0);
    common::for_random_cases(300, |rng| {
        let basic: Vec<String> = (0..3 + rng.below(2)).map(|i| format!("p{i}")).collect();
        let robot = random_model(rng, &basic);
        let human = if rng.chance(50) {
            robot.clone()
        } else {
            random_model(rng, &basic)
        };
        let mut goal_atoms = basic.clone();
        goal_atoms.extend(["d0".to_string(), "d1".to_string()]);
        let goal = lit(rng, &goal_atoms, 20);
        let init =
            |rng: &mut Rng| -> State { basic.iter().filter(|_| rng.chance(40)).cloned().collect() };
        let (r_init, h_init) = (init(rng), init(rng));
        let mods: Vec<(String, bool, &str)> = (0..rng.below(3))
            .map(|_| {
                (
                    basic[rng.below(basic.len())].clone(),
                    rng.chance(50),
                    ["both", "robot", "human"][rng.below(3)],
                )
            })
            .collect();
        let problem = |init: &State| {
            format!(
                "(define (problem q) (:domain dp) (:init {}) (:goal {}))",
                init.iter()
                    .map(|a| format!("({a})"))
                    .collect::<Vec<_>>()
                    .join(" "),
                pddl_lit(&goal)
            )
        };
        let mut manifest = String::from(
            "name = \"dp\"\n[robot]\ndomain = \"d.pddl\"\nproblem = \"r.pddl\"\n[human]\ndomain = \"hd.pddl\"\nproblem = \"h.pddl\"\n",
        );
        for (i, (atom, add, target)) in mods.iter().enumerate() {
            let (a, r) = if *add {
                (format!("\"({atom})\""), String::new())
            } else {
                (String::new(), format!("\"({atom})\""))
            };
            manifest.push_str(&format!(
                "[[modification]]\nname = \"m{i}\"\nadd = [{a}]\nremove = [{r}]\ntarget = \"{target}\"\n"
            ));
        }
        let dir = PathBuf::from("/mem/random");
        let mut files = HashMap::new();
        files.insert(dir.join("pair.toml"), manifest);
        files.insert(dir.join("d.pddl"), domain(&robot, &basic));
        files.insert(dir.join("hd.pddl"), domain(&human, &basic));
        files.insert(dir.join("r.pddl"), problem(&r_init));
        files.insert(dir.join("h.pddl"), problem(&h_init));
        let mem = Mem(files);
        let pair = Arc::new(common::load_random(&mem));
        let engines = [Encoding::Atoms, Encoding::Packed, Encoding::FiniteDomain].map(|e| {
            ExplicitEngine::new(
                pair.clone(),
                Limits {
                    encoding: e,
                    ..Limits::default()
                },
            )
        });
        for m in 0..1u32 << mods.len() {
            let design = Design::new((0..mods.len() as u32).filter(|i| m >> i & 1 == 1).collect());
            // The design's initial states, written out here: removes, then adds.
            let apply = |init: &State, side: &str| {
                let mut s = init.clone();
                let chosen: Vec<&(String, bool, &str)> = mods
                    .iter()
                    .enumerate()
                    .filter(|(i, x)| m >> i & 1 == 1 && (x.2 == "both" || x.2 == side))
                    .map(|(_, x)| x)
                    .collect();
                for x in chosen.iter().filter(|x| !x.1) {
                    s.remove(&x.0);
                }
                for x in chosen.iter().filter(|x| x.1) {
                    s.insert(x.0.clone());
                }
                s
            };
            let h = finals(&human, &apply(&h_init, "human"), &goal);
            let r = finals(&robot, &apply(&r_init, "robot"), &goal);
            let want = (!h.is_empty() && !r.is_empty()).then(|| {
                let d = |a: &State, b: &State| a.symmetric_difference(b).count();
                let all = h.iter().flat_map(|a| r.iter().map(move |b| d(a, b)));
                (all.clone().min().unwrap_or(0), all.max().unwrap_or(0))
            });
            for e in &engines {
                let b = e.bounds(&design).expect("small");
                let got = (b.status == Status::Ok)
                    .then(|| (b.lower_value().unwrap_or(0), b.upper_value().unwrap_or(0)));
                assert_eq!(got, want, "design {m:b}\n{:?}", mem.0);
                assert_eq!(
                    b.human_final_states,
                    Some(h.len()),
                    "design {m:b}\n{:?}",
                    mem.0
                );
                assert_eq!(
                    b.robot_final_states,
                    Some(r.len()),
                    "design {m:b}\n{:?}",
                    mem.0
                );
            }
            solved += usize::from(want.is_some());
        }
        cases += 1;
        with_derived_goal += usize::from(goal.atom.starts_with('d'));
    });
    println!("{cases} pairs, {with_derived_goal} with a derived goal, {solved} solved designs");
    assert!(
        with_derived_goal * 5 >= cases,
        "{with_derived_goal} of {cases}"
    );
    assert!(
        solved * 3 >= cases,
        "{solved} solved designs in {cases} pairs"
    );
}

/// A rule that negates a predicate which depends on its own head cannot be stratified: the
/// domain is refused (exit 2), as Fast Downward's translator refuses it.
#[test]
fn a_negative_cycle_through_derived_predicates_is_refused() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path().join("d.pddl");
    let p = dir.path().join("p.pddl");
    std::fs::write(
        &d,
        "(define (domain c) (:requirements :strips :negative-preconditions :derived-predicates)\n(:predicates (p) (a) (b))\n(:derived (a) (not (b)))\n(:derived (b) (not (a)))\n(:action go :parameters () :precondition (a) :effect (p)))",
    )
    .expect("write");
    std::fs::write(&p, "(define (problem q) (:domain c) (:init) (:goal (p)))").expect("write");
    let out = assert_cmd::Command::cargo_bin("gsd")
        .expect("binary")
        .args(["check", "--robot-domain"])
        .arg(&d)
        .arg("--robot-problem")
        .arg(&p)
        .arg("--human-problem")
        .arg(&p)
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("cannot be stratified"), "{err}");
    assert!(err.contains("d.pddl:3:1"), "{err}");
}

/// A random condition over `vars` (typed `obj`), with every connective and both quantifiers.
fn formula(rng: &mut Rng, depth: usize, vars: &mut Vec<String>) -> String {
    let atom = |rng: &mut Rng, vars: &[String]| -> String {
        if vars.is_empty() || rng.chance(15) {
            return ["(f)", "(g)"][rng.below(2)].to_string();
        }
        let v = |rng: &mut Rng| vars[rng.below(vars.len())].clone();
        match rng.below(3) {
            0 => format!("(p {})", v(rng)),
            1 => format!("(q {})", v(rng)),
            _ => format!("(r {} {})", v(rng), v(rng)),
        }
    };
    if depth == 0 || rng.chance(25) {
        return atom(rng, vars);
    }
    match rng.below(6) {
        0 => format!("(not {})", formula(rng, depth - 1, vars)),
        1 | 2 => {
            let op = ["and", "or"][rng.below(2)];
            let a = formula(rng, depth - 1, vars);
            let b = formula(rng, depth - 1, vars);
            format!("({op} {a} {b})")
        }
        3 => {
            let a = formula(rng, depth - 1, vars);
            let b = formula(rng, depth - 1, vars);
            format!("(imply {a} {b})")
        }
        _ => {
            let q = ["forall", "exists"][rng.below(2)];
            let v = format!("?v{}", vars.len());
            vars.push(v.clone());
            let body = formula(rng, depth - 1, vars);
            vars.pop();
            format!("({q} ({v} - obj) {body})")
        }
    }
}

/// Every goal state reachable in model 0 of `g`, as the names of its atoms of F, and the
/// number of states stored if the search went past the relaxed dead-end test (which sees
/// the two groundings' conditions differently: it ignores negated atoms, and an auxiliary
/// atom is used negated).
fn goal_states(g: &gsd::ground::Grounding) -> (BTreeSet<Vec<String>>, Option<usize>) {
    use gsd::engine::reach::{Budget, Reach};
    use gsd::engine::task::StateTask;
    let model = &g.models[0];
    let task = StateTask::new(&g.table, model, &model.init);
    let r = Reach::explore(&task, Budget::states(1 << 20, None)).expect("small");
    let names = |id: u32| -> Vec<String> {
        let w = r.store.get(id);
        let mut v: Vec<String> = gsd::engine::bits::ones(&w)
            .map(|i| g.table.atom_of_var[i])
            .chain(task.static_true.iter().copied())
            .filter(|&a| !g.table.hidden[a as usize])
            .map(|a| g.table.name(a).to_string())
            .collect();
        v.sort();
        v
    };
    let searched = task.goal_relaxed_reachable().then_some(r.store.len());
    (r.goals.iter().map(|&id| names(id)).collect(), searched)
}

/// Compiling universal conditions to auxiliary derived predicates (what the grounder does
/// where a condition's normal form is too large) changes no reachable state, goal state or
/// state count, on random domains whose preconditions, `when` conditions and goals nest
/// every connective and both quantifiers; and the auxiliary atoms stay out of the states.
#[test]
fn universal_conditions_compiled_to_axioms_keep_every_goal_state() {
    let (mut cases, mut with_aux, mut searched) = (0, 0, 0);
    common::for_random_cases(300, |rng| {
        let n = 2 + rng.below(2);
        let objs: Vec<String> = (1..=n).map(|i| format!("o{i}")).collect();
        let mut actions = String::new();
        for i in 0..2 + rng.below(3) {
            let mut vars = vec!["?a".to_string()];
            let pre = formula(rng, 3, &mut vars);
            let mut eff = vec![
                [
                    "(p ?a)",
                    "(not (p ?a))",
                    "(q ?a)",
                    "(not (q ?a))",
                    "(f)",
                    "(not (g))",
                ][rng.below(6)]
                .to_string(),
            ];
            if rng.chance(50) {
                let c = formula(rng, 2, &mut vars);
                let e = ["(g)", "(not (f))", "(r ?a ?a)", "(not (p ?a))"][rng.below(4)];
                eff.push(format!("(when {c} {e})"));
            }
            actions.push_str(&format!(
                "(:action a{i} :parameters (?a - obj) :precondition {pre} :effect (and {}))\n",
                eff.join(" ")
            ));
        }
        let domain = format!(
            "(define (domain ax) (:requirements :adl)\n(:types obj)\n(:predicates (p ?x - obj) (q ?x - obj) (r ?x ?y - obj) (f) (g))\n{actions})"
        );
        let mut init = Vec::new();
        for o in &objs {
            for pr in ["p", "q"] {
                if rng.chance(40) {
                    init.push(format!("({pr} {o})"));
                }
            }
        }
        if rng.chance(30) {
            init.push("(f)".into());
        }
        let goal = formula(rng, 2, &mut Vec::new());
        let problem = format!(
            "(define (problem q) (:domain ax) (:objects {} - obj) (:init {}) (:goal {goal}))",
            objs.join(" "),
            init.join(" ")
        );
        let parse = || {
            let d = gsd::pddl::parse_domain(&gsd::diag::Source::new("d.pddl", domain.clone()))
                .expect("domain parses");
            let p = gsd::pddl::parse_problem(&gsd::diag::Source::new("p.pddl", problem.clone()))
                .expect("problem parses");
            (d, p)
        };
        let (d, p) = parse();
        let models = [(&d, &p), (&d, &p)];
        let universe = || gsd::ground::Universe::build(models).expect("universe");
        let Ok(plain) = gsd::ground::ground(universe(), models, &[]) else {
            return; // a goal with too many cases: not what this test is about
        };
        let compiled = gsd::ground::ground_axiomatizing_all(universe(), models).expect("grounds");
        let want = goal_states(&plain);
        let got = goal_states(&compiled);
        assert_eq!(got.0, want.0, "\n{domain}\n{problem}");
        if let (Some(a), Some(b)) = (got.1, want.1) {
            assert_eq!(a, b, "states stored\n{domain}\n{problem}");
            searched += 1;
        }
        cases += 1;
        with_aux += usize::from(compiled.table.hidden.iter().any(|h| *h));
    });
    println!(
        "{cases} domains, {with_aux} with auxiliary atoms, {searched} searched past the relaxed test"
    );
    assert!(with_aux * 2 >= cases, "{with_aux} of {cases}");
    assert!(searched * 3 >= cases, "{searched} of {cases}");
}
