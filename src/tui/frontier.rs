//! `f`: the design frontier (SPEC §7) in the explorer. It is computed by the worker like the
//! design search (off the UI thread, with progress, Esc cancels); the overlay then lists the
//! points and `Enter` applies the selected point's first design as applying a found design
//! does, on the undo stack.

use super::app::{App, FrontierState, Overlay, Running, SearchState};
use super::worker::Job;
use crate::design::SearchError;
use crate::design::frontier::{Frontier, FrontierConfig, Point};
use crate::engine::EngineError;
use crossterm::event::KeyCode;
use std::time::Duration;

impl App {
    /// The frontier computed for the pair as it is now (same load, plan set, candidates).
    pub fn frontier(&self) -> Option<&Frontier> {
        match &self.frontier {
            FrontierState::Done {
                frontier,
                epoch,
                candidates,
                ..
            } if *epoch == self.epoch && *candidates == self.pair.modifications.len() => {
                Some(frontier)
            }
            _ => None,
        }
    }

    pub fn frontier_state(&self) -> &FrontierState {
        &self.frontier
    }

    /// `f`: open the overlay, computing the frontier unless it is known for this pair.
    pub(crate) fn open_frontier(&mut self) {
        // Known already: open on the current design's point, if it has one.
        if self.frontier().is_some() {
            let sel = self.frontier_point_of_design().unwrap_or(0);
            self.overlay = Some(Overlay::Frontier { sel });
            return;
        }
        self.overlay = Some(Overlay::Frontier { sel: 0 });
        if matches!(self.frontier, FrontierState::Running { .. }) {
            return;
        }
        if matches!(self.search, SearchState::Running { .. }) {
            // One worker: the frontier supersedes the search.
            self.search = SearchState::Failed("cancelled: the frontier started".into());
        }
        let config = FrontierConfig {
            cancel: Some(self.cancel.clone()),
            memory: self.memory,
            ..FrontierConfig::default()
        };
        let generation = self.worker.submit(Job::Frontier {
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
        self.frontier = FrontierState::Running {
            started,
            progress: None,
            epoch: self.epoch,
            candidates: self.pair.modifications.len(),
        };
    }

    pub(crate) fn on_frontier(&mut self, r: Result<Frontier, SearchError>, took: Duration) {
        // The status line reports bounds and searches; the overlay reports the frontier.
        self.last_job = Some((false, took));
        // The pair it was computed for: a candidate added since makes it stale at once.
        let (epoch, candidates) = match &self.frontier {
            FrontierState::Running {
                epoch, candidates, ..
            } => (*epoch, *candidates),
            _ => (self.epoch, self.pair.modifications.len()),
        };
        self.frontier = match r {
            Ok(frontier) => FrontierState::Done {
                frontier,
                took,
                epoch,
                candidates,
            },
            Err(SearchError::Engine(EngineError::Cancelled)) => {
                FrontierState::Failed("cancelled".into())
            }
            Err(e) => FrontierState::Failed(e.to_string()),
        };
    }

    /// A key while the overlay is open; whether it stays open.
    pub(crate) fn frontier_key(&mut self, code: KeyCode, sel: &mut usize) -> bool {
        let n = self.frontier().map_or(0, |f| f.points.len());
        match code {
            KeyCode::Esc | KeyCode::Char('q') | KeyCode::Char('f') => {
                if matches!(self.frontier, FrontierState::Running { .. }) {
                    self.worker.cancel();
                    self.say("cancelling the frontier…");
                }
                false
            }
            KeyCode::Up | KeyCode::Char('k') => {
                *sel = sel.saturating_sub(1);
                true
            }
            KeyCode::Down | KeyCode::Char('j') => {
                *sel = (*sel + 1).min(n.saturating_sub(1));
                true
            }
            KeyCode::Home => {
                *sel = 0;
                true
            }
            KeyCode::End => {
                *sel = n.saturating_sub(1);
                true
            }
            KeyCode::Enter => {
                let first = self
                    .frontier()
                    .and_then(|f| f.points.get(*sel))
                    .and_then(|p| p.designs.first().cloned());
                match first {
                    Some(d) => {
                        let names = self.pair.design_names(&d).join(", ");
                        self.set_design(d, true);
                        self.say(format!(
                            "applied {{{names}}} from the frontier: toggle further by hand, u undoes"
                        ));
                        false
                    }
                    None => true,
                }
            }
            _ => true,
        }
    }

    /// The frontier point the current design has, if its bounds are known and it is on it.
    pub fn frontier_point_of_design(&self) -> Option<usize> {
        let f = self.frontier()?;
        f.points
            .iter()
            .position(|p: &Point| p.designs.contains(&self.design))
    }
}
