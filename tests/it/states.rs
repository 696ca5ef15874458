//! The states each model's search stored, as `Bounds` reports them (`gsd bounds --json`
//! `"states"`): hand-counted on two samples, and on random pairs equal between the explicit
//! and the symbolic engine and to a naive breadth-first search over sets of atom ids.

use crate::common::{self, Rng, for_random_cases, holds, load_random, random_pair};
use gsd::engine::{Bounds, Engine, ExplicitEngine, Limits, Reachability};
use gsd::ground::{AtomId, GroundModel, Side};
use gsd::pair::{Design, Disk, Pair, load_manifest};
use std::collections::{BTreeSet, VecDeque};
use std::path::Path;
use std::sync::Arc;

fn sample(name: &str) -> Pair {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("samples")
        .join(name);
    load_manifest(&dir, &Disk).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn engines(pair: Pair) -> [ExplicitEngine; 2] {
    let pair = Arc::new(pair);
    [Reachability::Explicit, Reachability::Symbolic].map(|reachability| {
        ExplicitEngine::new(
            pair.clone(),
            Limits {
                reachability,
                ..Limits::default()
            },
        )
    })
}

/// `(human, robot)` states stored under the design named by `names`, from both engines.
fn counts(engines: &[ExplicitEngine; 2], names: &[&str]) -> [(usize, usize); 2] {
    engines.each_ref().map(|e| {
        let names: Vec<String> = names.iter().map(|s| s.to_string()).collect();
        let d = e.pair().design_from_names(&names).expect("design");
        let b: Bounds = e.bounds(&d).expect("small");
        (b.human_states, b.robot_states)
    })
}

/// Greenhouse, enumerated from `domain.pddl` / `human-domain.pddl` (ground actions: fetch-pail
/// tin-pail, pour tin-pail seedlings, and the robot's spray garden-hose seedlings, which also
/// shatters each uncovered lamp and sets the seedlings burning). With no design the robot's
/// states are S0 {stored, hose}, S1 = fetch(S0) {pail, hose, shed-open}, S2 = spray(S0)
/// {stored, hose, watered, shattered×2, burning}, S3 = pour(S1) = S1 + watered, S4 = spray(S1)
/// = fetch(S2) = spray(S3) = S3 + shattered×2 + burning: 5. The human has no spray and the pail
/// at hand: init and pour(init), 2 — in every design, as no modification changes what the
/// human's two actions can do beyond adding atoms they ignore.
#[test]
fn greenhouse_states_match_the_hand_count() {
    let e = engines(sample("greenhouse"));
    let table: [(&[&str], (usize, usize)); 8] = [
        (&[], (2, 5)),
        // {stored}; fetch → {pail, shed-open}; pour → + watered.
        (&["remove-hose"], (2, 3)),
        // {stored, hose, covers}: fetch → A, spray → B = + watered (nothing shatters);
        // pour(A) = spray(A) = fetch(B) = A + watered.
        (&["cover-lamps"], (2, 4)),
        // {pail, hose}: pour → + watered; spray → + watered, shattered×2, burning;
        // spray after pour and pour after spray give the latter.
        (&["move-pail"], (2, 3)),
        (&["remove-hose", "cover-lamps"], (2, 3)),
        // {pail}: pour only.
        (&["remove-hose", "move-pail"], (2, 2)),
        // {pail, hose, covers}: pour and spray both give + watered.
        (&["cover-lamps", "move-pail"], (2, 2)),
        (&["remove-hose", "cover-lamps", "move-pail"], (2, 2)),
    ];
    for (names, want) in table {
        assert_eq!(counts(&e, names), [want, want], "greenhouse {names:?}");
    }
}

/// Locked-stockroom: one domain (unlock needs has-keycard and a locked door; fetch needs the
/// toner behind an unlocked door and delivers it). From a state with the keycard: init,
/// unlock(init), fetch(unlock(init)): 3; without it nothing applies: 1. `lights-on` is in no
/// precondition and no effect. The robot has the keycard unless `remove-both (has-keycard)`
/// is applied without `add-both (has-keycard)` (adds win); the human only with the add. (The
/// tool names the default candidates `add (atom)` and `remove (atom)`; both target both.)
#[test]
fn locked_stockroom_states_match_the_hand_count() {
    let e = engines(sample("locked-stockroom"));
    let mods = ["add (has-keycard)", "remove (has-keycard)"];
    let lights = ["add (lights-on)", "remove (lights-on)"];
    for bits in 0..16u32 {
        let names: Vec<&str> = mods
            .iter()
            .chain(&lights)
            .enumerate()
            .filter(|(i, _)| bits >> i & 1 == 1)
            .map(|(_, n)| *n)
            .collect();
        let (add_kc, remove_kc) = (bits & 1 == 1, bits & 2 == 2);
        let n = |keycard: bool| if keycard { 3 } else { 1 };
        let want = (n(add_kc), n(add_kc || !remove_kc));
        assert_eq!(
            counts(&e, &names),
            [want, want],
            "locked-stockroom {names:?}"
        );
    }
}

#[test]
fn bounds_json_reports_the_states_after_the_final_state_counts() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/greenhouse");
    let v = common::gsd_json(["bounds".as_ref(), "--json".as_ref(), dir.as_os_str()]);
    assert_eq!(v["states"], serde_json::json!({"human": 2, "robot": 5}));
    let keys: Vec<&str> = v
        .as_object()
        .expect("object")
        .keys()
        .map(String::as_str)
        .collect();
    let at = |k: &str| keys.iter().position(|x| *x == k).expect(k);
    assert_eq!(at("states"), at("robot_final_states") + 1, "{keys:?}");
    let v = common::gsd_json([
        "bounds".as_ref(),
        "--json".as_ref(),
        "--apply".as_ref(),
        "move-pail".as_ref(),
        dir.as_os_str(),
    ]);
    assert_eq!(v["states"], serde_json::json!({"human": 2, "robot": 3}));
}

/// States reachable from `init` with the model's actions except `disabled` (sorted indices),
/// by breadth-first search over sets of atom ids, and whether one satisfies the goal; effects
/// as SPEC §3 has them (conditional effects evaluated in the state, adds win over deletes).
fn naive_reachable_count(model: &GroundModel, init: &[AtomId], disabled: &[u32]) -> (usize, bool) {
    let start: BTreeSet<AtomId> = init.iter().copied().collect();
    let mut seen = BTreeSet::from([start.clone()]);
    let mut queue = VecDeque::from([start]);
    while let Some(s) = queue.pop_front() {
        for (i, a) in model.actions.iter().enumerate() {
            if disabled.binary_search(&(i as u32)).is_ok() {
                continue;
            }
            let Some(t) = common::naive_successor(a, &s) else {
                continue;
            };
            if seen.insert(t.clone()) {
                queue.push_back(t);
            }
        }
    }
    let solvable = seen
        .iter()
        .any(|s| model.goal.disjuncts.iter().any(|(p, n)| holds(s, p, n)));
    (seen.len(), solvable)
}

/// Whether some goal disjunct's positive atoms are reachable with deletes ignored, and negative
/// literals too except over static atoms (`is_static`: atoms no action changes, true or false
/// in every state as in `init`), as the engines' test (`StateTask::goal_relaxed_reachable`
/// over a task whose static literals are decided) has it.
fn naive_relaxed_goal_reachable(
    model: &GroundModel,
    is_static: &[bool],
    init: &[AtomId],
    disabled: &[u32],
) -> bool {
    let init_set: BTreeSet<AtomId> = init.iter().copied().collect();
    // Negative literals over static atoms, decided by the initial state.
    let static_ok = |neg: &[AtomId]| {
        neg.iter()
            .all(|a| !is_static[*a as usize] || !init_set.contains(a))
    };
    let static_pos_ok = |pos: &[AtomId]| {
        pos.iter()
            .all(|a| !is_static[*a as usize] || init_set.contains(a))
    };
    let mut have = init_set.clone();
    loop {
        let before = have.len();
        for (i, a) in model.actions.iter().enumerate() {
            if disabled.binary_search(&(i as u32)).is_ok()
                || !holds(&have, &a.pre_pos, &[])
                || !static_ok(&a.pre_neg)
            {
                continue;
            }
            let fired: Vec<&Vec<AtomId>> = a
                .cond
                .iter()
                .filter(|c| holds(&have, &c.pos, &[]) && static_ok(&c.neg))
                .map(|c| &c.add)
                .collect();
            have.extend(a.add.iter().copied());
            for add in fired {
                have.extend(add.iter().copied());
            }
        }
        if have.len() == before {
            break;
        }
    }
    model
        .goal
        .disjuncts
        .iter()
        .any(|(p, n)| static_pos_ok(p) && static_ok(n) && p.iter().all(|a| have.contains(a)))
}

fn random_design(rng: &mut Rng, pair: &Pair) -> Design {
    Design::new(
        (0..pair.modifications.len() as u32)
            .filter(|_| rng.chance(50))
            .collect(),
    )
}

/// On random pairs and random designs: the explicit and the symbolic engine store the same
/// number of states per model, and that is the naive count of reachable states — or 1 where
/// the goal is unreachable even in the delete relaxation, where both searches stop at the
/// initial state.
#[test]
fn states_stored_equal_a_naive_count_on_random_pairs() {
    let (mut cases, mut full_searches, mut stopped_early, mut stopped_with_more) = (0, 0, 0, 0);
    let (mut max_states, mut symbolic_searches) = (0, 0);
    for_random_cases(300, |rng| {
        let pair = load_random(&random_pair(rng, None));
        let design = random_design(rng, &pair);
        let [explicit, symbolic] = engines(pair.clone());
        let b = explicit.bounds(&design).expect("small");
        let sb = symbolic.bounds(&design).expect("small");
        for side in Side::BOTH {
            let model = pair.grounding.model(side);
            let init = pair.initial_state(side, &design);
            let disabled = pair.disabled_actions(side, &design);
            let (all, solvable) = naive_reachable_count(model, &init, &disabled);
            let is_static = &pair.grounding.table.is_static;
            let want = if naive_relaxed_goal_reachable(model, is_static, &init, &disabled) {
                full_searches += 1;
                all
            } else {
                // The relaxation is a proof: no reachable state satisfies the goal.
                assert!(!solvable, "{side:?}: relaxed-unreachable goal reached");
                stopped_early += 1;
                if all > 1 {
                    stopped_with_more += 1;
                }
                1
            };
            max_states = max_states.max(all);
            let pick = |b: &Bounds| match side {
                Side::Human => b.human_states,
                Side::Robot => b.robot_states,
            };
            assert_eq!(pick(&b), want, "{side:?} explicit, design {design:?}");
            assert_eq!(pick(&sb), want, "{side:?} symbolic, design {design:?}");
            // Models with conditional effects fall back to the explicit search.
            if symbolic
                .final_states(side, &design)
                .expect("cached")
                .symbolic()
            {
                symbolic_searches += 1;
            }
        }
        cases += 1;
    });
    eprintln!(
        "{cases} cases: {full_searches} full searches, {stopped_early} stopped at the initial \
         state ({stopped_with_more} of them with more states reachable), at most {max_states} \
         states; {symbolic_searches} of the {} model searches symbolic",
        2 * cases
    );
    assert!(cases >= 300);
    assert!(full_searches >= 300, "{full_searches}");
    assert!(max_states >= 8, "{max_states}");
    assert!(stopped_with_more >= 20, "{stopped_with_more}");
    assert!(symbolic_searches >= 200, "{symbolic_searches}");
}

/// The explorer's header shows the states stored, R then H, and recomputes them with the
/// design; at the narrowest screen it drops them rather than overflow.
#[cfg(feature = "tui")]
#[test]
fn the_explorer_header_shows_the_states_stored() {
    use crossterm::event::KeyCode;
    use gsd::tui::app::{App, Options};
    use gsd::tui::{Clock, PairSource, Theme};
    use ratatui::{Terminal, backend::TestBackend};
    use std::time::{Duration, Instant};
    let wait = Duration::from_secs(60);
    let header = |app: &App, w: u16| -> String {
        let mut t = Terminal::new(TestBackend::new(w, 24)).expect("terminal");
        t.draw(|f| gsd::tui::ui::draw(f, app)).expect("draw");
        let buf = t.backend().buffer();
        (0..w).map(|x| buf[(x, 1)].symbol()).collect::<String>()
    };
    let themes = Theme::cycle_from(Theme::bundled("dark").expect("bundled theme"));
    let options = Options {
        watch: false,
        clock: Clock::Frozen(Instant::now()),
        size: (80, 24),
        ..Options::default()
    };
    let mut app = App::open(PairSource::Embedded, themes, options).expect("greenhouse");
    assert!(app.settle(wait));
    let line = header(&app, 80);
    assert!(
        line.contains("final states R 3 H 1 · states R 5 H 2"),
        "{line:?}"
    );
    // 60 columns (the smallest screen drawn): the 71 columns do not fit, the states go.
    let line = header(&app, 60);
    assert!(line.contains("final states R 3 H 1"), "{line:?}");
    assert!(!line.contains("· states"), "{line:?}");
    let id = app.pair().modification_id("move-pail").expect("move-pail") as usize;
    app.key(KeyCode::Char(char::from(b'1' + id as u8)));
    assert!(app.settle(wait));
    assert_eq!(app.design_names(), ["move-pail"]);
    let line = header(&app, 80);
    assert!(
        line.contains("final states R 2 H 1 · states R 3 H 2"),
        "{line:?}"
    );
}

/// `gsd --engine auto bounds` on a problem against itself: `--engine` before the subcommand
/// reaches it, and the one search that serves both sides (the same model and initial state)
/// is described for both, not as "not searched yet" for the side that read it from the cache.
/// A command that reads no pair refuses the flag (exit 2).
#[test]
fn one_search_serving_both_sides_is_described_for_both() {
    let dir = tempfile::tempdir().expect("tempdir");
    let problem = dir.path().join("tower.pddl");
    std::fs::write(
        &problem,
        "(define (problem tower) (:domain bw) (:objects a b c)
         (:init (ontable a) (ontable b) (ontable c) (clear a) (clear b) (clear c) (handempty))
         (:goal (and (on a b) (on b c))))",
    )
    .expect("write");
    let domain = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/blocksworld.pddl");
    let v = common::gsd_json([
        "--engine".as_ref(),
        "auto".as_ref(),
        "bounds".as_ref(),
        "--json".as_ref(),
        "--robot-domain".as_ref(),
        domain.as_os_str(),
        "--robot-problem".as_ref(),
        problem.as_os_str(),
        "--human-problem".as_ref(),
        problem.as_os_str(),
    ]);
    let described = v["engine"].as_str().expect("engine string");
    assert!(described.starts_with("auto:"), "{described}");
    assert!(!described.contains("not searched yet"), "{described}");
    assert_eq!(
        described.matches("explicit (at most").count(),
        2,
        "{described}"
    );
    // 3 blocks: 22 states (13 with the hand empty, 9 holding a block).
    assert_eq!(v["states"]["robot"], 22, "{v}");

    let plan = assert_cmd::Command::cargo_bin("gsd")
        .expect("binary")
        .args(["--engine", "symbolic", "plan"])
        .arg(&domain)
        .arg(&problem)
        .output()
        .expect("runs");
    assert_eq!(plan.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&plan.stderr).contains("--engine"));
}
