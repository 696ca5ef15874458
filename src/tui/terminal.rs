//! The real terminal: raw mode, the alternate screen and mouse capture, restored on every way
//! out (normal exit, error, panic), and the input thread that feeds terminal events into the
//! explorer's queue.

use super::event::Event;
use crossterm::event::{self as ct, DisableMouseCapture, EnableMouseCapture, KeyEventKind};
use crossterm::execute;
use crossterm::terminal::{
    EnterAlternateScreen, LeaveAlternateScreen, disable_raw_mode, enable_raw_mode,
};
use ratatui::Terminal;
use ratatui::backend::CrosstermBackend;
use std::io::{Stdout, stdout};
use std::panic::PanicHookInfo;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Sender;
use std::thread::{JoinHandle, ThreadId};
use std::time::Duration;

type Hook = Box<dyn Fn(&PanicHookInfo<'_>) + Sync + Send + 'static>;

/// Undo everything [`Session::enter`] did; safe to call more than once.
pub(crate) fn restore() {
    let _ = disable_raw_mode();
    let _ = execute!(
        stdout(),
        DisableMouseCapture,
        LeaveAlternateScreen,
        crossterm::cursor::Show
    );
}

/// The terminal in explorer mode; dropping it restores the terminal and the panic hook.
pub struct Session {
    pub terminal: Terminal<CrosstermBackend<Stdout>>,
    previous_hook: Option<Arc<Hook>>,
}

impl Session {
    pub fn enter() -> std::io::Result<Session> {
        // The hook goes in first, so a panic anywhere below still restores the terminal.
        let previous: Arc<Hook> = Arc::new(std::panic::take_hook());
        let ui_thread: ThreadId = std::thread::current().id();
        let prev = previous.clone();
        std::panic::set_hook(Box::new(move |info| {
            // Worker and reload threads catch their panics and report them on screen; only a
            // panic of the UI thread ends the explorer, so only then is the terminal restored
            // and the message printed.
            super::threads::note_panic(info);
            if std::thread::current().id() == ui_thread {
                restore();
                prev(info);
            }
        }));
        let mut session = Session {
            terminal: Terminal::new(CrosstermBackend::new(stdout()))?,
            previous_hook: Some(previous),
        };
        enable_raw_mode()?;
        execute!(stdout(), EnterAlternateScreen, EnableMouseCapture)?;
        session.terminal.clear()?;
        Ok(session)
    }
}

impl Drop for Session {
    fn drop(&mut self) {
        restore();
        if let Some(prev) = self.previous_hook.take() {
            std::panic::set_hook(Box::new(move |info| prev(info)));
        }
    }
}

/// Reads terminal events on its own thread and forwards them to the queue.
pub struct Input {
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl Input {
    pub fn spawn(events: Sender<Event>) -> Input {
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        let thread = std::thread::Builder::new()
            .name("gsd-input".into())
            .spawn(move || {
                let read = || forward_input(&flag, &events);
                if let Err(p) = std::panic::catch_unwind(std::panic::AssertUnwindSafe(read)) {
                    let _ = events.send(Event::ThreadPanicked {
                        thread: "input",
                        report: super::threads::panic_report(p.as_ref()),
                    });
                }
            })
            .ok();
        Input { stop, thread }
    }
}

/// Forward terminal events until `stop` is raised or the queue is gone.
fn forward_input(stop: &AtomicBool, events: &Sender<Event>) {
    while !stop.load(Ordering::Relaxed) {
        match ct::poll(Duration::from_millis(100)) {
            Ok(true) => {}
            Ok(false) => continue,
            Err(_) => break,
        }
        let ev = match ct::read() {
            Ok(ct::Event::Key(k)) if k.kind != KeyEventKind::Release => Event::Key(k),
            Ok(ct::Event::Mouse(m)) => Event::Mouse(m),
            Ok(ct::Event::Resize(w, h)) => Event::Resize(w, h),
            Ok(_) => continue,
            Err(_) => break,
        };
        if events.send(ev).is_err() {
            break;
        }
    }
}

/// How long dropping [`Input`] waits for its thread: a poll round and some.
const INPUT_JOIN: Duration = Duration::from_millis(300);

impl Drop for Input {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        // After SIGHUP the terminal is gone and crossterm's read may never return: wait a
        // little, then leave the thread behind rather than hang the way out.
        if let Some(t) = self.thread.take() {
            let end = std::time::Instant::now() + INPUT_JOIN;
            while !t.is_finished() && std::time::Instant::now() < end {
                std::thread::sleep(Duration::from_millis(10));
            }
            if t.is_finished() {
                let _ = t.join();
            }
        }
    }
}
