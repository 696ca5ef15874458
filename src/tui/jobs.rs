//! The explorer's side of the worker: what to compute, and what to do with a result.

use super::app::App;
use super::event::{Done, JobOutcome};
use super::model::{Computed, FrontierState, Pane, Running, SearchState};
use super::worker::Job;
use crate::design::SearchConfig;
use crate::engine::{Engine, EngineError};

impl App {
    pub(crate) fn request_bounds(&mut self) {
        let generation = self.worker.submit(Job::Bounds {
            engine: self.engine.clone(),
            design: self.design.clone(),
        });
        if matches!(self.search, SearchState::Running { .. }) {
            self.search = SearchState::Failed("cancelled: the design changed".into());
        }
        if matches!(self.frontier, FrontierState::Running { .. }) {
            self.frontier = FrontierState::Failed("cancelled: the pair changed".into());
        }
        self.running = Some(Running {
            generation,
            search: false,
            warm: false,
            started: self.clock.now(),
        });
    }

    /// Compute the current design's bounds unless they are known or being computed.
    pub(crate) fn ensure_bounds(&mut self) {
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
            memory: self.memory,
            max_states: self.limits.max_states,
            ..SearchConfig::default()
        };
        if matches!(self.frontier, FrontierState::Running { .. }) {
            // Its result will never be read: the search supersedes it.
            self.frontier = FrontierState::Failed("cancelled: the search started".into());
        }
        let generation = self.worker.submit(Job::Search {
            engine: self.engine.clone(),
            config,
        });
        let started = self.clock.now();
        self.running = Some(Running {
            generation,
            search: true,
            warm: false,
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

    pub(crate) fn on_done(&mut self, done: Done) {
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
            JobOutcome::Bounds {
                design,
                result,
                engine,
            } => {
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
                        engine,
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
            JobOutcome::Frontier(r) => self.on_frontier(r, done.took),
            JobOutcome::Warm => {}
            JobOutcome::Panicked(msg) => {
                self.say_error(format!("internal error in the worker: {msg}"));
                // A fresh engine, in case the panic left its cache poisoned.
                let pair = (*self.pair).clone();
                self.install(pair, false);
                if matches!(self.search, SearchState::Running { .. }) {
                    self.search = SearchState::Failed(format!("internal error: {msg}"));
                }
                if matches!(self.frontier, FrontierState::Running { .. }) {
                    self.frontier = FrontierState::Failed(format!("internal error: {msg}"));
                }
                // Do not retry the design that panicked: that would loop.
                self.current = Some(Computed {
                    design: self.design.clone(),
                    names: self.design_names(),
                    result: Err(EngineError::Cancelled),
                    took: done.took,
                    epoch: self.epoch,
                    engine: self.engine.describe(),
                });
            }
        }
        self.ensure_bounds();
        self.warm_engine();
    }

    /// Once the first bounds are in and the worker is idle, let a symbolic or automatic
    /// engine build its fixpoint over every design for both models, so that no later toggle
    /// waits for it (each model's is otherwise built when a design first changes its state).
    pub(crate) fn warm_engine(&mut self) {
        if self.warmed
            || self.running.is_some()
            || self.limits.reachability == crate::engine::Reachability::Explicit
            // A plan subset is searched explicitly whatever the engine: nothing to build.
            || self.plans() != crate::engine::PlanSet::All
        {
            return;
        }
        self.warmed = true;
        let generation = self.worker.submit(Job::Warm {
            engine: self.engine.clone(),
        });
        self.running = Some(Running {
            generation,
            search: false,
            warm: true,
            started: self.clock.now(),
        });
    }
}
