//! How the explorer stops without losing work: the recovery file written on a signal or a
//! panic, offered back at the next start, and deleted once the work is written or dropped.

use super::app::App;
use super::model::{Overlay, push_extra};
use super::recovery::{self, Recovered};
use std::path::{Path, PathBuf};

/// Why the explorer is stopping other than by the user's `q`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Stop {
    /// SIGTERM, SIGINT or SIGHUP, by number.
    Signal(i32),
    /// A thread the explorer cannot run without (terminal input) panicked.
    Fatal(String),
}

impl App {
    /// Use this recovery file (`None`: none; the default, so tests never touch the user's
    /// state folder). [`crate::tui::run`] sets [`recovery::path_for`] the pair.
    pub fn set_recovery_file(&mut self, path: Option<PathBuf>) {
        self.recovery = path;
    }

    pub fn recovery_file(&self) -> Option<&Path> {
        self.recovery.as_deref()
    }

    /// Why the explorer stops, when not by `q`.
    pub fn stop_reason(&self) -> Option<&Stop> {
        self.stop.as_ref()
    }

    /// If the recovery file holds work for this pair, ask whether to restore it.
    pub fn offer_recovery(&mut self) {
        let Some(path) = self.recovery.clone() else {
            return;
        };
        match recovery::load(&path) {
            Ok(Some(r)) if r.pair == recovery::pair_key(&self.source) => {
                self.overlay = Some(Overlay::Restore(Box::new(r)));
            }
            Ok(_) => {}
            Err(e) => self.say_error(format!("recovery file unreadable, kept: {e}")),
        }
    }

    /// Save the unwritten work to the recovery file, if there is any work and a file; the
    /// path written.
    pub fn save_recovery(&self) -> Result<Option<PathBuf>, String> {
        let Some(path) = &self.recovery else {
            return Ok(None);
        };
        if self.unsaved().is_none() {
            return Ok(None);
        }
        let r = Recovered {
            pair: recovery::pair_key(&self.source),
            saved_at: recovery::now(),
            design: self.design_names(),
            candidates: self.extras.clone(),
        };
        recovery::save(path, &r)
            .map(|()| Some(path.clone()))
            .map_err(|e| format!("cannot write the recovery file {}: {e}", path.display()))
    }

    /// The work is written or deliberately dropped: the recovery file goes.
    pub(crate) fn discard_recovery(&mut self) {
        if let Some(path) = &self.recovery
            && let Err(e) = recovery::discard(path)
        {
            let msg = format!("cannot delete the recovery file {}: {e}", path.display());
            self.say_error(msg);
        }
    }

    /// `y` on the offer: the saved candidates join the checklist and the design is set. The
    /// file stays until the work is written (`w`) or dropped (`q`), so a second stop before
    /// that still finds it.
    pub(crate) fn restore(&mut self, r: &Recovered) {
        let mut pair = (*self.pair).clone();
        let mut lost = Vec::new();
        for e in &r.candidates {
            if pair.modification_id(&e.name).is_some() {
                continue;
            }
            if push_extra(&mut pair, e) {
                self.extras.push(e.clone());
            } else {
                lost.push(e.name.clone());
            }
        }
        self.install(pair, false);
        let design = self.design_from_names(&r.design);
        let missing: Vec<&str> = r
            .design
            .iter()
            .filter(|n| self.pair.modification_id(n).is_none())
            .map(String::as_str)
            .collect();
        let mut msg = format!(
            "restored the design {} from {}",
            super::ui::design_label(&r.design),
            recovery::utc_label(r.saved_at)
        );
        if !missing.is_empty() || !lost.is_empty() {
            let mut gone: Vec<&str> = missing;
            gone.extend(lost.iter().map(String::as_str));
            msg.push_str(&format!("; not in the pair any more: {}", gone.join(", ")));
        }
        self.set_design(design, true);
        self.say(msg);
    }

    /// A signal: stop, the caller saves the work.
    pub(crate) fn on_signal(&mut self, signal: i32) {
        self.stop = Some(Stop::Signal(signal));
        self.quit = true;
    }

    /// A thread the explorer needs panicked: stop like on a signal; a thread it can do
    /// without (the file watcher) only costs a message.
    pub(crate) fn on_thread_panicked(&mut self, thread: &str, report: String) {
        if thread == "input" {
            self.stop = Some(Stop::Fatal(format!(
                "the {thread} thread panicked: {report}"
            )));
            self.quit = true;
        } else {
            self.say_error(format!(
                "internal error in the {thread} thread (a panic: {report}); the last good state stays"
            ));
        }
    }
}
