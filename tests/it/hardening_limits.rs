//! Issue 8, item 3 and the CLI structure: every limit is a resource limit (exit 3, with the
//! figure reached and the flag that raises it), flags are parsed into typed values, and a
//! closed stdout is an ordinary end.

use assert_cmd::Command;
use predicates::prelude::*;
use std::path::Path;

fn gsd() -> Command {
    Command::cargo_bin("gsd").expect("the gsd binary")
}

/// Exit 3, with every one of `says` in the message.
trait StopsAtLimit {
    fn stops_at_limit(&mut self, says: &[&str]);
}

impl StopsAtLimit for Command {
    fn stops_at_limit(&mut self, says: &[&str]) {
        let mut out = self.assert().code(3);
        for text in says {
            out = out.stderr(predicate::str::contains(*text));
        }
    }
}

/// `n` independent switches: 2^n reachable states. The goal (every switch on) is reached
/// only at depth `n`, so both the engine's search and the planner's store nearly all of
/// them first.
fn switches(dir: &Path, n: usize) {
    let objects: Vec<String> = (0..n).map(|i| format!("s{i}")).collect();
    let goal: Vec<String> = objects.iter().map(|o| format!("(on {o})")).collect();
    std::fs::write(
        dir.join("domain.pddl"),
        "(define (domain switches)
  (:requirements :strips :negative-preconditions)
  (:predicates (on ?x))
  (:action switch-on :parameters (?x) :precondition (not (on ?x)) :effect (on ?x))
  (:action switch-off :parameters (?x) :precondition (on ?x) :effect (not (on ?x))))
",
    )
    .expect("write");
    std::fs::write(
        dir.join("problem.pddl"),
        format!(
            "(define (problem all-on) (:domain switches) (:objects {}) (:init) (:goal (and {})))\n",
            objects.join(" "),
            goal.join(" ")
        ),
    )
    .expect("write");
}

fn direct_files(dir: &Path) -> Vec<String> {
    let p = |f: &str| dir.join(f).display().to_string();
    vec![
        "--robot-domain".into(),
        p("domain.pddl"),
        "--robot-problem".into(),
        p("problem.pddl"),
        "--human-problem".into(),
        p("problem.pddl"),
    ]
}

#[test]
fn a_huge_state_space_stops_at_the_memory_limit() {
    let dir = tempfile::tempdir().expect("tempdir");
    // 2^28 states of one word each: about 6 GiB in the engine's store, far over 32 MiB.
    // The goal names every switch, so the targeted search would answer at once (the next
    // test): `--exhaustive` asks for every reachable state.
    switches(dir.path(), 28);
    gsd()
        .arg("bounds")
        .args(direct_files(dir.path()))
        .args(["--max-memory", "32M", "--exhaustive"])
        .timeout(std::time::Duration::from_secs(120))
        .stops_at_limit(&[
            "memory limit reached",
            "states stored",
            "--max-memory 32.0 MiB",
        ]);
}

/// The same 2^28 states with the targeted search: the goal (every switch on) pins one final
/// state, which a greedy search reaches storing a few hundred states, well within 32 MiB;
/// the witness plan switches each switch on once.
#[test]
fn a_pinned_goal_is_answered_within_the_memory_limit_without_storing_every_state() {
    let dir = tempfile::tempdir().expect("tempdir");
    switches(dir.path(), 28);
    let out = gsd()
        .arg("bounds")
        .args(direct_files(dir.path()))
        .args(["--max-memory", "32M", "--json"])
        .timeout(std::time::Duration::from_secs(120))
        .output()
        .expect("runs");
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(v["robot_final_states"], 1);
    assert_eq!(
        (v["lower"].as_u64(), v["upper"].as_u64()),
        (Some(0), Some(0))
    );
    let stored = v["states"]["robot"].as_u64().expect("states");
    assert!(stored < 100_000, "{stored} states stored");
    let plan = v["lower_witness"]["robot_plan"].as_array().expect("plan");
    assert_eq!(plan.len(), 28, "{plan:?}");
}

#[test]
fn the_planner_stops_at_the_memory_limit() {
    let dir = tempfile::tempdir().expect("tempdir");
    switches(dir.path(), 28);
    gsd()
        .arg("plan")
        .arg(dir.path().join("domain.pddl"))
        .arg(dir.path().join("problem.pddl"))
        .args(["--max-memory", "32M"])
        .timeout(std::time::Duration::from_secs(120))
        .stops_at_limit(&[
            "memory limit reached",
            "by the planner",
            "--max-memory 32.0 MiB",
        ]);
}

#[test]
fn max_states_still_caps_the_states_stored() {
    let dir = tempfile::tempdir().expect("tempdir");
    // 2^10 = 1024 states: more than 100.
    switches(dir.path(), 10);
    gsd()
        .arg("bounds")
        .args(direct_files(dir.path()))
        .args(["--max-states", "100"])
        .stops_at_limit(&["more than 100 states stored", "--max-states 100"]);
    // Without the cap, the same pair finishes: both models are the same task, so both
    // bounds are 0.
    gsd()
        .arg("bounds")
        .args(direct_files(dir.path()))
        .assert()
        .success()
        .stdout(predicate::str::contains("MnGD (lower) 0   MxGD (upper) 0"));
}

#[test]
fn max_states_caps_the_planner_of_main() {
    let dir = tempfile::tempdir().expect("tempdir");
    // 2^10 = 1,024 states in each model's copy of the compiled tasks, more than 100; the
    // human starts with one switch on, so the pair has a candidate and a design task.
    switches(dir.path(), 10);
    let problem = std::fs::read_to_string(dir.path().join("problem.pddl")).expect("read");
    let human = dir.path().join("human.pddl");
    std::fs::write(&human, problem.replace("(:init)", "(:init (on s0))")).expect("write");
    let mut files = direct_files(dir.path());
    let last = files.len() - 1;
    files[last] = human.display().to_string();
    let design = || {
        let mut c = gsd();
        c.arg("design").args(&files).args(["--method", "main"]);
        c
    };
    design().args(["--max-states", "100"]).stops_at_limit(&[
        "more than 100 states stored by the planner",
        "--max-states 100",
    ]);
    design()
        .assert()
        .success()
        .stdout(predicate::str::contains("cheapest cost 0"));
}

/// A robot that knows something the human does not and no action can change, with `n`
/// candidates that change nothing that matters: no design qualifies (MnGD is 1 whatever is
/// applied), so the walk checks all 2^n designs.
fn hopeless_pair(dir: &Path, n: usize) {
    let objects: Vec<String> = (0..n).map(|i| format!("o{i}")).collect();
    std::fs::write(
        dir.join("domain.pddl"),
        "(define (domain marks)
  (:requirements :strips)
  (:predicates (mark ?x) (secret) (done))
  (:action finish :parameters () :precondition () :effect (done)))
",
    )
    .expect("write");
    for (file, init) in [("robot.pddl", "(secret)"), ("human.pddl", "")] {
        std::fs::write(
            dir.join(file),
            format!(
                "(define (problem p) (:domain marks) (:objects {}) (:init {init}) (:goal (done)))\n",
                objects.join(" ")
            ),
        )
        .expect("write");
    }
    let mut manifest = String::from(
        "name = \"hopeless\"\n[robot]\ndomain = \"domain.pddl\"\nproblem = \"robot.pddl\"\n[human]\nproblem = \"human.pddl\"\n",
    );
    for o in &objects {
        manifest += &format!(
            "[[modification]]\nname = \"mark-{o}\"\ncost = 1\nadd = [\"(mark {o})\"]\nremove = []\ntarget = \"both\"\n"
        );
    }
    std::fs::write(dir.join("pair.toml"), manifest).expect("write");
}

#[test]
fn the_design_walk_stops_at_max_designs() {
    let dir = tempfile::tempdir().expect("tempdir");
    hopeless_pair(dir.path(), 8);
    gsd()
        .arg("design")
        .arg(dir.path())
        .args(["--max-designs", "5"])
        .stops_at_limit(&[
            "designs limit reached: 5 designs checked",
            "--max-designs 5",
        ]);
    // Without it the walk finishes: every one of the 2^8 = 256 subsets is checked.
    gsd()
        .arg("design")
        .arg(dir.path())
        .assert()
        .success()
        .stdout(predicate::str::contains("no design"))
        .stdout(predicate::str::contains("256 designs checked"));
}

#[test]
fn a_negative_limit_says_what_is_accepted() {
    for flag in ["--max-lower", "--max-upper"] {
        gsd()
            .args(["design", "samples/greenhouse", flag, "-1"])
            .assert()
            .code(2)
            .stderr(predicate::str::contains(
                "expected a whole number ≥ 0 (such as 0 or 3) or `any`",
            ));
    }
    gsd()
        .args([
            "design",
            "samples/greenhouse",
            "--max-upper",
            "99999999999999999999",
        ])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("is too large"));
}

#[test]
fn a_bad_size_says_what_is_accepted() {
    gsd()
        .args(["bounds", "samples/greenhouse", "--max-memory", "lots"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("such as 4G"));
}

#[test]
fn a_closed_stdout_ends_quietly() {
    // A pipe whose reading end is already closed: every write fails with BrokenPipe, as
    // with `gsd bounds … | head -c1` once head has exited.
    let (reader, writer) = std::io::pipe().expect("pipe");
    drop(reader);
    let out = std::process::Command::new(assert_cmd::cargo::cargo_bin("gsd"))
        .args(["bounds", "samples/greenhouse"])
        .stdout(writer)
        .stderr(std::process::Stdio::piped())
        .output()
        .expect("runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(stderr.is_empty(), "{stderr}");
}

#[test]
fn many_atoms_and_actions_stop_at_the_memory_limit_before_the_masks_are_built() {
    // A 4-ary predicate over 12 objects: 12^4 = 20,736 atoms and as many actions that set
    // one each; dense masks over 20,736 variables take about 300 MiB, over 64 MiB.
    let dir = quad_pair(12);
    gsd()
        .arg("bounds")
        .args(direct_files(dir.path()))
        .args(["--max-memory", "64M"])
        .timeout(std::time::Duration::from_secs(120))
        .stops_at_limit(&[
            "memory limit reached",
            "20,748 ground actions",
            "bit masks",
            "--max-memory 64.0 MiB",
        ]);
}

/// Grounding honours `--max-memory` too (it once stopped only at a count of 2 M ground actions,
/// with exit 2): a 4-ary predicate over 20 objects has 20^4 = 160,000 ground actions, far more
/// than 8 MiB of heap holds, so `gsd check` stops while grounding, with exit 3.
#[test]
fn grounding_stops_at_the_memory_limit_with_exit_3() {
    let dir = quad_pair(20);
    gsd()
        .arg("check")
        .args(direct_files(dir.path()))
        .args(["--max-memory", "8M"])
        .timeout(std::time::Duration::from_secs(120))
        .stops_at_limit(&["while grounding", "--max-memory"]);
}

/// A pair of one model (robot and human alike) with a 4-ary predicate over `objects` objects:
/// `objects`^4 atoms and as many ground actions that set one each, plus `objects` that finish.
fn quad_pair(objects: usize) -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("tempdir");
    let objects: Vec<String> = (0..objects).map(|i| format!("o{i}")).collect();
    std::fs::write(
        dir.path().join("domain.pddl"),
        "(define (domain quad)
  (:requirements :strips :negative-preconditions)
  (:predicates (p ?a ?b ?c ?d) (done))
  (:action set :parameters (?a ?b ?c ?d) :precondition (not (p ?a ?b ?c ?d)) :effect (p ?a ?b ?c ?d))
  (:action finish :parameters (?a) :precondition (p ?a ?a ?a ?a) :effect (done)))
",
    )
    .expect("write");
    std::fs::write(
        dir.path().join("problem.pddl"),
        format!(
            "(define (problem q) (:domain quad) (:objects {}) (:init) (:goal (done)))\n",
            objects.join(" ")
        ),
    )
    .expect("write");
    dir
}
