//! SIGTERM, SIGINT and SIGHUP while the explorer runs: each becomes an [`Event::Signal`] so
//! the event loop saves the unwritten work and leaves through the ordinary way out, which
//! restores the terminal. (In raw mode Ctrl-C is a key, not SIGINT; a SIGINT comes from
//! `kill -INT`.) Should the event loop not get there within [`GRACE`], this thread restores
//! the terminal itself and exits with the signal's code.

use super::event::Event;
use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
use signal_hook::iterator::{Handle, Signals};
use std::io::Write;
use std::sync::mpsc::Sender;
use std::thread::JoinHandle;
use std::time::Duration;

/// How long the event loop has to save the work and leave after a signal.
pub const GRACE: Duration = Duration::from_secs(3);

/// The exit code of a process stopped by `signal`: 128 + its number, as shells report it.
pub fn exit_code(signal: i32) -> i32 {
    128 + signal
}

/// The signal's name, for messages.
pub fn name(signal: i32) -> String {
    match signal {
        SIGTERM => "SIGTERM".into(),
        SIGINT => "SIGINT".into(),
        SIGHUP => "SIGHUP".into(),
        n => format!("signal {n}"),
    }
}

/// Catches the signals while it lives.
pub struct SignalWatch {
    handle: Handle,
    thread: Option<JoinHandle<()>>,
}

impl SignalWatch {
    pub fn start(events: Sender<Event>) -> std::io::Result<SignalWatch> {
        let mut signals = Signals::new([SIGTERM, SIGINT, SIGHUP])?;
        let handle = signals.handle();
        let thread = super::threads::spawn("gsd-signals", move || {
            if let Some(sig) = signals.forever().next() {
                if events.send(Event::Signal(sig)).is_err() {
                    return;
                }
                std::thread::sleep(GRACE);
                // Still running: the event loop is stuck. Leave anyway, terminal restored.
                super::terminal::restore();
                // Not `eprintln!`: after SIGHUP the terminal is gone and it would panic.
                let _ = writeln!(
                    std::io::stderr(),
                    "gsd: stopped by {} (the explorer did not stop within {} s)",
                    name(sig),
                    GRACE.as_secs()
                );
                std::process::exit(exit_code(sig));
            }
        })?;
        Ok(SignalWatch {
            handle,
            thread: Some(thread),
        })
    }
}

impl Drop for SignalWatch {
    fn drop(&mut self) {
        self.handle.close();
        if let Some(t) = self.thread.take() {
            // After a signal the thread sleeps out its grace period; don't wait for it.
            if t.is_finished() {
                let _ = t.join();
            }
        }
    }
}
