//! The explorer's state and its reducer: every [`Event`] goes through [`App::handle`], which
//! changes the state and hands long work (bounds, searches, reloads) to background threads
//! whose results come back as events. Drawing only reads the state (see `ui`).

pub(crate) use super::model::Running;
use super::model::push_extra;
pub use super::model::{
    AtomRow, Bound, CANDIDATE_KINDS, Computed, Extra, FrontierState, Notice, Options, Overlay,
    PairInfo, Pane, SearchState, candidate_name,
};

use super::event::Event;
use super::history::History;
use super::source::{PairSource, Snapshot};
use super::theme::Theme;
use super::watch::Watcher;
use super::worker::{Clock, Worker};
use crate::design::{Outcome, SearchResult};
use crate::diag::Diagnostics;
use crate::engine::{Bounds, Engine, ExplicitEngine, Limits, PlanSet};
use crate::ground::{AtomId, Side};
use crate::pair::{Design, Limit, Pair, Target};
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use std::collections::BTreeSet;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::sync::mpsc::{Receiver, Sender, channel};
use std::time::{Duration, Instant};

/// The explorer.
pub struct App {
    pub(crate) source: PairSource,
    pub(crate) pair: Arc<Pair>,
    pub(crate) info: PairInfo,
    pub(crate) engine: Arc<ExplicitEngine>,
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
    /// The design frontier (`f`).
    pub(crate) frontier: FrontierState,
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
    /// The new candidates and the design as last written (or as loaded): `q` asks before
    /// quitting when the work differs from it.
    pub(crate) saved: (Vec<Extra>, Design),
    /// `q` was pressed once with unsaved work; a second `q` quits.
    pub(crate) quit_asked: bool,
    pub(crate) quit: bool,
    pub(crate) clock: Clock,
    /// The engine's limits and reachability search, from the options (the cancel flag is
    /// the worker's; the plan set is the engine's).
    pub(crate) limits: Limits,
    /// The engine was given its [`super::worker::Job::Warm`] (a new engine needs another).
    pub(crate) warmed: bool,
    pub(crate) memory: crate::limits::MemoryLimit,
    pub(crate) cancel: Arc<AtomicBool>,
    /// The text of every file at the last load attempt.
    pub(crate) seen: Snapshot,
    pub(crate) reloading: bool,
    pub(crate) reload_again: bool,
    pub(crate) reloads: usize,
    pub(crate) failed_reloads: usize,
    pub(crate) skipped_reloads: usize,
    pub(crate) tx: Sender<Event>,
    pub(crate) rx: Receiver<Event>,
    pub(crate) worker: Worker,
    pub(crate) watcher: Option<Watcher>,
    /// Where unwritten work goes on a signal or a panic (see `recovery`).
    pub(crate) recovery: Option<PathBuf>,
    /// Why the explorer stops, when not by `q`.
    pub(crate) stop: Option<super::stopping::Stop>,
    /// The pair's files are gone (moved or deleted): the status line says so.
    pub(crate) missing: Option<String>,
    /// When the explorer last looked for them (see `presence`).
    pub(crate) presence_checked: Option<Instant>,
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
        App::on_queue(channel(), source, pair, seen, themes, opts)
    }

    /// [`App::new`] on an event queue that already has senders (the terminal's input and
    /// signal threads, started before the pair had loaded).
    pub(crate) fn on_queue(
        (tx, rx): (Sender<Event>, Receiver<Event>),
        source: PairSource,
        pair: Pair,
        seen: Snapshot,
        themes: Vec<Theme>,
        opts: Options,
    ) -> App {
        let cancel = Arc::new(AtomicBool::new(false));
        let worker = Worker::spawn(tx.clone(), cancel.clone(), opts.clock);
        let pair = Arc::new(pair);
        let themes = if themes.is_empty() {
            Theme::cycle_from(Theme::default_theme())
        } else {
            themes
        };
        let limits = Limits {
            max_states: opts.max_states,
            memory: opts.memory,
            cancel: Some(cancel.clone()),
            reachability: opts.reachability,
            max_joint_nodes: opts.max_joint_nodes,
            auto_probe_states: opts.auto_probe_states,
            auto_joint_probes: opts.auto_joint_probes,
            ..Limits::default()
        };
        let mut app = App {
            source,
            info: PairInfo::of(&pair),
            engine: engine_for(&pair, &limits, opts.plans),
            limits,
            warmed: false,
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
            frontier: FrontierState::Idle,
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
            saved: (Vec::new(), Design::empty()),
            quit_asked: false,
            quit: false,
            clock: opts.clock,
            memory: opts.memory,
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
            recovery: None,
            stop: None,
            missing: None,
            presence_checked: None,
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
    /// What answered the current bounds ([`crate::engine::Engine::describe`]), once computed.
    pub fn engine_description(&self) -> Option<&str> {
        self.current
            .as_ref()
            .filter(|c| c.epoch == self.epoch)
            .map(|c| c.engine.as_str())
    }
    /// The reachability search the explorer's engine runs.
    pub fn reachability(&self) -> crate::engine::Reachability {
        self.limits.reachability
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
        self.running.as_ref().is_some_and(|r| !r.search && !r.warm)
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
        self.check_presence_now_and_then();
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
                {
                    if let SearchState::Running { progress: p, .. } = &mut self.search {
                        *p = Some(progress);
                    } else if let FrontierState::Running { progress: p, .. } = &mut self.frontier {
                        *p = Some(progress);
                    }
                }
            }
            Event::Files(paths) => {
                if self.watcher.as_ref().is_some_and(|w| w.concerns(&paths)) {
                    self.start_reload(false);
                }
                self.check_presence();
            }
            Event::WatchError(e) => self.say_error(format!("file watcher: {e}")),
            Event::Reloaded(r) => self.on_reloaded(*r),
            Event::Signal(s) => self.on_signal(s),
            // Only the loading screen waits for it; the explorer runs on a loaded pair.
            Event::Loaded(_) => {}
            Event::ThreadPanicked { thread, report } => self.on_thread_panicked(thread, report),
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
    pub(crate) fn install(&mut self, pair: Pair, changed: bool) {
        let pair = Arc::new(pair);
        self.info = PairInfo::of(&pair);
        self.engine = engine_for(&pair, &self.limits, self.plans());
        self.warmed = false;
        self.pair = pair;
        self.sel_mod = self
            .sel_mod
            .min(self.pair.modifications.len().saturating_sub(1));
        if changed {
            self.epoch += 1;
            // Atom ids of the old pair mean nothing in the new one.
            if matches!(
                self.overlay,
                Some(Overlay::Find { .. } | Overlay::NewCandidate { .. })
            ) {
                self.overlay = None;
            }
            self.sel_atom = 0;
            self.witness_scroll = 0;
        }
    }

    // ----- misc -----

    /// What would be lost by quitting now, in words; `None` when everything is written.
    pub(crate) fn unsaved(&self) -> Option<String> {
        let mut parts = Vec::new();
        let new = self
            .extras
            .iter()
            .filter(|e| !self.saved.0.contains(e))
            .count();
        if new > 0 {
            parts.push(format!(
                "{new} new candidate{}",
                if new == 1 { "" } else { "s" }
            ));
        }
        if self.design != self.saved.1 && !self.design.is_empty() {
            parts.push(format!("the design {{{}}}", self.design_names().join(", ")));
        }
        (!parts.is_empty()).then(|| parts.join(" and "))
    }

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

    pub fn plans(&self) -> PlanSet {
        self.engine.plans()
    }

    /// `p`: all plans, optimal plans only, plans within 1 of the optimum, and round again. A
    /// new engine over the same pair (the old one's cache holds the old plan set's states),
    /// and a new epoch so the bounds computed before count as stale; the search starts afresh.
    pub(crate) fn next_plans(&mut self) {
        const CYCLE: [PlanSet; 3] = [PlanSet::All, PlanSet::Optimal, PlanSet::Slack(1)];
        let plans = match CYCLE.iter().position(|&p| p == self.plans()) {
            Some(i) => CYCLE[(i + 1) % CYCLE.len()],
            None => PlanSet::All,
        };
        self.engine = engine_for(&self.pair, &self.limits, plans);
        self.warmed = false;
        self.epoch += 1;
        self.search = SearchState::Idle;
        if self.focus == Pane::Suggestions {
            self.focus = Pane::Mods;
        }
        self.request_bounds();
        self.say(format!("plans counted: {}", plans_label(plans)));
    }

    pub(crate) fn next_theme(&mut self) {
        self.theme = (self.theme + 1) % self.themes.len().max(1);
        let n = self.theme().name.clone();
        self.say(format!("theme {n}"));
    }
}

/// The explorer's engine over `pair`: the options' limits and reachability search (with the
/// worker's cancel flag), a plan set.
fn engine_for(pair: &Arc<Pair>, limits: &Limits, plans: PlanSet) -> Arc<ExplicitEngine> {
    Arc::new(ExplicitEngine::new(
        pair.clone(),
        Limits {
            plans,
            ..limits.clone()
        },
    ))
}

/// `--engine`'s word for a reachability search.
pub fn reachability_label(r: crate::engine::Reachability) -> &'static str {
    match r {
        crate::engine::Reachability::Explicit => "explicit",
        crate::engine::Reachability::Symbolic => "symbolic",
        crate::engine::Reachability::Auto => "auto",
    }
}

/// How the explorer names a plan set.
pub fn plans_label(p: PlanSet) -> String {
    match p {
        PlanSet::All => "all plans".into(),
        PlanSet::Optimal => "optimal plans only".into(),
        PlanSet::CostAtMost(c) => format!("plans of cost ≤ {c}"),
        PlanSet::Slack(s) => format!("plans within {s} of the optimum"),
    }
}
