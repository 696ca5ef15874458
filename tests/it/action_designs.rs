//! Designs beyond the initial state (SPEC §6): modifications that take actions away. Checked
//! against a naive search written here over the ground model with the named actions removed
//! (matched by name in this file, not by the loader's indices), and `auto` against `naive`.

use crate::common;

use common::{Mem, Rng, load_random, naive_costed_finals, random_pair};
use gsd::design::{Method, Outcome, SearchError};
use gsd::engine::{Engine, ExplicitEngine, Limits};
use gsd::ground::{GroundModel, Side};
use gsd::pair::{Design, Pair};
use std::collections::BTreeSet;
use std::path::PathBuf;
use std::sync::Arc;

/// `common::random_pair` plus one to three modifications that each disable an action of the
/// targeted model: a whole schema, or one ground action.
fn with_disabling(rng: &mut Rng) -> Mem {
    let mut mem = random_pair(rng, None);
    let base = load_random(&mem);
    let manifest = PathBuf::from("/mem/random/pair.toml");
    let text = mem.0.get_mut(&manifest).expect("manifest");
    for k in 0..1 + rng.below(3) {
        let (target, side) = [
            ("robot", Side::Robot),
            ("human", Side::Human),
            ("both", Side::Robot),
        ][rng.below(3)];
        let actions = &base.grounding.model(side).actions;
        if actions.is_empty() {
            continue;
        }
        let ground = &actions[rng.below(actions.len())].name;
        let name = if rng.chance(50) {
            ground.clone()
        } else {
            ground
                .trim_matches(['(', ')'])
                .split(' ')
                .next()
                .unwrap_or("")
                .to_string()
        };
        text.push_str(&format!(
            "[[modification]]\nname = \"off{k}\"\ncost = {}\ndisable = [\"{name}\"]\ntarget = \"{target}\"\n",
            rng.below(3)
        ));
    }
    mem
}

/// The model without the actions a design disables for `side`, by this file's own reading of
/// the manifest's names.
fn naive_model(pair: &Pair, side: Side, design: &Design) -> GroundModel {
    let mut model = pair.grounding.model(side).clone();
    let names: Vec<String> = design
        .ids()
        .iter()
        .map(|&i| &pair.modifications[i as usize])
        .filter(|m| m.target.applies_to(side))
        .flat_map(|m| m.disable.iter().cloned())
        .collect();
    model.actions.retain(|a| {
        let schema = a
            .name
            .trim_matches(['(', ')'])
            .split(' ')
            .next()
            .unwrap_or("");
        !names.iter().any(|n| *n == a.name || n == schema)
    });
    model
}

fn naive_bounds(pair: &Pair, design: &Design) -> Option<(usize, usize)> {
    let [h, r] = [Side::Human, Side::Robot].map(|side| {
        let finals = naive_costed_finals(
            &naive_model(pair, side, design),
            &pair.initial_state(side, design),
        );
        finals
            .into_iter()
            .map(|f| f.0)
            .collect::<Vec<BTreeSet<_>>>()
    });
    let d = |s: &BTreeSet<u32>, t: &BTreeSet<u32>| s.symmetric_difference(t).count();
    let all = h.iter().flat_map(|s| r.iter().map(move |t| d(s, t)));
    Some((all.clone().min()?, all.max()?))
}

#[test]
fn bounds_with_disabled_actions_equal_a_naive_search() {
    let (mut pairs, mut changed, mut rejected) = (0, 0, 0);
    let mut seed = 0;
    common::for_random_cases(300, |rng| {
        seed += 1;
        let pair = match gsd::pair::load_manifest(
            &PathBuf::from("/mem/random/pair.toml"),
            &with_disabling(rng),
        ) {
            Ok(p) => Arc::new(p),
            Err(e) => {
                // Only a name that matches no ground action may be refused.
                assert!(
                    e.0.iter()
                        .all(|d| d.message.contains("names no ground action")),
                    "seed {seed}: {e}"
                );
                rejected += 1;
                return;
            }
        };
        pairs += 1;
        let engine = ExplicitEngine::new(pair.clone(), Limits::default());
        let n = pair.modifications.len();
        let empty = naive_bounds(&pair, &Design::empty());
        for mask in 0..1u32 << n.min(6) {
            let design = Design::new((0..n as u32).filter(|i| mask >> i & 1 == 1).collect());
            let b = engine.bounds(&design).expect("engine");
            let want = naive_bounds(&pair, &design);
            assert_eq!(
                b.lower_value().zip(b.upper_value()),
                want,
                "seed {seed}, design {:?}",
                pair.design_names(&design)
            );
            changed += usize::from(want != empty);
        }
    });
    eprintln!("{pairs} pairs loaded, {rejected} refused, {changed} designs change the bounds");
    assert!(
        pairs >= 150,
        "only {pairs} pairs loaded ({rejected} refused)"
    );
    assert!(changed >= 200, "only {changed} designs change the bounds");
}

#[test]
fn auto_and_naive_agree_and_the_compilations_refuse() {
    let mut found = 0;
    let mut seed = 0;
    common::for_random_cases(200, |rng| {
        seed += 1;
        let Ok(pair) = gsd::pair::load_manifest(
            &PathBuf::from("/mem/random/pair.toml"),
            &with_disabling(rng),
        ) else {
            return;
        };
        let pair = Arc::new(pair);
        let run = |method| common::cheapest_within_one(&pair, &Limits::default(), method);
        let auto = run(Method::Auto).expect("auto");
        assert_eq!(Ok(&auto), run(Method::Naive).as_ref(), "seed {seed}");
        found += usize::from(matches!(auto, Outcome::Found { .. }));
        if pair.has_action_modifications() {
            assert!(matches!(run(Method::Main), Err(SearchError::Compile(_))));
        }
    });
    assert!(found >= 50, "only {found} searches found a design");
}

/// By hand, on the greenhouse (samples/greenhouse/domain.pddl): locking the hose reel for the
/// robot leaves it one plan, fetch the pail and pour, which ends with the shed open; the
/// human expects pouring from the pail at hand. Both final states are unique and differ in
/// `(shed-open)` only: MnGD = MxGD = 1.
#[test]
fn greenhouse_with_the_hose_reel_locked() {
    let lock = "\n[[modification]]\nname = \"lock-hose-reel\"\ndisable = [\"spray\"]\ntarget = \"robot\"\n";
    let (_dir, manifest) = common::sample_copy("greenhouse", lock);
    let text = std::fs::read_to_string(&manifest).expect("manifest");
    let m = manifest.to_string_lossy().to_string();
    let v = common::gsd_json(["bounds", "--json", "--apply", "lock-hose-reel", m.as_str()]);
    assert_eq!((&v["lower"], &v["upper"]), (&1.into(), &1.into()));
    assert_eq!(v["lower_witness"]["robot_only"][0], "(shed-open)");
    assert_eq!(
        v["lower_witness"]["robot_plan"],
        serde_json::json!(["(fetch-pail tin-pail)", "(pour tin-pail seedlings)"])
    );

    // A name that matches no action is an error at its manifest line.
    std::fs::write(&manifest, text.replace("[\"spray\"]", "[\"sprya\"]")).expect("write");
    let out = assert_cmd::Command::cargo_bin("gsd")
        .expect("binary")
        .args(["bounds"])
        .arg(&manifest)
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    let line = text.lines().count();
    assert!(
        err.contains("`sprya` names no ground action")
            && err.contains(&format!("pair.toml:{}:", line - 1)),
        "{err}"
    );
}
