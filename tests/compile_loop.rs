//! The closed loop of SPEC §4: the built-in planner's optimal cost on each compiled task
//! equals the engine's bound (an independent computation: explicit final-state sets), for
//! every sample and for random small pairs, ordered and flattened; the design compilation has
//! a plan iff brute force over the designs finds one of cost τ with MnGD = 0, and with
//! exclusions it enumerates exactly those designs. Fast Downward (`../shared/tools/fd-check`)
//! agrees on the samples where it can be installed.

use gsd::compile::{self, Bound, Compiled, Costs};
use gsd::diag::{Diagnostic, Source};
use gsd::engine::{Engine, ExplicitEngine, Limits, Status};
use gsd::pair::{self, Design, Disk, FileSource, Pair};
use std::collections::{BTreeSet, HashMap};
use std::path::{Path, PathBuf};
use std::sync::Arc;

const MAX_STATES: usize = 2_000_000;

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

/// The built-in planner's optimal cost on a compiled task, `None` when it has no plan.
fn solve(c: &Compiled) -> Option<(u64, Vec<String>)> {
    let s = gsd::plan::solve_text(
        &c.domain,
        &c.problem,
        (Path::new("domain.pddl"), Path::new("problem.pddl")),
        MAX_STATES,
        None,
    )
    .unwrap_or_else(|e| panic!("the compiled task does not solve: {e}\n{}", c.domain));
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
    found_total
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
                    v.push(c.domain + &c.problem);
                }
                let c = compile::design_task(&pair, 2, &[Design::new(vec![0])], flat)
                    .expect("compiles");
                v.push(c.domain + &c.problem);
            }
            v
        };
        assert_eq!(texts(0), texts(1), "{}", path.display());
    }
}

// ---------------------------------------------------------------------------------------
// Random small pairs.

/// splitmix64: a fixed, seedable sequence.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn chance(&mut self, percent: u64) -> bool {
        self.next() % 100 < percent
    }
}

/// The shape of a random pair: 0-ary predicates `p0..`, unary `q0..` over objects o1, o2.
struct Shape {
    nullary: usize,
    unary: usize,
}

impl Shape {
    /// An atom inside an action; `param` says whether `?x` is bound.
    fn lifted(&self, rng: &mut Rng, param: bool) -> String {
        if param && self.unary > 0 && rng.chance(50) {
            format!("(q{} ?x)", rng.below(self.unary))
        } else {
            format!("(p{})", rng.below(self.nullary))
        }
    }
    fn ground_atoms(&self) -> Vec<String> {
        let mut v: Vec<String> = (0..self.nullary).map(|i| format!("(p{i})")).collect();
        for i in 0..self.unary {
            v.push(format!("(q{i} o1)"));
            v.push(format!("(q{i} o2)"));
        }
        v
    }
    fn action(&self, rng: &mut Rng, name: &str) -> String {
        let param = self.unary > 0 && rng.chance(50);
        let lit = |rng: &mut Rng, s: &Shape| {
            let a = s.lifted(rng, param);
            if rng.chance(30) {
                format!("(not {a})")
            } else {
                a
            }
        };
        let pre: Vec<String> = (0..rng.below(3)).map(|_| lit(rng, self)).collect();
        let mut eff: Vec<String> = (0..1 + rng.below(3)).map(|_| lit(rng, self)).collect();
        if rng.chance(25) {
            let c = lit(rng, self);
            let e = lit(rng, self);
            eff.push(format!("(when {c} {e})"));
        }
        format!(
            "  (:action {name} :parameters ({}) :precondition (and {}) :effect (and {}))\n",
            if param { "?x" } else { "" },
            pre.join(" "),
            eff.join(" ")
        )
    }
    fn domain(&self, actions: &[String]) -> String {
        let mut preds: Vec<String> = (0..self.nullary).map(|i| format!("(p{i})")).collect();
        preds.extend((0..self.unary).map(|i| format!("(q{i} ?x)")));
        format!(
            "(define (domain rnd)\n  (:requirements :strips :negative-preconditions :conditional-effects)\n  (:predicates {})\n{})\n",
            preds.join(" "),
            actions.concat()
        )
    }
}

fn problem(init: &[String], goal: &str) -> String {
    format!(
        "(define (problem rnd-p) (:domain rnd) (:objects o1 o2)\n  (:init {})\n  (:goal {goal}))\n",
        init.join(" ")
    )
}

/// PDDL and manifest text kept in memory.
struct Mem(HashMap<PathBuf, String>);

impl FileSource for Mem {
    fn read(&self, path: &Path) -> Result<Arc<Source>, Diagnostic> {
        self.0
            .get(path)
            .map(|t| Source::new(path, t.clone()))
            .ok_or_else(|| Diagnostic::plain(format!("no file {}", path.display())))
    }
}

/// A random pair with small state spaces, as files; `goal` overrides the random goal.
fn random_pair(seed: u64, goal: Option<&str>) -> Mem {
    let mut rng = Rng(seed);
    let shape = Shape {
        nullary: 2 + rng.below(3),
        unary: rng.below(2),
    };
    let robot: Vec<String> = (0..2 + rng.below(4))
        .map(|i| shape.action(&mut rng, &format!("a{i}")))
        .collect();
    let human_domain = rng.chance(50).then(|| {
        let mut acts: Vec<String> = Vec::new();
        for (i, a) in robot.iter().enumerate() {
            match rng.below(10) {
                0 => {}
                1..=3 => acts.push(shape.action(&mut rng, &format!("a{i}"))),
                _ => acts.push(a.clone()),
            }
        }
        if rng.chance(30) {
            acts.push(shape.action(&mut rng, "extra"));
        }
        shape.domain(&acts)
    });
    let atoms = shape.ground_atoms();
    let r_init: Vec<String> = atoms.iter().filter(|_| rng.chance(40)).cloned().collect();
    let mut h_init = r_init.clone();
    for _ in 0..rng.below(3) {
        let a = &atoms[rng.below(atoms.len())];
        match h_init.iter().position(|x| x == a) {
            Some(i) => {
                h_init.remove(i);
            }
            None => h_init.push(a.clone()),
        }
    }
    let goal = goal.map(str::to_string).unwrap_or_else(|| {
        let lits: Vec<String> = (0..1 + rng.below(2))
            .map(|_| {
                let a = atoms[rng.below(atoms.len())].clone();
                if rng.chance(20) {
                    format!("(not {a})")
                } else {
                    a
                }
            })
            .collect();
        format!("(and {})", lits.join(" "))
    });
    let mut manifest = String::from(
        "name = \"random\"\n[robot]\ndomain = \"d.pddl\"\nproblem = \"r.pddl\"\n[human]\nproblem = \"h.pddl\"\n",
    );
    if human_domain.is_some() {
        manifest.push_str("domain = \"hd.pddl\"\n");
    }
    if rng.chance(75) {
        for m in 0..1 + rng.below(4) {
            let pick = |rng: &mut Rng| -> Vec<String> {
                (0..rng.below(3))
                    .map(|_| format!("\"{}\"", atoms[rng.below(atoms.len())]))
                    .collect()
            };
            let add = pick(&mut rng);
            let remove = pick(&mut rng);
            let target = ["both", "robot", "human"][rng.below(3)];
            let cost = [0, 1, 1, 1, 2][rng.below(5)];
            manifest.push_str(&format!(
                "[[modification]]\nname = \"m{m}\"\ncost = {cost}\nadd = [{}]\nremove = [{}]\ntarget = \"{target}\"\n",
                add.join(", "),
                remove.join(", ")
            ));
        }
    }
    let dir = PathBuf::from("/mem/random");
    let mut files = HashMap::new();
    files.insert(dir.join("pair.toml"), manifest);
    files.insert(dir.join("d.pddl"), shape.domain(&robot));
    if let Some(hd) = human_domain {
        files.insert(dir.join("hd.pddl"), hd);
    }
    files.insert(dir.join("r.pddl"), problem(&r_init, &goal));
    files.insert(dir.join("h.pddl"), problem(&h_init, &goal));
    Mem(files)
}

fn load_random(mem: &Mem) -> Pair {
    let mut pair = pair::load_manifest(Path::new("/mem/random/pair.toml"), mem)
        .unwrap_or_else(|e| panic!("random pair does not load: {e}\n{:?}", mem.0));
    if pair.modifications.len() > 5 {
        let keep = pair.modifications[..5].to_vec();
        pair.set_modifications(keep);
    }
    pair
}

const RANDOM_PAIRS: u64 = 240;

#[test]
fn random_pairs_closed_loop() {
    let (mut ok, mut designs_found, mut with_mods) = (0, 0, 0);
    for seed in 0..RANDOM_PAIRS {
        let pair = load_random(&random_pair(seed, None));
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
            let mut rng = Rng(seed ^ 0xD1CE);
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
    }
    eprintln!(
        "{RANDOM_PAIRS} random pairs: {ok} with both models solvable, {with_mods} with modifications, {designs_found} designs enumerated"
    );
    // The generator must produce enough pairs where the comparison has numbers in it.
    assert!(ok >= RANDOM_PAIRS as usize / 4, "only {ok} solvable pairs");
    assert!(designs_found >= 100, "only {designs_found} designs found");
}

#[test]
fn disjunctive_goal_is_refused() {
    let pair = load_random(&random_pair(7, Some("(or (p0) (p1))")));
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
// The command line, end to end.

fn gsd() -> assert_cmd::Command {
    let mut c = assert_cmd::Command::cargo_bin("gsd").expect("binary");
    c.current_dir(root());
    c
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
        let out = gsd()
            .arg("plan")
            .arg(v["domain"].as_str().expect("path"))
            .arg(v["problem"].as_str().expect("path"))
            .arg("--json")
            .assert()
            .success()
            .get_output()
            .stdout
            .clone();
        let p = json_of(&out);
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
        let out = gsd()
            .arg("plan")
            .arg(dir.join("domain.pddl"))
            .arg(dir.join("problem.pddl"))
            .arg("--json")
            .assert()
            .success()
            .get_output()
            .stdout
            .clone();
        let p = json_of(&out);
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
    std::fs::write(&d, &c.domain).map_err(|e| e.to_string())?;
    std::fs::write(&p, &c.problem).map_err(|e| e.to_string())?;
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
fn fast_downward_agrees_on_the_samples() {
    let tool = root().join("../shared/tools/fd-check");
    if !tool.exists() {
        eprintln!("skipped: {} is absent", tool.display());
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
                        eprintln!("skipped: Fast Downward cannot be installed here:\n{out}");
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
    }
}
