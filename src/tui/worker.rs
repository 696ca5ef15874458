//! The background worker: one thread that computes bounds and runs design searches, so the
//! event loop never waits on the engine.
//!
//! Every job gets a generation number. Submitting a job raises the shared cancel flag (the
//! engine and the search both poll it), so a job still running stops early; the worker then
//! skips every queued job but the newest. The event loop only accepts the result whose
//! generation it last submitted, so a superseded result can never overwrite a newer one.
//!
//! The worker lowers the flag when it starts a job; `cancelled_upto` keeps a cancel that
//! arrives before that moment (Esc right after `s`) from being lost.

use super::event::{Done, Event, JobOutcome};
use super::threads::panic_report;
use crate::design::frontier::{self, FrontierConfig};
use crate::design::{self, SearchConfig};
use crate::engine::{Engine, ExplicitEngine};
use crate::ground::Side;
use crate::pair::Design;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, Sender, channel};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How often the search may report progress (the event loop redraws on each report).
const PROGRESS_EVERY: Duration = Duration::from_millis(40);

/// Measures job durations. Tests freeze it so nothing they see depends on wall time.
#[derive(Clone, Copy, Debug)]
pub enum Clock {
    System,
    /// Every duration reads as zero.
    Frozen(Instant),
}

impl Clock {
    pub fn now(self) -> Instant {
        match self {
            Clock::System => Instant::now(),
            Clock::Frozen(t) => t,
        }
    }
    pub fn since(self, t: Instant) -> Duration {
        self.now().saturating_duration_since(t)
    }
}

/// What the worker can be asked to do.
pub enum Job {
    Bounds {
        engine: Arc<ExplicitEngine>,
        design: Design,
    },
    Search {
        engine: Arc<ExplicitEngine>,
        config: SearchConfig,
    },
    Frontier {
        engine: Arc<ExplicitEngine>,
        config: FrontierConfig,
    },
    /// Build what the engine builds once per model (the symbolic fixpoint over every design)
    /// before a toggle needs it: each model is asked for a design one toggle away that
    /// changes its initial state. A toggle supersedes it like any job.
    Warm { engine: Arc<ExplicitEngine> },
}

/// The event loop's handle on the worker thread.
pub struct Worker {
    jobs: Option<Sender<(u64, Job)>>,
    cancel: Arc<AtomicBool>,
    /// Every job up to this generation is cancelled.
    cancelled_upto: Arc<AtomicU64>,
    generation: u64,
    thread: Option<JoinHandle<()>>,
}

impl Worker {
    /// Start the worker; results go to `events`. `cancel` must be the flag the engines were
    /// built with.
    pub fn spawn(events: Sender<Event>, cancel: Arc<AtomicBool>, clock: Clock) -> Worker {
        let (tx, rx) = channel();
        let flag = cancel.clone();
        let cancelled_upto = Arc::new(AtomicU64::new(0));
        let upto = cancelled_upto.clone();
        let thread =
            super::threads::spawn("gsd-worker", move || work(rx, events, flag, upto, clock)).ok();
        Worker {
            jobs: Some(tx),
            cancel,
            cancelled_upto,
            generation: 0,
            thread,
        }
    }

    /// Queue a job that supersedes whatever runs; returns its generation.
    pub fn submit(&mut self, job: Job) -> u64 {
        self.cancelled_upto.store(self.generation, Ordering::SeqCst);
        self.generation += 1;
        self.cancel.store(true, Ordering::SeqCst);
        if let Some(tx) = &self.jobs {
            let _ = tx.send((self.generation, job));
        }
        self.generation
    }

    /// Stop the running job without queuing another.
    pub fn cancel(&self) {
        self.cancelled_upto.store(self.generation, Ordering::SeqCst);
        self.cancel.store(true, Ordering::SeqCst);
    }

    pub fn cancel_flag(&self) -> &Arc<AtomicBool> {
        &self.cancel
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        self.cancel.store(true, Ordering::SeqCst);
        self.jobs.take();
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn work(
    rx: Receiver<(u64, Job)>,
    events: Sender<Event>,
    cancel: Arc<AtomicBool>,
    cancelled_upto: Arc<AtomicU64>,
    clock: Clock,
) {
    while let Ok(mut next) = rx.recv() {
        // Only the newest queued job matters: the others were superseded while queued.
        while let Ok(newer) = rx.try_recv() {
            next = newer;
        }
        let (generation, job) = next;
        cancel.store(false, Ordering::SeqCst);
        if cancelled_upto.load(Ordering::SeqCst) >= generation {
            cancel.store(true, Ordering::SeqCst);
        }
        let start = clock.now();
        let outcome = catch_unwind(AssertUnwindSafe(|| run(job, generation, &events)))
            .unwrap_or_else(|p| JobOutcome::Panicked(panic_report(p.as_ref())));
        let done = Done {
            generation,
            took: clock.since(start),
            outcome,
        };
        if events.send(Event::Done(Box::new(done))).is_err() {
            return;
        }
    }
}

fn run(job: Job, generation: u64, events: &Sender<Event>) -> JobOutcome {
    match job {
        Job::Bounds { engine, design } => {
            let result = Box::new(engine.bounds(&design));
            JobOutcome::Bounds {
                design,
                result,
                engine: engine.describe(),
            }
        }
        Job::Search { engine, config } => {
            let mut report = reporter(generation, events);
            JobOutcome::Search(design::search(engine.as_ref(), &config, &mut report))
        }
        Job::Frontier { engine, config } => {
            let mut report = reporter(generation, events);
            JobOutcome::Frontier(frontier::frontier(engine.as_ref(), &config, &mut report))
        }
        Job::Warm { engine } => {
            let pair = engine.pair();
            for side in [Side::Human, Side::Robot] {
                let init = pair.initial_state(side, &Design::empty());
                let neighbour = (0..pair.modifications.len() as u32)
                    .map(|i| Design::empty().toggled(i))
                    .find(|d| pair.initial_state(side, d) != init);
                if let Some(d) = neighbour {
                    // Only the side effect counts; an error shows when that design is asked.
                    let _ = engine.final_states(side, &d);
                }
            }
            JobOutcome::Warm
        }
    }
}

/// A progress callback that sends at most one report per [`PROGRESS_EVERY`].
fn reporter(generation: u64, events: &Sender<Event>) -> impl FnMut(&design::Progress) + '_ {
    let mut last: Option<Instant> = None;
    move |p: &design::Progress| {
        if last.is_none_or(|t| t.elapsed() >= PROGRESS_EVERY) {
            last = Some(Instant::now());
            let _ = events.send(Event::Progress {
                generation,
                progress: p.clone(),
            });
        }
    }
}
