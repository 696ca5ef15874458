//! The closed loop of SPEC §4: the built-in planner's optimal cost on each compiled task
//! equals the engine's bound (an independent computation: explicit final-state sets), for
//! every sample and for random small pairs, ordered and flattened; the design compilation has
//! a plan iff brute force over the designs finds one of cost τ with MnGD = 0, and with
//! exclusions it enumerates exactly those designs; the priced design task's optimal cost is
//! the least cost of such a design, and with exclusions it enumerates every one of them in
//! order of cost. Fast Downward (`../shared/tools/fd-check`)
//! agrees on the samples where it can be installed.

use crate::common;

use common::{Rng, Shape, load_random, random_pair};
use gsd::compile::{self, Bound, Compiled, Costs};
use gsd::diag::Source;
use gsd::engine::{Engine, ExplicitEngine, Limits, Status};
use gsd::pair::{self, Design, Disk, Pair};
use std::collections::{BTreeSet, HashMap};
use std::path::{Path, PathBuf};
use std::sync::Arc;

const MAX_STATES: usize = 2_000_000;

thread_local! {
    /// One decoupled-search memo for every compiled task a test thread solves.
    static SHARED_MEMO: std::cell::RefCell<gsd::plan::decoupled::Memo> = Default::default();
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn samples() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(root().join("samples"))
        .expect("samples folder")
        .filter_map(|e| e.ok().map(|e| e.path().join("pair.toml")))
        .filter(|p| p.exists())
        .collect();
    v.sort();
    assert!(v.len() >= 5, "expected the five samples, found {v:?}");
    v
}

fn engine(pair: Pair) -> ExplicitEngine {
    ExplicitEngine::new(Arc::new(pair), Limits::default())
}

/// The built-in planner's optimal cost on a compiled task, `None` when it has no plan: on the
/// PDDL text, parsed and grounded, and on the task built without the text
/// ([`Compiled::search`], what `main` plans on), which must agree (cost and states expanded).
fn solve(c: &Compiled) -> Option<(u64, Vec<String>)> {
    let budget = gsd::engine::reach::Budget::states(MAX_STATES, None);
    let s = gsd::plan::solve_text(
        c.domain(),
        c.problem(),
        (Path::new("domain.pddl"), Path::new("problem.pddl")),
        budget,
    )
    .unwrap_or_else(|e| panic!("the compiled task does not solve: {e}\n{}", c.domain()));
    let direct = c
        .search(budget, gsd::plan::DEFAULT_HEURISTIC)
        .unwrap_or_else(|e| panic!("the task built without text does not solve: {e:?}"));
    // The same task with its actions in the same order: the same search, state for state.
    assert_eq!(
        (direct.solution.as_ref().map(|d| d.cost), direct.expanded),
        (s.solution.as_ref().map(|t| t.cost), s.expanded),
        "built without text and from the text, the optimal costs or the searches differ\n{}{}",
        c.domain(),
        c.problem()
    );
    // Decoupled search, the two copies as leaves: the same optimal cost, and it applies
    // to every task whose model actions are free.
    let decoupled = c
        .search_decoupled(
            &mut Default::default(),
            budget,
            gsd::plan::decoupled::Goal::Cheapest,
        )
        .unwrap_or_else(|e| panic!("decoupled search stopped: {e:?}"));
    match &decoupled {
        Some(d) => assert_eq!(
            d.solution.as_ref().map(|d| d.cost),
            s.solution.as_ref().map(|t| t.cost),
            "decoupled search's optimal cost differs\n{}{}",
            c.domain(),
            c.problem()
        ),
        None => assert_eq!(
            c.costs,
            Costs::Paper,
            "decoupled search refused an exact task"
        ),
    }
    // Again with every closure that stops at its exits searched for by the targeted search
    // at once, not only past `engine::TARGETED_AFTER` states (which these tasks rarely
    // reach): the exit states it finds must be every one the breadth-first search keeps.
    let targeted = c
        .search_decoupled(
            &mut gsd::plan::decoupled::Memo::with_targeted_after(0),
            budget,
            gsd::plan::decoupled::Goal::Cheapest,
        )
        .unwrap_or_else(|e| panic!("decoupled search stopped: {e:?}"));
    assert_eq!(
        targeted.map(|d| d.solution.map(|d| d.cost)),
        decoupled
            .as_ref()
            .map(|d| d.solution.as_ref().map(|d| d.cost)),
        "with targeted closures, the decoupled search's optimal cost differs\n{}{}",
        c.domain(),
        c.problem()
    );
    // Again with the memo of every decoupled search this thread ran before, on tasks of
    // this pair and of others: closures kept from them must be the ones this task needs.
    SHARED_MEMO.with_borrow_mut(|memo| {
        let shared = c
            .search_decoupled(memo, budget, gsd::plan::decoupled::Goal::Cheapest)
            .unwrap_or_else(|e| panic!("decoupled search stopped: {e:?}"));
        assert_eq!(
            shared.map(|d| d.solution.map(|d| d.cost)),
            decoupled.map(|d| d.solution.map(|d| d.cost)),
            "with a memo of other tasks, the decoupled search's optimal cost differs\n{}{}",
            c.domain(),
            c.problem()
        );
    });
    // Within a bound: a plan at the optimum's cost or less, none below it.
    if let Some(best) = s.solution.as_ref().map(|t| t.cost)
        && c.costs == Costs::Exact
    {
        let within = |bound: u64| {
            c.search_decoupled(
                &mut Default::default(),
                budget,
                gsd::plan::decoupled::Goal::Within(bound),
            )
            .expect("decoupled search within a bound")
            .expect("splits")
            .solution
            .map(|p| p.cost)
        };
        let at = within(best);
        assert!(
            at.is_some_and(|cost| cost <= best),
            "within {best}: {at:?}\n{}{}",
            c.domain(),
            c.problem()
        );
        if best > 0 {
            assert_eq!(within(best - 1), None, "a plan below the optimum {best}");
        }
    }
    s.solution.map(|s| (s.cost, s.plan))
}

/// Every subset of the candidates.
fn all_designs(pair: &Pair) -> Vec<Design> {
    let n = pair.modifications.len() as u32;
    (0u32..1 << n)
        .map(|mask| Design::new((0..n).filter(|i| mask >> i & 1 == 1).collect()))
        .collect()
}

/// Compiled lower and upper bounds, ordered and flattened, against the engine. Returns
/// whether both models had a plan.
fn check_bounds(eng: &ExplicitEngine, design: &Design, costs: Costs, what: &str) -> bool {
    let pair = eng.pair();
    let b = eng.bounds(design).expect("engine");
    for flat in [false, true] {
        for bound in [Bound::Lower, Bound::Upper] {
            let c = compile::bound_task(pair, design, bound, flat, costs).expect("compiles");
            assert_eq!(c.fluents, b.fluents, "{what}: |F|");
            let expected = match bound {
                Bound::Lower => b.lower_value(),
                Bound::Upper => b.upper_value(),
            };
            let got = solve(&c).map(|(cost, _)| {
                c.bound_from_cost(cost)
                    .unwrap_or_else(|| panic!("{what}: cost {cost} is no bound"))
            });
            assert_eq!(
                got,
                expected,
                "{what}: {bound:?} flat={flat} costs={costs:?} design={:?} status={:?}",
                pair.design_names(design),
                b.status
            );
        }
    }
    b.status == Status::Ok
}

/// Per budget τ, the designs of cost exactly τ after which both models have a plan and
/// MnGD = 0, by brute force with the engine.
fn qualifying(eng: &ExplicitEngine) -> HashMap<u64, BTreeSet<Design>> {
    let pair = eng.pair();
    let mut out: HashMap<u64, BTreeSet<Design>> = HashMap::new();
    for d in all_designs(pair) {
        let b = eng.bounds(&d).expect("engine");
        if b.lower_value() == Some(0) {
            out.entry(pair.design_cost(&d)).or_default().insert(d);
        }
    }
    out
}

/// The design compilation for every budget up to `max_budget`: solvable iff brute force
/// says so, and with exclusions it finds exactly the qualifying designs, each once.
fn check_design(eng: &ExplicitEngine, max_budget: u64, flats: &[bool], what: &str) -> usize {
    let pair = eng.pair();
    let want = qualifying(eng);
    let mut found_total = 0;
    for tau in 0..=max_budget {
        let expected = want.get(&tau).cloned().unwrap_or_default();
        for &flat in flats {
            let mut found = BTreeSet::new();
            let mut excluded = Vec::new();
            loop {
                let c = compile::design_task(pair, tau, &excluded, flat).expect("compiles");
                let Some((_, plan)) = solve(&c) else { break };
                let d = compile::design_of_plan(&c, &plan);
                assert!(
                    expected.contains(&d) && !found.contains(&d),
                    "{what}: tau={tau} flat={flat}: the plan chose {:?}, brute force allows {:?}, found before {:?}",
                    pair.design_names(&d),
                    expected
                        .iter()
                        .map(|d| pair.design_names(d))
                        .collect::<Vec<_>>(),
                    found
                        .iter()
                        .map(|d| pair.design_names(d))
                        .collect::<Vec<_>>()
                );
                found.insert(d.clone());
                excluded.push(d);
            }
            assert_eq!(found, expected, "{what}: tau={tau} flat={flat}");
            found_total += found.len();
        }
    }
    check_priced(eng, &want, flats, what);
    found_total
}

/// The priced design task (no budget, each design action at its modification's cost), with
/// the designs it found excluded one after another: each optimal cost is the least cost of a
/// qualifying design left, the plan chooses one of that cost, and the loop ends with every
/// qualifying design of every cost found once.
fn check_priced(
    eng: &ExplicitEngine,
    want: &HashMap<u64, BTreeSet<Design>>,
    flats: &[bool],
    what: &str,
) {
    let pair = eng.pair();
    let all: BTreeSet<&Design> = want.values().flatten().collect();
    for &flat in flats {
        let mut excluded: Vec<Design> = Vec::new();
        loop {
            let c = compile::design_task_priced(pair, &excluded, flat).expect("compiles");
            let left = all.iter().filter(|d| !excluded.contains(d));
            let cheapest = left.map(|d| pair.design_cost(d)).min();
            let Some((cost, plan)) = solve(&c) else {
                assert_eq!(cheapest, None, "{what}: flat={flat}: no plan, designs left");
                break;
            };
            let d = compile::design_of_plan(&c, &plan);
            assert_eq!(Some(cost), cheapest, "{what}: flat={flat}: optimal cost");
            assert!(
                all.contains(&d) && !excluded.contains(&d) && pair.design_cost(&d) == cost,
                "{what}: flat={flat}: the plan chose {:?} at cost {cost}",
                pair.design_names(&d)
            );
            excluded.push(d);
        }
        assert_eq!(excluded.len(), all.len(), "{what}: flat={flat}");
    }
}

#[test]
fn samples_closed_loop() {
    for path in samples() {
        let pair = pair::load_manifest(&path, &Disk).expect("sample loads");
        let name = pair.name.clone();
        let max_budget = pair.modifications.iter().map(|m| m.cost).sum::<u64>();
        let eng = engine(pair);
        for d in all_designs(eng.pair()) {
            check_bounds(&eng, &d, Costs::Exact, &name);
        }
        check_design(&eng, max_budget, &[false, true], &name);
    }
}

#[test]
fn paper_costs_give_the_same_bounds_or_refuse() {
    let mut accepted = 0;
    for path in samples() {
        let pair = pair::load_manifest(&path, &Disk).expect("sample loads");
        let n = pair.grounding.table.len();
        // Independently: n checks of 4^n + 1 and two plans of under 2^n steps, in i32.
        let worst = n as u128 * ((1u128 << (2 * n)) + 1) + (1u128 << (n + 1));
        let fits = worst <= i32::MAX as u128;
        match compile::bound_task(&pair, &Design::empty(), Bound::Upper, false, Costs::Paper) {
            Ok(c) => {
                assert!(fits, "{}: paper costs accepted for |F| = {n}", pair.name);
                assert_eq!(c.check_cost, (1u64 << (2 * n)) + 1);
                accepted += 1;
                let eng = engine(pair);
                for d in all_designs(eng.pair()) {
                    check_bounds(&eng, &d, Costs::Paper, "paper");
                }
            }
            Err(e) => {
                assert!(!fits, "{}: refused for |F| = {n}: {e}", pair.name);
                assert!(e.message.contains("overflow"), "{e}");
            }
        }
    }
    assert!(
        accepted >= 3,
        "too few samples small enough for paper costs"
    );
    let many = pair::load_manifest(&root().join("samples/many-finals"), &Disk).expect("loads");
    assert_eq!(many.grounding.table.len(), 14);
    let e = compile::bound_task(&many, &Design::empty(), Bound::Lower, true, Costs::Paper)
        .expect_err("14 atoms overflow the paper's costs");
    assert!(e.to_string().contains("--costs exact"), "{e}");
}

#[test]
fn output_is_deterministic() {
    for path in samples() {
        let texts = |_: u8| {
            let pair = pair::load_manifest(&path, &Disk).expect("loads");
            let all = Design::new((0..pair.modifications.len() as u32).collect());
            let mut v = Vec::new();
            for flat in [false, true] {
                for bound in [Bound::Lower, Bound::Upper] {
                    let c = compile::bound_task(&pair, &all, bound, flat, Costs::Exact)
                        .expect("compiles");
                    v.push(c.domain().to_string() + c.problem());
                }
                let c = compile::design_task(&pair, 2, &[Design::new(vec![0])], flat)
                    .expect("compiles");
                v.push(c.domain().to_string() + c.problem());
            }
            v
        };
        assert_eq!(texts(0), texts(1), "{}", path.display());
    }
}

const RANDOM_PAIRS: u64 = 240;

#[test]
fn random_pairs_closed_loop() {
    let (mut ok, mut designs_found, mut with_mods) = (0, 0, 0);
    let mut seed = 0;
    common::for_random_cases(RANDOM_PAIRS as u32, |rng| {
        seed += 1;
        let pair = load_random(&random_pair(rng, None));
        let what = format!("random pair {seed}");
        let n_mods = pair.modifications.len() as u32;
        let max_budget = pair
            .modifications
            .iter()
            .map(|m| m.cost)
            .sum::<u64>()
            .min(4);
        let eng = engine(pair);
        if check_bounds(&eng, &Design::empty(), Costs::Exact, &what) {
            ok += 1;
        }
        if n_mods > 0 {
            with_mods += 1;
            let d = Design::new((0..n_mods).filter(|_| rng.chance(50)).collect());
            check_bounds(&eng, &d, Costs::Exact, &what);
        }
        if seed % 4 == 0 {
            check_bounds(&eng, &Design::empty(), Costs::Paper, &what);
        }
        let flats: &[bool] = if seed % 2 == 0 {
            &[false, true]
        } else {
            &[false]
        };
        designs_found += check_design(&eng, max_budget, flats, &what);
    });
    eprintln!(
        "{RANDOM_PAIRS} random pairs: {ok} with both models solvable, {with_mods} with modifications, {designs_found} designs enumerated"
    );
    // The generator must produce enough pairs where the comparison has numbers in it.
    assert!(ok >= RANDOM_PAIRS as usize / 4, "only {ok} solvable pairs");
    assert!(designs_found >= 100, "only {designs_found} designs found");
}

#[test]
fn disjunctive_goal_is_refused() {
    let pair = load_random(&random_pair(&mut Rng::seeded(7), Some("(or (p0) (p1))")));
    assert_eq!(
        pair.grounding.models[0].goal.disjuncts.len(),
        2,
        "the goal should stay disjunctive"
    );
    let e = compile::bound_task(&pair, &Design::empty(), Bound::Lower, false, Costs::Exact)
        .expect_err("disjunctive goals are refused");
    assert!(e.message.contains("conjunctive"), "{e}");
    assert!(compile::design_task(&pair, 1, &[], false).is_err());
}

// ---------------------------------------------------------------------------------------
// The planner alone, with action costs.

/// A random single task with costs 0..3 per action.
fn random_cost_task(rng: &mut Rng) -> (String, String) {
    let shape = Shape {
        nullary: 2 + rng.below(3),
        unary: rng.below(2),
    };
    let actions: Vec<String> = (0..2 + rng.below(5))
        .map(|i| {
            let a = shape.action(rng, &format!("a{i}"));
            let cost = rng.below(4);
            // `... :effect (and X))\n` becomes `... :effect (and X (increase (total-cost) c)))\n`.
            let body = a.trim_end().strip_suffix("))").expect("action text");
            format!("{body} (increase (total-cost) {cost})))\n")
        })
        .collect();
    let domain = shape.domain(&actions, true);
    let atoms = shape.ground_atoms();
    let init: Vec<String> = atoms.iter().filter(|_| rng.chance(40)).cloned().collect();
    let goal = atoms[rng.below(atoms.len())].clone();
    let problem = format!(
        "(define (problem rnd-p) (:domain rnd) (:objects o1 o2)\n  (:init {} (= (total-cost) 0))\n  (:goal {goal})\n  (:metric minimize (total-cost)))\n",
        init.join(" ")
    );
    (domain, problem)
}

/// Every reachable state and the goal states among them, by plain breadth-first search.
struct Explored {
    store: gsd::engine::reach::StateStore,
    goals: Vec<u32>,
}

fn explore_all(task: &gsd::engine::task::StateTask) -> Explored {
    use gsd::engine::task::StateTask;
    let mut store = gsd::engine::reach::StateStore::new(task.codec.clone());
    store.insert(&task.init);
    let (mut goals, mut next, mut i) = (Vec::new(), vec![0u64; task.words], 0);
    while i < store.len() {
        let cur = store.get(i as u32).to_vec();
        if task.is_goal(&cur) {
            goals.push(i as u32);
        }
        for a in &task.actions {
            if StateTask::applicable(a, &cur) {
                StateTask::apply(a, &cur, &mut next);
                store.insert(&next);
            }
        }
        i += 1;
    }
    Explored { store, goals }
}

#[test]
fn planner_is_optimal_with_costs() {
    use gsd::engine::task::StateTask;
    let (mut solved, mut nonzero) = (0, 0);
    let mut seed = 0;
    common::for_random_cases(300, |rng| {
        seed += 1;
        let (dt, pt) = random_cost_task(rng);
        let d = gsd::pddl::parse_domain(&Source::new("d.pddl", dt.clone()))
            .unwrap_or_else(|e| panic!("{e}\n{dt}"));
        let p = gsd::pddl::parse_problem(&Source::new("p.pddl", pt.clone()))
            .unwrap_or_else(|e| panic!("{e}\n{pt}"));
        let g = gsd::plan::ground_task(&d, &p).expect("grounds");
        let model = &g.models[0];
        let task = StateTask::new(&g.table, model, &model.init);
        let found = gsd::plan::search(
            &task,
            model,
            gsd::engine::reach::Budget::states(MAX_STATES, None),
        )
        .expect("search");
        // Independently: Bellman-Ford over the whole reachable graph, explored here without
        // the engine's shortcuts.
        let reach = explore_all(&task);
        let n = reach.store.len();
        let mut dist = vec![u64::MAX; n];
        dist[0] = 0;
        let mut next = vec![0u64; task.words];
        let mut changed = true;
        while changed {
            changed = false;
            for s in 0..n {
                if dist[s] == u64::MAX {
                    continue;
                }
                let cur = reach.store.get(s as u32).to_vec();
                for a in &task.actions {
                    if StateTask::applicable(a, &cur) {
                        StateTask::apply(a, &cur, &mut next);
                        let t = reach.store.find(&next).expect("reachable") as usize;
                        if dist[s] + a.cost < dist[t] {
                            dist[t] = dist[s] + a.cost;
                            changed = true;
                        }
                    }
                }
            }
        }
        let best = reach.goals.iter().map(|&i| dist[i as usize]).min();
        assert_eq!(
            found.solution.as_ref().map(|s| s.cost),
            best,
            "seed {seed}\n{dt}\n{pt}"
        );
        // The plan is valid and costs what it says.
        if let Some(sol) = &found.solution {
            solved += 1;
            nonzero += usize::from(sol.cost > 0);
            let mut state = task.init.clone();
            let mut cost = 0;
            for step in &sol.plan {
                let a = task
                    .actions
                    .iter()
                    .find(|a| {
                        &model.actions[a.index as usize].name == step
                            && StateTask::applicable(a, &state)
                    })
                    .unwrap_or_else(|| panic!("seed {seed}: {step} is not applicable"));
                StateTask::apply(a, &state.clone(), &mut state);
                cost += a.cost;
            }
            assert!(
                task.is_goal(&state),
                "seed {seed}: the plan does not reach the goal"
            );
            assert_eq!(cost, sol.cost, "seed {seed}");
        }
    });
    assert!(
        solved >= 100 && nonzero >= 50,
        "{solved} solved, {nonzero} with a positive cost"
    );
}

#[test]
fn planner_stops_when_cancelled() {
    let (dt, pt) = random_cost_task(&mut Rng::seeded(1));
    let d = gsd::pddl::parse_domain(&Source::new("d.pddl", dt)).expect("parses");
    let p = gsd::pddl::parse_problem(&Source::new("p.pddl", pt)).expect("parses");
    let g = gsd::plan::ground_task(&d, &p).expect("grounds");
    let flag = std::sync::atomic::AtomicBool::new(true);
    assert_eq!(
        gsd::plan::search_grounding(
            &g,
            gsd::engine::reach::Budget::states(MAX_STATES, Some(&flag))
        ),
        Err(gsd::engine::reach::Interrupt::Cancelled)
    );
}

// ---------------------------------------------------------------------------------------
// The command line, end to end.

fn gsd() -> assert_cmd::Command {
    let mut c = assert_cmd::Command::cargo_bin("gsd").expect("binary");
    c.current_dir(root());
    c
}

/// `gsd plan D P --json`, which must succeed.
fn plan_json(domain: &Path, problem: &Path) -> serde_json::Value {
    let out = gsd()
        .arg("plan")
        .arg(domain)
        .arg(problem)
        .arg("--json")
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    json_of(&out)
}

fn json_of(out: &[u8]) -> serde_json::Value {
    serde_json::from_slice(out).unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(out)))
}

#[test]
fn cli_compile_then_plan() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let pair = pair::load_manifest(&root().join("samples/greenhouse"), &Disk).expect("loads");
    let eng = engine(pair);
    let design = eng
        .pair()
        .design_from_names(&["cover-lamps"])
        .expect("named");
    let b = eng.bounds(&design).expect("engine");
    for (bound, flat) in [("lower", false), ("upper", true)] {
        let dir = tmp.path().join(format!("{bound}{flat}"));
        let mut cmd = gsd();
        cmd.args(["compile", "samples/greenhouse", "--bound", bound, "--apply"])
            .arg("cover-lamps")
            .arg("-o")
            .arg(&dir)
            .arg("--json");
        if flat {
            cmd.arg("--flat");
        }
        let out = cmd.assert().success().get_output().stdout.clone();
        let v = json_of(&out);
        let keys: Vec<&String> = v.as_object().expect("object").keys().collect();
        assert_eq!(
            keys.len(),
            5,
            "{v}: domain, problem, fluents, bound, bound_from_cost"
        );
        assert_eq!(v["fluents"], b.fluents);
        assert_eq!(v["bound"], bound);
        let p = plan_json(
            Path::new(v["domain"].as_str().expect("path")),
            Path::new(v["problem"].as_str().expect("path")),
        );
        assert_eq!(p["status"], "solved");
        let cost = p["cost"].as_u64().expect("cost") as usize;
        match v["bound_from_cost"].as_str() {
            Some("cost") => assert_eq!(Some(cost), b.lower_value()),
            Some("fluents - cost") => assert_eq!(Some(b.fluents - cost), b.upper_value()),
            other => panic!("bound_from_cost {other:?}"),
        }
    }
}

#[test]
fn cli_design_compilation_with_exclusions() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let pair = pair::load_manifest(&root().join("samples/greenhouse"), &Disk).expect("loads");
    let eng = engine(pair);
    let want: Vec<Vec<String>> = qualifying(&eng)
        .remove(&2)
        .unwrap_or_default()
        .iter()
        .map(|d| eng.pair().design_names(d))
        .collect();
    assert!(
        !want.is_empty(),
        "greenhouse has designs of cost 2 with MnGD = 0"
    );
    // Excluding all but the last leaves a plan; excluding all leaves none.
    for keep_last in [true, false] {
        let excluded = if keep_last {
            &want[..want.len() - 1]
        } else {
            &want[..]
        };
        let dir = tmp.path().join(format!("d{keep_last}"));
        let mut cmd = gsd();
        cmd.args(["compile", "samples/greenhouse", "--design", "2", "-o"])
            .arg(&dir);
        for d in excluded {
            cmd.arg("--exclude").arg(d.join(","));
        }
        cmd.assert().success();
        let p = plan_json(&dir.join("domain.pddl"), &dir.join("problem.pddl"));
        let expect = if keep_last { "solved" } else { "no-plan" };
        assert_eq!(p["status"], expect, "{p}");
        if keep_last {
            let chosen: BTreeSet<String> = p["plan"]
                .as_array()
                .expect("plan")
                .iter()
                .filter_map(|s| s.as_str())
                .filter(|s| s.starts_with("(design") && !s.starts_with("(design_"))
                .map(str::to_string)
                .collect();
            assert_eq!(chosen.len(), want[want.len() - 1].len(), "{p}");
        }
    }
    // `--design priced`: the plan costs the cheapest design with MnGD = 0, by brute force.
    let cheapest = *qualifying(&eng).keys().min().expect("a design");
    let dir = tmp.path().join("priced");
    gsd()
        .args(["compile", "samples/greenhouse", "--design", "priced", "-o"])
        .arg(&dir)
        .assert()
        .success();
    let p = plan_json(&dir.join("domain.pddl"), &dir.join("problem.pddl"));
    assert_eq!(p["cost"], cheapest, "{p}");
    let out = gsd()
        .args(["compile", "samples/greenhouse", "--design", "cheap", "-o"])
        .arg(&dir)
        .assert()
        .failure()
        .get_output()
        .clone();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("`priced`"), "{err}");
}

#[test]
fn cli_bad_input_and_limits() {
    gsd()
        .args(["plan", "no-such-domain.pddl", "no-such-problem.pddl"])
        .assert()
        .code(2);
    gsd()
        .args([
            "compile",
            "samples/greenhouse",
            "-o",
            "/nonexistent-dir-gsd/x",
        ])
        .assert()
        .code(2);
    let tmp = tempfile::tempdir().expect("tempdir");
    gsd()
        .args(["compile", "samples/many-finals", "--bound", "upper", "-o"])
        .arg(tmp.path())
        .assert()
        .success();
    gsd()
        .arg("plan")
        .arg(tmp.path().join("domain.pddl"))
        .arg(tmp.path().join("problem.pddl"))
        .args(["--max-states", "10"])
        .assert()
        .code(3);
}

// ---------------------------------------------------------------------------------------
// Fast Downward.

/// `cost N` or `no plan` from fd-check's last line; `Err` with the output otherwise.
fn fd_check(tool: &Path, dir: &Path, c: &Compiled) -> Result<Option<u64>, String> {
    std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
    let (d, p) = (dir.join("domain.pddl"), dir.join("problem.pddl"));
    std::fs::write(&d, c.domain()).map_err(|e| e.to_string())?;
    std::fs::write(&p, c.problem()).map_err(|e| e.to_string())?;
    let out = std::process::Command::new(tool)
        .arg(&d)
        .arg(&p)
        .output()
        .map_err(|e| e.to_string())?;
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    let last = text.lines().last().unwrap_or_default().trim().to_string();
    if last == "no plan" {
        Ok(None)
    } else if let Some(n) = last.strip_prefix("cost ") {
        n.parse().map(Some).map_err(|_| text.clone())
    } else {
        Err(format!("{text}{}", String::from_utf8_lossy(&out.stderr)))
    }
}

#[test]
#[ignore = "needs ../shared"]
fn fast_downward_agrees_on_the_samples() {
    let tool = root().join("../shared/tools/fd-check");
    if !tool.exists() {
        common::say_skipped(&format!("{} is absent", tool.display()));
        return;
    }
    let tmp = tempfile::tempdir().expect("tempdir");
    let mut runs = 0;
    for path in samples() {
        let pair = pair::load_manifest(&path, &Disk).expect("loads");
        let name = pair.name.clone();
        let eng = engine(pair);
        let pair = eng.pair();
        let b = eng.bounds(&Design::empty()).expect("engine");
        for flat in [false, true] {
            for bound in [Bound::Lower, Bound::Upper] {
                let c = compile::bound_task(pair, &Design::empty(), bound, flat, Costs::Exact)
                    .expect("compiles");
                let dir = tmp.path().join(format!("{name}-{bound:?}-{flat}"));
                let got = match fd_check(&tool, &dir, &c) {
                    Ok(v) => v,
                    Err(out) if runs == 0 && out.contains("could not install") => {
                        common::say_skipped(&format!(
                            "Fast Downward cannot be installed here:\n{out}"
                        ));
                        return;
                    }
                    Err(out) => panic!("{name}: fd-check failed:\n{out}"),
                };
                runs += 1;
                let want = match bound {
                    Bound::Lower => b.lower_value(),
                    Bound::Upper => b.upper_value(),
                };
                assert_eq!(
                    got.map(|cost| c.bound_from_cost(cost).expect("a bound")),
                    want,
                    "{name} {bound:?} flat={flat}"
                );
                eprintln!("fd-check {name} {bound:?} flat={flat}: {got:?} -> {want:?}");
            }
        }
        // The design compilation (conditional effects, exclusions) for the smallest budgets.
        let want = qualifying(&eng);
        for tau in 0..=2 {
            let c = compile::design_task(pair, tau, &[], false).expect("compiles");
            let dir = tmp.path().join(format!("{name}-design{tau}"));
            let got = fd_check(&tool, &dir, &c).unwrap_or_else(|o| panic!("{name}: {o}"));
            assert_eq!(got.is_some(), want.contains_key(&tau), "{name} tau={tau}");
        }
        // Priced: Fast Downward's optimal cost is the cheapest qualifying design's.
        let c = compile::design_task_priced(pair, &[], false).expect("compiles");
        let dir = tmp.path().join(format!("{name}-design-priced"));
        let got = fd_check(&tool, &dir, &c).unwrap_or_else(|o| panic!("{name}: {o}"));
        assert_eq!(got, want.keys().min().copied(), "{name} priced");
    }
}
