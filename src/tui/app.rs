//! The explorer's state and its reducer: every [`Event`] goes through [`App::handle`], which
//! changes the state and hands long work (bounds, searches, reloads) to background threads
//! whose results come back as events. Drawing only reads the state (see `ui`).

use super::event::{Done, Event, JobOutcome, Reload};
use super::history::History;
use super::source::{PairSource, Snapshot};
use super::theme::Theme;
use super::watch::Watcher;
use super::worker::{Clock, Job, Worker};
use crate::design::{Outcome, Progress, SearchConfig, SearchResult};
use crate::diag::{Diagnostic, Diagnostics};
use crate::engine::{Bounds, EngineError, ExplicitEngine, Limits};
use crate::ground::{AtomId, Side};
use crate::pair::{Design, Limit, Modification, Pair, Target};
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use std::collections::BTreeSet;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::sync::mpsc::{Receiver, Sender, channel};
use std::time::{Duration, Instant};

/// How the explorer runs: tests turn the watcher off (or on) and freeze the clock.
#[derive(Clone, Copy, Debug)]
pub struct Options {
    pub watch: bool,
    pub clock: Clock,
    /// The terminal size before the first resize event (for mouse hit-testing).
    pub size: (u16, u16),
    pub max_states: usize,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            watch: true,
            clock: Clock::System,
            size: (80, 24),
            max_states: crate::engine::DEFAULT_MAX_STATES,
        }
    }
}

/// The panes the keyboard can be in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pane {
    Mods,
    Suggestions,
    Atoms,
    /// The witness: focused, it shows every atom and plan step and scrolls.
    Witness,
}

/// Which bound's witness is shown.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Bound {
    Lower,
    Upper,
}

/// The bounds of one design, as the worker computed them.
#[derive(Clone, Debug)]
pub struct Computed {
    pub design: Design,
    pub names: Vec<String>,
    pub result: Result<Bounds, EngineError>,
    pub took: Duration,
    /// Which load of the pair it belongs to.
    pub epoch: u64,
}

/// The design search, as far as the explorer knows.
#[derive(Clone, Debug)]
pub enum SearchState {
    Idle,
    Running {
        started: Instant,
        progress: Option<Progress>,
        limits: (Limit, Limit),
    },
    Done {
        result: SearchResult,
        took: Duration,
        limits: (Limit, Limit),
    },
    Failed(String),
}

/// A popup over the main screen; it gets the keys while open.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Overlay {
    Help {
        scroll: u16,
    },
    Explain {
        scroll: u16,
    },
    /// `/`: search every atom of F.
    Find {
        query: String,
        sel: usize,
    },
    /// Choose how a new candidate modification treats an atom.
    NewCandidate {
        atom: AtomId,
        sel: usize,
    },
    /// `w`: where to write the manifest; `confirm` once the file exists.
    Write {
        path: String,
        confirm: Vec<PathBuf>,
        error: Option<String>,
    },
}

/// The six kinds of new candidate, in the order the popup lists them.
pub const CANDIDATE_KINDS: [(bool, Target); 6] = [
    (true, Target::Both),
    (true, Target::Robot),
    (true, Target::Human),
    (false, Target::Both),
    (false, Target::Robot),
    (false, Target::Human),
];

/// A candidate modification added in the explorer: kept by atom *name* so it can be re-added
/// after a reload.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Extra {
    pub name: String,
    pub atom: String,
    pub add: bool,
    pub target: Target,
}

/// One line of the initial-states pane.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AtomRow {
    RobotOnly(AtomId),
    HumanOnly(AtomId),
    Shared(AtomId),
    /// "N shared atoms folded".
    Folded(usize),
}

impl AtomRow {
    pub fn atom(self) -> Option<AtomId> {
        match self {
            AtomRow::RobotOnly(a) | AtomRow::HumanOnly(a) | AtomRow::Shared(a) => Some(a),
            AtomRow::Folded(_) => None,
        }
    }
}

/// Facts about the loaded pair that drawing needs and that do not change with the design.
#[derive(Clone, Debug)]
pub struct PairInfo {
    /// For each atom: the modifications that add (`true`) or remove (`false`) it.
    pub touches: Vec<Vec<(u32, bool)>>,
    pub actions: [usize; 2],
}

impl PairInfo {
    fn of(pair: &Pair) -> PairInfo {
        let mut touches = vec![Vec::new(); pair.grounding.table.len()];
        for (i, m) in pair.modifications.iter().enumerate() {
            for &a in &m.add {
                if let Some(t) = touches.get_mut(a as usize) {
                    t.push((i as u32, true));
                }
            }
            for &a in &m.remove {
                if let Some(t) = touches.get_mut(a as usize) {
                    t.push((i as u32, false));
                }
            }
        }
        PairInfo {
            touches,
            actions: [
                pair.grounding.model(Side::Robot).actions.len(),
                pair.grounding.model(Side::Human).actions.len(),
            ],
        }
    }
}

/// What the worker is busy with.
#[derive(Clone, Debug)]
pub(crate) struct Running {
    pub generation: u64,
    pub search: bool,
    pub started: Instant,
}

/// A message in the status line.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Notice {
    pub text: String,
    pub error: bool,
}

/// The explorer.
pub struct App {
    pub(crate) source: PairSource,
    pub(crate) pair: Arc<Pair>,
    pub(crate) info: PairInfo,
    engine: Arc<ExplicitEngine>,
    pub(crate) epoch: u64,
    pub(crate) extras: Vec<Extra>,
    pub(crate) design: Design,
    pub(crate) history: History,
    pub(crate) current: Option<Computed>,
    pub(crate) previous: Option<Computed>,
    pub(crate) running: Option<Running>,
    /// The kind (search or not) and duration of the last finished job.
    pub(crate) last_job: Option<(bool, Duration)>,
    pub(crate) search: SearchState,
    /// Diagnostics of the last reload, which failed; the last good pair stays loaded.
    pub(crate) diagnostics: Option<Diagnostics>,
    pub(crate) focus: Pane,
    pub(crate) sel_mod: usize,
    pub(crate) sel_atom: usize,
    pub(crate) sel_found: usize,
    pub(crate) witness_scroll: usize,
    pub(crate) bound: Bound,
    pub(crate) show_shared: bool,
    pub(crate) overlay: Option<Overlay>,
    pub(crate) themes: Vec<Theme>,
    pub(crate) theme: usize,
    pub(crate) size: (u16, u16),
    pub(crate) notice: Option<Notice>,
    /// Where `w` last wrote; proposed again next time.
    pub(crate) last_write: Option<PathBuf>,
    pub(crate) quit: bool,
    pub(crate) clock: Clock,
    max_states: usize,
    cancel: Arc<AtomicBool>,
    /// The text of every file at the last load attempt.
    seen: Snapshot,
    reloading: bool,
    reload_again: bool,
    reloads: usize,
    failed_reloads: usize,
    skipped_reloads: usize,
    tx: Sender<Event>,
    rx: Receiver<Event>,
    worker: Worker,
    watcher: Option<Watcher>,
}

impl App {
    /// Load the pair and start the explorer on it (no terminal needed).
    pub fn open(source: PairSource, themes: Vec<Theme>, opts: Options) -> Result<App, Diagnostics> {
        let (pair, seen) = source.load();
        Ok(App::new(source, pair?, seen, themes, opts))
    }

    /// Start the explorer on a loaded pair; `seen` is the text of the files it was read from.
    pub fn new(
        source: PairSource,
        pair: Pair,
        seen: Snapshot,
        themes: Vec<Theme>,
        opts: Options,
    ) -> App {
        let (tx, rx) = channel();
        let cancel = Arc::new(AtomicBool::new(false));
        let worker = Worker::spawn(tx.clone(), cancel.clone(), opts.clock);
        let pair = Arc::new(pair);
        let themes = if themes.is_empty() {
            Theme::cycle_from(Theme::default_theme())
        } else {
            themes
        };
        let mut app = App {
            source,
            info: PairInfo::of(&pair),
            engine: Arc::new(ExplicitEngine::new(
                pair.clone(),
                Limits {
                    max_states: opts.max_states,
                    cancel: Some(cancel.clone()),
                    ..Default::default()
                },
            )),
            pair,
            epoch: 0,
            extras: Vec::new(),
            design: Design::empty(),
            history: History::default(),
            current: None,
            previous: None,
            running: None,
            last_job: None,
            search: SearchState::Idle,
            diagnostics: None,
            focus: Pane::Mods,
            sel_mod: 0,
            sel_atom: 0,
            sel_found: 0,
            witness_scroll: 0,
            bound: Bound::Upper,
            show_shared: false,
            overlay: None,
            themes,
            theme: 0,
            size: opts.size,
            notice: None,
            last_write: None,
            quit: false,
            clock: opts.clock,
            max_states: opts.max_states,
            cancel,
            seen,
            reloading: false,
            reload_again: false,
            reloads: 0,
            failed_reloads: 0,
            skipped_reloads: 0,
            tx,
            rx,
            worker,
            watcher: None,
        };
        if opts.watch && !app.source.is_embedded() {
            app.start_watching();
        }
        app.request_bounds();
        app
    }

    fn start_watching(&mut self) {
        match Watcher::start(self.tx.clone()) {
            Ok(mut w) => {
                if let Err(e) = w.set_files(&self.pair.files.all()) {
                    self.say_error(e);
                }
                self.watcher = Some(w);
            }
            Err(e) => self.say_error(e),
        }
    }

    // ----- reading the state (tests and drawing) -----

    pub fn pair(&self) -> &Pair {
        &self.pair
    }
    pub fn design(&self) -> &Design {
        &self.design
    }
    /// The current design, by modification name.
    pub fn design_names(&self) -> Vec<String> {
        self.pair.design_names(&self.design)
    }
    /// The bounds of the current design, once computed.
    pub fn bounds(&self) -> Option<&Bounds> {
        self.current
            .as_ref()
            .filter(|c| c.design == self.design && c.epoch == self.epoch)
            .and_then(|c| c.result.as_ref().ok())
    }
    pub fn computed(&self) -> Option<&Computed> {
        self.current.as_ref()
    }
    pub fn previous(&self) -> Option<&Computed> {
        self.previous.as_ref()
    }
    pub fn search_state(&self) -> &SearchState {
        &self.search
    }
    /// The designs the last search found, by modification name.
    pub fn found_designs(&self) -> Option<Vec<Vec<String>>> {
        match &self.search {
            SearchState::Done {
                result:
                    SearchResult {
                        outcome: Outcome::Found { designs, .. },
                        ..
                    },
                ..
            } => Some(
                designs
                    .iter()
                    .map(|f| self.pair.design_names(&f.design))
                    .collect(),
            ),
            _ => None,
        }
    }
    pub fn diagnostics(&self) -> Option<&Diagnostics> {
        self.diagnostics.as_ref()
    }
    pub fn theme(&self) -> &Theme {
        &self.themes[self.theme.min(self.themes.len() - 1)]
    }
    pub fn overlay(&self) -> Option<&Overlay> {
        self.overlay.as_ref()
    }
    pub fn notice(&self) -> Option<&Notice> {
        self.notice.as_ref()
    }
    pub fn focus(&self) -> Pane {
        self.focus
    }
    pub fn should_quit(&self) -> bool {
        self.quit
    }
    /// Reloads so far: done, failed, and skipped because no file's text had changed.
    pub fn reloads(&self) -> (usize, usize, usize) {
        (self.reloads, self.failed_reloads, self.skipped_reloads)
    }
    /// Whether the worker or a reload is still busy.
    pub fn busy(&self) -> bool {
        self.running.is_some() || self.reloading
    }
    pub fn is_computing_bounds(&self) -> bool {
        self.running.as_ref().is_some_and(|r| !r.search)
    }
    /// A sender into the event queue (the terminal's input thread uses it).
    pub fn sender(&self) -> Sender<Event> {
        self.tx.clone()
    }
    pub fn search_limits(&self) -> (Limit, Limit) {
        (
            self.pair.max_lower.unwrap_or(Limit::AtMost(0)),
            self.pair.max_upper.unwrap_or(Limit::AtMost(0)),
        )
    }
    pub fn extras(&self) -> &[Extra] {
        &self.extras
    }

    /// The lines of the initial-states pane for the current design.
    pub fn atom_rows(&self) -> Vec<AtomRow> {
        let r = self.pair.initial_state(Side::Robot, &self.design);
        let h = self.pair.initial_state(Side::Human, &self.design);
        let hs: BTreeSet<AtomId> = h.iter().copied().collect();
        let rs: BTreeSet<AtomId> = r.iter().copied().collect();
        let mut rows: Vec<AtomRow> = r
            .iter()
            .filter(|a| !hs.contains(a))
            .map(|&a| AtomRow::RobotOnly(a))
            .collect();
        rows.extend(
            h.iter()
                .filter(|a| !rs.contains(a))
                .map(|&a| AtomRow::HumanOnly(a)),
        );
        let shared: Vec<AtomId> = r.iter().filter(|a| hs.contains(a)).copied().collect();
        if self.show_shared {
            rows.extend(shared.iter().map(|&a| AtomRow::Shared(a)));
        } else if !shared.is_empty() {
            rows.push(AtomRow::Folded(shared.len()));
        }
        rows
    }

    /// Every atom of F matching the `/` query (case-insensitive substring), in table order.
    pub fn find_atoms(&self, query: &str) -> Vec<AtomId> {
        let q = query.to_lowercase();
        self.pair
            .grounding
            .table
            .names
            .iter()
            .enumerate()
            .filter(|(_, n)| n.to_lowercase().contains(&q))
            .map(|(i, _)| i as AtomId)
            .collect()
    }

    // ----- the event loop -----

    /// Wait up to `timeout` for events and handle every one queued; whether any came.
    pub fn pump(&mut self, timeout: Duration) -> bool {
        let Ok(first) = self.rx.recv_timeout(timeout) else {
            return false;
        };
        self.handle(first);
        while let Ok(ev) = self.rx.try_recv() {
            self.handle(ev);
        }
        true
    }

    /// Handle events until `done` holds or `timeout` passes; whether `done` held.
    pub fn wait_until(&mut self, timeout: Duration, done: impl Fn(&App) -> bool) -> bool {
        let end = Instant::now() + timeout;
        loop {
            if done(self) {
                return true;
            }
            let now = Instant::now();
            if now >= end {
                return false;
            }
            self.pump((end - now).min(Duration::from_millis(50)));
        }
    }

    /// Handle events until nothing is computing or reloading.
    pub fn settle(&mut self, timeout: Duration) -> bool {
        self.wait_until(timeout, |a| !a.busy())
    }

    /// Send one key through the reducer (as the terminal would).
    pub fn key(&mut self, code: KeyCode) {
        self.key_with(code, KeyModifiers::NONE);
    }

    pub fn key_with(&mut self, code: KeyCode, modifiers: KeyModifiers) {
        self.handle(Event::Key(KeyEvent::new(code, modifiers)));
    }

    /// The reducer.
    pub fn handle(&mut self, ev: Event) {
        match ev {
            Event::Key(k) => self.on_key(k),
            Event::Mouse(m) => self.on_mouse(m),
            Event::Resize(w, h) => self.size = (w, h),
            Event::Done(d) => self.on_done(*d),
            Event::Progress {
                generation,
                progress,
            } => {
                if self
                    .running
                    .as_ref()
                    .is_some_and(|r| r.generation == generation)
                    && let SearchState::Running { progress: p, .. } = &mut self.search
                {
                    *p = Some(progress);
                }
            }
            Event::Files(paths) => {
                if self.watcher.as_ref().is_some_and(|w| w.concerns(&paths)) {
                    self.start_reload(false);
                }
            }
            Event::WatchError(e) => self.say_error(format!("file watcher: {e}")),
            Event::Reloaded(r) => self.on_reloaded(*r),
        }
    }

    // ----- design changes -----

    /// Make `d` the design; `record` puts the old one on the undo stack.
    pub(crate) fn set_design(&mut self, d: Design, record: bool) {
        if d == self.design {
            return;
        }
        if record {
            let before = self.design_names();
            self.history.record(before);
        }
        self.design = d;
        self.request_bounds();
    }

    pub(crate) fn toggle(&mut self, id: usize) {
        if id < self.pair.modifications.len() {
            self.sel_mod = id;
            let d = self.design.toggled(id as u32);
            self.set_design(d, true);
        }
    }

    pub(crate) fn design_from_names(&self, names: &[String]) -> Design {
        Design::new(
            names
                .iter()
                .filter_map(|n| self.pair.modification_id(n))
                .collect(),
        )
    }

    pub(crate) fn undo(&mut self) {
        match self.history.undo(self.design_names()) {
            Some(names) => {
                let d = self.design_from_names(&names);
                self.set_design(d, false);
                self.say("undone");
            }
            None => self.say("nothing to undo"),
        }
    }

    pub(crate) fn redo(&mut self) {
        match self.history.redo(self.design_names()) {
            Some(names) => {
                let d = self.design_from_names(&names);
                self.set_design(d, false);
                self.say("redone");
            }
            None => self.say("nothing to redo"),
        }
    }

    /// Apply the selected design of the last search.
    pub(crate) fn apply_found(&mut self, index: usize) {
        let picked = match &self.search {
            SearchState::Done {
                result:
                    SearchResult {
                        outcome: Outcome::Found { designs, .. },
                        ..
                    },
                ..
            } => designs.get(index).map(|f| f.design.clone()),
            _ => None,
        };
        if let Some(d) = picked {
            self.sel_found = index;
            let names = self.pair.design_names(&d).join(", ");
            self.set_design(d, true);
            self.say(format!(
                "applied {{{names}}}: toggle further by hand, u undoes"
            ));
        }
    }

    /// Add a candidate modification on one atom of F; it joins the checklist.
    pub(crate) fn add_candidate(&mut self, atom: AtomId, add: bool, target: Target) {
        let Some(atom_name) = self.pair.grounding.table.names.get(atom as usize).cloned() else {
            return;
        };
        let name = candidate_name(&atom_name, add, target);
        if let Some(i) = self.pair.modification_id(&name) {
            self.focus = Pane::Mods;
            self.sel_mod = i as usize;
            self.say(format!("`{name}` is already candidate {}", i + 1));
            return;
        }
        let extra = Extra {
            name,
            atom: atom_name,
            add,
            target,
        };
        let mut pair = (*self.pair).clone();
        push_extra(&mut pair, &extra);
        self.extras.push(extra.clone());
        // Appending keeps every id of the design valid, and no bound changes.
        self.install(pair, false);
        self.focus = Pane::Mods;
        self.sel_mod = self.pair.modifications.len().saturating_sub(1);
        self.say(format!(
            "new candidate {}: `{}` (Space toggles it)",
            self.pair.modifications.len(),
            extra.name
        ));
    }

    /// Replace the pair; `changed` says whether its models may differ (a reload).
    fn install(&mut self, pair: Pair, changed: bool) {
        let pair = Arc::new(pair);
        self.info = PairInfo::of(&pair);
        self.engine = Arc::new(ExplicitEngine::new(
            pair.clone(),
            Limits {
                max_states: self.max_states,
                cancel: Some(self.cancel.clone()),
                ..Default::default()
            },
        ));
        self.pair = pair;
        self.sel_mod = self
            .sel_mod
            .min(self.pair.modifications.len().saturating_sub(1));
        if changed {
            self.epoch += 1;
        }
    }

    // ----- the worker -----

    fn request_bounds(&mut self) {
        let generation = self.worker.submit(Job::Bounds {
            engine: self.engine.clone(),
            design: self.design.clone(),
        });
        if matches!(self.search, SearchState::Running { .. }) {
            self.search = SearchState::Failed("cancelled: the design changed".into());
        }
        self.running = Some(Running {
            generation,
            search: false,
            started: self.clock.now(),
        });
    }

    /// Compute the current design's bounds unless they are known or being computed.
    fn ensure_bounds(&mut self) {
        let known = self
            .current
            .as_ref()
            .is_some_and(|c| c.design == self.design && c.epoch == self.epoch);
        if self.running.is_none() && !known {
            self.request_bounds();
        }
    }

    pub(crate) fn start_search(&mut self) {
        let limits = self.search_limits();
        let config = SearchConfig {
            max_lower: limits.0,
            max_upper: limits.1,
            all: true,
            cancel: Some(self.cancel.clone()),
            ..SearchConfig::default()
        };
        let generation = self.worker.submit(Job::Search {
            engine: self.engine.clone(),
            config,
        });
        let started = self.clock.now();
        self.running = Some(Running {
            generation,
            search: true,
            started,
        });
        self.search = SearchState::Running {
            started,
            progress: None,
            limits,
        };
        self.sel_found = 0;
        self.focus = Pane::Suggestions;
    }

    pub(crate) fn cancel_search(&mut self) -> bool {
        if matches!(self.search, SearchState::Running { .. }) {
            self.worker.cancel();
            true
        } else {
            false
        }
    }

    fn on_done(&mut self, done: Done) {
        if self
            .running
            .as_ref()
            .is_none_or(|r| r.generation != done.generation)
        {
            return; // superseded
        }
        let search = self.running.take().is_some_and(|r| r.search);
        self.last_job = Some((search, done.took));
        match done.outcome {
            JobOutcome::Bounds { design, result } => {
                let result = *result;
                if result == Err(EngineError::Cancelled) {
                    // Cancelled without a newer job: e.g. Esc pressed as it started.
                } else {
                    let names = self.pair.design_names(&design);
                    let computed = Computed {
                        design,
                        names,
                        result,
                        took: done.took,
                        epoch: self.epoch,
                    };
                    // The same design computed again (e.g. after undo-redo) keeps the
                    // previous design's values; a different one pushes them back.
                    if let Some(old) = self.current.take()
                        && (old.names != computed.names || old.epoch != computed.epoch)
                    {
                        self.previous = Some(old);
                    }
                    self.current = Some(computed);
                }
            }
            JobOutcome::Search(r) => {
                let limits = self.search_limits();
                self.search = match r {
                    Ok(result) => {
                        self.focus = Pane::Suggestions;
                        SearchState::Done {
                            result,
                            took: done.took,
                            limits,
                        }
                    }
                    Err(crate::design::SearchError::Engine(EngineError::Cancelled)) => {
                        self.notice = None;
                        SearchState::Failed("cancelled".into())
                    }
                    Err(e) => SearchState::Failed(e.to_string()),
                };
            }
            JobOutcome::Panicked(msg) => {
                self.say_error(format!("internal error in the worker: {msg}"));
                // A fresh engine, in case the panic left its cache poisoned.
                let pair = (*self.pair).clone();
                self.install(pair, false);
                if matches!(self.search, SearchState::Running { .. }) {
                    self.search = SearchState::Failed(format!("internal error: {msg}"));
                }
                // Do not retry the design that panicked: that would loop.
                self.current = Some(Computed {
                    design: self.design.clone(),
                    names: self.design_names(),
                    result: Err(EngineError::Cancelled),
                    took: done.took,
                    epoch: self.epoch,
                });
            }
        }
        self.ensure_bounds();
    }

    // ----- reloading -----

    /// Reload in the background; unless `force`, only if some file's text changed.
    pub(crate) fn start_reload(&mut self, force: bool) {
        if self.source.is_embedded() {
            self.say("the embedded sample has no files to reload");
            return;
        }
        if self.reloading {
            self.reload_again = true;
            return;
        }
        self.reloading = true;
        let source = self.source.clone();
        let files: Vec<PathBuf> = match &self.watcher {
            Some(w) => w.files().cloned().collect(),
            None => self.pair.files.all(),
        };
        let seen = self.seen.clone();
        let tx = self.tx.clone();
        let spawned = std::thread::Builder::new()
            .name("gsd-reload".into())
            .spawn(move || {
                let load = || {
                    let now = super::source::read_all(&files);
                    let same = now.iter().all(|(p, t)| seen.get(p) == Some(t));
                    if same && !force {
                        return Reload::Unchanged;
                    }
                    match source.load() {
                        (Ok(pair), seen) => Reload::Loaded {
                            pair: Box::new(pair),
                            seen,
                        },
                        (Err(errors), seen) => Reload::Failed { errors, seen },
                    }
                };
                // A loader bug must not leave the explorer waiting for a reload forever.
                let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(load))
                    .unwrap_or_else(|_| Reload::Failed {
                        errors: Diagnostic::plain("internal error while reloading").into(),
                        seen: Snapshot::new(),
                    });
                let _ = tx.send(Event::Reloaded(Box::new(r)));
            });
        if spawned.is_err() {
            self.reloading = false;
            self.say_error("cannot start a reload thread");
        }
    }

    fn on_reloaded(&mut self, r: Reload) {
        self.reloading = false;
        match r {
            Reload::Unchanged => self.skipped_reloads += 1,
            Reload::Loaded { pair, seen } => {
                let mut pair = *pair;
                self.seen.extend(seen);
                let names = self.design_names();
                let mut lost_extras = Vec::new();
                for e in &self.extras {
                    if pair.modification_id(&e.name).is_some() {
                        continue;
                    }
                    if !push_extra(&mut pair, e) {
                        lost_extras.push(e.name.clone());
                    }
                }
                self.extras.retain(|e| !lost_extras.contains(&e.name));
                let files = pair.files.all();
                self.install(pair, true);
                let kept = self.design_from_names(&names);
                let dropped: Vec<&String> = names
                    .iter()
                    .filter(|n| self.pair.modification_id(n).is_none())
                    .collect();
                let mut msg = format!("reloaded {}", self.pair.name);
                if !dropped.is_empty() {
                    let d: Vec<&str> = dropped.iter().map(|s| s.as_str()).collect();
                    msg.push_str(&format!(
                        "; dropped toggles no longer listed: {}",
                        d.join(", ")
                    ));
                }
                if !lost_extras.is_empty() {
                    msg.push_str(&format!(
                        "; dropped new candidates on atoms no longer in F: {}",
                        lost_extras.join(", ")
                    ));
                }
                self.design = kept;
                self.diagnostics = None;
                if !matches!(self.search, SearchState::Idle) {
                    self.search = SearchState::Idle;
                    if self.focus == Pane::Suggestions {
                        self.focus = Pane::Mods;
                    }
                }
                if let Some(w) = &mut self.watcher
                    && let Err(e) = w.set_files(&files)
                {
                    msg.push_str(&format!("; {e}"));
                }
                self.reloads += 1;
                self.say(msg);
                self.request_bounds();
            }
            Reload::Failed { errors, seen } => {
                let mut files: Vec<PathBuf> = match &self.watcher {
                    Some(w) => w.files().cloned().collect(),
                    None => Vec::new(),
                };
                files.extend(seen.keys().cloned());
                files.sort();
                files.dedup();
                self.seen.extend(seen);
                if let Some(w) = &mut self.watcher {
                    let _ = w.set_files(&files);
                }
                self.diagnostics = Some(errors);
                self.failed_reloads += 1;
                self.say_error("reload failed: the last good pair stays loaded");
            }
        }
        if std::mem::take(&mut self.reload_again) {
            self.start_reload(false);
        }
    }

    // ----- misc -----

    pub(crate) fn say(&mut self, text: impl Into<String>) {
        self.notice = Some(Notice {
            text: text.into(),
            error: false,
        });
    }

    pub(crate) fn say_error(&mut self, text: impl Into<String>) {
        self.notice = Some(Notice {
            text: text.into(),
            error: true,
        });
    }

    pub(crate) fn next_theme(&mut self) {
        self.theme = (self.theme + 1) % self.themes.len().max(1);
        let n = self.theme().name.clone();
        self.say(format!("theme {n}"));
    }
}

/// The name of a new candidate: the SPEC §3 default names for target `both`.
pub fn candidate_name(atom: &str, add: bool, target: Target) -> String {
    let verb = if add { "add" } else { "remove" };
    match target {
        Target::Both => format!("{verb} {atom}"),
        Target::Robot => format!("{verb} {atom} for robot"),
        Target::Human => format!("{verb} {atom} for human"),
    }
}

/// Append an explorer-made candidate to a pair; false if its atom is not in F.
fn push_extra(pair: &mut Pair, e: &Extra) -> bool {
    let Some(id) = pair.grounding.table.id_by_name(&e.atom) else {
        return false;
    };
    let (add, remove) = if e.add {
        (vec![id], vec![])
    } else {
        (vec![], vec![id])
    };
    pair.modifications.push(Modification {
        name: e.name.clone(),
        description: Some("added in the explorer".into()),
        cost: 1,
        add,
        remove,
        target: e.target,
    });
    true
}
