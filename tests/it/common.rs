//! Random small pairs shared by the integration tests: 0-ary and unary predicates, actions
//! with negative preconditions and conditional effects, a human domain that may differ,
//! candidate modifications with costs 0–2 and every target.
#![allow(dead_code)]

use gsd::diag::{Diagnostic, Source};
use gsd::ground::{AtomId, GroundAction, GroundModel};
use gsd::pair::{self, FileSource, Pair};
use std::collections::{BTreeSet, BinaryHeap, HashMap};
use std::path::{Path, PathBuf};
use std::sync::Arc;

// ---------------------------------------------------------------------------------------
// Random small pairs.

/// The random choices a generator makes. In a property test they are drawn by proptest
/// ([`for_random_cases`]), so a failing case shrinks: proptest drops choices and moves each
/// toward 0, and every generator here reads a 0 as its simplest option (no action, the first
/// predicate, no negation). Past the end of the sequence every choice is 0.
pub struct Rng {
    choices: Vec<u64>,
    at: usize,
}

impl Rng {
    pub fn new(choices: Vec<u64>) -> Self {
        Rng { choices, at: 0 }
    }
    /// A fixed sequence (splitmix64 from `seed`), for tests that want one particular case.
    pub fn seeded(seed: u64) -> Self {
        let mut x = seed;
        let choices = (0..4096)
            .map(|_| {
                x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
                let mut z = x;
                z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
                z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
                z ^ (z >> 31)
            })
            .collect();
        Rng::new(choices)
    }
    pub fn next(&mut self) -> u64 {
        let v = self.choices.get(self.at).copied().unwrap_or(0);
        self.at += 1;
        v
    }
    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    /// True with `percent` % probability; a 0 choice is `false`.
    pub fn chance(&mut self, percent: u64) -> bool {
        self.next() % 100 >= 100 - percent
    }
}

/// Run `test` on `cases` random choice sequences, the same ones every run (proptest's
/// deterministic generator). A failing case (a panic) is shrunk to a minimal choice sequence,
/// which the failure reports; `Rng::new(choices)` rebuilds that case. `test` may count what it
/// saw (the counts are only meaningful when every case passed: shrinking re-runs cases).
pub fn for_random_cases(cases: u32, test: impl FnMut(&mut Rng)) {
    let test = std::cell::RefCell::new(test);
    use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    let mut runner =
        TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha));
    let choices = proptest::collection::vec(proptest::num::u64::ANY, 0..512);
    if let Err(e) = runner.run(&choices, |c| {
        (test.borrow_mut())(&mut Rng::new(c));
        Ok(())
    }) {
        panic!("{e}");
    }
}

/// The shape of a random pair: 0-ary predicates `p0..`, unary `q0..` over objects o1, o2.
pub struct Shape {
    pub nullary: usize,
    pub unary: usize,
}

impl Shape {
    /// An atom inside an action; `param` says whether `?x` is bound.
    pub fn lifted(&self, rng: &mut Rng, param: bool) -> String {
        if param && self.unary > 0 && rng.chance(50) {
            format!("(q{} ?x)", rng.below(self.unary))
        } else {
            format!("(p{})", rng.below(self.nullary))
        }
    }
    pub fn ground_atoms(&self) -> Vec<String> {
        let mut v: Vec<String> = (0..self.nullary).map(|i| format!("(p{i})")).collect();
        for i in 0..self.unary {
            v.push(format!("(q{i} o1)"));
            v.push(format!("(q{i} o2)"));
        }
        v
    }
    pub fn action(&self, rng: &mut Rng, name: &str) -> String {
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
    /// With `costs`, the domain declares `:action-costs` and `(total-cost)`.
    pub fn domain(&self, actions: &[String], costs: bool) -> String {
        let mut preds: Vec<String> = (0..self.nullary).map(|i| format!("(p{i})")).collect();
        preds.extend((0..self.unary).map(|i| format!("(q{i} ?x)")));
        let (req, funcs) = if costs {
            (" :action-costs", "  (:functions (total-cost) - number)\n")
        } else {
            ("", "")
        };
        format!(
            "(define (domain rnd)\n  (:requirements :strips :negative-preconditions :conditional-effects{req})\n  (:predicates {})\n{funcs}{})\n",
            preds.join(" "),
            actions.concat()
        )
    }
}

pub fn problem(init: &[String], goal: &str) -> String {
    format!(
        "(define (problem rnd-p) (:domain rnd) (:objects o1 o2)\n  (:init {})\n  (:goal {goal}))\n",
        init.join(" ")
    )
}

/// PDDL and manifest text kept in memory.
pub struct Mem(pub HashMap<PathBuf, String>);

impl FileSource for Mem {
    fn read(&self, path: &Path) -> Result<Arc<Source>, Diagnostic> {
        self.0
            .get(path)
            .map(|t| Source::new(path, t.clone()))
            .ok_or_else(|| Diagnostic::plain(format!("no file {}", path.display())))
    }
}

/// A robot's initial state over `atoms`, and the human's: the robot's with up to two atoms
/// flipped.
pub fn random_inits(rng: &mut Rng, atoms: &[String]) -> (Vec<String>, Vec<String>) {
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
    (r_init, h_init)
}

/// A random pair with small state spaces, as files; `goal` overrides the random goal.
pub fn random_pair(rng: &mut Rng, goal: Option<&str>) -> Mem {
    let shape = Shape {
        nullary: 2 + rng.below(3),
        unary: rng.below(2),
    };
    let robot: Vec<String> = (0..2 + rng.below(4))
        .map(|i| shape.action(rng, &format!("a{i}")))
        .collect();
    let human_domain = rng.chance(50).then(|| {
        let mut acts: Vec<String> = Vec::new();
        for (i, a) in robot.iter().enumerate() {
            match rng.below(10) {
                0 => {}
                1..=3 => acts.push(shape.action(rng, &format!("a{i}"))),
                _ => acts.push(a.clone()),
            }
        }
        if rng.chance(30) {
            acts.push(shape.action(rng, "extra"));
        }
        shape.domain(&acts, false)
    });
    let atoms = shape.ground_atoms();
    let (r_init, h_init) = random_inits(rng, &atoms);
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
            let add = pick(rng);
            let remove = pick(rng);
            let target = ["both", "robot", "human"][rng.below(3)];
            let cost = [0, 1, 1, 1, 2][rng.below(5)];
            manifest.push_str(&format!(
                "[[modification]]\nname = \"m{m}\"\ncost = {cost}\nadd = [{}]\nremove = [{}]\ntarget = \"{target}\"\n",
                add.join(", "),
                remove.join(", ")
            ));
        }
    }
    mem_pair(
        manifest,
        shape.domain(&robot, false),
        human_domain,
        problem(&r_init, &goal),
        problem(&h_init, &goal),
    )
}

/// A random pair's files under `/mem/random`: `pair.toml`, the robot's domain `d.pddl` (and
/// the human's `hd.pddl` when it has its own; the manifest names it), and the two problems.
pub fn mem_pair(
    manifest: String,
    domain: String,
    human_domain: Option<String>,
    robot_problem: String,
    human_problem: String,
) -> Mem {
    let dir = PathBuf::from("/mem/random");
    let mut files = HashMap::new();
    files.insert(dir.join("pair.toml"), manifest);
    files.insert(dir.join("d.pddl"), domain);
    if let Some(hd) = human_domain {
        files.insert(dir.join("hd.pddl"), hd);
    }
    files.insert(dir.join("r.pddl"), robot_problem);
    files.insert(dir.join("h.pddl"), human_problem);
    Mem(files)
}

pub fn load_random(mem: &Mem) -> Pair {
    let mut pair = pair::load_manifest(Path::new("/mem/random/pair.toml"), mem)
        .unwrap_or_else(|e| panic!("random pair does not load: {e}\n{:?}", mem.0));
    if pair.modifications.len() > 5 {
        let keep = pair.modifications[..5].to_vec();
        pair.set_modifications(keep);
    }
    pair
}

/// Say why a test is skipped where a person sees it: the harness captures `eprintln!` of
/// passing tests, but not writes to the stderr handle itself.
pub fn say_skipped(why: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "skipped: {why}");
}

/// Whether the literals `pos` hold in `s` and `neg` do not.
pub fn holds(s: &BTreeSet<AtomId>, pos: &[AtomId], neg: &[AtomId]) -> bool {
    pos.iter().all(|a| s.contains(a)) && neg.iter().all(|a| !s.contains(a))
}

/// The state ground action `a` leads to from `s`, if it applies, written here from SPEC §1
/// with the library's ground actions: conditional effects evaluated in `s`, adds win over
/// deletes.
pub fn naive_successor(a: &GroundAction, s: &BTreeSet<AtomId>) -> Option<BTreeSet<AtomId>> {
    if !holds(s, &a.pre_pos, &a.pre_neg) {
        return None;
    }
    let (mut add, mut del) = (a.add.clone(), a.del.clone());
    for c in a.cond.iter().filter(|c| holds(s, &c.pos, &c.neg)) {
        add.extend(&c.add);
        del.extend(&c.del);
    }
    let mut t = s.clone();
    for d in &del {
        t.remove(d);
    }
    t.extend(add);
    Some(t)
}

/// Every goal state with the cost of its cheapest plan: plain Dijkstra over atom sets.
pub fn naive_costed_finals(model: &GroundModel, init: &[AtomId]) -> Vec<(BTreeSet<AtomId>, u64)> {
    let start: BTreeSet<AtomId> = init.iter().copied().collect();
    let mut best: HashMap<BTreeSet<AtomId>, u64> = HashMap::from([(start.clone(), 0)]);
    let mut open = BinaryHeap::from([std::cmp::Reverse((0u64, start))]);
    let mut done: BTreeSet<BTreeSet<AtomId>> = BTreeSet::new();
    while let Some(std::cmp::Reverse((g, s))) = open.pop() {
        if !done.insert(s.clone()) {
            continue;
        }
        for a in &model.actions {
            let Some(t) = naive_successor(a, &s) else {
                continue;
            };
            let ng = g + a.cost;
            if best.get(&t).is_none_or(|&old| ng < old) {
                best.insert(t.clone(), ng);
                open.push(std::cmp::Reverse((ng, t)));
            }
        }
    }
    best.into_iter()
        .filter(|(s, _)| model.goal.disjuncts.iter().any(|(p, n)| holds(s, p, n)))
        .collect()
}

/// A copy of a bundled sample in a fresh temporary folder (kept while the guard lives), with
/// `extra` appended to its manifest; the path of that manifest.
pub fn sample_copy(name: &str, extra: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().expect("temp dir");
    let sample = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("samples")
        .join(name);
    for f in std::fs::read_dir(&sample).expect("sample") {
        let f = f.expect("entry").path();
        std::fs::copy(&f, dir.path().join(f.file_name().expect("name"))).expect("copy");
    }
    let manifest = dir.path().join("pair.toml");
    let mut text = std::fs::read_to_string(&manifest).expect("manifest");
    text.push_str(extra);
    std::fs::write(&manifest, text).expect("write");
    (dir, manifest)
}

/// Every cheapest design with MnGD ≤ 0 and MxGD ≤ 1 by one method, on a fresh engine.
pub fn cheapest_within_one(
    pair: &Arc<Pair>,
    limits: &gsd::engine::Limits,
    method: gsd::design::Method,
) -> Result<gsd::design::Outcome, gsd::design::SearchError> {
    let engine = gsd::engine::ExplicitEngine::new(pair.clone(), limits.clone());
    let cfg = gsd::design::SearchConfig {
        method,
        all: true,
        max_lower: gsd::pair::Limit::AtMost(0),
        max_upper: gsd::pair::Limit::AtMost(1),
        ..Default::default()
    };
    gsd::design::search(&engine, &cfg, &mut |_| {}).map(|r| r.outcome)
}

/// Run the `gsd` binary with `args` (paths are `OsStr`-like), expect success, parse its JSON.
pub fn gsd_json<I, S>(args: I) -> serde_json::Value
where
    I: IntoIterator<Item = S>,
    S: AsRef<std::ffi::OsStr>,
{
    serde_json::from_slice(&gsd_stdout(args)).expect("json")
}

/// What `gsd ARGS` prints, from the crate's folder, after checking that it succeeded.
pub fn gsd_stdout<I, S>(args: I) -> Vec<u8>
where
    I: IntoIterator<Item = S>,
    S: AsRef<std::ffi::OsStr>,
{
    let out = assert_cmd::Command::cargo_bin("gsd")
        .expect("binary")
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .expect("runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

/// A design search's outcome as what the methods must agree on: the cost and the set of
/// cheapest designs, or why there is none.
pub fn outcome_set(
    o: &gsd::design::Outcome,
) -> Result<(u64, BTreeSet<gsd::pair::Design>), gsd::design::NoneReason> {
    match o {
        gsd::design::Outcome::Found { cost, designs } => {
            Ok((*cost, designs.iter().map(|f| f.design.clone()).collect()))
        }
        gsd::design::Outcome::None(r) => Err(*r),
    }
}

/// Every sample of `samples/` (a folder with a `pair.toml`), loaded, with its folder; at
/// least five, so that a lost folder fails the tests that walk them.
pub fn samples() -> Vec<(PathBuf, Pair)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples");
    let mut out = Vec::new();
    for entry in std::fs::read_dir(&dir).expect("samples") {
        let path = entry.expect("entry").path();
        if !path.join("pair.toml").is_file() {
            continue;
        }
        let pair = pair::load_manifest(&path.join("pair.toml"), &pair::Disk).expect("sample loads");
        out.push((path, pair));
    }
    assert!(out.len() >= 5, "{} samples", out.len());
    out
}
