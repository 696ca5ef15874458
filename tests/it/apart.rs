//! `auto`'s probe ([`gsd::engine::apart`]) against the bounds from every final state: where
//! it says two final states are more than `k` apart, MxGD > `k`; where it says a model has no
//! plan, that model has no final state; and the engine's bounds after a probe are the
//! bounds from every final state. On random pairs (goals that leave atoms free, models
//! and initial states that differ), every design, a fresh engine for each probe (an engine
//! stops probing a model once its searches turn out small). Goals that pin their final
//! states down (the targeted tests' Blocksworld and mover pairs) are never probed.

use crate::common::{self, Rng};
use gsd::engine::apart::Probe;
use gsd::engine::{Bounds, Engine, ExplicitEngine, Limits, Status};
use gsd::pair::{Design, Pair};
use std::sync::Arc;

/// Probes of every design of `pair` for k = 0 and 1, checked; counts of (apart, no plan).
fn check(pair: Pair, what: &str) -> (usize, usize) {
    let pair = Arc::new(pair);
    let full = ExplicitEngine::new(
        pair.clone(),
        Limits {
            targeted_after: usize::MAX,
            ..Limits::default()
        },
    );
    let n = pair.modifications.len() as u32;
    let (mut apart, mut no_plan) = (0, 0);
    for m in 0..1u32 << n {
        let d = Design::new((0..n).filter(|i| m >> i & 1 == 1).collect());
        let want = full.bounds(&d).expect("small");
        for k in [0, 1] {
            let probe = ExplicitEngine::new(pair.clone(), Limits::default());
            let what = format!("{what}, design {d:?}, k = {k}");
            match probe.probe_apart(&d, k as u32).expect("small") {
                Probe::Apart => {
                    assert_eq!(want.status, Status::Ok, "{what}: apart, yet no plan");
                    let upper = want.upper_value().expect("both have plans");
                    assert!(upper > k, "{what}: apart, yet MxGD = {upper}");
                    apart += 1;
                }
                Probe::NoPlan => {
                    assert_ne!(
                        want.status,
                        Status::Ok,
                        "{what}: no plan, yet both have one"
                    );
                    no_plan += 1;
                }
                Probe::Unknown => {}
            }
            // What the probe cached (the final states of a model whose search ran out of
            // states) gives the same answers as the searches of every state.
            let got = probe.bounds(&d).expect("small");
            let values = |b: &Bounds| {
                (
                    b.status,
                    b.lower_value(),
                    b.upper_value(),
                    b.human_final_states,
                    b.robot_final_states,
                )
            };
            assert_eq!(
                values(&got),
                values(&want),
                "{what}: bounds after the probe"
            );
        }
    }
    (apart, no_plan)
}

fn check_random(cases: u32, what: &str, mut make: impl FnMut(&mut Rng) -> common::Mem) {
    let (mut seen, mut apart, mut no_plan) = (0, 0, 0);
    common::for_random_cases(cases, |rng: &mut Rng| {
        let mem = make(rng);
        let (a, n) = check(common::load_random(&mem), &format!("{:?}", mem.0));
        apart += a;
        no_plan += n;
        seen += 1;
    });
    println!("{seen} {what}: {apart} probes found a pair apart, {no_plan} a model with no plan");
    // A probe that never answers would make the checks above vacuous.
    assert!(apart > 0 && no_plan > 0, "{apart} apart, {no_plan} no plan");
}

#[test]
fn probes_agree_with_every_final_state_on_random_pairs() {
    check_random(500, "random pairs", |rng| common::random_pair(rng, None));
}
