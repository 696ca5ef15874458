//! Bad input: each error class gives a message naming file, line and column, and exit code 2.

use assert_cmd::Command;
use predicates::prelude::*;
use std::path::Path;

const DOMAIN: &str = "(define (domain blocks)
  (:requirements :strips :typing)
  (:types block)
  (:predicates (on-table ?x - block) (clear ?x - block) (holding ?x - block) (handempty))
  (:action pick-up
    :parameters (?x - block)
    :precondition (and (clear ?x) (on-table ?x) (handempty))
    :effect (and (holding ?x) (not (on-table ?x)) (not (clear ?x)) (not (handempty)))))
";

const PROBLEM: &str = "(define (problem p) (:domain blocks)
  (:objects a b - block)
  (:init (on-table a) (clear a) (handempty))
  (:goal (holding a)))
";

fn write(dir: &Path, files: &[(&str, &str)]) {
    for (name, text) in files {
        std::fs::write(dir.join(name), text).expect("write");
    }
}

const MANIFEST: &str = "name = \"t\"\n[robot]\ndomain = \"domain.pddl\"\nproblem = \"robot.pddl\"\n[human]\nproblem = \"human.pddl\"\n";

/// A folder holding the good pair.
fn good_pair() -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("temp dir");
    write(
        dir.path(),
        &[
            ("domain.pddl", DOMAIN),
            ("robot.pddl", PROBLEM),
            ("human.pddl", PROBLEM),
            ("pair.toml", MANIFEST),
        ],
    );
    dir
}

/// Run `gsd bounds` on a pair made of these files, expecting exit 2 and every fragment.
fn expect_error(files: &[(&str, &str)], fragments: &[&str]) {
    let dir = good_pair();
    write(dir.path(), files);
    let mut assert = Command::cargo_bin("gsd")
        .expect("binary")
        .arg("bounds")
        .arg(dir.path())
        .assert()
        .code(2);
    for f in fragments {
        assert = assert.stderr(predicate::str::contains(*f));
    }
}

#[test]
fn the_good_pair_itself_is_fine() {
    let dir = good_pair();
    Command::cargo_bin("gsd")
        .expect("binary")
        .args(["bounds", "--json"])
        .arg(dir.path())
        .assert()
        .code(0)
        .stdout(predicate::str::contains("\"lower\":0"));
}

#[test]
fn unknown_predicate_with_a_suggestion() {
    let bad = PROBLEM.replace("(on-table a) (clear a)", "(ontable a) (clear a)");
    expect_error(
        &[("human.pddl", &bad)],
        &[
            "unknown predicate `ontable` (did you mean `on-table`?)",
            "human.pddl:3:11",
        ],
    );
}

#[test]
fn unsupported_requirement_is_named() {
    let bad = DOMAIN.replace(":strips :typing", ":strips :durative-actions");
    expect_error(
        &[("domain.pddl", &bad)],
        &["`:durative-actions` is not supported", "domain.pddl:2:26"],
    );
}

#[test]
fn every_error_of_a_file_is_reported() {
    let bad = DOMAIN
        .replace("(clear ?x) (on-table ?x)", "(clear ?y) (on-tabel ?x)")
        .replace(":typing", ":typing :fluents");
    expect_error(
        &[("domain.pddl", &bad)],
        &[
            "`:fluents` is not supported",
            "unbound variable `?y`",
            "unknown predicate `on-tabel` (did you mean `on-table`?)",
            "domain.pddl:7:",
        ],
    );
}

#[test]
fn unbalanced_parentheses() {
    let bad = PROBLEM.replace("(handempty))", "(handempty)");
    expect_error(&[("robot.pddl", &bad)], &["unclosed `(`", "robot.pddl:1:1"]);
    let bad = format!("{PROBLEM})");
    expect_error(
        &[("robot.pddl", &bad)],
        &["unmatched `)`", "robot.pddl:5:1"],
    );
}

#[test]
fn object_type_clash_between_the_problems() {
    let domain = DOMAIN.replace("(:types block)", "(:types block table)");
    let human = PROBLEM.replace("a b - block", "a - block b - table");
    expect_error(
        &[("domain.pddl", &domain), ("human.pddl", &human)],
        &["type clash: object `b`", "human.pddl:2:"],
    );
}

#[test]
fn goals_that_differ_name_the_atoms() {
    let human = PROBLEM.replace("(:goal (holding a))", "(:goal (holding b))");
    expect_error(
        &[("human.pddl", &human)],
        &[
            "the human's goal differs",
            "only the robot's goal has (holding a)",
            "only the human's goal has (holding b)",
        ],
    );
}

#[test]
fn manifest_errors_name_the_manifest_line() {
    expect_error(
        &[("pair.toml", &format!("{MANIFEST}colour = \"red\"\n"))],
        &["unknown field `colour`", "pair.toml:7:1"],
    );
    expect_error(
        &[("pair.toml", &MANIFEST.replace("robot.pddl", "missing.pddl"))],
        &["cannot read", "missing.pddl", "pair.toml:4:11"],
    );
    let m = format!("{MANIFEST}[[modification]]\nname = \"x\"\nadd = [\"(clear c)\"]\n");
    expect_error(
        &[("pair.toml", &m)],
        &["unknown object `c`", "pair.toml:9:"],
    );
    let m = format!("{MANIFEST}[[modification]]\nname = \"x\"\nremove = [\"(clean a)\"]\n");
    expect_error(
        &[("pair.toml", &m)],
        &[
            "unknown predicate `clean` (did you mean `clear`?)",
            "pair.toml:9:",
        ],
    );
}

#[test]
fn unknown_modification_name() {
    let dir = good_pair();
    Command::cargo_bin("gsd")
        .expect("binary")
        .args(["bounds", "--apply", "nothing"])
        .arg(dir.path())
        .assert()
        .code(2)
        .stderr(predicate::str::contains("no modification named `nothing`"));
}

#[test]
fn the_state_cap_is_a_resource_limit() {
    let dir = good_pair();
    Command::cargo_bin("gsd")
        .expect("binary")
        .args(["bounds", "--max-states", "1"])
        .arg(dir.path())
        .assert()
        .code(3)
        .stderr(predicate::str::contains("more than 1 states stored"));
}

#[test]
fn undeclared_types_and_ill_typed_atoms() {
    let bad = DOMAIN.replace(":parameters (?x - block)", ":parameters (?x - blok)");
    expect_error(
        &[("domain.pddl", &bad)],
        &[
            "unknown type `blok` (did you mean `block`?)",
            "domain.pddl:6:",
        ],
    );
    let domain = DOMAIN.replace("(:types block)", "(:types block table)");
    let robot = PROBLEM
        .replace("a b - block", "a - block b - table")
        .replace("(clear a)", "(clear a) (clear b)");
    let human = PROBLEM.replace("a b - block", "a - block b - table");
    expect_error(
        &[
            ("domain.pddl", &domain),
            ("robot.pddl", &robot),
            ("human.pddl", &human),
        ],
        &[
            "`b` is not of type `block`, which argument 1 of `clear` needs",
            "robot.pddl:3:",
        ],
    );
}
