//! Hardening of the explorer (issue 8): themes that would break the screen are refused at
//! their line and column, the reload thread survives deep input, unwritten work survives
//! signals and panics through a recovery file, a pair folder moved away is noticed, and the
//! start-up load draws progress. The explorer runs on ratatui's `TestBackend`; the signal
//! path runs the real binary in tmux when tmux is installed.

use crate::common;

use crossterm::event::{KeyCode, KeyModifiers};
use gsd::tui::app::{App, Options, Overlay};
use gsd::tui::event::Event;
use gsd::tui::{Clock, PairSource, Stop, Theme};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use std::path::{Path, PathBuf};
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
    let e = Theme::parse("t.toml", &text, Some(&Theme::default_theme())).err();
    assert!(e.is_some(), "theme with symbols {symbols:?} was accepted");
    e.map(|e| e.to_string()).unwrap_or_default()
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

// ----- the recovery file: saved on a signal, offered back, deleted when done -----

fn screen_text(app: &App, w: u16, h: u16) -> String {
    let mut t = Terminal::new(TestBackend::new(w, h)).expect("test terminal");
    t.draw(|f| gsd::tui::ui::draw(f, app)).expect("draw");
    let buf = t.backend().buffer().clone();
    let mut s = String::new();
    for y in 0..h {
        for x in 0..w {
            s.push_str(buf[(x, y)].symbol());
        }
        s.push('\n');
    }
    s
}

/// Toggle the first modification and add a new candidate found with `/` (its first kind:
/// "add … for both"), so both a design and a candidate are unwritten.
fn make_unwritten_work(app: &mut App) {
    app.key(KeyCode::Char('1'));
    app.key(KeyCode::Char('/'));
    for c in "stored".chars() {
        app.key(KeyCode::Char(c));
    }
    app.key(KeyCode::Enter);
    app.key(KeyCode::Enter);
    assert!(app.settle(WAIT));
    assert_eq!(app.extras().len(), 1, "one new candidate");
}

#[test]
fn a_signal_saves_the_unwritten_work_and_the_next_start_offers_it_back() {
    let (dir, manifest) = common::sample_copy("greenhouse", "");
    let rec = dir.path().join("state").join("recovery.toml");
    let mut app = open(&manifest);
    app.set_recovery_file(Some(rec.clone()));
    make_unwritten_work(&mut app);
    let design = app.design_names();
    let extra = app.extras()[0].clone();
    assert_eq!(design, ["remove-hose"]);
    // A SIGTERM, as the signal thread delivers it.
    app.sender().send(Event::Signal(15)).expect("queue");
    assert!(
        app.wait_until(WAIT, |a| a.should_quit()),
        "the signal stops the explorer"
    );
    assert_eq!(app.stop_reason(), Some(&Stop::Signal(15)));
    assert_eq!(app.save_recovery().expect("saved"), Some(rec.clone()));
    drop(app);
    assert!(rec.exists(), "the recovery file is written");

    // The next start offers it; `y` restores the toggle and the candidate.
    let mut next = open(&manifest);
    next.set_recovery_file(Some(rec.clone()));
    next.offer_recovery();
    assert!(
        matches!(next.overlay(), Some(Overlay::Restore(_))),
        "the offer is open"
    );
    let screen = screen_text(&next, 100, 30);
    assert!(
        screen.contains("Restore the unwritten design from 20"),
        "{screen}"
    );
    assert!(
        screen.contains("y restore") && screen.contains("n discard"),
        "{screen}"
    );
    next.key(KeyCode::Char('y'));
    assert!(next.settle(WAIT));
    assert_eq!(next.extras(), std::slice::from_ref(&extra));
    assert_eq!(next.design_names(), design, "the design is restored");
    assert!(
        next.pair().modification_id(&extra.name).is_some(),
        "the candidate is back"
    );
    // The file stays until the work is written: `w` to a new manifest deletes it.
    assert!(rec.exists());
    next.key(KeyCode::Char('w'));
    for _ in 0..200 {
        next.key(KeyCode::Backspace);
    }
    let out = dir.path().join("out.toml");
    for c in out.display().to_string().chars() {
        next.key(KeyCode::Char(c));
    }
    next.key(KeyCode::Enter);
    assert!(out.exists(), "the manifest is written");
    assert!(!rec.exists(), "a successful w deletes the recovery file");
}

/// An explorer on `manifest` whose design is {cover-lamps}, stopped with that design saved
/// to the recovery file `rec`.
fn save_cover_lamps(manifest: &Path, rec: &Path) {
    let mut app = open(manifest);
    app.set_recovery_file(Some(rec.to_path_buf()));
    app.key(KeyCode::Char('2'));
    assert!(app.settle(WAIT));
    assert!(app.save_recovery().expect("saved").is_some());
}

/// The next explorer on `manifest`, with `rec` as its recovery file, after its offer.
fn reopen(manifest: &Path, rec: &Path) -> App {
    let mut next = open(manifest);
    next.set_recovery_file(Some(rec.to_path_buf()));
    next.offer_recovery();
    next
}

#[test]
fn discarding_the_offer_deletes_the_recovery_file() {
    let (dir, manifest) = common::sample_copy("greenhouse", "");
    let rec = dir.path().join("recovery.toml");
    save_cover_lamps(&manifest, &rec);
    let mut next = reopen(&manifest, &rec);
    assert!(matches!(next.overlay(), Some(Overlay::Restore(_))));
    next.key(KeyCode::Char('n'));
    assert!(next.overlay().is_none());
    assert!(next.design().is_empty(), "nothing restored");
    assert!(!rec.exists(), "n deletes the recovery file");
}

#[test]
fn a_recovery_file_of_another_pair_is_not_offered() {
    let (dir, manifest) = common::sample_copy("greenhouse", "");
    let (_other_dir, other) = common::sample_copy("greenhouse", "");
    let rec = dir.path().join("recovery.toml");
    save_cover_lamps(&manifest, &rec);
    let next = reopen(&other, &rec);
    assert!(
        next.overlay().is_none(),
        "another pair's work is not offered"
    );
}

#[test]
fn nothing_unwritten_writes_no_recovery_file() {
    let (dir, manifest) = common::sample_copy("greenhouse", "");
    let rec = dir.path().join("recovery.toml");
    let mut app = open(&manifest);
    app.set_recovery_file(Some(rec.clone()));
    assert_eq!(app.save_recovery().expect("no error"), None);
    assert!(!rec.exists());
}

#[test]
fn ctrl_c_in_a_popup_keeps_the_unwritten_work_guard() {
    let (_dir, manifest) = common::sample_copy("greenhouse", "");
    let mut app = open(&manifest);
    app.key(KeyCode::Char('1'));
    assert!(app.settle(WAIT));
    app.key(KeyCode::Char('?'));
    assert!(matches!(app.overlay(), Some(Overlay::Help { .. })));
    app.key_with(KeyCode::Char('c'), KeyModifiers::CONTROL);
    assert!(!app.should_quit(), "the first Ctrl-C asks, like q");
    let notice = app.notice().map(|n| n.text.clone()).unwrap_or_default();
    assert!(notice.contains("not written"), "{notice}");
    app.key_with(KeyCode::Char('c'), KeyModifiers::CONTROL);
    assert!(app.should_quit(), "the second one quits");
}

#[test]
fn a_panicking_file_watcher_is_reported_and_the_state_kept() {
    let (_dir, manifest) = common::sample_copy("greenhouse", "");
    let mut app = open(&manifest);
    app.key(KeyCode::Char('1'));
    assert!(app.settle(WAIT));
    let before = app.design_names();
    app.sender()
        .send(Event::ThreadPanicked {
            thread: "file watcher",
            report: "boom at src/x.rs:1:1".into(),
        })
        .expect("queue");
    app.pump(WAIT);
    assert!(!app.should_quit());
    let n = app.notice().cloned().expect("a notice");
    assert!(n.error && n.text.contains("boom at src/x.rs:1:1"), "{n:?}");
    assert_eq!(app.design_names(), before);
}

// ----- the real binary in a real terminal (tmux), stopped by signals -----

/// A tmux server of this test's own, with one 100×30 window running `gsd` on a pair.
struct Tmux {
    socket: String,
    pid_file: std::path::PathBuf,
}

impl Tmux {
    fn available() -> bool {
        std::process::Command::new("tmux")
            .arg("-V")
            .output()
            .is_ok_and(|o| o.status.success())
    }

    fn run(&self, args: &[&str]) -> String {
        let out = std::process::Command::new("tmux")
            .args(["-L", &self.socket])
            .args(args)
            .output()
            .expect("tmux runs");
        String::from_utf8_lossy(&out.stdout).into_owned()
    }

    /// Start `gsd PAIR` with its state folder in `state`; the shell stays after it exits.
    fn start(tag: &str, dir: &Path, pair: &Path, state: &Path) -> Tmux {
        let t = Tmux {
            socket: format!("gsd-test-{}-{tag}", std::process::id()),
            pid_file: dir.join(format!("{tag}.pid")),
        };
        let script = dir.join(format!("{tag}.sh"));
        let text = format!(
            "#!/bin/sh\nsh -c 'echo $$ > {pid}; exec env XDG_STATE_HOME={state} {gsd} {pair}'\necho EXIT=$?\nexec sh\n",
            pid = t.pid_file.display(),
            state = state.display(),
            gsd = env!("CARGO_BIN_EXE_gsd"),
            pair = pair.display(),
        );
        std::fs::write(&script, text).expect("script");
        let s = script.display().to_string();
        t.run(&[
            "new-session",
            "-d",
            "-s",
            "t",
            "-x",
            "100",
            "-y",
            "30",
            "sh",
            &s,
        ]);
        t
    }

    fn screen(&self) -> String {
        self.run(&["capture-pane", "-p", "-t", "t"])
    }

    /// Wait (bounded) until the screen shows `text`.
    fn wait_for(&self, text: &str) -> String {
        let end = Instant::now() + WAIT;
        loop {
            let s = self.screen();
            if s.contains(text) || Instant::now() > end {
                return s;
            }
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    fn keys(&self, keys: &str) {
        self.run(&["send-keys", "-t", "t", keys]);
    }

    fn flag(&self, name: &str) -> String {
        self.run(&["display", "-p", "-t", "t", &format!("#{{{name}}}")])
            .trim()
            .to_string()
    }

    fn kill(&self, signal: &str) {
        let pid = std::fs::read_to_string(&self.pid_file).expect("pid file");
        let ok = std::process::Command::new("kill")
            .args([&format!("-{signal}"), pid.trim()])
            .status()
            .expect("kill runs");
        assert!(ok.success());
    }
}

impl Drop for Tmux {
    fn drop(&mut self) {
        self.run(&["kill-server"]);
    }
}

/// The explorer on a fresh copy of the greenhouse in a tmux session named after `tag`: the
/// copy's folder (kept while it lives), its manifest, the explorer's state folder and the
/// session; `None`, saying why, where tmux is not installed.
fn greenhouse_in_tmux(tag: &str) -> Option<(tempfile::TempDir, PathBuf, PathBuf, Tmux)> {
    if !Tmux::available() {
        common::say_skipped("tmux is not installed: the signal test needs a real terminal");
        return None;
    }
    let (dir, manifest) = common::sample_copy("greenhouse", "");
    let state = dir.path().join("state");
    let t = Tmux::start(tag, dir.path(), &manifest, &state);
    Some((dir, manifest, state, t))
}

#[test]
fn sigterm_restores_the_terminal_and_the_next_start_offers_the_design_back() {
    let Some((dir, manifest, state, t)) = greenhouse_in_tmux("term") else {
        return;
    };
    let s = t.wait_for("move-pail");
    assert!(s.contains("Modifications"), "{s}");
    assert_eq!(
        t.flag("alternate_on"),
        "1",
        "the explorer is on the alternate screen"
    );
    t.keys("3");
    t.wait_for("[x] move-pail");
    t.kill("TERM");
    let s = t.wait_for("EXIT=");
    // 128 + SIGTERM's 15, as a shell reports a process stopped by SIGTERM.
    assert!(s.contains("EXIT=143"), "{s}");
    assert!(s.contains("gsd: stopped by SIGTERM"), "{s}");
    assert_eq!(t.flag("alternate_on"), "0", "back on the main screen");
    assert_eq!(t.flag("cursor_flag"), "1", "the cursor is shown");
    assert_eq!(t.flag("mouse_any_flag"), "0", "mouse capture is off");
    assert_eq!(t.flag("mouse_standard_flag"), "0", "mouse capture is off");
    // The shell's terminal is in cooked mode again.
    let stty = dir.path().join("stty.txt");
    t.keys(&format!("stty -a > {}", stty.display()));
    t.keys("Enter");
    let end = Instant::now() + WAIT;
    while !std::fs::read_to_string(&stty).is_ok_and(|s| s.contains("icanon")) {
        assert!(Instant::now() < end, "stty ran");
        std::thread::sleep(Duration::from_millis(100));
    }
    let modes = std::fs::read_to_string(&stty).expect("stty output");
    let words: Vec<&str> = modes.split_whitespace().collect();
    assert!(
        words.contains(&"icanon") && words.contains(&"echo"),
        "{modes}"
    );
    drop(t);

    // The design comes back at the next start.
    let t = Tmux::start("again", dir.path(), &manifest, &state);
    let s = t.wait_for("Restore the unwritten design from");
    assert!(s.contains("design: {move-pail}"), "{s}");
    t.keys("y");
    let s = t.wait_for("[x] move-pail");
    assert!(s.contains("[x] move-pail"), "{s}");
}

#[test]
fn sighup_saves_the_unwritten_design() {
    let Some((_dir, _manifest, state, t)) = greenhouse_in_tmux("hup") else {
        return;
    };
    t.wait_for("move-pail");
    t.keys("2");
    t.wait_for("[x] cover-lamps");
    t.kill("HUP");
    let s = t.wait_for("EXIT=");
    assert!(s.contains("EXIT=129"), "128 + SIGHUP's 1: {s}");
    let files: Vec<_> = std::fs::read_dir(state.join("gsd").join("recovery"))
        .expect("recovery folder")
        .map(|e| e.expect("entry").path())
        .collect();
    assert_eq!(files.len(), 1, "{files:?}");
    let text = std::fs::read_to_string(&files[0]).expect("recovery file");
    assert!(text.contains("design = [\"cover-lamps\"]"), "{text}");
}

// ----- the pair's folder moved away -----

#[test]
fn a_pair_folder_renamed_away_is_shown_and_the_pair_stays_loaded() {
    let (dir, manifest) = common::sample_copy("greenhouse", "");
    let mut app = open(&manifest);
    app.key(KeyCode::Char('1'));
    assert!(app.settle(WAIT));
    let bounds = app.bounds().cloned().expect("bounds");
    let moved = dir.path().with_extension("moved");
    std::fs::rename(dir.path(), &moved).expect("rename the pair folder");
    let noticed = app.wait_until(WAIT, |a| a.missing_files().is_some());
    // Put it back before asserting, so the temporary folder is cleaned up either way.
    let back = std::fs::rename(&moved, dir.path());
    assert!(noticed, "the explorer noticed the folder is gone");
    back.expect("rename back");
    let screen = screen_text(&app, 200, 30);
    assert!(
        screen.contains(
            "pair.toml was moved or deleted: w writes it back; the last loaded pair stays loaded"
        ),
        "{screen}"
    );
    assert_eq!(app.design_names(), ["remove-hose"], "the design is kept");
    assert_eq!(app.bounds(), Some(&bounds), "the bounds are kept");
    // Back in place: the message goes.
    assert!(app.wait_until(WAIT, |a| a.missing_files().is_none()));
    assert!(app.settle(WAIT));
    assert_eq!(app.design_names(), ["remove-hose"]);
}

// ----- the start-up load draws progress -----

#[test]
fn the_loading_screen_names_the_pair_and_the_time_so_far() {
    let mut t = Terminal::new(TestBackend::new(80, 24)).expect("test terminal");
    let theme = Theme::default_theme();
    t.draw(|f| gsd::tui::loading::draw(f, &theme, "big/pair.toml", Duration::from_millis(2500)))
        .expect("draw");
    let buf = t.backend().buffer().clone();
    let text: String = (0..24)
        .map(|y| (0..80).map(|x| buf[(x, y)].symbol()).collect::<String>() + "\n")
        .collect();
    // 2500 ms is the 25th spinner step: 25 mod 10 = 5, the sixth frame "⠴".
    assert!(text.contains("⠴ loading big/pair.toml… 2.50 s"), "{text}");
    assert!(text.contains("q quits"), "{text}");
}

#[test]
fn the_start_up_load_runs_on_its_own_thread_and_reports_back() {
    let (_dir, manifest) = common::sample_copy("greenhouse", "");
    let (tx, rx) = std::sync::mpsc::channel();
    gsd::tui::loading::start(PairSource::Manifest(manifest.clone()), tx).expect("thread");
    match rx.recv_timeout(WAIT) {
        Ok(Event::Loaded(loaded)) => {
            let (pair, seen) = *loaded;
            assert_eq!(pair.expect("loads").name, "greenhouse");
            assert!(seen.contains_key(&manifest), "the manifest's text is kept");
        }
        other => unreachable!("expected the loaded pair, got {other:?}"),
    }
    // A manifest that does not load comes back as its diagnostics, not as a dead thread.
    let (tx, rx) = std::sync::mpsc::channel();
    let missing = manifest.with_file_name("nothing.toml");
    gsd::tui::loading::start(PairSource::Manifest(missing), tx).expect("thread");
    match rx.recv_timeout(WAIT) {
        Ok(Event::Loaded(loaded)) => assert!(loaded.0.is_err()),
        other => unreachable!("expected the failed load, got {other:?}"),
    }
}

/// A pair that takes long to load shows the loading screen, and `q` quits it. "Long" must
/// not depend on this machine's speed: the manifest is a named pipe that nobody writes, so
/// the load waits until the test is over.
#[test]
fn a_slow_load_shows_the_loading_screen_in_a_real_terminal() {
    if !Tmux::available() {
        common::say_skipped("tmux is not installed: the loading test needs a real terminal");
        return;
    }
    let dir = tempfile::tempdir().expect("temp dir");
    let manifest = dir.path().join("pair.toml");
    let made = std::process::Command::new("mkfifo")
        .arg(&manifest)
        .status()
        .is_ok_and(|s| s.success());
    if !made {
        common::say_skipped("mkfifo is not available: the loading test needs a named pipe");
        return;
    }
    let t = Tmux::start("load", dir.path(), &manifest, &dir.path().join("state"));
    let s = t.wait_for("loading ");
    assert!(
        s.contains(&format!("loading {}…", manifest.display())),
        "{s}"
    );
    t.keys("q");
    let s = t.wait_for("EXIT=");
    assert!(s.contains("EXIT=0"), "q on the loading screen quits: {s}");
}

#[test]
fn a_panicking_input_thread_stops_the_explorer_so_the_work_is_saved() {
    let (dir, manifest) = common::sample_copy("greenhouse", "");
    let rec = dir.path().join("recovery.toml");
    let mut app = open(&manifest);
    app.set_recovery_file(Some(rec.clone()));
    app.key(KeyCode::Char('3'));
    assert!(app.settle(WAIT));
    // Without terminal input the explorer cannot be used or quit: it stops as on a signal.
    app.sender()
        .send(Event::ThreadPanicked {
            thread: "input",
            report: "boom at src/x.rs:2:3".into(),
        })
        .expect("queue");
    assert!(app.wait_until(WAIT, |a| a.should_quit()));
    match app.stop_reason() {
        Some(Stop::Fatal(m)) => assert!(m.contains("boom at src/x.rs:2:3"), "{m}"),
        other => unreachable!("expected a fatal stop, got {other:?}"),
    }
    assert_eq!(app.save_recovery().expect("saved"), Some(rec.clone()));
    let text = std::fs::read_to_string(&rec).expect("recovery file");
    assert!(text.contains("design = [\"move-pail\"]"), "{text}");
}

#[test]
fn sigint_restores_the_terminal_too() {
    let Some((_dir, _manifest, _state, t)) = greenhouse_in_tmux("int") else {
        return;
    };
    t.wait_for("move-pail");
    t.kill("INT");
    let s = t.wait_for("EXIT=");
    assert!(s.contains("EXIT=130"), "128 + SIGINT's 2: {s}");
    assert_eq!(t.flag("alternate_on"), "0", "back on the main screen");
    assert_eq!(t.flag("mouse_any_flag"), "0", "mouse capture is off");
}

#[test]
fn ctrl_c_on_the_restore_offer_quits_and_keeps_the_recovery_file() {
    let (dir, manifest) = common::sample_copy("greenhouse", "");
    let rec = dir.path().join("recovery.toml");
    save_cover_lamps(&manifest, &rec);
    let mut next = reopen(&manifest, &rec);
    next.key_with(KeyCode::Char('c'), KeyModifiers::CONTROL);
    assert!(next.should_quit());
    assert!(
        rec.exists(),
        "not answered: the work is still offered next time"
    );
}

#[test]
fn closing_the_terminal_saves_the_design_and_ends_the_process() {
    let Some((_dir, _manifest, state, t)) = greenhouse_in_tmux("close") else {
        return;
    };
    t.wait_for("move-pail");
    t.keys("1");
    t.wait_for("[x] remove-hose");
    let pid = std::fs::read_to_string(&t.pid_file).expect("pid file");
    let proc_dir = Path::new("/proc").join(pid.trim());
    // The window closes: the terminal hangs up on the explorer (SIGHUP).
    t.run(&["kill-server"]);
    let end = Instant::now() + WAIT;
    while proc_dir.exists() && Instant::now() < end {
        std::thread::sleep(Duration::from_millis(50));
    }
    let still_running = proc_dir.exists();
    if still_running {
        let _ = std::process::Command::new("kill")
            .args(["-KILL", pid.trim()])
            .status();
    }
    assert!(
        !still_running,
        "the explorer ended after its terminal closed"
    );
    let files: Vec<_> = std::fs::read_dir(state.join("gsd").join("recovery"))
        .expect("recovery folder")
        .map(|e| e.expect("entry").path())
        .collect();
    assert_eq!(files.len(), 1, "{files:?}");
    let text = std::fs::read_to_string(&files[0]).expect("recovery file");
    assert!(text.contains("design = [\"remove-hose\"]"), "{text}");
}
