//! Issue 8, the manifest and the pair: costs that would wrap around, limits out of range,
//! large manifests loading in linear time, and `w` editing a `pair.toml` instead of
//! regenerating it.

use crate::common;

use assert_cmd::Command;
use gsd::pair::{self, Disk, Limit};

/// 2^63: two of these add up to 2^64, one more than a u64 holds.
const HALF_OF_2_64: &str = "9223372036854775808";

/// The greenhouse sample with two costs of 2^63 (on its first two modifications).
fn greenhouse_with_costs(first: &str, second: &str) -> (tempfile::TempDir, std::path::PathBuf) {
    let (dir, manifest) = common::sample_copy("greenhouse", "");
    let text = std::fs::read_to_string(&manifest).expect("read");
    let mut costs = text.match_indices("cost = 1").map(|(i, _)| i);
    let (a, b) = (costs.next().expect("cost 1"), costs.next().expect("cost 2"));
    let edited = format!(
        "{}cost = {first}{}cost = {second}{}",
        &text[..a],
        &text[a + 8..b],
        &text[b + 8..]
    );
    std::fs::write(&manifest, edited).expect("write");
    (dir, manifest)
}

/// The 1-based line of the `n`-th (0-based) `cost =` line of a manifest.
fn line_of_cost(manifest: &std::path::Path, n: usize) -> usize {
    let text = std::fs::read_to_string(manifest).expect("read");
    text.lines()
        .enumerate()
        .filter(|(_, l)| l.starts_with("cost ="))
        .nth(n)
        .map(|(i, _)| i + 1)
        .expect("cost line")
}

#[test]
fn two_costs_of_2_pow_63_are_an_error_at_the_second_cost() {
    let (_dir, manifest) = greenhouse_with_costs(HALF_OF_2_64, HALF_OF_2_64);
    let line = line_of_cost(&manifest, 1);
    for cmd in ["check", "design"] {
        let out = Command::cargo_bin("gsd")
            .expect("binary")
            .arg(cmd)
            .arg(&manifest)
            .output()
            .expect("runs");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{cmd}: {err}");
        assert!(err.contains("costs add up past"), "{cmd}: {err}");
        assert!(err.contains(&format!("pair.toml:{line}:8")), "{cmd}: {err}");
        assert!(!String::from_utf8_lossy(&out.stdout).contains("cheapest"));
    }
}

#[test]
fn costs_that_add_up_to_exactly_u64_max_load_and_cost_what_they_add_up_to() {
    // 2^63 + (2^63 - 1) = 2^64 - 1 fits; the third candidate's cost 1 does not.
    let (_dir, manifest) = greenhouse_with_costs(HALF_OF_2_64, "9223372036854775807");
    let err = pair::load_manifest(&manifest, &Disk).expect_err("the third cost overflows");
    let text = err.to_string();
    assert!(text.contains("costs add up past"), "{text}");
    assert!(
        text.contains(&format!("pair.toml:{}:", line_of_cost(&manifest, 2))),
        "{text}"
    );

    // With the third cost 0 everything fits, and the dearest design costs exactly 2^64 - 1.
    let text = std::fs::read_to_string(&manifest).expect("read");
    let last = text.rfind("cost = 1").expect("third cost");
    let edited = format!("{}cost = 0{}", &text[..last], &text[last + 8..]);
    std::fs::write(&manifest, edited).expect("write");
    let p = pair::load_manifest(&manifest, &Disk).expect("fits in a u64");
    let all = p
        .design_from_names(&["remove-hose", "cover-lamps", "move-pail"])
        .expect("names");
    assert_eq!(p.design_cost(&all), u64::MAX);
}

#[test]
fn design_cost_saturates_instead_of_wrapping_for_candidates_added_after_loading() {
    let mut p =
        pair::load_manifest(&common::sample_copy("greenhouse", "").1, &Disk).expect("loads");
    let mut mods = p.modifications.clone();
    mods[0].cost = u64::MAX;
    mods[1].cost = 2;
    p.set_modifications(mods);
    let d = p
        .design_from_names(&["remove-hose", "cover-lamps"])
        .expect("names");
    assert_eq!(p.design_cost(&d), u64::MAX);
}

#[test]
fn a_huge_or_negative_search_limit_says_what_is_accepted_at_its_line() {
    for (value, found) in [
        ("99999999999999999999", "found 99999999999999999999"),
        ("-1", "found -1"),
        ("\"all\"", "found \"all\""),
        ("1.5", "found 1.5"),
    ] {
        let (_dir, manifest) = common::sample_copy("greenhouse", "");
        let text = std::fs::read_to_string(&manifest).expect("read");
        std::fs::write(
            &manifest,
            text.replace("max_upper = 0", &format!("max_upper = {value}")),
        )
        .expect("write");
        let line = std::fs::read_to_string(&manifest)
            .expect("read")
            .lines()
            .position(|l| l.starts_with("max_upper"))
            .expect("line")
            + 1;
        let out = Command::cargo_bin("gsd")
            .expect("binary")
            .arg("design")
            .arg(&manifest)
            .output()
            .expect("runs");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{value}: {err}");
        assert!(
            err.contains(&format!(
                "max_upper must be a whole number from 0 to {}, or \"any\", {found}",
                usize::MAX
            )),
            "{value}: {err}"
        );
        assert!(
            err.contains(&format!("pair.toml:{line}:13")),
            "{value}: {err}"
        );
    }
}

#[test]
fn limit_from_str_accepts_numbers_and_any_and_says_what_it_accepts() {
    assert_eq!("7".parse::<Limit>(), Ok(Limit::AtMost(7)));
    assert_eq!("any".parse::<Limit>(), Ok(Limit::Any));
    let err = "-1".parse::<Limit>().expect_err("negative");
    assert_eq!(
        err,
        format!(
            "expected a whole number from 0 to {}, or \"any\", found `-1`",
            usize::MAX
        )
    );
}

/// `n` candidates over the greenhouse atoms, the last of which names an unknown object.
fn many_candidates(n: usize, bad_last: bool) -> (tempfile::TempDir, std::path::PathBuf) {
    let mut extra = String::new();
    for i in 0..n {
        let obj = if bad_last && i + 1 == n {
            "no-such-lamp"
        } else if i % 2 == 0 {
            "lamp-1"
        } else {
            "lamp-2"
        };
        extra.push_str(&format!(
            "\n[[modification]]\nname = \"m{i}\"\nadd = [\"(covered {obj})\"]\n"
        ));
    }
    common::sample_copy("greenhouse", &extra)
}

#[test]
fn ten_thousand_candidates_all_load() {
    // No assertion on time (the suite never asserts on wall time): the load used to read each
    // atom from a copy of the manifest padded to its offset, quadratic in the file's size;
    // the before/after times are in the closing note of the hardening issue.
    let (_dir, manifest) = many_candidates(10_000, false);
    let p = pair::load_manifest(&manifest, &Disk).expect("loads");
    assert_eq!(p.modifications.len(), 10_003);
}

#[test]
fn an_error_in_the_last_of_many_candidates_is_at_its_line_and_column() {
    let (_dir, manifest) = many_candidates(500, true);
    let text = std::fs::read_to_string(&manifest).expect("read");
    let line = text
        .lines()
        .position(|l| l.contains("no-such-lamp"))
        .expect("line")
        + 1;
    // `add = ["(covered no-such-lamp)"]`: the object starts at column 18.
    let column = text
        .lines()
        .nth(line - 1)
        .and_then(|l| l.find("no-such-lamp"))
        .expect("column")
        + 1;
    assert_eq!(column, 18);
    let err = pair::load_manifest(&manifest, &Disk)
        .expect_err("unknown object")
        .to_string();
    assert!(err.contains(&format!("pair.toml:{line}:{column}")), "{err}");
}

#[test]
fn loading_reports_progress_from_zero_to_twice_the_candidates() {
    let (_dir, manifest) = many_candidates(10, false);
    let mut calls = Vec::new();
    let p = pair::load_manifest_with_progress(&manifest, &Disk, &mut |done, total| {
        calls.push((done, total))
    })
    .expect("loads");
    // The greenhouse's 3 candidates and 10 more: 13 resolved, then 13 built.
    assert_eq!(p.modifications.len(), 13);
    let want: Vec<(usize, usize)> = (0..=26).map(|d| (d, 26)).collect();
    assert_eq!(calls, want);
}

/// The per-model index of action names gives what a scan gives: a ground action in any
/// letter case and spacing, a schema by its name, and every instance for each.
#[test]
fn disable_names_match_ground_actions_and_schemas_in_any_case_and_spacing() {
    let plain =
        pair::load_manifest(&common::sample_copy("greenhouse", "").1, &Disk).expect("loads");
    let robot = plain.grounding.model(gsd::ground::Side::Robot);
    let first = robot.actions[0].name.to_lowercase();
    let schema = first
        .trim_start_matches('(')
        .split([' ', ')'])
        .next()
        .expect("schema")
        .to_string();
    let shouted = first.to_uppercase().replace(' ', "   ");
    let of_schema: Vec<u32> = (0..robot.actions.len() as u32)
        .filter(|&i| {
            let n = robot.actions[i as usize].name.to_lowercase();
            n.starts_with(&format!("({schema} ")) || n == format!("({schema})")
        })
        .collect();
    let extra = format!(
        "\n[[modification]]\nname = \"one\"\ndisable = [\"{shouted}\"]\ntarget = \"robot\"\n\
         \n[[modification]]\nname = \"all\"\ndisable = [\"{}\"]\ntarget = \"robot\"\n",
        schema.to_uppercase()
    );
    let p =
        pair::load_manifest(&common::sample_copy("greenhouse", &extra).1, &Disk).expect("loads");
    let one = &p.modifications[p.modification_id("one").expect("one") as usize];
    let all = &p.modifications[p.modification_id("all").expect("all") as usize];
    assert_eq!(one.disabled[0], vec![0]);
    assert!(one.disabled[1].is_empty());
    assert!(!of_schema.is_empty());
    assert_eq!(all.disabled[0], of_schema);
}

// ---------------------------------------------------------------------------------------
// `w`: the explorer edits an existing manifest instead of regenerating it.

mod write {
    use super::common;
    use crossterm::event::KeyCode;
    use gsd::pair::edit::{self, Change, Header};
    use gsd::pair::{self, Disk, ManifestOut, ModificationOut, Target};
    use gsd::tui::app::{App, Options, Overlay};
    use gsd::tui::{Clock, PairSource, Theme};
    use ratatui::Terminal;
    use ratatui::backend::TestBackend;
    use std::path::Path;
    use std::time::{Duration, Instant};

    const WAIT: Duration = Duration::from_secs(60);

    fn open(manifest: &Path) -> App {
        let themes = Theme::cycle_from(Theme::bundled("dark").expect("bundled theme"));
        let opts = Options {
            watch: false,
            clock: Clock::Frozen(Instant::now()),
            size: (100, 30),
            ..Options::default()
        };
        let mut app =
            App::open(PairSource::Manifest(manifest.to_path_buf()), themes, opts).expect("opens");
        assert!(app.settle(WAIT));
        app
    }

    /// `w`, the proposed path replaced by `out`, `Enter`.
    fn w_to(app: &mut App, out: &Path) {
        app.key(KeyCode::Char('w'));
        for _ in 0..300 {
            app.key(KeyCode::Backspace);
        }
        for c in out.display().to_string().chars() {
            app.key(KeyCode::Char(c));
        }
        app.key(KeyCode::Enter);
    }

    fn screen(app: &App) -> String {
        let mut t = Terminal::new(TestBackend::new(100, 30)).expect("terminal");
        t.draw(|f| gsd::tui::ui::draw(f, app)).expect("draw");
        let buf = t.backend().buffer().clone();
        let mut s = String::new();
        for y in 0..buf.area.height {
            for x in 0..buf.area.width {
                s.push_str(buf[(x, y)].symbol());
            }
            s.push('\n');
        }
        s
    }

    const COMMENTED: &str = "# My greenhouse: keep this note.\n";
    const INLINE: &str = "cost = 1 # the hose is cheap to move";

    /// The greenhouse sample with a comment at the top and one after a cost.
    fn commented_greenhouse() -> (tempfile::TempDir, std::path::PathBuf, String) {
        let (dir, manifest) = common::sample_copy("greenhouse", "");
        let text = std::fs::read_to_string(&manifest).expect("read");
        let text = format!("{COMMENTED}{}", text.replacen("cost = 1", INLINE, 1));
        std::fs::write(&manifest, &text).expect("write");
        (dir, manifest, text)
    }

    #[test]
    fn w_over_a_commented_manifest_keeps_its_comments_and_says_what_changes() {
        let (_dir, manifest, before) = commented_greenhouse();
        let mut app = open(&manifest);
        app.key(KeyCode::Tab); // the initial-states pane; its first row is the robot-only atom
        app.key(KeyCode::Char('a'));
        app.key(KeyCode::Char('3')); // add it, for the human only
        let name = "add (stored tin-pail) for human";
        assert!(app.pair().modification_id(name).is_some());
        app.key(KeyCode::Esc);
        app.key(KeyCode::Char('2')); // cover-lamps
        assert!(app.settle(WAIT));
        assert_eq!(app.design_names(), ["cover-lamps"]);

        w_to(&mut app, &manifest);
        let changes = match app.overlay() {
            Some(Overlay::Write {
                confirm, changes, ..
            }) => {
                assert_eq!(confirm, &vec![manifest.clone()]);
                changes.clone().expect("a summary of the changes")
            }
            other => panic!("expected the overwrite prompt, got {other:?}"),
        };
        assert_eq!(
            changes,
            format!(
                "adds 1 modification ({name}) and records the design cover-lamps (cost 1) in its header comment"
            )
        );
        let shown = screen(&app);
        assert!(shown.contains("exists: w adds 1 modification"), "{shown}");
        assert!(shown.contains("y to write, n to cancel"), "{shown}");
        assert_eq!(
            std::fs::read_to_string(&manifest).expect("read"),
            before,
            "asks first"
        );

        app.key(KeyCode::Char('y'));
        assert!(app.overlay().is_none(), "written: {:?}", app.notice());
        let after = std::fs::read_to_string(&manifest).expect("read");
        assert!(after.contains(COMMENTED), "{after}");
        assert!(after.contains(INLINE), "{after}");
        // Everything the user wrote is there, in order, untouched: the new text is the
        // header, the old text up to `[search]`, the new table, then `[search]` on.
        let search = before.find("[search]").expect("search table");
        let body_start = after.find(COMMENTED).expect("user text");
        assert!(after[..body_start].starts_with(edit::HEADER_MARK));
        assert!(
            after[..body_start].ends_with("\n\n"),
            "one blank line after the header"
        );
        assert!(
            after[body_start..].starts_with(&before[..search]),
            "{after}"
        );
        assert!(after.ends_with(&before[search..]), "{after}");
        let added = &after[body_start + search..after.len() - (before.len() - search)];
        assert_eq!(
            added,
            format!(
                "[[modification]]\nname = \"{name}\"\ndescription = \"added in the explorer\"\ncost = 1\nadd = [\"(stored tin-pail)\"]\nremove = []\ntarget = \"human\"\n\n"
            )
        );
        let loaded = pair::load_manifest(&manifest, &Disk).expect("loads");
        assert_eq!(loaded.modifications.len(), 4);

        // Written again with nothing new: only the header is ours to rewrite.
        w_to(&mut app, &manifest);
        match app.overlay() {
            Some(Overlay::Write { changes, .. }) => {
                assert_eq!(changes.as_deref(), Some("changes nothing"))
            }
            other => panic!("expected the prompt, got {other:?}"),
        }
        app.key(KeyCode::Char('y'));
        assert_eq!(std::fs::read_to_string(&manifest).expect("read"), after);
    }

    #[test]
    fn w_into_a_missing_folder_fails_and_creates_nothing() {
        let (dir, manifest, _) = commented_greenhouse();
        let mut app = open(&manifest);
        let missing = dir.path().join("no-such-folder");
        let out = missing.join("pair.toml");
        w_to(&mut app, &out);
        match app.overlay() {
            Some(Overlay::Write { error: Some(e), .. }) => {
                assert!(e.contains("does not exist"), "{e}");
                assert!(e.contains("creates no folders"), "{e}");
            }
            other => panic!("expected an error, got {other:?}"),
        }
        assert!(!missing.exists(), "no folder is created");
    }

    fn greenhouse_out() -> ManifestOut {
        ManifestOut {
            name: "greenhouse".into(),
            description: None,
            robot_domain: "domain.pddl".into(),
            robot_problem: "robot.pddl".into(),
            human_domain: None,
            human_problem: "human.pddl".into(),
            modifications: vec![ModificationOut {
                name: "keep".into(),
                cost: 2,
                add: vec!["(covered lamp-1)".into()],
                target: Target::Both,
                ..ModificationOut::default()
            }],
            max_lower: None,
            max_upper: None,
        }
    }

    #[test]
    fn writing_over_another_manifest_edits_each_difference_in_place() {
        let existing = "\
name = \"greenhouse\" # same name
[robot]
domain = \"./domain.pddl\"
problem = \"old-robot.pddl\"

[human]
problem = \"human.pddl\"

# gone soon
[[modification]]
name = \"gone\"

# the one to keep
[[modification]]
name = \"keep\"
cost = 1 # was cheap
add = [\"(covered   lamp-1)\"]
";
        let same = |a: &str, b: &str| a.trim_start_matches("./") == b.trim_start_matches("./");
        let header = Header {
            lines: vec!["# Design when written: none.".into()],
            design: "none".into(),
        };
        let e = edit::write(Some(existing), &greenhouse_out(), &header, "x", &same).expect("edits");
        assert_eq!(
            e.changes,
            vec![
                Change::Set("robot.problem"),
                Change::RemovedModification("gone".into()),
                Change::UpdatedModification("keep".into()),
                Change::RecordedDesign("none".into()),
            ]
        );
        // By hand: the header, then the document with `problem` and `cost` replaced (their
        // trailing comments kept), the `gone` table dropped, the rest as written.
        let want = "\
# Written by the gsd explorer.
# Design when written: none.

name = \"greenhouse\" # same name
[robot]
domain = \"./domain.pddl\"
problem = \"robot.pddl\"

[human]
problem = \"human.pddl\"

# the one to keep
[[modification]]
name = \"keep\"
cost = 2 # was cheap
add = [\"(covered   lamp-1)\"]
";
        assert_eq!(e.text, want);
        assert_eq!(
            edit::describe(&e.changes),
            "updates 1 modification (keep), removes 1 modification (gone), sets robot.problem \
             and records the design none in its header comment"
        );
    }

    #[test]
    fn a_fresh_manifest_has_every_key_and_a_cost_toml_cannot_hold_is_an_error() {
        let header = Header {
            lines: vec!["# Design when written: none.".into()],
            design: "none".into(),
        };
        let same = |a: &str, b: &str| a == b;
        let e = edit::write(None, &greenhouse_out(), &header, "x", &same).expect("writes");
        assert_eq!(
            e.changes,
            vec![
                Change::Created,
                Change::Set("name"),
                Change::Set("robot.domain"),
                Change::Set("robot.problem"),
                Change::Set("human.problem"),
                Change::AddedModification("keep".into()),
                Change::RecordedDesign("none".into())
            ]
        );
        assert_eq!(
            e.text,
            "# Written by the gsd explorer.\n# Design when written: none.\n\nname = \"greenhouse\"\n\n\
             [robot]\ndomain = \"domain.pddl\"\nproblem = \"robot.pddl\"\n\n\
             [human]\nproblem = \"human.pddl\"\n\n\
             [[modification]]\nname = \"keep\"\ncost = 2\nadd = [\"(covered lamp-1)\"]\nremove = []\ntarget = \"both\"\n"
        );
        let mut out = greenhouse_out();
        out.modifications[0].cost = 1 << 63;
        let err = edit::write(None, &out, &header, "x", &same).expect_err("too large");
        assert!(err.contains("9223372036854775808"), "{err}");
    }
}
