//! The built-in planner's A* (h^max, LM-cut) against its blind uniform-cost search and
//! against an independent cost-to-go: on random costed tasks with zero-cost actions,
//! conditional effects, negative preconditions and sometimes disjunctive goals, every
//! heuristic gives the blind optimum and a valid plan, and on every reachable state
//! h^max ≤ LM-cut ≤ h* (h* by a backwards Dijkstra over the whole reachable graph, explored
//! here without the planner). The compiled tasks of the samples solve to the same cost with
//! each heuristic.

use crate::common::{self, Rng, Shape};
use gsd::compile::{self, Bound, Compiled, Costs};
use gsd::diag::Source;
use gsd::engine::reach::{Budget, Interrupt, StateStore};
use gsd::engine::task::StateTask;
use gsd::ground::GroundModel;
use gsd::pair::{self, Design, Disk};
use gsd::plan::heuristic::{INF, Relaxed};
use gsd::plan::{self, Heuristic, PlanError, Search};
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::path::{Path, PathBuf};

const MAX_STATES: usize = 2_000_000;
const ALL: [Heuristic; 3] = [Heuristic::Blind, Heuristic::Hmax, Heuristic::Lmcut];

/// A random task: costs 0–3 (0 half the time), conditional effects often, a goal of one to
/// four atoms, sometimes negated or a disjunction.
fn random_task(rng: &mut Rng) -> (String, String) {
    let shape = Shape {
        nullary: 3 + rng.below(4),
        unary: rng.below(2),
    };
    let actions: Vec<String> = (0..3 + rng.below(6))
        .map(|i| {
            let mut a = shape.action(rng, &format!("a{i}"));
            let cost = if rng.chance(50) { 0 } else { 1 + rng.below(3) };
            let body = a.trim_end().strip_suffix("))").expect("action text");
            let extra = if rng.chance(40) {
                // A second conditional effect, so one action can serve two goals at once.
                let c = shape.lifted(rng, false);
                let e = shape.lifted(rng, false);
                format!(" (when {c} {e})")
            } else {
                String::new()
            };
            a = format!("{body}{extra} (increase (total-cost) {cost})))\n");
            a
        })
        .collect();
    let domain = shape.domain(&actions, true);
    let atoms = shape.ground_atoms();
    let init: Vec<String> = atoms.iter().filter(|_| rng.chance(35)).cloned().collect();
    let pick = |rng: &mut Rng| {
        let a = atoms[rng.below(atoms.len())].clone();
        if rng.chance(10) {
            format!("(not {a})")
        } else {
            a
        }
    };
    let conj = |rng: &mut Rng| {
        let v: Vec<String> = (0..1 + rng.below(4)).map(|_| pick(rng)).collect();
        format!("(and {})", v.join(" "))
    };
    let goal = if rng.chance(15) {
        format!("(or {} {})", conj(rng), conj(rng))
    } else {
        conj(rng)
    };
    let problem = format!(
        "(define (problem rnd-p) (:domain rnd) (:objects o1 o2)\n  (:init {} (= (total-cost) 0))\n  (:goal {goal})\n  (:metric minimize (total-cost)))\n",
        init.join(" ")
    );
    (domain, problem)
}

/// Every reachable state, with its outgoing edges `(target, cost)`, by breadth-first search.
struct Graph {
    store: StateStore,
    edges: Vec<Vec<(u32, u64)>>,
    goal: Vec<bool>,
}

fn explore(task: &StateTask) -> Graph {
    let mut store = StateStore::new(task.codec.clone());
    store.insert(&task.init);
    let (mut edges, mut goal) = (Vec::new(), Vec::new());
    let mut next = vec![0u64; task.words];
    let mut i = 0;
    while i < store.len() {
        let cur = store.get(i as u32).to_vec();
        goal.push(task.is_goal(&cur));
        let mut out = Vec::new();
        for a in &task.actions {
            if StateTask::applicable(a, &cur) {
                StateTask::apply(a, &cur, &mut next);
                out.push((store.insert(&next).0, a.cost));
            }
        }
        edges.push(out);
        i += 1;
    }
    Graph { store, edges, goal }
}

/// The true cost-to-go of every state: Dijkstra backwards from the goal states.
fn cost_to_go(g: &Graph) -> Vec<u64> {
    let n = g.edges.len();
    let mut rev: Vec<Vec<(u32, u64)>> = vec![Vec::new(); n];
    for (s, out) in g.edges.iter().enumerate() {
        for &(t, c) in out {
            rev[t as usize].push((s as u32, c));
        }
    }
    let mut dist = vec![INF; n];
    let mut heap = BinaryHeap::new();
    for (s, d) in dist.iter_mut().enumerate() {
        if g.goal[s] {
            *d = 0;
            heap.push(Reverse((0u64, s as u32)));
        }
    }
    while let Some(Reverse((d, s))) = heap.pop() {
        if d > dist[s as usize] {
            continue;
        }
        for &(p, c) in &rev[s as usize] {
            let nd = d + c;
            if nd < dist[p as usize] {
                dist[p as usize] = nd;
                heap.push(Reverse((nd, p)));
            }
        }
    }
    dist
}

/// Replays `plan` from the initial state: every step applicable, the goal reached, the costs
/// summing to `cost`.
fn replay(task: &StateTask, model: &GroundModel, plan: &[String], cost: u64, what: &str) {
    let mut state = task.init.clone();
    let mut total = 0;
    for step in plan {
        let a = task
            .actions
            .iter()
            .find(|a| {
                &model.actions[a.index as usize].name == step && StateTask::applicable(a, &state)
            })
            .unwrap_or_else(|| panic!("{what}: {step} is not applicable"));
        StateTask::apply(a, &state.clone(), &mut state);
        total += a.cost;
    }
    assert!(task.is_goal(&state), "{what}: the plan misses the goal");
    assert_eq!(total, cost, "{what}: the plan's cost");
}

fn budget() -> Budget<'static> {
    Budget::states(MAX_STATES, None)
}

#[test]
fn astar_is_optimal_and_heuristics_admissible_on_random_tasks() {
    let mut seen = Counts::default();
    let mut seed = 0;
    common::for_random_cases(400, |rng| {
        seed += 1;
        let (dt, pt) = random_task(rng);
        let what = format!("case {seed}\n{dt}\n{pt}");
        let d = gsd::pddl::parse_domain(&Source::new("d.pddl", dt.clone()))
            .unwrap_or_else(|e| panic!("{e}\n{what}"));
        let p = gsd::pddl::parse_problem(&Source::new("p.pddl", pt.clone()))
            .unwrap_or_else(|e| panic!("{e}\n{what}"));
        let g = plan::ground_task(&d, &p).expect("grounds");
        let model = &g.models[0];
        let task = StateTask::new(&g.table, model, &model.init);
        seen.zero_cost += usize::from(task.actions.iter().any(|a| a.cost == 0));
        seen.conditional += usize::from(task.actions.iter().any(|a| !a.cond.is_empty()));
        seen.disjunctive += usize::from(task.goal.len() > 1);

        // h* of every reachable state, independently.
        let graph = explore(&task);
        let hstar = cost_to_go(&graph);
        let mut relaxed = Relaxed::new(&task);
        let mut negations = Relaxed::with_negations(&task);
        for (s, &star) in hstar.iter().enumerate() {
            let state = graph.store.get(s as u32);
            let hm = relaxed.hmax(&state);
            let lm = relaxed.lmcut(&state);
            assert!(hm <= lm, "{what}: state {s}: h^max {hm} > LM-cut {lm}");
            assert!(
                lm <= star,
                "{what}: state {s}: LM-cut {lm} > h* {star} (h^max {hm})"
            );
            // With complement facts: a relaxed plan of it is one of the plain relaxation
            // (drop the complements), so its h^max is at least as high, and still admissible.
            let hn = negations.hmax(&state);
            let ln = negations.lmcut(&state);
            assert!(
                hm <= hn && hn <= ln && ln <= star,
                "{what}: state {s}: h^max {hm}, with negations h^max {hn}, LM-cut {ln}, h* {star}"
            );
            seen.negations_above += usize::from(hn > hm);
            if star == INF {
                seen.dead += 1;
                seen.dead_found += usize::from(hm == INF);
            }
            if graph.goal[s] {
                assert_eq!(lm, 0, "{what}: a goal state's LM-cut");
            }
            seen.states += 1;
            seen.hmax_positive += usize::from(hm > 0 && hm != INF);
            seen.lmcut_above += usize::from(lm > hm);
            seen.lmcut_exact += usize::from(lm == star && star > 0 && star != INF);
        }

        let best = hstar[0];
        let blind = plan::search_with(&task, model, budget(), Heuristic::Blind).expect("blind");
        let want = (best != INF).then_some(best);
        assert_eq!(
            blind.solution.as_ref().map(|s| s.cost),
            want,
            "{what}: blind"
        );
        for h in ALL {
            let s = plan::search_with(&task, model, budget(), h).expect("search");
            assert_eq!(
                s.solution.as_ref().map(|s| s.cost),
                want,
                "{what}: {h:?} against blind"
            );
            if let Some(sol) = &s.solution {
                replay(&task, model, &sol.plan, sol.cost, &format!("{what}: {h:?}"));
            }
            if h == Heuristic::Lmcut {
                seen.expanded_blind += blind.expanded;
                seen.expanded_lmcut += s.expanded;
            }
        }
        // A plan within a bound exists exactly when the bound reaches h*; the plan found
        // may cost more than h*, never more than the bound.
        if let Some(best) = want {
            let bounds = [best.checked_sub(1), Some(best), Some(best + 2)];
            for bound in bounds.into_iter().flatten() {
                let s = plan::search_within(&task, model, budget(), bound).expect("within");
                assert_eq!(
                    s.solution.is_some(),
                    bound >= best,
                    "{what}: within {bound}"
                );
                if let Some(sol) = &s.solution {
                    assert!(
                        sol.cost <= bound,
                        "{what}: within {bound}, cost {}",
                        sol.cost
                    );
                    replay(
                        &task,
                        model,
                        &sol.plan,
                        sol.cost,
                        &format!("{what}: within"),
                    );
                    seen.within_above += usize::from(sol.cost > best);
                }
            }
        } else {
            let s = plan::search_within(&task, model, budget(), u64::MAX).expect("within");
            assert!(s.solution.is_none(), "{what}: within, with no plan");
        }
        seen.solved += usize::from(want.is_some());
        seen.positive += usize::from(want.is_some_and(|c| c > 0));
    });
    eprintln!("{seen:?}");
    // The generator must exercise what the test is about.
    assert!(seen.solved >= 150 && seen.positive >= 80, "{seen:?}");
    assert!(
        seen.zero_cost >= 200 && seen.conditional >= 150 && seen.disjunctive >= 20,
        "{seen:?}"
    );
    assert!(
        seen.hmax_positive >= 300 && seen.lmcut_above >= 10 && seen.dead >= 100,
        "{seen:?}"
    );
    assert!(
        seen.dead_found > 0 && seen.negations_above >= 50,
        "{seen:?}"
    );
    // Some bounded searches end at a plan dearer than the cheapest: they are not A*.
    assert!(seen.within_above > 0, "{seen:?}");
}

#[derive(Debug, Default)]
struct Counts {
    solved: usize,
    positive: usize,
    zero_cost: usize,
    conditional: usize,
    disjunctive: usize,
    states: usize,
    hmax_positive: usize,
    lmcut_above: usize,
    lmcut_exact: usize,
    dead: usize,
    dead_found: usize,
    negations_above: usize,
    expanded_blind: usize,
    expanded_lmcut: usize,
    within_above: usize,
}

fn task_of(domain: &str, problem: &str) -> (gsd::ground::Grounding, StateTask) {
    let d = gsd::pddl::parse_domain(&Source::new("d.pddl", domain.to_string())).expect("parses");
    let p = gsd::pddl::parse_problem(&Source::new("p.pddl", problem.to_string())).expect("parses");
    let g = plan::ground_task(&d, &p).expect("grounds");
    let model = &g.models[0];
    let task = StateTask::new(&g.table, model, &model.init);
    (g, task)
}

/// Blind search, h^max and LM-cut each find a plan of cost `cost`.
fn solves_to_cost_with_every_heuristic(task: &StateTask, model: &GroundModel, cost: u64) {
    for h in ALL {
        let s = plan::search_with(task, model, budget(), h).expect("search");
        assert_eq!(s.solution.map(|s| s.cost), Some(cost), "{h:?}");
    }
}

/// One action of cost 1 whose two conditional effects give both goal atoms: LM-cut must
/// charge the action once (h = 1 = h*), not once per effect (2).
#[test]
fn lmcut_charges_an_action_once_for_two_conditional_effects() {
    let domain = "(define (domain d) (:requirements :strips :conditional-effects :action-costs)
  (:predicates (p) (q) (r))
  (:functions (total-cost) - number)
  (:action a :parameters () :precondition ()
    :effect (and (when (p) (q)) (when (p) (r)) (increase (total-cost) 1))))";
    let problem = "(define (problem x) (:domain d) (:init (p) (= (total-cost) 0))
  (:goal (and (q) (r))) (:metric minimize (total-cost)))";
    let (g, task) = task_of(domain, problem);
    let mut r = Relaxed::new(&task);
    assert_eq!(r.hmax(&task.init), 1);
    assert_eq!(r.lmcut(&task.init), 1);
    let s = plan::search_with(&task, &g.models[0], budget(), Heuristic::Lmcut).expect("search");
    assert_eq!(s.solution.map(|s| s.cost), Some(1));
}

/// Zero-cost actions around the costly ones: LM-cut finds the two unit landmarks (h = 2 > h^max
/// = 1), and a goal reachable only through zero-cost actions has h = 0.
#[test]
fn lmcut_with_zero_cost_actions() {
    let domain = "(define (domain d) (:requirements :strips :action-costs)
  (:predicates (s) (a) (b) (g1) (g2) (free))
  (:functions (total-cost) - number)
  (:action start :parameters () :precondition (s) :effect (and (a) (b) (increase (total-cost) 0)))
  (:action x :parameters () :precondition (a) :effect (and (g1) (increase (total-cost) 1)))
  (:action y :parameters () :precondition (b) :effect (and (g2) (increase (total-cost) 1)))
  (:action z :parameters () :precondition (s) :effect (and (free) (increase (total-cost) 0))))";
    let problem = |goal: &str| {
        format!(
            "(define (problem x) (:domain d) (:init (s) (= (total-cost) 0)) (:goal {goal}) (:metric minimize (total-cost)))"
        )
    };
    let (g, task) = task_of(domain, &problem("(and (g1) (g2))"));
    let mut r = Relaxed::new(&task);
    assert_eq!(r.hmax(&task.init), 1);
    assert_eq!(r.lmcut(&task.init), 2);
    solves_to_cost_with_every_heuristic(&task, &g.models[0], 2);
    let (_, task) = task_of(domain, &problem("(free)"));
    let mut r = Relaxed::new(&task);
    assert_eq!((r.hmax(&task.init), r.lmcut(&task.init)), (0, 0));
    // Unreachable in the relaxation: ∞ for both, and no plan.
    let (g, task) = task_of(
        &domain.replace("(s) (a)", "(s) (a) (never)"),
        &problem("(never)"),
    );
    let mut r = Relaxed::new(&task);
    assert_eq!((r.hmax(&task.init), r.lmcut(&task.init)), (INF, INF));
    let s = plan::search_with(&task, &g.models[0], budget(), Heuristic::Lmcut).expect("search");
    assert_eq!((s.solution, s.expanded), (None, 0));
}

/// A robot on a 3×3 grid that marks each cell it steps on, with every cell marked as the
/// goal. Each of the 8 unmarked cells needs a step of its own, and a snake path takes 8
/// steps, so h* = h+ = 8; the farthest cell is 4 steps away, so h^max = 4. LM-cut reaches 8
/// only if each round cuts the steps into one cell: with the supporter ties broken towards the
/// goal zone's border (as Fast Downward does), the round after a cell's steps became free
/// cuts another cell's steps, not the steps into the cells next to it, which would also pay
/// for those cells (classic tie-breaking gives 4 here).
#[test]
fn lmcut_cuts_each_cell_of_a_grid_tour_once() {
    let domain = "(define (domain tour) (:requirements :strips)
  (:predicates (at ?c) (seen ?c) (adj ?a ?b))
  (:action step :parameters (?a ?b) :precondition (and (at ?a) (adj ?a ?b))
    :effect (and (at ?b) (not (at ?a)) (seen ?b))))";
    let cells: Vec<(i32, i32)> = (0..3).flat_map(|x| (0..3).map(move |y| (x, y))).collect();
    let name = |(x, y): (i32, i32)| format!("c{x}{y}");
    let mut adj = String::new();
    for &(x, y) in &cells {
        for (a, b) in [(x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)] {
            if (0..3).contains(&a) && (0..3).contains(&b) {
                adj += &format!("(adj {} {}) ", name((x, y)), name((a, b)));
            }
        }
    }
    let objects: Vec<String> = cells.iter().map(|&c| name(c)).collect();
    let goal: Vec<String> = objects.iter().map(|c| format!("(seen {c})")).collect();
    let problem = format!(
        "(define (problem p) (:domain tour) (:objects {}) (:init (at c00) (seen c00) {adj}) (:goal (and {})))",
        objects.join(" "),
        goal.join(" ")
    );
    let (g, task) = task_of(domain, &problem);
    let mut r = Relaxed::new(&task);
    assert_eq!(r.hmax(&task.init), 4);
    assert_eq!(r.lmcut(&task.init), 8);
    solves_to_cost_with_every_heuristic(&task, &g.models[0], 8);
}

#[test]
fn astar_stops_at_the_memory_limit() {
    let domain = "(define (domain d) (:requirements :strips)
  (:predicates (on ?x))
  (:action set :parameters (?x) :precondition () :effect (on ?x)))";
    let problem = "(define (problem p) (:domain d) (:objects a b c) (:init) (:goal (and (on a) (on b) (on c))))";
    for h in [Heuristic::Hmax, Heuristic::Lmcut] {
        let budget = Budget {
            max_states: usize::MAX,
            memory: gsd::limits::MemoryLimit { bytes: 64 },
            cancel: None,
        };
        let r = plan::solve_text_with(
            domain,
            problem,
            (Path::new("d.pddl"), Path::new("p.pddl")),
            budget,
            h,
        );
        assert!(
            matches!(
                r,
                Err(PlanError::Interrupted(Interrupt::MemoryLimit { .. }))
            ),
            "{h:?}: {r:?}"
        );
        let r = plan::solve_text_with(
            domain,
            problem,
            (Path::new("d.pddl"), Path::new("p.pddl")),
            Budget::states(MAX_STATES, None),
            h,
        )
        .map(|s| s.solution.map(|s| s.cost));
        assert!(matches!(r, Ok(Some(3))), "{h:?}: {r:?}");
    }
}

// ---------------------------------------------------------------------------------------
// The compiled tasks of the samples.

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn solve(c: &Compiled, h: Heuristic) -> Search {
    plan::solve_text_with(
        c.domain(),
        c.problem(),
        (Path::new("domain.pddl"), Path::new("problem.pddl")),
        budget(),
        h,
    )
    .unwrap_or_else(|e| panic!("the compiled task does not solve: {e}"))
}

/// The plan of `s` replayed on the compiled task's own grounding.
fn replay_compiled(c: &Compiled, s: &Search, what: &str) {
    let Some(sol) = &s.solution else { return };
    let (g, task) = task_of(c.domain(), c.problem());
    replay(&task, &g.models[0], &sol.plan, sol.cost, what);
}

#[test]
fn compiled_samples_solve_to_the_same_cost_with_each_heuristic() {
    let mut names: Vec<PathBuf> = std::fs::read_dir(root().join("samples"))
        .expect("samples")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.join("pair.toml").exists())
        .collect();
    names.sort();
    assert!(names.len() >= 5);
    let mut tasks = 0;
    for path in names {
        let pair = pair::load_manifest(&path, &Disk).expect("loads");
        let n = pair.modifications.len() as u32;
        let mut compiled = Vec::new();
        for design in [Design::empty(), Design::new((0..n).collect())] {
            for flat in [false, true] {
                for bound in [Bound::Lower, Bound::Upper] {
                    let c = compile::bound_task(&pair, &design, bound, flat, Costs::Exact)
                        .expect("compiles");
                    compiled.push((format!("{bound:?} flat={flat} {design:?}"), c));
                }
            }
        }
        for tau in 0..=2 {
            for flat in [false, true] {
                let c = compile::design_task(&pair, tau, &[], flat).expect("compiles");
                compiled.push((format!("design {tau} flat={flat}"), c));
            }
        }
        for (what, c) in &compiled {
            let what = format!("{}: {what}", pair.name);
            let blind = solve(c, Heuristic::Blind);
            for h in [Heuristic::Hmax, Heuristic::Lmcut] {
                let s = solve(c, h);
                assert_eq!(
                    s.solution.as_ref().map(|s| s.cost),
                    blind.solution.as_ref().map(|s| s.cost),
                    "{what}: {h:?}"
                );
                replay_compiled(c, &s, &format!("{what}: {h:?}"));
            }
            tasks += 1;
        }
    }
    assert!(tasks >= 70, "{tasks} compiled tasks");
}

#[test]
fn cli_plan_heuristic_flag() {
    let tmp = tempfile::tempdir().expect("tempdir");
    assert_cmd::Command::cargo_bin("gsd")
        .expect("binary")
        .current_dir(root())
        .args(["compile", "samples/greenhouse", "--bound", "upper", "-o"])
        .arg(tmp.path())
        .assert()
        .success();
    let (d, p) = (
        tmp.path().join("domain.pddl"),
        tmp.path().join("problem.pddl"),
    );
    let mut costs = Vec::new();
    for h in ["blind", "hmax", "lmcut"] {
        let out = assert_cmd::Command::cargo_bin("gsd")
            .expect("binary")
            .arg("plan")
            .arg(&d)
            .arg(&p)
            .args(["--json", "--heuristic", h])
            .assert()
            .success()
            .get_output()
            .stdout
            .clone();
        let v: serde_json::Value = serde_json::from_slice(&out).expect("json");
        assert_eq!(v["status"], "solved", "{v}");
        assert_eq!(v["heuristic"], h, "{v}");
        assert!(v["expanded"].as_u64().is_some_and(|e| e > 0), "{v}");
        costs.push(v["cost"].as_u64().expect("cost"));
    }
    assert!(costs.windows(2).all(|w| w[0] == w[1]), "{costs:?}");
    assert_cmd::Command::cargo_bin("gsd")
        .expect("binary")
        .arg("plan")
        .arg(&d)
        .arg(&p)
        .args(["--heuristic", "ff"])
        .assert()
        .code(2);
}

/// A hoist that lifts a crate off a surface (a pallet or a crate) and drops it on a clear
/// surface at the crate's place. `(drop c c p)` needs `(lifting c)` and `(at c p)`, two
/// places of one crate: a mutex group.
const HOIST: &str = "(define (domain hoist) (:requirements :strips)
 (:predicates (at ?c ?p) (on ?c ?s) (clear ?s) (lifting ?c) (free))
 (:action lift :parameters (?c ?s ?p)
  :precondition (and (at ?c ?p) (on ?c ?s) (clear ?c) (free))
  :effect (and (lifting ?c) (clear ?s) (not (at ?c ?p)) (not (on ?c ?s)) (not (clear ?c)) (not (free))))
 (:action drop :parameters (?c ?s ?p)
  :precondition (and (lifting ?c) (clear ?s) (at ?s ?p))
  :effect (and (not (lifting ?c)) (at ?c ?p) (on ?c ?s) (clear ?c) (free) (not (clear ?s)))))";

/// Dropping the actions whose precondition holds two atoms of one mutex group (as Fast
/// Downward's translator does; `gsd plan` and `main` plan on such tasks) changes no search: on
/// random hoist tasks ([`HOIST`]), no dropped action applies in any state reachable from the
/// initial state (explored here with every action), blind search stores and expands the same
/// states to the same cost, and each heuristic finds that cost on the smaller task.
#[test]
fn dropping_mutex_preconditions_changes_no_search() {
    let d = gsd::pddl::parse_domain(&Source::new("hoist.pddl", HOIST.to_string())).expect("domain");
    let mut dropped = 0;
    common::for_random_cases(60, |rng| {
        let (places, crates) = (1 + rng.below(2), 2 + rng.below(3));
        // Each crate on a pallet (one per place) or on a crate still clear at that place.
        let stacks = |rng: &mut Rng| -> Vec<String> {
            let mut clear: Vec<(String, usize)> =
                (0..places).map(|p| (format!("q{p}"), p)).collect();
            let mut atoms = Vec::new();
            for c in 0..crates {
                let (under, p) = clear.remove(rng.below(clear.len()));
                atoms.push(format!("(on c{c} {under})"));
                atoms.push(format!("(at c{c} l{p})"));
                clear.push((format!("c{c}"), p));
            }
            atoms.extend(clear.iter().map(|(s, _)| format!("(clear {s})")));
            atoms
        };
        let mut init = stacks(rng);
        init.extend((0..places).map(|p| format!("(at q{p} l{p})")));
        init.push("(free)".into());
        let goal: Vec<String> = stacks(rng)
            .into_iter()
            .filter(|a| a.starts_with("(on") && rng.chance(60))
            .collect();
        let objects: Vec<String> = (0..places)
            .flat_map(|p| [format!("q{p}"), format!("l{p}")])
            .chain((0..crates).map(|c| format!("c{c}")))
            .collect();
        let text = format!(
            "(define (problem p) (:domain hoist) (:objects {}) (:init {}) (:goal (and {})))",
            objects.join(" "),
            init.join(" "),
            goal.join(" ")
        );
        let p = gsd::pddl::parse_problem(&Source::new("p.pddl", text.clone())).expect("problem");
        let g = plan::ground_task(&d, &p).expect("grounds");
        let model = &g.models[0];
        let groups = gsd::ground::mutex::MutexGroups::find(&g.table, &g.models);
        let holding = groups.vars_holding_in(&g.table, &model.init);
        let full = StateTask::new(&g.table, model, &model.init);
        let pruned = StateTask::new(&g.table, model, &model.init)
            .without_mutex_preconditions(g.table.num_vars(), &holding);
        let kept: Vec<u32> = pruned.actions.iter().map(|a| a.index).collect();
        let gone: Vec<_> = full
            .actions
            .iter()
            .filter(|a| !kept.contains(&a.index))
            .collect();
        dropped += gone.len();
        let graph = explore(&full);
        for s in 0..graph.edges.len() {
            let state = graph.store.get(s as u32);
            for a in &gone {
                assert!(
                    !StateTask::applicable(a, &state),
                    "{text}: dropped {} applies in a reachable state",
                    model.actions[a.index as usize].name
                );
            }
        }
        let (a, b) = (
            plan::search_with(&full, model, budget(), Heuristic::Blind).expect("full"),
            plan::search_with(&pruned, model, budget(), Heuristic::Blind).expect("pruned"),
        );
        let cost = a.solution.as_ref().map(|s| s.cost);
        assert_eq!(
            (cost, a.expanded, a.states),
            (b.solution.as_ref().map(|s| s.cost), b.expanded, b.states),
            "{text}"
        );
        for h in [Heuristic::Hmax, Heuristic::Lmcut] {
            let s = plan::search_with(&pruned, model, budget(), h).expect("search");
            assert_eq!(s.solution.as_ref().map(|s| s.cost), cost, "{text}: {h:?}");
        }
    });
    // (drop c c p) for every crate of every task, at least.
    assert!(dropped >= 2 * 60, "only {dropped} actions dropped");
}

/// FF's relaxed plan from h^add's supporters, and its helpful actions: the goal `door` needs
/// `key` (grabbed at `b`) and the robot at `c`. From `a` the relaxed plan is both walks, the
/// grab and the opening (4 actions), and starts with both walks; the distraction is in no
/// relaxed plan. From `b` it starts with grabbing the key and walking back towards `c`. With
/// the key already held, only the walks and the opening are left (3). With `lamp` in the goal
/// too, which needs the key again, FF counts the grab once (5 actions) where h^add counts it
/// for both facts: 4 for `door` plus 3 for `lamp`.
#[test]
fn relaxed_plans_count_each_action_once_and_start_with_helpful_actions() {
    let domain = "(define (domain keys) (:requirements :strips)
  (:predicates (at-a) (at-b) (at-c) (key) (door) (lamp) (junk))
  (:action walk-ab :parameters () :precondition (at-a) :effect (and (at-b) (not (at-a))))
  (:action walk-ba :parameters () :precondition (at-b) :effect (and (at-a) (not (at-b))))
  (:action walk-ac :parameters () :precondition (at-a) :effect (and (at-c) (not (at-a))))
  (:action grab :parameters () :precondition (at-b) :effect (key))
  (:action open :parameters () :precondition (and (key) (at-c)) :effect (door))
  (:action light :parameters () :precondition (key) :effect (lamp))
  (:action distract :parameters () :precondition (at-a) :effect (junk)))";
    let problem = |init: &str, goal: &str| {
        format!("(define (problem p) (:domain keys) (:init {init}) (:goal {goal}))")
    };
    for (init, goal, want, length, hadd) in [
        ("(at-a)", "(door)", vec!["(walk-ab)", "(walk-ac)"], 4, 4),
        ("(at-b)", "(door)", vec!["(grab)", "(walk-ba)"], 4, 4),
        ("(at-b) (key)", "(door)", vec!["(walk-ba)"], 3, 3),
        (
            "(at-a)",
            "(and (door) (lamp))",
            vec!["(walk-ab)", "(walk-ac)"],
            5,
            7,
        ),
    ] {
        let (g, task) = task_of(domain, &problem(init, goal));
        let mut r = Relaxed::new(&task);
        let goal = r.goal_fact();
        let h = r.hadd_steps_until(&task.init, |f| f == goal)[goal];
        assert_eq!(h, hadd, "h^add from {init}");
        let mut helpful = Vec::new();
        assert_eq!(r.relaxed_plan(&[goal], &mut helpful), length, "from {init}");
        let mut names: Vec<&str> = helpful
            .iter()
            .map(|&a| g.models[0].actions[a as usize].name.as_str())
            .collect();
        names.sort_unstable();
        assert_eq!(names, want, "from {init}");
    }
}

/// Complement facts, by hand: a door that must not be locked. The plain relaxation drops
/// `(not (locked))` and sees the goal one step away; with complement facts it sees that the
/// lock must go first (cost 2 + 1), or that nothing can open it (∞: `lock` keeps `locked`
/// from being static, so the grounder keeps `leave`).
#[test]
fn relaxation_with_negations_sees_a_condition_that_must_become_false() {
    let domain = |unlock: &str| {
        format!(
            "(define (domain door) (:requirements :strips :negative-preconditions :action-costs)
  (:predicates (locked) (out))
  (:functions (total-cost))
  (:action leave :parameters () :precondition (not (locked))
    :effect (and (out) (increase (total-cost) 1)))
  (:action lock :parameters () :effect (and (locked) (increase (total-cost) 1)))
  {unlock})"
        )
    };
    let unlock = "(:action unlock :parameters () :precondition (locked)
    :effect (and (not (locked)) (increase (total-cost) 2)))";
    let problem = "(define (problem p) (:domain door) (:init (locked) (= (total-cost) 0))
  (:goal (out)) (:metric minimize (total-cost)))";
    for (unlock, plain, with) in [(unlock, 1, 3), ("", 1, INF)] {
        let (_, task) = task_of(&domain(unlock), problem);
        let h = |mut r: Relaxed| (r.hmax(&task.init), r.lmcut(&task.init));
        assert_eq!(h(Relaxed::new(&task)), (plain, plain), "plain, {unlock:?}");
        assert_eq!(
            h(Relaxed::with_negations(&task)),
            (with, with),
            "with negations, {unlock:?}"
        );
    }
}

/// LM-cut with complement facts, by hand: the cheap way out needs a door that is not locked
/// (true from the start: a complement fact of the state), the dear one a key. h* = 1
/// (`leave`); a cut that left `leave` out would give 5 (`climb`).
#[test]
fn lmcut_with_negations_starts_its_cuts_from_the_complement_facts() {
    let domain =
        "(define (domain door) (:requirements :strips :negative-preconditions :action-costs)
  (:predicates (locked) (key) (out))
  (:functions (total-cost))
  (:action leave :parameters () :precondition (not (locked))
    :effect (and (out) (increase (total-cost) 1)))
  (:action climb :parameters () :precondition (key)
    :effect (and (out) (increase (total-cost) 5)))
  (:action lock :parameters () :effect (and (locked) (increase (total-cost) 1))))";
    let problem = "(define (problem p) (:domain door) (:init (key) (= (total-cost) 0))
  (:goal (out)) (:metric minimize (total-cost)))";
    let (_, task) = task_of(domain, problem);
    let mut r = Relaxed::with_negations(&task);
    assert_eq!((r.hmax(&task.init), r.lmcut(&task.init)), (1, 1));
}

/// The lazy greedy search's preferred queue. A robot on a line of eight cells must reach the
/// last, and six one-way switches it may flip anywhere give 64 states per cell. The guide is
/// flat (1 everywhere), so without preferred actions the search takes states first in, first
/// out: breadth-first, through every switch setting of every cell before the goal, far more
/// than 50 evaluations. With the step forward preferred, the preferred queue (1,000 turns in a
/// row after the first value) follows the steps: one evaluation per cell before the last, 7,
/// and the goal is seen when the seventh step generates it.
#[test]
fn lazy_greedy_follows_its_preferred_actions() {
    use gsd::engine::lazy::lazy_greedy;
    use gsd::engine::targeted::GreedyEnd;
    let domain = "(define (domain line) (:requirements :strips)
  (:predicates (at ?c) (next ?a ?b) (off ?w) (on ?w))
  (:action step :parameters (?a ?b) :precondition (and (at ?a) (next ?a ?b))
    :effect (and (at ?b) (not (at ?a))))
  (:action flip :parameters (?w) :precondition (off ?w) :effect (and (on ?w) (not (off ?w)))))";
    let cells: Vec<String> = (0..8).map(|i| format!("c{i}")).collect();
    let switches: Vec<String> = (0..6).map(|i| format!("w{i}")).collect();
    let next: String = cells
        .windows(2)
        .map(|w| format!("(next {} {}) ", w[0], w[1]))
        .collect();
    let off: String = switches.iter().map(|w| format!("(off {w}) ")).collect();
    let problem = format!(
        "(define (problem p) (:domain line) (:objects {} {}) (:init (at c0) {next}{off}) (:goal (at c7)))",
        cells.join(" "),
        switches.join(" ")
    );
    let (g, task) = task_of(domain, &problem);
    let model = &g.models[0];
    let mut applicable = Vec::new();
    for prefer in [true, false] {
        let mut evaluations = 0;
        let mut guide = |s: &[u64], preferred: &mut Vec<u32>| {
            evaluations += 1;
            preferred.clear();
            if prefer {
                task.applicable_actions(s, &mut applicable);
                preferred.extend(applicable.iter().copied().filter(|&ai| {
                    let a = &task.actions[ai as usize];
                    model.actions[a.index as usize].name.starts_with("(step")
                }));
            }
            1
        };
        let mut reached = false;
        let (_, end) = lazy_greedy(&task, budget(), 10_000, 50, &mut guide, &mut |_, s| {
            reached = task.is_goal(s);
            !reached
        })
        .expect("search");
        if prefer {
            assert!(matches!(end, GreedyEnd::Stopped) && reached);
            assert_eq!(evaluations, 7, "one evaluation per cell before the last");
        } else {
            assert!(matches!(end, GreedyEnd::Capped) && !reached);
        }
    }
}
