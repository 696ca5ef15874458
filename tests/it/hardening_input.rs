//! Hostile PDDL input (issue 8): deep and wide formulas, many errors, bytes that are not
//! UTF-8, duplicate names, costs that overflow, groundings past the memory limit. Each input
//! once crashed gsd, hung it, or was accepted silently; now each is an error with a position
//! (exit 2) or a resource limit (exit 3).

use assert_cmd::Command;
use gsd::diag::Source;
use gsd::limits::MemoryLimit;
use predicates::prelude::*;
use std::time::Duration;

const DOMAIN: &str = "(define (domain t) (:requirements :strips) (:predicates (p) (q))
 (:action a :parameters () :precondition (q) :effect (p)))";

/// The problem with this goal; the goal starts at byte `PROBLEM_HEAD.len()`.
const PROBLEM_HEAD: &str = "(define (problem t) (:domain t) (:init (q)) (:goal ";

fn problem(goal: &str) -> String {
    format!("{PROBLEM_HEAD}{goal}))")
}

/// `gsd plan` on these two texts, written to a fresh folder as `d.pddl` and `p.pddl`.
fn plan(domain: &str, problem: &str) -> assert_cmd::assert::Assert {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("d.pddl"), domain).expect("write");
    std::fs::write(dir.path().join("p.pddl"), problem).expect("write");
    Command::cargo_bin("gsd")
        .expect("binary")
        .current_dir(dir.path())
        .args(["plan", "d.pddl", "p.pddl"])
        .timeout(Duration::from_secs(60))
        .assert()
}

fn nested(head: &str, depth: usize, inner: &str) -> String {
    format!(
        "{}{inner}{}",
        format!("({head} ").repeat(depth),
        ")".repeat(depth)
    )
}

// ---------------------------------------------------------------------------------------
// 1. Deep nesting: once a stack overflow (exit 134), now exit 2 at the `(` past the limit.

#[test]
fn two_hundred_thousand_parentheses_are_an_error_not_an_abort() {
    let text = format!("{}{}", "(".repeat(200_000), ")".repeat(200_000));
    // The first level past the limit is opened by the `(` at column MAX_DEPTH + 1.
    let column = gsd::pddl::sexp::MAX_DEPTH + 1;
    plan(&text, &problem("(p)"))
        .code(2)
        .stderr(predicate::str::contains("parentheses nested too deeply"))
        .stderr(predicate::str::contains(format!("d.pddl:1:{column}")));
}

#[test]
fn a_goal_nine_thousand_deep_is_an_error_one_level_past_the_limit() {
    // `(define` is level 1, `(:goal` level 2, so the (MAX_DEPTH - 1)th `(and ` is level
    // MAX_DEPTH + 1, after MAX_DEPTH - 2 others. Each `(and ` is 5 bytes; columns are 1-based.
    let max = gsd::pddl::sexp::MAX_DEPTH;
    let column = PROBLEM_HEAD.len() + (max - 2) * 5 + 1;
    plan(DOMAIN, &problem(&nested("and", 9_000, "(p)")))
        .code(2)
        .stderr(predicate::str::contains("parentheses nested too deeply"))
        .stderr(predicate::str::contains(format!("p.pddl:1:{column}")));
}

#[test]
fn a_precondition_ten_thousand_deep_is_an_error() {
    let domain = DOMAIN.replace(
        ":precondition (q)",
        &format!(":precondition {}", nested("and", 10_000, "(q)")),
    );
    plan(&domain, &problem("(p)"))
        .code(2)
        .stderr(predicate::str::contains("parentheses nested too deeply"))
        .stderr(predicate::str::contains("d.pddl:2:"));
}

/// The deepest input the reader accepts goes through every recursive walk (parser, checks,
/// normal forms, grounding, drop) on a thread with a quarter of a spawned thread's default
/// stack, as the explorer's reload thread would run it.
#[test]
fn the_deepest_accepted_formulas_fit_a_small_thread_stack() {
    let max = gsd::pddl::sexp::MAX_DEPTH;
    // Goal: `(define` and `(:goal` take two levels; alternate `and`/`or`/`not not` below.
    let mut goal = "(p)".to_string();
    for level in 0..max - 3 {
        goal = match level % 3 {
            0 => format!("(and {goal})"),
            1 => format!("(or {goal})"),
            _ => format!("(imply (q) {goal})"),
        };
    }
    // Precondition and effect: `(define`, `(:action`, then nested lists down to the limit.
    let mut pre = "(q)".to_string();
    for level in 0..max - 3 {
        pre = if level % 2 == 0 {
            format!("(and {pre})")
        } else {
            format!("(or {pre})")
        };
    }
    let mut effect = "(p)".to_string();
    for level in 0..max - 3 {
        effect = if level % 2 == 0 {
            format!("(when (q) {effect})")
        } else {
            format!("(and {effect})")
        };
    }
    let domain = DOMAIN
        .replace(":effect (p)", &format!(":effect {effect}"))
        .replace(":precondition (q)", &format!(":precondition {pre}"));
    let problem = problem(&goal);
    let run = std::thread::Builder::new()
        .stack_size(512 << 10)
        .spawn(move || -> Result<usize, String> {
            let d = gsd::pddl::parse_domain(&Source::new("d.pddl", domain))
                .map_err(|e| e.to_string())?;
            let p = gsd::pddl::parse_problem(&Source::new("p.pddl", problem))
                .map_err(|e| e.to_string())?;
            let g = gsd::plan::ground_task(&d, &p).map_err(|e| e.to_string())?;
            Ok(g.model(gsd::ground::Side::Robot).actions.len())
        })
        .expect("thread");
    assert_eq!(run.join().expect("no overflow"), Ok(1));
}

#[test]
fn one_level_past_the_limit_is_refused_and_the_limit_itself_is_not() {
    let max = gsd::pddl::sexp::MAX_DEPTH;
    // The whole file at depth `d`: `(define` plus `d - 1` more levels.
    let at = |d: usize| format!("(define {} (domain t))", nested("x", d - 1, ""));
    let (_, errs) = gsd::pddl::sexp::read(&Source::new("a", at(max)));
    assert!(errs.is_empty(), "{errs:?}");
    let (_, errs) = gsd::pddl::sexp::read(&Source::new("a", at(max + 1)));
    assert_eq!(errs.len(), 1);
    assert!(errs[0].message.contains("nested too deeply"));
}

// ---------------------------------------------------------------------------------------
// Wide input: once a recursion per atom or variable (a stack overflow) or quadratic time.

#[test]
fn a_precondition_of_a_hundred_thousand_atoms_plans() {
    let atoms = "(q) ".repeat(100_000);
    let domain = DOMAIN.replace(":precondition (q)", &format!(":precondition (and {atoms})"));
    plan(&domain, &problem("(p)"))
        .success()
        .stdout(predicate::str::contains("cost 1"));
}

#[test]
fn an_action_with_three_hundred_thousand_parameters_grounds() {
    // One object: each parameter has one value, so there is exactly one ground action.
    let params: String = (0..300_000).map(|i| format!("?v{i} ")).collect();
    let domain = DOMAIN.replace(":parameters ()", &format!(":parameters ({params})"));
    let problem = problem("(p)").replace("(:init", "(:objects o) (:init");
    plan(&domain, &problem)
        .success()
        .stdout(predicate::str::contains("cost 1"));
}

#[test]
fn a_forall_effect_over_two_hundred_thousand_variables_grounds() {
    let vars: String = (0..200_000).map(|i| format!("?v{i} ")).collect();
    let domain = DOMAIN.replace(":effect (p)", &format!(":effect (forall ({vars}) (p))"));
    let problem = problem("(p)").replace("(:init", "(:objects o) (:init");
    plan(&domain, &problem)
        .success()
        .stdout(predicate::str::contains("cost 1"));
}

// ---------------------------------------------------------------------------------------
// 4. Many errors: once quadratic (129 s for 100,000), now linear and capped.

#[test]
fn a_hundred_thousand_errors_are_reported_capped() {
    // Each `()` in the domain body is one "expected a section" error.
    let domain = format!("(define (domain t) {})", "() ".repeat(100_000));
    plan(&domain, &problem("(p)"))
        .code(2)
        .stderr(predicate::str::contains("… and 99950 more errors"))
        .stderr(predicate::str::contains("d.pddl:1:20"));
}

// ---------------------------------------------------------------------------------------
// 7. Non-UTF-8 input, duplicate names.

#[test]
fn a_byte_that_is_not_utf8_is_reported_at_its_line_and_column() {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(
        dir.path().join("d.pddl"),
        b"(define (domain t)\n (:predicates (p\xff)))",
    )
    .expect("write");
    std::fs::write(dir.path().join("p.pddl"), problem("(p)")).expect("write");
    // Line 2 is ` (:predicates (p\xff)))`: the byte follows ` (:predicates (p`, 16 characters.
    Command::cargo_bin("gsd")
        .expect("binary")
        .current_dir(dir.path())
        .args(["plan", "d.pddl", "p.pddl"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("d.pddl:2:17"))
        .stderr(predicate::str::contains("byte 0xFF at offset 35"));
}

fn expect_twice(domain: &str, problem: &str, fragments: &[&str]) {
    let mut a = plan(domain, problem).code(2);
    for f in fragments {
        a = a.stderr(predicate::str::contains(*f));
    }
}

#[test]
fn an_action_declared_twice_is_an_error() {
    let domain = DOMAIN.replace(")))", "))\n (:action a :parameters () :effect (q)))");
    // The second `a` is on line 3 after ` (:action `: column 11.
    expect_twice(
        &domain,
        &problem("(p)"),
        &["action `a` is declared twice", "d.pddl:3:11"],
    );
}

#[test]
fn a_predicate_a_constant_or_a_parameter_declared_twice_is_an_error() {
    let domain = DOMAIN.replace("(p) (q))", "(p) (q) (p)) (:constants c c)");
    expect_twice(
        &domain,
        &problem("(p)"),
        &[
            "predicate `p` is declared twice",
            "constant `c` is declared twice",
        ],
    );
    let domain = DOMAIN.replace(":parameters ()", ":parameters (?x ?x)");
    expect_twice(
        &domain,
        &problem("(p)"),
        &["parameter `?x` is declared twice"],
    );
}

#[test]
fn an_object_declared_twice_is_an_error() {
    let problem = problem("(p)").replace("(:init", "(:objects o o) (:init");
    // `(:objects o o)` starts at column 33; the second `o` is 12 characters later.
    expect_twice(
        DOMAIN,
        &problem,
        &["object `o` is declared twice", "p.pddl:1:45"],
    );
}

// ---------------------------------------------------------------------------------------
// 5. Costs: the sum of one action's costs is checked, never wrapped.

#[test]
fn action_costs_that_overflow_are_an_error_at_the_cost() {
    let max = i64::MAX;
    // Three costs of 2^63 - 1 sum to 3·2^63 - 3, past 2^64 - 1.
    let effect = format!(
        "(and (p) (increase (total-cost) {max}) (increase (total-cost) {max}) (increase (total-cost) {max}))"
    );
    let domain = DOMAIN
        .replace(
            ":strips)",
            ":strips :action-costs) (:functions (total-cost))",
        )
        .replace(":effect (p)", &format!(":effect {effect}"));
    let problem = format!("{PROBLEM_HEAD}(p)) (:metric minimize (total-cost)))");
    plan(&domain, &problem)
        .code(2)
        .stderr(predicate::str::contains("add up to more than 2^64 - 1"));
}

// ---------------------------------------------------------------------------------------
// 3./7. Grounding is bounded by memory in bytes and stops as a resource limit (exit 3).

#[test]
fn grounding_past_the_memory_limit_is_a_resource_limit() {
    // 130³ = 2,197,000 instances of `touch` per model: far past 64 MiB more than now.
    let domain = "(define (domain big) (:requirements :strips) (:predicates (p ?x ?y ?z))
  (:action touch :parameters (?x ?y ?z) :precondition (and) :effect (p ?x ?y ?z)))";
    let objects: Vec<String> = (0..130).map(|i| format!("o{i}")).collect();
    let problem = format!(
        "(define (problem b) (:domain big) (:objects {}) (:init) (:goal (p o1 o2 o3)))",
        objects.join(" ")
    );
    let d = gsd::pddl::parse_domain(&Source::new("d.pddl", domain)).expect("parses");
    let p = gsd::pddl::parse_problem(&Source::new("p.pddl", problem)).expect("parses");
    let models = [(&d, &p), (&d, &p)];
    let universe = gsd::ground::Universe::build(models).expect("universe");
    let memory = MemoryLimit {
        bytes: gsd::limits::live_bytes() as u64 + (64 << 20),
    };
    let errs =
        gsd::ground::ground_within(universe, models, &[], memory).expect_err("stops at the limit");
    let hit = errs.limit().expect("a resource limit, exit 3");
    assert_eq!(hit.resource, "memory");
    assert!(hit.flag.starts_with("--max-memory"), "{}", hit.flag);
    assert!(hit.reached.contains("while grounding"), "{}", hit.reached);
    // It stopped near the limit, not after building everything.
    assert!(gsd::limits::peak_bytes() < (memory.bytes + (64 << 20)) as usize);
}

// ---------------------------------------------------------------------------------------
// Bounded fuzzing with deep and wide shapes, not only mutated samples: any nesting of the
// connectives, to any depth around the limit, in a goal, a precondition or an effect, parses
// and grounds to an answer or an error, never a panic or an overflow (on the test thread's
// 2 MiB stack, like the explorer's reload thread).

mod shapes {
    use super::*;
    use proptest::prelude::*;

    /// Wrap `inner` in the condition connectives listed, innermost first.
    fn condition(ops: &[u8], inner: &str) -> String {
        ops.iter().fold(inner.to_string(), |f, op| match op % 7 {
            0 => format!("(and {f})"),
            1 => format!("(or (q) {f})"),
            2 => format!("(not {f})"),
            3 => format!("(imply (q) {f})"),
            4 => format!("(exists (?e) {f})"),
            5 => format!("(forall (?f) {f})"),
            _ => format!("(and (q) {f} (p))"),
        })
    }

    fn effect(ops: &[u8]) -> String {
        ops.iter().fold("(p)".to_string(), |e, op| match op % 3 {
            0 => format!("(and {e} (not (q)))"),
            1 => format!("(when (q) {e})"),
            _ => format!("(forall (?w) {e})"),
        })
    }

    fn run(domain: String, problem: String) -> Result<usize, String> {
        let d =
            gsd::pddl::parse_domain(&Source::new("d.pddl", domain)).map_err(|e| e.to_string())?;
        let p =
            gsd::pddl::parse_problem(&Source::new("p.pddl", problem)).map_err(|e| e.to_string())?;
        // Nested `forall` effects multiply: the memory limit, not the machine, stops them.
        let models = [(&d, &p), (&d, &p)];
        let u = gsd::ground::Universe::build(models).map_err(|e| e.to_string())?;
        let memory = MemoryLimit {
            bytes: gsd::limits::live_bytes() as u64 + (256 << 20),
        };
        let g = gsd::ground::ground_within(u, models, &[], memory).map_err(|e| e.to_string())?;
        Ok(g.model(gsd::ground::Side::Robot).actions.len())
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]

        #[test]
        fn any_nesting_is_an_answer_or_an_error(
            ops in prop::collection::vec(any::<u8>(), 0..150),
            wide in 0usize..100,
            place in 0u8..3,
        ) {
            let max = gsd::pddl::sexp::MAX_DEPTH;
            let wide_and = format!("(and {})", "(q) ".repeat(wide));
            let (domain, problem, depth) = match place {
                0 => {
                    let goal = condition(&ops, &wide_and);
                    (DOMAIN.to_string(), super::problem(&goal), ops.len() + 3)
                }
                1 => {
                    let pre = condition(&ops, &wide_and);
                    let d = DOMAIN.replace(":precondition (q)", &format!(":precondition {pre}"));
                    (d, super::problem("(p)"), ops.len() + 3)
                }
                _ => {
                    let d = DOMAIN.replace(":effect (p)", &format!(":effect {}", effect(&ops)));
                    (d, super::problem("(p)"), ops.len() + 3)
                }
            };
            let problem = problem.replace("(:init", "(:objects o1 o2) (:init");
            match run(domain, problem) {
                Ok(_) => prop_assert!(depth <= max),
                Err(e) if depth > max => prop_assert!(e.contains("nested too deeply"), "{e}"),
                Err(_) => {}
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// Grounding's fixpoint is incremental: an atom reached late still triggers every rule it
// can, including conditional effects that waited on it, and an action without a positive
// precondition (joined whole, after the queue of new atoms runs dry) starts the chain.

#[test]
fn an_atom_reached_after_forty_rounds_still_triggers_every_rule() {
    // `start` adds `(at o0)`; `step` walks a chain o0 → o1 → … → o40 listed backwards (a
    // pass over the actions in turn reaches one `at` per pass) and carries `lit` along in a
    // conditional effect. Each `mark` is instantiated from the start (its `next` holds
    // initially) but its effect waits on a `lit` reached later; `finish` waits on the last
    // `marked` and `at`.
    let domain = "(define (domain chain) (:requirements :strips :conditional-effects)
  (:constants o0 o40)
  (:predicates (at ?x) (next ?x ?y) (lit ?x) (marked ?x) (done))
  (:action start :parameters () :precondition (and) :effect (at o0))
  (:action step :parameters (?x ?y) :precondition (and (at ?x) (next ?x ?y))
    :effect (and (at ?y) (when (lit ?x) (lit ?y))))
  (:action mark :parameters (?x ?y) :precondition (next ?x ?y)
    :effect (when (lit ?x) (marked ?y)))
  (:action finish :parameters () :precondition (and)
    :effect (when (and (marked o40) (at o40)) (done))))";
    let objects: Vec<String> = (1..40).map(|i| format!("o{i}")).collect();
    let next: Vec<String> = (0..40)
        .rev()
        .map(|i| format!("(next o{i} o{})", i + 1))
        .collect();
    let problem = format!(
        "(define (problem c) (:domain chain) (:objects {}) (:init (lit o0) {}) (:goal (done)))",
        objects.join(" "),
        next.join(" ")
    );
    let d = gsd::pddl::parse_domain(&Source::new("d.pddl", domain)).expect("parses");
    let p = gsd::pddl::parse_problem(&Source::new("p.pddl", problem)).expect("parses");
    let models = [(&d, &p), (&d, &p)];
    let universe = gsd::ground::Universe::build(models).expect("universe");
    let g = gsd::ground::ground(universe, models, &[]).expect("grounds");
    // 41 `at`, 41 `lit`, 40 `next`, `marked` o1 … o40, `done`; static: the 40 `next` and
    // `(lit o0)`, which no action adds.
    assert_eq!(g.table.len(), 41 + 41 + 40 + 40 + 1);
    assert_eq!(g.table.num_static(), 41);
    assert_eq!(g.table.num_vars(), 122);
    for m in &g.models {
        // Sorted by name: `finish`, 40 `mark`, `start`, 40 `step`.
        assert_eq!(m.actions.len(), 82);
        assert_eq!(m.actions[0].name, "(finish)");
        assert_eq!(m.actions[40].name, "(mark o9 o10)");
        assert_eq!(m.actions[41].name, "(start)");
        assert_eq!(m.actions[81].name, "(step o9 o10)");
        assert_eq!(m.init.len(), 41);
    }
}
