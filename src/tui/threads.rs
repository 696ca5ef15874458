//! The explorer's background threads: one stack size for all of them, and panic reports
//! with the panic's location.
//!
//! A thread's default stack is 2 MiB, a quarter of the main thread's usual 8 MiB: input the
//! CLI reads on the main thread would overflow the same reader on a background thread, and a
//! stack overflow is not a panic — it aborts the process, raw terminal and unwritten work
//! included. So every thread that reads, grounds or computes on the user's input gets
//! [`STACK_SIZE`], more than the main thread has.

use std::any::Any;
use std::cell::RefCell;
use std::io;
use std::thread::{Builder, JoinHandle};

/// The stack of every thread that parses or computes on the user's input: 16 MiB.
pub const STACK_SIZE: usize = 16 << 20;

/// Spawn a named thread with the explorer's stack size.
pub fn spawn<F, T>(name: &str, body: F) -> io::Result<JoinHandle<T>>
where
    F: FnOnce() -> T + Send + 'static,
    T: Send + 'static,
{
    Builder::new()
        .name(name.into())
        .stack_size(STACK_SIZE)
        .spawn(body)
}

thread_local! {
    /// The last panic on this thread, with its location, as the panic hook saw it.
    static LAST_PANIC: RefCell<Option<String>> = const { RefCell::new(None) };
}

/// Called from the panic hook: remember `message at location` for [`panic_report`].
pub(crate) fn note_panic(info: &std::panic::PanicHookInfo<'_>) {
    let msg = payload_message(info.payload());
    let report = match info.location() {
        Some(l) => format!("{msg} at {}:{}:{}", l.file(), l.line(), l.column()),
        None => msg,
    };
    LAST_PANIC.with(|p| *p.borrow_mut() = Some(report));
}

/// What a caught panic said, with its location when the explorer's panic hook noted it on
/// this thread (it is installed while the terminal is in explorer mode).
pub fn panic_report(payload: &(dyn Any + Send)) -> String {
    LAST_PANIC
        .with(|p| p.borrow_mut().take())
        .unwrap_or_else(|| payload_message(payload))
}

fn payload_message(p: &(dyn Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}
