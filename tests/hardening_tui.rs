//! Hardening of the explorer (issue 8): themes that would break the screen are refused at
//! their line and column, the reload thread survives deep input, unwritten work survives
//! signals and panics through a recovery file, a pair folder moved away is noticed, and the
//! start-up load draws progress. The explorer runs on ratatui's `TestBackend`; the signal
//! path runs the real binary in tmux when tmux is installed.

mod common;

use crossterm::event::KeyCode;
use gsd::tui::app::{App, Options};
use gsd::tui::{Clock, PairSource, Theme};
use std::path::Path;
use std::time::{Duration, Instant};

/// Generous: only a hung explorer takes this long.
const WAIT: Duration = Duration::from_secs(60);

fn options() -> Options {
    Options {
        watch: false,
        clock: Clock::Frozen(Instant::now()),
        size: (80, 24),
        ..Options::default()
    }
}

fn open(manifest: &Path) -> App {
    let themes = Theme::cycle_from(Theme::default_theme());
    let mut app = App::open(
        PairSource::Manifest(manifest.to_path_buf()),
        themes,
        options(),
    )
    .expect("pair loads");
    assert!(app.settle(WAIT), "start-up computation finished");
    app
}

// ----- theme symbols -----

fn theme_error(symbols: &str) -> String {
    let text = format!("name = \"t\"\n\n[symbols]\n{symbols}\n");
    match Theme::parse("t.toml", &text, Some(&Theme::default_theme())) {
        Ok(_) => panic!("theme with symbols {symbols:?} was accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn an_empty_theme_symbol_is_an_error_at_its_line_and_column() {
    // `robot = ""` is line 4 of the file; the value starts at column 9 (after `robot = `).
    let e = theme_error("robot = \"\"");
    assert!(e.starts_with("theme t.toml, line 4, column 9:"), "{e}");
    assert!(e.contains("`robot`") && e.contains("0 columns"), "{e}");
}

#[test]
fn a_wide_theme_symbol_is_an_error_at_its_line_and_column() {
    // Line 5, after one good symbol on line 4. "ROBOT" is 5 columns; `cursor = ` is 9 long.
    let e = theme_error("human = \"h\"\ncursor = \"ROBOT\"");
    assert!(e.starts_with("theme t.toml, line 5, column 10:"), "{e}");
    assert!(e.contains("`cursor`") && e.contains("5 columns"), "{e}");
    // A CJK character is two terminal columns although it is one char.
    let e = theme_error("lower = \"界\"");
    assert!(e.contains("2 columns"), "{e}");
    // The checklist boxes may be up to three columns, but no wider, and equally wide.
    let e = theme_error("on = \"[xx]\"");
    assert!(e.contains("`on`") && e.contains("4 columns"), "{e}");
    let e = theme_error("on = \"●\"");
    assert!(e.contains("`on` and `off` are 1 and 3 columns"), "{e}");
}

#[test]
fn one_column_symbols_and_the_bundled_themes_are_accepted() {
    let text = "name = \"t\"\n[symbols]\nrobot = \"▲\"\non = \"●\"\noff = \"○\"\n";
    let t = Theme::parse("t.toml", text, Some(&Theme::default_theme())).expect("valid theme");
    assert_eq!(t.symbols.robot, "▲");
    assert_eq!(Theme::all_bundled().len(), 3);
}

// ----- the reload thread and deep input -----

/// `(and (and … (watered seedlings) …))`, `depth` levels deep.
fn deep_goal(depth: usize) -> String {
    format!(
        "{}(watered seedlings){}",
        "(and ".repeat(depth),
        ")".repeat(depth)
    )
}

#[test]
fn a_reload_of_a_goal_3000_deep_does_not_abort_the_explorer() {
    let (_dir, manifest) = common::sample_copy("greenhouse", "");
    let mut app = open(&manifest);
    let robot = manifest.with_file_name("robot.pddl");
    let text = std::fs::read_to_string(&robot).expect("robot problem");
    let deep = text.replace(
        "(:goal (watered seedlings))",
        &format!("(:goal {})", deep_goal(3000)),
    );
    assert_ne!(deep, text, "the sample's goal was replaced");
    std::fs::write(&robot, deep).expect("write");
    app.key(KeyCode::Char('R'));
    assert!(app.settle(WAIT), "the reload finished");
    // Whether the parser accepts this depth or refuses it with a diagnostic, the explorer is
    // still running with a pair loaded and has counted the reload one way or the other.
    let (done, failed, _) = app.reloads();
    assert_eq!(done + failed, 1, "one reload, done or failed");
    assert_eq!(app.pair().name, "greenhouse");
}
