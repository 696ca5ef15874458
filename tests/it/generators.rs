//! The random-pair generators shrink: a property that fails on some generated pairs is
//! reported with a minimal one, not with whatever large pair happened to fail first.

use crate::common::{self, random_pair};
use std::cell::RefCell;
use std::path::Path;

/// "No robot domain has four actions or more" is false (the generator makes 2–5); proptest
/// must shrink the counterexample to exactly four actions, each in its simplest form: no
/// parameter, no precondition, one positive effect on the first predicate.
#[test]
fn a_failing_case_shrinks_to_the_simplest_pair() {
    let last_failing = RefCell::new(String::new());
    let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        common::for_random_cases(200, |rng| {
            let mem = random_pair(rng, None);
            let domain = mem.0[Path::new("/mem/random/d.pddl")].clone();
            if domain.matches("(:action").count() >= 4 {
                // Shrinking keeps the last failing case as the current minimum.
                *last_failing.borrow_mut() = domain;
                panic!("four actions or more");
            }
        })
    }));
    assert!(
        run.is_err(),
        "the property must fail on some generated pair"
    );
    let domain = last_failing.into_inner();
    let actions: Vec<&str> = domain.lines().filter(|l| l.contains("(:action")).collect();
    assert_eq!(actions.len(), 4, "not shrunk to four actions:\n{domain}");
    for (i, a) in actions.iter().enumerate() {
        assert_eq!(
            a.trim(),
            format!("(:action a{i} :parameters () :precondition (and ) :effect (and (p0)))"),
            "action {i} not shrunk:\n{domain}"
        );
    }
}
