//! The explorer driven without a terminal: key and mouse events in, a ratatui `TestBackend`
//! buffer out. Expected numbers are computed independently through the library (engine and
//! design search), never pasted. Nothing here depends on wall time: the explorer's clock is
//! frozen and every wait is a bounded loop over the app's event processing.

use crate::common;

use crossterm::event::{KeyCode, KeyModifiers, MouseButton, MouseEvent, MouseEventKind};
use gsd::design::{self, Method, Outcome, SearchConfig};
use gsd::engine::{Bounds, Engine, ExplicitEngine, Limits};
use gsd::pair::{self, Design, Disk, Limit, Modification, Pair, Target};
use gsd::tui::app::{App, FrontierState, Options, Overlay};
use gsd::tui::{Clock, PairSource, Theme};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::buffer::Buffer;
use ratatui::style::Style;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Generous: only a hung explorer takes this long.
const WAIT: Duration = Duration::from_secs(60);

fn sample(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("samples")
        .join(name)
}

fn options(watch: bool) -> Options {
    Options {
        watch,
        clock: Clock::Frozen(Instant::now()),
        size: (80, 24),
        ..Options::default()
    }
}

fn open(source: PairSource, theme: &str, watch: bool) -> App {
    let themes = Theme::cycle_from(Theme::bundled(theme).expect("bundled theme"));
    let mut app = App::open(source, themes, options(watch)).expect("pair loads");
    assert!(app.settle(WAIT), "start-up computation finished");
    app
}

/// The greenhouse pair read from disk, for computing expectations independently.
fn greenhouse() -> Pair {
    pair::load_manifest(&sample("greenhouse"), &Disk).expect("greenhouse loads")
}

fn bounds_of(pair: &Pair, names: &[&str]) -> Bounds {
    let d = pair.design_from_names(names).expect("known modifications");
    ExplicitEngine::new(Arc::new(pair.clone()), Limits::default())
        .bounds(&d)
        .expect("bounds")
}

fn draw(app: &App, w: u16, h: u16) -> Buffer {
    let mut t = Terminal::new(TestBackend::new(w, h)).expect("test terminal");
    t.draw(|f| gsd::tui::ui::draw(f, app)).expect("draw");
    t.backend().buffer().clone()
}

fn rows(buf: &Buffer) -> Vec<String> {
    (0..buf.area.height)
        .map(|y| {
            (0..buf.area.width)
                .map(|x| buf[(x, y)].symbol())
                .collect::<String>()
        })
        .collect()
}

/// Cell position of the first occurrence of `text` (every symbol here is one column wide).
fn find(buf: &Buffer, text: &str) -> Option<(u16, u16)> {
    for y in 0..buf.area.height {
        let cells: Vec<&str> = (0..buf.area.width).map(|x| buf[(x, y)].symbol()).collect();
        let want: Vec<String> = text.chars().map(String::from).collect();
        if let Some(x) = cells
            .windows(want.len())
            .position(|w| w.iter().zip(&want).all(|(a, b)| *a == b))
        {
            return Some((x as u16, y));
        }
    }
    None
}

/// The number right after `label` on the row that has it, e.g. `MnGD (lower)   1`.
fn value_after(buf: &Buffer, label: &str) -> Option<usize> {
    rows(buf).iter().find_map(|r| {
        let rest = &r[r.find(label)? + label.len()..];
        rest.split_whitespace().next()?.parse().ok()
    })
}

fn assert_bounds_shown(buf: &Buffer, b: &Bounds) {
    assert_eq!(
        value_after(buf, "MnGD (lower)"),
        b.lower_value(),
        "MnGD on screen"
    );
    assert_eq!(
        value_after(buf, "MxGD (upper)"),
        b.upper_value(),
        "MxGD on screen"
    );
}

/// The cell style at the start of `text` carries `style` (its colour and modifiers).
fn assert_style(buf: &Buffer, text: &str, style: Style, what: &str) {
    let (x, y) = find(buf, text).unwrap_or_else(|| panic!("`{text}` on screen ({what})"));
    let cell = &buf[(x, y)];
    if let Some(fg) = style.fg {
        assert_eq!(cell.fg, fg, "{what}: colour of `{text}`");
    }
    assert!(
        cell.modifier.contains(style.add_modifier),
        "{what}: modifiers of `{text}` are {:?}, want {:?}",
        cell.modifier,
        style.add_modifier
    );
}

#[test]
fn startup_shows_both_bounds_and_toggling_recomputes_them() {
    let reference = greenhouse();
    let mut app = open(PairSource::Embedded, "dark", false);
    let none = bounds_of(&reference, &[]);
    assert_eq!(app.bounds(), Some(&none));
    let screen = draw(&app, 80, 24);
    assert_bounds_shown(&screen, &none);

    let id = app
        .pair()
        .modification_id("remove-hose")
        .expect("remove-hose") as usize;
    app.key(KeyCode::Char(char::from(b'1' + id as u8)));
    assert!(app.settle(WAIT));
    let hose = bounds_of(&reference, &["remove-hose"]);
    assert_eq!(app.design_names(), ["remove-hose"]);
    assert_eq!(app.bounds(), Some(&hose));
    let screen = draw(&app, 80, 24);
    assert_bounds_shown(&screen, &hose);
    // The previous design's values stay beside the new ones.
    let was = |label: &str| {
        rows(&screen).iter().find_map(|r| {
            let rest = &r[r.find(label)?..];
            rest[rest.find("was")? + 3..]
                .split_whitespace()
                .next()?
                .parse::<usize>()
                .ok()
        })
    };
    assert_eq!(was("MnGD"), none.lower_value());
    assert_eq!(was("MxGD"), none.upper_value());
    // The witness of the selected (upper) bound lists the atoms that differ.
    let table = &reference.grounding.table;
    for &a in &hose.upper.as_ref().expect("witness").robot_only {
        assert!(find(&screen, table.name(a)).is_some(), "{}", table.name(a));
    }
}

/// `w`, the proposed path replaced by `out`, `Enter`: the dialog closes on success.
fn write_with_w(app: &mut App, out: &Path) {
    app.key(KeyCode::Char('w'));
    for _ in 0..200 {
        app.key(KeyCode::Backspace);
    }
    for c in out.display().to_string().chars() {
        app.key(KeyCode::Char(c));
    }
    app.key(KeyCode::Enter);
    assert!(app.overlay().is_none(), "written: {:?}", app.notice());
}

/// The library's cheapest designs, by name, for the explorer to match.
fn cheapest_designs(pair: &Pair, engine: &ExplicitEngine, cfg: &SearchConfig) -> Vec<Vec<String>> {
    match design::search(engine, cfg, &mut |_| {})
        .expect("search")
        .outcome
    {
        Outcome::Found { designs, .. } => designs
            .iter()
            .map(|f| pair.design_names(&f.design))
            .collect(),
        Outcome::None(r) => panic!("the library finds no design: {r:?}"),
    }
}

/// `p` switches to optimal plans only: on the greenhouse the robot's cheapest plan is the
/// hose and the human's the pail, 5 atoms apart (hand-derived in docs/concepts.md §9).
#[test]
fn p_switches_to_optimal_plans_and_back() {
    let reference = greenhouse();
    let mut app = open(PairSource::Embedded, "dark", false);
    app.key(KeyCode::Char('p'));
    assert!(app.settle(WAIT));
    assert_eq!(app.plans(), gsd::engine::PlanSet::Optimal);
    let b = app.bounds().expect("bounds").clone();
    assert_eq!((b.lower_value(), b.upper_value()), (Some(5), Some(5)));
    let screen = draw(&app, 80, 24);
    assert_bounds_shown(&screen, &b);
    assert!(find(&screen, "optimal plans only").is_some());
    // The search runs over the same plan set.
    app.key(KeyCode::Char('s'));
    assert!(app.settle(WAIT));
    let engine = ExplicitEngine::new(
        Arc::new(reference.clone()),
        Limits {
            plans: gsd::engine::PlanSet::Optimal,
            ..Limits::default()
        },
    );
    let cfg = SearchConfig {
        all: true,
        ..Default::default()
    };
    assert_eq!(
        app.found_designs(),
        Some(cheapest_designs(&reference, &engine, &cfg))
    );
    // Round the cycle (optimum + 1, then all plans) to the start-up numbers.
    app.key(KeyCode::Char('p'));
    app.key(KeyCode::Char('p'));
    assert!(app.settle(WAIT));
    assert_eq!(app.bounds(), Some(&bounds_of(&reference, &[])));
}

#[test]
fn search_finds_the_designs_the_library_finds_and_applies_one() {
    let reference = greenhouse();
    let mut app = open(PairSource::Embedded, "dark", false);
    app.key(KeyCode::Char('s'));
    assert!(app.settle(WAIT));

    let cfg = SearchConfig {
        max_lower: reference.max_lower.unwrap_or(Limit::AtMost(0)),
        max_upper: reference.max_upper.unwrap_or(Limit::AtMost(0)),
        method: Method::Auto,
        all: true,
        ..SearchConfig::default()
    };
    let engine = ExplicitEngine::new(Arc::new(reference.clone()), Limits::default());
    let expected = cheapest_designs(&reference, &engine, &cfg);
    assert_eq!(app.found_designs(), Some(expected.clone()));
    let screen = draw(&app, 120, 40);
    for d in &expected {
        let label = format!("{{{}}}", d.join(", "));
        assert!(find(&screen, &label).is_some(), "{label} listed");
    }

    // Enter applies the selected (first) suggestion; then the user tweaks it by hand.
    app.key(KeyCode::Enter);
    assert!(app.settle(WAIT));
    assert_eq!(app.design_names(), expected[0]);
    let names: Vec<&str> = expected[0].iter().map(String::as_str).collect();
    let applied = bounds_of(&reference, &names);
    assert_eq!(app.bounds(), Some(&applied));
    assert_bounds_shown(&draw(&app, 80, 24), &applied);

    app.key(KeyCode::Char('0'));
    assert!(app.settle(WAIT));
    assert!(app.design().is_empty());
    app.key(KeyCode::Char('u'));
    assert!(app.settle(WAIT));
    assert_eq!(
        app.design_names(),
        expected[0],
        "undo restores the suggestion"
    );
    app.key(KeyCode::Char('u'));
    assert!(app.settle(WAIT));
    assert!(app.design().is_empty(), "undo restores the start");
    app.key_with(KeyCode::Char('r'), KeyModifiers::CONTROL);
    assert!(app.settle(WAIT));
    assert_eq!(app.design_names(), expected[0], "redo");
    assert_eq!(app.bounds(), Some(&applied));
}

/// Save like an editor that writes a temporary file and renames it over the original.
fn save_by_rename(path: &Path, text: &str) {
    let tmp = path.with_extension("swp-tmp");
    std::fs::write(&tmp, text).expect("write temp");
    std::fs::rename(&tmp, path).expect("rename");
}

#[test]
fn reload_after_a_save_keeps_toggles_and_a_broken_file_shows_its_position() {
    let (dir, manifest) = common::sample_copy("greenhouse", "");
    let robot = dir.path().join("robot.pddl");
    let mut app = open(PairSource::Manifest(manifest.clone()), "dark", true);
    app.key(KeyCode::Char('2')); // cover-lamps
    assert!(app.settle(WAIT));
    assert_eq!(app.design_names(), ["cover-lamps"]);

    // Saving the same text again is no reason to reload.
    let original = std::fs::read_to_string(&robot).expect("robot.pddl");
    save_by_rename(&robot, &original);
    assert!(
        app.wait_until(WAIT, |a| a.reloads().2 >= 1),
        "skipped reload"
    );
    assert_eq!(app.reloads().0, 0);

    // A real change, saved by rename: the pail is at hand in the robot's world too.
    let changed = original.replace("(stored tin-pail)", "(at-hand tin-pail)");
    assert_ne!(changed, original);
    save_by_rename(&robot, &changed);
    assert!(
        app.wait_until(WAIT, |a| a.reloads().0 == 1 && !a.busy()),
        "reloaded"
    );
    assert_eq!(
        app.design_names(),
        ["cover-lamps"],
        "toggles survive by name"
    );
    let reloaded = pair::load_manifest(&manifest, &Disk).expect("changed pair loads");
    let expected = bounds_of(&reloaded, &["cover-lamps"]);
    assert_eq!(app.bounds(), Some(&expected));
    assert_bounds_shown(&draw(&app, 80, 24), &expected);

    // A broken file, saved by truncate-and-write: its position shows, the last pair stays.
    let broken = changed.replace("(at-hand garden-hose)", "(at-hand garden-hose) (frob)");
    std::fs::write(&robot, &broken).expect("write");
    assert!(
        app.wait_until(WAIT, |a| a.reloads().1 == 1),
        "failed reload reported"
    );
    let errors = match pair::load_manifest(&manifest, &Disk) {
        Err(e) => e,
        Ok(_) => panic!("the broken pair must not load"),
    };
    let (_, line, col) = errors.0[0].position().expect("a position");
    let screen = draw(&app, 80, 24);
    let at = format!("robot.pddl:{line}:{col}");
    assert!(
        find(&screen, &at).is_some(),
        "{at} on screen:\n{}",
        rows(&screen).join("\n")
    );
    assert_eq!(app.design_names(), ["cover-lamps"]);
    assert_eq!(
        app.bounds(),
        Some(&expected),
        "the last good pair stays loaded"
    );
    assert_bounds_shown(&screen, &expected);

    // Fixing it clears the panel.
    std::fs::write(&robot, &changed).expect("write");
    assert!(app.wait_until(WAIT, |a| a.reloads().0 == 2 && !a.busy()));
    assert!(app.diagnostics().is_none());
}

#[test]
fn main_screen_snapshots_and_meaningful_styles() {
    for theme in ["dark", "light", "high-contrast"] {
        let app = open(PairSource::Embedded, theme, false);
        let st = &app.theme().styles;
        let sy = &app.theme().symbols;
        for (w, h) in [(80, 24), (120, 40)] {
            let mut t = Terminal::new(TestBackend::new(w, h)).expect("terminal");
            t.draw(|f| gsd::tui::ui::draw(f, &app)).expect("draw");
            insta::assert_snapshot!(format!("main_{theme}_{w}x{h}"), t.backend());
            let buf = t.backend().buffer();
            // Sides: the robot-only and human-only atoms and their markers.
            let robot_row = format!("{} (stored tin-pail)", sy.robot);
            let human_row = format!("{} (at-hand tin-pail)", sy.human);
            assert_style(buf, &robot_row, st.robot, "robot marker");
            assert_style(buf, "(stored tin-pail)", st.robot, "robot-only atom");
            assert_style(buf, &human_row, st.human, "human marker");
            assert_style(buf, "(at-hand tin-pail)", st.human, "human-only atom");
            // Bounds: labels and values, and their marks on the bar.
            assert_style(buf, "MnGD", st.lower, "MnGD label");
            assert_style(buf, "MxGD", st.upper, "MxGD label");
            let bar = format!(" 0 {}", sy.track);
            let (bx, by) = find(buf, &bar).expect("the bar");
            let marks: Vec<(u16, &str)> = (bx..buf.area.width)
                .map(|x| (x, buf[(x, by)].symbol()))
                .filter(|(_, s)| *s == sy.lower || *s == sy.upper)
                .collect();
            assert_eq!(marks.len(), 2, "both bounds marked on the bar");
            assert_eq!(buf[(marks[0].0, by)].fg, st.lower.fg.unwrap_or_default());
            assert_eq!(buf[(marks[1].0, by)].fg, st.upper.fg.unwrap_or_default());
        }
        // Meaning never rests on colour alone: sides and bounds differ in symbol, and in the
        // high-contrast theme also in text attributes.
        assert_ne!(sy.robot, sy.human);
        assert_ne!(sy.lower, sy.upper);
        if theme == "high-contrast" {
            assert_ne!(st.robot.add_modifier, st.human.add_modifier);
            assert_ne!(st.lower.add_modifier, st.upper.add_modifier);
        }
    }
}

#[test]
fn new_candidate_on_an_atom_is_written_as_a_manifest_the_loader_accepts() {
    let reference = greenhouse();
    let mut app = open(PairSource::Embedded, "dark", false);
    app.key(KeyCode::Tab); // the initial-states pane; its first row is the robot-only atom
    app.key(KeyCode::Char('a'));
    assert!(matches!(app.overlay(), Some(Overlay::NewCandidate { .. })));
    app.key(KeyCode::Char('3')); // add it, for the human only
    let name = "add (stored tin-pail) for human";
    let id = app.pair().modification_id(name).expect("new candidate") as usize;
    assert_eq!(
        id,
        reference.modifications.len(),
        "joins the end of the checklist"
    );
    app.key(KeyCode::Char(char::from(b'1' + id as u8)));
    assert!(app.settle(WAIT));

    let mut with = reference.clone();
    let atom = with
        .grounding
        .table
        .id_by_name("(stored tin-pail)")
        .expect("atom of F");
    with.modifications.push(Modification {
        name: name.into(),
        description: None,
        cost: 1,
        add: vec![atom],
        remove: vec![],
        target: Target::Human,
        ..Default::default()
    });
    let expected = bounds_of(&with, &[name]);
    assert_eq!(app.bounds(), Some(&expected));

    // Unwritten work: the first `q` says what would be lost, another key cancels the quit,
    // and only `q` twice in a row quits.
    app.key(KeyCode::Char('q'));
    assert!(!app.should_quit(), "asks before dropping a new candidate");
    let said = app.notice().map(|n| n.text.clone()).unwrap_or_default();
    assert!(
        said.contains("1 new candidate") && said.contains(name),
        "{said}"
    );
    app.key(KeyCode::Char('j'));
    app.key(KeyCode::Char('q'));
    assert!(!app.should_quit(), "a key between the two presses cancels");

    // `w`: replace the proposed path, write, and read the manifest back.
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("pair.toml");
    write_with_w(&mut app, &out);
    let written = pair::load_manifest(&out, &Disk).expect("the written manifest loads");
    let m = &written.modifications[written.modification_id(name).expect("kept") as usize];
    assert_eq!((m.add.clone(), m.target), (vec![atom], Target::Human));
    assert_eq!(bounds_of(&written, &[name]), expected);
    let text = std::fs::read_to_string(&out).expect("read");
    assert!(text.contains(&format!("# Design when written: {name}")));

    // Writing again asks before replacing; `n` leaves the file alone.
    app.key(KeyCode::Char('w'));
    app.key(KeyCode::Enter);
    match app.overlay() {
        Some(Overlay::Write { confirm, .. }) => assert!(confirm.contains(&out)),
        other => panic!("expected a confirmation, got {other:?}"),
    }
    app.key(KeyCode::Char('n'));
    app.key(KeyCode::Esc);
    assert!(app.overlay().is_none());
    assert_eq!(std::fs::read_to_string(&out).expect("read"), text);

    // Everything is written now: one `q` quits.
    app.key(KeyCode::Char('q'));
    assert!(app.should_quit(), "{:?}", app.notice());
}

#[test]
fn mouse_toggles_resize_works_and_a_tiny_terminal_says_so() {
    let mut app = open(PairSource::Embedded, "dark", false);
    let screen = draw(&app, 80, 24);
    let (x, y) = find(&screen, "cover-lamps").expect("cover-lamps listed");
    app.handle(gsd::tui::event::Event::Mouse(MouseEvent {
        kind: MouseEventKind::Down(MouseButton::Left),
        column: x,
        row: y,
        modifiers: KeyModifiers::NONE,
    }));
    assert!(app.settle(WAIT));
    assert_eq!(app.design_names(), ["cover-lamps"]);
    let expected = bounds_of(&greenhouse(), &["cover-lamps"]);
    assert_eq!(app.bounds(), Some(&expected));

    app.handle(gsd::tui::event::Event::Resize(120, 40));
    let big = draw(&app, 120, 40);
    assert_bounds_shown(&big, &expected);
    let small = draw(&app, 40, 10);
    assert!(find(&small, "terminal too small").is_some());
    assert_eq!(app.design(), &Design::new(vec![1]));
}

#[test]
fn theme_errors_name_the_line() {
    let base = Theme::default_theme();
    let bad_colour = "name = \"x\"\n\n[styles]\nrobot = { fg = \"reddish\" }\n";
    let e = Theme::parse("x.toml", bad_colour, Some(&base)).expect_err("bad colour");
    assert!(e.to_string().contains("x.toml, line 4"), "{e}");
    let bad_key = "name = \"x\"\n[styles]\nrobot = { fg = \"red\" }\nrobott = { fg = \"red\" }\n";
    let e = Theme::parse("x.toml", bad_key, Some(&base)).expect_err("unknown key");
    assert!(
        e.to_string().contains("line 4") && e.to_string().contains("robott"),
        "{e}"
    );
    for t in Theme::all_bundled() {
        assert!(!t.name.is_empty());
    }
    assert_eq!(Theme::all_bundled().len(), 3, "every bundled theme parses");
}

/// Random keys, clicks and resizes, drawn at random sizes: nothing panics, and once the
/// worker settles the bounds shown are the library's for the design and plan set the
/// explorer ends in. (`w` is kept out: its dialog writes files.)
#[test]
fn random_input_never_panics_and_the_bounds_stay_right() {
    let keys: Vec<KeyCode> = "jkasxz/0123456789bBpuUtesR? q"
        .chars()
        .map(KeyCode::Char)
        .chain([
            KeyCode::Tab,
            KeyCode::BackTab,
            KeyCode::Enter,
            KeyCode::Esc,
            KeyCode::Backspace,
            KeyCode::Up,
            KeyCode::Down,
            KeyCode::Left,
            KeyCode::Right,
            KeyCode::PageUp,
            KeyCode::PageDown,
            KeyCode::F(1),
        ])
        .collect();
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move |n: u64| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed % n
    };
    for round in 0..60 {
        let source = if round % 2 == 0 {
            PairSource::Embedded
        } else {
            PairSource::Manifest(sample("many-finals").join("pair.toml"))
        };
        let mut app = open(source, "high-contrast", false);
        let (mut w, mut h) = (80u16, 24u16);
        for _ in 0..60 {
            match next(10) {
                0 => {
                    (w, h) = (20 + next(180) as u16, 5 + next(55) as u16);
                    app.handle(gsd::tui::event::Event::Resize(w, h));
                }
                1 => app.handle(gsd::tui::event::Event::Mouse(MouseEvent {
                    kind: MouseEventKind::Down(MouseButton::Left),
                    column: next(w as u64) as u16,
                    row: next(h as u64) as u16,
                    modifiers: KeyModifiers::NONE,
                })),
                2 => app.key_with(KeyCode::Char('r'), KeyModifiers::CONTROL),
                _ => app.key(keys[next(keys.len() as u64) as usize]),
            }
            if matches!(app.overlay(), Some(Overlay::Write { .. })) {
                app.key(KeyCode::Esc);
            }
            app.pump(Duration::from_millis(1));
            draw(&app, w, h);
        }
        app.key(KeyCode::Esc);
        assert!(app.settle(WAIT), "round {round}: the worker settles");
        let engine = ExplicitEngine::new(
            Arc::new(app.pair().clone()),
            Limits {
                plans: app.plans(),
                ..Limits::default()
            },
        );
        let want = engine.bounds(app.design()).expect("bounds");
        assert_eq!(app.bounds(), Some(&want), "round {round}");
    }
}

/// A candidate that disables an action survives the explorer's `w`: the written manifest
/// names the same action and target, and gives the same bounds.
#[test]
fn a_disabling_candidate_is_written_back() {
    let lock = "\n[[modification]]\nname = \"lock-hose-reel\"\ndisable = [\"spray\"]\ntarget = \"robot\"\n";
    let (dir, manifest) = common::sample_copy("greenhouse", lock);
    let mut app = open(PairSource::Manifest(manifest.clone()), "dark", false);
    app.key(KeyCode::Char('4'));
    assert!(app.settle(WAIT));
    assert_eq!(app.design_names(), ["lock-hose-reel"]);
    let loaded = pair::load_manifest(&manifest, &Disk).expect("loads");
    let expected = bounds_of(&loaded, &["lock-hose-reel"]);
    assert_eq!(app.bounds(), Some(&expected));

    let out = dir.path().join("written.toml");
    write_with_w(&mut app, &out);
    let written = pair::load_manifest(&out, &Disk).expect("the written manifest loads");
    let m =
        &written.modifications[written.modification_id("lock-hose-reel").expect("kept") as usize];
    assert_eq!(
        (m.disable.clone(), m.target),
        (vec!["spray".to_string()], Target::Robot)
    );
    assert_eq!(bounds_of(&written, &["lock-hose-reel"]), expected);
}

/// `f` on the greenhouse: the overlay lists the frontier the library computes (checked
/// against samples/EXPECTED.md by hand in tests/it/frontier.rs), ↓ and Enter apply the
/// selected point's first design, u undoes it.
#[test]
fn frontier_overlay_lists_points_and_applies_one() {
    let mut app = open(PairSource::Embedded, "dark", false);
    app.key(KeyCode::Char('f'));
    assert!(matches!(app.overlay(), Some(Overlay::Frontier { .. })));
    assert!(app.settle(WAIT), "frontier computed");
    let want = {
        let engine = ExplicitEngine::new(Arc::new(greenhouse()), Limits::default());
        gsd::design::frontier::frontier(
            &engine,
            &gsd::design::frontier::FrontierConfig::default(),
            &mut |_| {},
        )
        .expect("frontier")
    };
    let got = app.frontier().expect("computed").clone();
    let key = |f: &gsd::design::frontier::Frontier| -> Vec<(u64, usize, usize, usize)> {
        f.points
            .iter()
            .map(|p| (p.cost, p.lower, p.upper, p.designs.len()))
            .collect()
    };
    assert_eq!(key(&got), key(&want));
    for (w, h) in [(80, 24), (120, 40)] {
        let mut t = Terminal::new(TestBackend::new(w, h)).expect("terminal");
        t.draw(|f| gsd::tui::ui::draw(f, &app)).expect("draw");
        insta::assert_snapshot!(format!("frontier_{w}x{h}"), t.backend());
        let buf = t.backend().buffer();
        let screen = rows(buf).join("\n");
        assert!(find(buf, "Design frontier").is_some(), "{screen}");
        for p in &want.points {
            let row = format!("{:>4} {:>4} {:>4}", p.cost, p.lower, p.upper);
            assert!(find(buf, &row).is_some(), "{row} listed:\n{screen}");
        }
        // The empty design is the current one, on the frontier at (0, 1, 5).
        assert!(find(buf, "on the frontier").is_some(), "{screen}");
    }
    // The last point is the cheapest with MnGD = MxGD = 0; Enter applies its first design.
    for _ in 0..want.points.len() {
        app.key(KeyCode::Down);
    }
    app.key(KeyCode::Enter);
    assert!(app.overlay().is_none(), "Enter closes the overlay");
    let last = want.points.last().expect("points");
    let first_names = greenhouse().design_names(&last.designs[0]);
    assert_eq!(app.design_names(), first_names);
    assert!(app.settle(WAIT));
    let b = bounds_of(&greenhouse(), &["cover-lamps", "move-pail"]);
    assert_eq!(app.bounds(), Some(&b));
    app.key(KeyCode::Char('u'));
    assert!(app.design_names().is_empty(), "u undoes the applied design");
    // Opening again reuses the computed frontier; Esc closes.
    app.key(KeyCode::Char('f'));
    assert!(
        matches!(app.frontier_state(), FrontierState::Done { .. }) && app.frontier().is_some(),
        "the frontier is kept for the same pair"
    );
    app.key(KeyCode::Esc);
    assert!(app.overlay().is_none());
}

/// Esc while the frontier is computed cancels it: 2^18 cost-0 designs take far longer than
/// the two keys, and the walk polls the cancel flag before every design.
#[test]
fn frontier_overlay_esc_cancels_the_computation() {
    let dir = tempfile::tempdir().expect("tmp");
    for f in [
        "domain.pddl",
        "human-domain.pddl",
        "robot.pddl",
        "human.pddl",
    ] {
        std::fs::copy(sample("greenhouse").join(f), dir.path().join(f)).expect("copy");
    }
    let mut manifest =
        std::fs::read_to_string(sample("greenhouse").join("pair.toml")).expect("manifest");
    for i in 0..18 {
        manifest.push_str(&format!(
            "\n[[modification]]\nname = \"noop-{i}\"\ncost = 0\nadd = [\"(covered lamp-1)\"]\ntarget = \"human\"\n"
        ));
    }
    // The [search] table must stay last in TOML terms: move it to the end.
    let manifest = manifest.replacen("[search]\nmax_lower = 0\nmax_upper = 0\n", "", 1);
    std::fs::write(dir.path().join("pair.toml"), manifest).expect("write");
    let mut app = open(
        PairSource::Manifest(dir.path().to_path_buf()),
        "dark",
        false,
    );
    assert_eq!(app.pair().modifications.len(), 21);
    app.key(KeyCode::Char('f'));
    assert!(matches!(
        app.frontier_state(),
        FrontierState::Running { .. }
    ));
    app.key(KeyCode::Esc);
    assert!(app.overlay().is_none(), "Esc closes the overlay");
    assert!(app.settle(WAIT));
    match app.frontier_state() {
        FrontierState::Failed(m) => assert_eq!(m, "cancelled"),
        other => panic!("expected a cancelled frontier, got {other:?}"),
    }
    assert!(app.frontier().is_none());
    // The explorer goes on: the bounds of the current design are known again.
    assert!(app.bounds().is_some());

    // A search started before a cancelled frontier has answered supersedes it: the frontier
    // must not be left "running" with no job behind it, and `f` computes it again.
    app.key(KeyCode::Char('f'));
    app.key(KeyCode::Esc);
    app.key(KeyCode::Char('s'));
    assert!(!matches!(
        app.frontier_state(),
        FrontierState::Running { .. }
    ));
    app.key(KeyCode::Esc); // and cancel the search too (it has 2^21 designs to walk)
    assert!(app.settle(WAIT));
    app.key(KeyCode::Char('f'));
    assert!(matches!(
        app.frontier_state(),
        FrontierState::Running { .. }
    ));
    app.key(KeyCode::Esc);
    assert!(app.settle(WAIT));
    assert!(matches!(app.frontier_state(), FrontierState::Failed(_)));
}

/// The explorer on `name` with `reachability` (and a probe of one state, so `auto` turns to
/// the joint fixpoint at once), toggled through `keys`: after each toggle the bounds, on
/// screen and in the app, are those `ExplicitEngine::bounds` gives with the explicit search.
fn same_bounds_as_explicit(
    name: &str,
    reachability: gsd::engine::Reachability,
    keys: &str,
) -> String {
    let reference = pair::load_manifest(&sample(name), &Disk).expect("sample loads");
    let explicit = ExplicitEngine::new(Arc::new(reference.clone()), Limits::default());
    let themes = Theme::cycle_from(Theme::default_theme());
    let opts = Options {
        reachability,
        // Turned symbolic at once, with no time limit on the fixpoint (which would make the
        // choice depend on the machine's speed).
        auto_probe_states: 1,
        auto_joint_probes: 0,
        size: (120, 40),
        ..options(false)
    };
    let mut app = App::open(PairSource::Manifest(sample(name)), themes, opts).expect("loads");
    assert!(app.settle(WAIT));
    for c in std::iter::once(None).chain(keys.chars().map(Some)) {
        if let Some(c) = c {
            app.key(KeyCode::Char(c));
            assert!(app.settle(WAIT), "{name}: toggle {c} finished");
        }
        let d = reference
            .design_from_names(&app.design_names())
            .expect("the explorer's design is the pair's");
        let want = explicit.bounds(&d).expect("explicit bounds");
        let got = app.bounds().expect("bounds computed");
        let what = format!("{name} {:?} after {:?}", reachability, app.design_names());
        assert_eq!(got.status, want.status, "{what}");
        assert_eq!(got.lower_value(), want.lower_value(), "{what}");
        assert_eq!(got.upper_value(), want.upper_value(), "{what}");
        assert_eq!(
            (got.human_final_states, got.robot_final_states),
            (want.human_final_states, want.robot_final_states),
            "{what}"
        );
        let screen = draw(&app, 120, 40);
        assert_bounds_shown(&screen, &want);
    }
    // What answered, named in full on the `e` screen.
    let described = app.engine_description().expect("described").to_string();
    let explained = gsd::tui::explain::paragraphs(&app);
    assert!(
        explained.iter().any(|(_, text)| text.contains(&described)),
        "{explained:?}"
    );
    described
}

#[test]
fn symbolic_and_auto_explorers_show_the_explicit_bounds_after_toggles() {
    use gsd::engine::Reachability::{Auto, Symbolic};
    for (name, keys) in [
        ("greenhouse", "1213231"),
        ("many-finals", "1213231"),
        ("phantom-action", "12121"),
        ("static-difference", "1234213"),
    ] {
        let sym = same_bounds_as_explicit(name, Symbolic, keys);
        let auto = same_bounds_as_explicit(name, Auto, &keys[..4]);
        // Both sides by the fixpoint over every design (built for both models together),
        // unless a model is beyond the symbolic search (conditional effects: the
        // greenhouse's robot): that side explicit, the other then searched per design.
        for d in [sym, auto] {
            let joint = d.matches("symbolic-joint").count();
            let unsupported = d.matches("explicit (not supported symbolically)").count();
            let per_design = d.matches("(joint fixpoint: conditional effects").count();
            assert_eq!(joint + unsupported + per_design, 2, "{d}");
            assert!(joint == 2 || unsupported >= 1, "{d}");
        }
    }
}

#[test]
fn the_header_names_the_engine_shortly() {
    use gsd::tui::ui::engine_labels;
    assert_eq!(engine_labels("explicit"), ["engine: explicit"]);
    assert_eq!(
        engine_labels(
            "auto: human explicit (at most 50,000 states); robot symbolic-joint over 5 candidates (29 nodes)"
        ),
        [
            "engine: robot joint (29 nodes), human explicit",
            "engine: robot joint, human explicit",
            "engine: auto",
        ]
    );
    assert_eq!(
        engine_labels(
            "symbolic: human symbolic-joint over 2 candidates (7 nodes); robot symbolic-joint over 2 candidates (7 nodes)"
        ),
        [
            "engine: symbolic, joint (7 nodes) for both",
            "engine: symbolic, joint for both",
            "engine: symbolic",
        ]
    );
}
