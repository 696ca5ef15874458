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
pub mod history;
mod input;
mod jobs;
pub mod keys;
pub mod manifest;
pub mod model;
mod reload;
pub mod source;
pub mod terminal;
pub mod theme;
pub mod ui;
pub mod watch;
pub mod worker;

pub use app::{App, Options};
pub use source::PairSource;
pub use theme::Theme;
pub use worker::Clock;

use crate::diag::Diagnostics;
use crate::pair::Pair;
use std::path::PathBuf;
use std::time::Duration;

/// Why the explorer could not run.
#[derive(Debug)]
pub enum TuiError {
    Theme(theme::ThemeError),
    /// The pair did not load (there is no last good pair to show yet).
    Load(Diagnostics),
    Terminal(std::io::Error),
}

impl std::fmt::Display for TuiError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TuiError::Theme(e) => write!(f, "{e}"),
            TuiError::Load(d) => write!(f, "{}", d.render(false)),
            TuiError::Terminal(e) => write!(f, "terminal error: {e}"),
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
/// TOML file; `opts` carries the search limits. Returns when the user quits.
pub fn run(pair: Option<PathBuf>, theme: Option<String>, opts: Options) -> Result<(), TuiError> {
    let themes = themes(theme.as_deref())?;
    let source = match pair {
        None => PairSource::Embedded,
        Some(p) => PairSource::Manifest(p),
    };
    let (loaded, seen) = source.load();
    let pair = loaded.map_err(TuiError::Load)?;
    run_app(source, pair, seen, themes, opts)
}

/// Open the explorer on a pair already loaded (e.g. from four files, with a candidate set
/// chosen by the CLI); it is reloaded from the same files when they change.
pub fn run_pair(pair: Pair, theme: Option<String>, opts: Options) -> Result<(), TuiError> {
    let themes = themes(theme.as_deref())?;
    let source = PairSource::of(&pair);
    let seen = source.load().1;
    run_app(source, pair, seen, themes, opts)
}

fn run_app(
    source: PairSource,
    pair: Pair,
    seen: source::Snapshot,
    themes: Vec<Theme>,
    opts: Options,
) -> Result<(), TuiError> {
    let mut session = terminal::Session::enter()?;
    let size = session.terminal.size()?;
    let mut app = App::new(
        source,
        pair,
        seen,
        themes,
        Options {
            size: (size.width, size.height),
            ..opts
        },
    );
    let _input = terminal::Input::spawn(app.sender());
    loop {
        session.terminal.draw(|f| ui::draw(f, &app))?;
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
