//! Reloading the pair when its files change: in the background, skipped when no file's text
//! changed, keeping the design by modification name and the last good pair on failure.

use super::app::App;
use super::event::{Event, Reload};
use super::model::{Pane, SearchState, push_extra};
use super::source::Snapshot;
use crate::diag::Diagnostic;
use std::path::PathBuf;

impl App {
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
        let spawned =
            super::threads::spawn("gsd-reload", move || {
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
                    .unwrap_or_else(|p| Reload::Failed {
                        errors: Diagnostic::plain(format!(
                            "internal error while reloading (a panic: {})",
                            super::threads::panic_report(p.as_ref())
                        ))
                        .into(),
                        seen: Snapshot::new(),
                    });
                let _ = tx.send(Event::Reloaded(Box::new(r)));
            });
        if spawned.is_err() {
            self.reloading = false;
            self.say_error("cannot start a reload thread");
        }
    }

    pub(crate) fn on_reloaded(&mut self, r: Reload) {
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
}
