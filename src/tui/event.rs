//! The one queue every input of the explorer goes through: terminal input, worker results,
//! file-system changes and finished reloads. One event loop drains it, so no state is ever
//! touched from two threads.

use super::source::Snapshot;
use crate::design::{Progress, SearchError, SearchResult};
use crate::diag::Diagnostics;
use crate::engine::{Bounds, EngineError};
use crate::pair::{Design, Pair};
use crossterm::event::{KeyEvent, MouseEvent};
use std::path::PathBuf;
use std::time::Duration;

/// Everything the event loop reacts to.
#[derive(Debug)]
pub enum Event {
    Key(KeyEvent),
    Mouse(MouseEvent),
    Resize(u16, u16),
    /// A job of the background worker finished (or was cancelled).
    Done(Box<Done>),
    /// The search reported progress.
    Progress {
        generation: u64,
        progress: Progress,
    },
    /// The watcher saw these paths change.
    Files(Vec<PathBuf>),
    /// The watcher itself failed.
    WatchError(String),
    /// A background reload finished.
    Reloaded(Box<Reload>),
    /// The start-up load finished (see `loading`).
    Loaded(Box<super::loading::Loaded>),
    /// SIGTERM, SIGINT or SIGHUP arrived (by number).
    Signal(i32),
    /// A background thread panicked outside any job: which one, and the report.
    ThreadPanicked {
        thread: &'static str,
        report: String,
    },
}

/// A finished job of the worker, tagged with the generation it was submitted as.
#[derive(Debug)]
pub struct Done {
    pub generation: u64,
    pub took: Duration,
    pub outcome: JobOutcome,
}

#[derive(Debug)]
pub enum JobOutcome {
    Bounds {
        design: Design,
        result: Box<Result<Bounds, EngineError>>,
        /// [`crate::engine::Engine::describe`] after the computation.
        engine: String,
    },
    Search(Result<SearchResult, SearchError>),
    Frontier(Result<crate::design::frontier::Frontier, SearchError>),
    /// The engine built its per-model structures ([`super::worker::Job::Warm`]).
    Warm,
    /// The job panicked: an internal error, reported instead of taking the explorer down.
    Panicked(String),
}

/// What a reload found.
#[derive(Debug)]
pub enum Reload {
    /// The files read the same as at the last load: nothing to do.
    Unchanged,
    Loaded {
        pair: Box<Pair>,
        seen: Snapshot,
    },
    Failed {
        errors: Diagnostics,
        seen: Snapshot,
    },
}
