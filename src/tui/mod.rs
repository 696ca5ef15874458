//! The interactive design explorer: a terminal app over a model pair.
//!
//! It shows where the two models differ, lets the user toggle candidate modifications and
//! watch MnGD and MxGD recompute live, runs the design search one key away, and reloads the
//! pair when its files are saved.
//!
//! The parts, each in its own module:
//! - [`app`]: the state and the reducer over [`event::Event`]s (keys in [`input`]);
//! - [`worker`]: the background thread for bounds and searches (newer jobs supersede older);
//! - [`watch`]: file watching (parent folders, debounced), feeding the same event queue;
//! - [`ui`]: drawing from the state, read-only; [`theme`]: TOML themes;
//! - [`terminal`]: raw mode and the input thread, for [`run`] only.
//!
//! Nothing outside this module knows about terminals. Tests drive [`App`] directly with
//! ratatui's `TestBackend`.

pub mod app;
pub mod event;
pub mod explain;
mod frontier;
pub mod history;
mod input;
mod jobs;
pub mod keys;
pub mod loading;
pub mod manifest;
pub mod model;
mod presence;
pub mod recovery;
mod reload;
pub mod signals;
pub mod source;
mod stopping;
pub mod terminal;
pub mod theme;
pub mod threads;
pub mod ui;
pub mod watch;
pub mod worker;

pub use app::{App, Options};
pub use source::PairSource;
pub use stopping::Stop;
pub use theme::Theme;
pub use worker::Clock;

use crate::diag::Diagnostics;
use crate::pair::Pair;
use crossterm::event::KeyCode;
use event::Event;
use std::path::PathBuf;
use std::sync::mpsc::{Receiver, Sender, channel};
use std::time::{Duration, Instant};

/// Why the explorer could not run.
#[derive(Debug)]
pub enum TuiError {
    Theme(theme::ThemeError),
    /// The pair did not load (there is no last good pair to show yet).
    Load(Diagnostics),
    Terminal(std::io::Error),
    /// A panic stopped the explorer (message and location; where the work was saved).
    Panicked(String),
}

impl std::fmt::Display for TuiError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TuiError::Theme(e) => write!(f, "{e}"),
            TuiError::Load(d) => write!(f, "{}", d.render(false)),
            TuiError::Terminal(e) => write!(f, "terminal error: {e}"),
            TuiError::Panicked(m) => write!(f, "internal error (a panic): {m}"),
        }
    }
}

impl std::error::Error for TuiError {}

impl From<std::io::Error> for TuiError {
    fn from(e: std::io::Error) -> Self {
        TuiError::Terminal(e)
    }
}

fn themes(theme: Option<&str>) -> Result<Vec<Theme>, TuiError> {
    let first = match theme {
        Some(t) => Theme::load(t).map_err(TuiError::Theme)?,
        None => Theme::default_theme(),
    };
    Ok(Theme::cycle_from(first))
}

/// Open the explorer on a pair manifest (or a folder with `pair.toml`); `None` opens the
/// bundled greenhouse sample. `theme` is a bundled name (dark, light, high-contrast) or a
/// TOML file; `opts` carries the search limits. Returns when the user quits; a signal ends
/// the process with 128 + its number once the work is saved and the terminal restored.
pub fn run(pair: Option<PathBuf>, theme: Option<String>, opts: Options) -> Result<(), TuiError> {
    let themes = themes(theme.as_deref())?;
    let source = match pair {
        None => PairSource::Embedded,
        Some(p) => PairSource::Manifest(p),
    };
    let mut ui = Ui::enter()?;
    loading::start(source.clone(), ui.events.0.clone())?;
    let what = loading::label(&source);
    let started = Instant::now();
    let (pair, seen) = loop {
        let theme = themes.first().cloned().unwrap_or_else(Theme::default_theme);
        ui.session
            .terminal
            .draw(|f| loading::draw(f, &theme, &what, started.elapsed()))?;
        match ui.events.1.recv_timeout(Duration::from_millis(100)) {
            Ok(Event::Loaded(loaded)) => break *loaded,
            Ok(Event::Key(k)) if quits_loading(k) => return Ok(()),
            Ok(Event::Signal(sig)) => {
                drop(ui);
                say_on_stderr(&format!(
                    "gsd: stopped by {} while loading",
                    signals::name(sig)
                ));
                std::process::exit(signals::exit_code(sig));
            }
            Ok(Event::ThreadPanicked { thread, report }) => {
                return Err(TuiError::Panicked(format!("the {thread} thread: {report}")));
            }
            _ => {}
        }
    };
    let pair = pair.map_err(TuiError::Load)?;
    run_app(ui, source, pair, seen, themes, opts)
}

/// q, Esc and Ctrl-C on the loading screen: nothing is loaded, nothing to lose.
fn quits_loading(k: crossterm::event::KeyEvent) -> bool {
    use crossterm::event::KeyModifiers;
    matches!(k.code, KeyCode::Char('q') | KeyCode::Esc)
        || (k.code == KeyCode::Char('c') && k.modifiers.contains(KeyModifiers::CONTROL))
}

/// Open the explorer on a pair already loaded (e.g. from four files, with a candidate set
/// chosen by the CLI); it is reloaded from the same files when they change.
pub fn run_pair(pair: Pair, theme: Option<String>, opts: Options) -> Result<(), TuiError> {
    let themes = themes(theme.as_deref())?;
    let source = PairSource::of(&pair);
    let seen = source.load().1;
    run_app(Ui::enter()?, source, pair, seen, themes, opts)
}

/// The terminal in explorer mode, with the event queue its input and signal threads feed.
struct Ui {
    events: (Sender<Event>, Receiver<Event>),
    // Fields drop in order: input and signal threads stop before the terminal is restored.
    _input: terminal::Input,
    _signals: Option<signals::SignalWatch>,
    session: terminal::Session,
}

impl Ui {
    fn enter() -> Result<Ui, TuiError> {
        let session = terminal::Session::enter()?;
        let events = channel();
        let signals = signals::SignalWatch::start(events.0.clone()).ok();
        let input = terminal::Input::spawn(events.0.clone());
        Ok(Ui {
            events,
            _input: input,
            _signals: signals,
            session,
        })
    }
}

fn run_app(
    ui: Ui,
    source: PairSource,
    pair: Pair,
    seen: source::Snapshot,
    themes: Vec<Theme>,
    opts: Options,
) -> Result<(), TuiError> {
    let Ui {
        events,
        _input,
        _signals,
        mut session,
    } = ui;
    let size = session.terminal.size()?;
    let mut app = App::on_queue(
        events,
        source,
        pair,
        seen,
        themes,
        Options {
            size: (size.width, size.height),
            ..opts
        },
    );
    app.set_recovery_file(recovery::path_for(&app.source));
    app.offer_recovery();
    // A panic of the event loop or the drawing: the panic hook has restored the terminal
    // and printed the panic; the unwritten work is saved below, like on a signal.
    let ran = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        event_loop(&mut session, &mut app)
    }));
    let saved = app.save_recovery();
    drop(_input);
    drop(session);
    match ending(ran, app.stop_reason(), &saved) {
        Ending::Quit => Ok(()),
        Ending::Failed(e) => Err(e),
        Ending::Signal { code, message } => {
            say_on_stderr(&message);
            drop(app);
            std::process::exit(code);
        }
    }
}

/// A line on stderr that may be a terminal already closed (SIGHUP): an error writing it is
/// ignored, where `eprintln!` would panic.
fn say_on_stderr(line: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "{line}");
}

/// How a run of the explorer ends, once its terminal is restored.
#[derive(Debug)]
enum Ending {
    /// By the user's `q`.
    Quit,
    Failed(TuiError),
    /// By a signal: the message for stderr and the exit code.
    Signal {
        code: i32,
        message: String,
    },
}

/// What the event loop's result, the stop reason and the recovery save add up to.
fn ending(
    ran: std::thread::Result<Result<(), TuiError>>,
    stop: Option<&Stop>,
    saved: &Result<Option<PathBuf>, String>,
) -> Ending {
    let saved_note = match saved {
        Ok(Some(p)) => format!(
            "; the unwritten work was saved to {} and `gsd` on this pair offers it back",
            p.display()
        ),
        Ok(None) => String::new(),
        Err(e) => format!("; {e}"),
    };
    match ran {
        Err(payload) => Ending::Failed(TuiError::Panicked(format!(
            "{}{saved_note}",
            threads::panic_report(payload.as_ref())
        ))),
        // A signal ends the run with its code even if the terminal failed on the way (after
        // SIGHUP drawing fails).
        Ok(_) if matches!(stop, Some(Stop::Signal(_))) => match stop {
            Some(Stop::Signal(sig)) => Ending::Signal {
                code: signals::exit_code(*sig),
                message: format!("gsd: stopped by {}{saved_note}", signals::name(*sig)),
            },
            _ => Ending::Quit,
        },
        Ok(Err(e)) => Ending::Failed(e),
        Ok(Ok(())) => match stop {
            Some(Stop::Signal(sig)) => Ending::Signal {
                code: signals::exit_code(*sig),
                message: format!("gsd: stopped by {}{saved_note}", signals::name(*sig)),
            },
            Some(Stop::Fatal(msg)) => {
                Ending::Failed(TuiError::Panicked(format!("{msg}{saved_note}")))
            }
            None => Ending::Quit,
        },
    }
}

fn event_loop(session: &mut terminal::Session, app: &mut App) -> Result<(), TuiError> {
    loop {
        session.terminal.draw(|f| ui::draw(f, app))?;
        if app.should_quit() {
            return Ok(());
        }
        // While busy, redraw often enough for the elapsed time to move.
        let wait = if app.busy() {
            Duration::from_millis(100)
        } else {
            Duration::from_millis(500)
        };
        app.pump(wait);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[allow(clippy::panic)] // the panic is the input under test
    fn a_panic_of_the_event_loop_ends_with_its_message_and_where_the_work_went() {
        let ran = std::panic::catch_unwind(|| -> Result<(), TuiError> {
            std::panic::panic_any("drawing broke".to_string())
        });
        let saved = Ok(Some(PathBuf::from("/state/gsd/recovery/p.toml")));
        match ending(ran, None, &saved) {
            Ending::Failed(TuiError::Panicked(m)) => {
                assert!(m.starts_with("drawing broke"), "{m}");
                assert!(m.contains("saved to /state/gsd/recovery/p.toml"), "{m}");
            }
            other => unreachable!("{other:?}"),
        }
    }

    #[test]
    fn a_signal_ends_with_128_plus_its_number() {
        let saved = Ok(None);
        match ending(Ok(Ok(())), Some(&Stop::Signal(15)), &saved) {
            Ending::Signal { code, message } => {
                assert_eq!(code, 143);
                assert_eq!(message, "gsd: stopped by SIGTERM");
            }
            other => unreachable!("{other:?}"),
        }
        assert!(matches!(ending(Ok(Ok(())), None, &saved), Ending::Quit));
    }
}
