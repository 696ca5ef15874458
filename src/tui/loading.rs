//! The start-up load on a background thread, so the screen shows what is happening while a
//! large manifest loads (10,000 candidates take seconds): "loading pair.toml…" with a spinner
//! and the time so far. The thread has the explorer's stack size, and a panic in the loader
//! comes back as a diagnostic instead of a dead screen.

use super::event::Event;
use super::source::{PairSource, Snapshot};
use super::theme::Theme;
use super::threads;
use crate::diag::{Diagnostic, Diagnostics};
use crate::pair::Pair;
use ratatui::Frame;
use ratatui::layout::{Alignment, Rect};
use ratatui::text::Line;
use ratatui::widgets::{Block, Paragraph};
use std::sync::mpsc::Sender;
use std::time::Duration;

/// What the start-up load gives: the pair (or why not) and the text of the files read.
pub type Loaded = (Result<Pair, Diagnostics>, Snapshot);

/// Load `source` on its own thread; the result arrives as [`Event::Loaded`].
pub fn start(source: PairSource, events: Sender<Event>) -> std::io::Result<()> {
    threads::spawn("gsd-load", move || {
        let load = std::panic::AssertUnwindSafe(|| source.load());
        let loaded = std::panic::catch_unwind(load).unwrap_or_else(|p| {
            let report = threads::panic_report(p.as_ref());
            let d = Diagnostic::plain(format!("internal error while loading (a panic: {report})"));
            (Err(d.into()), Snapshot::new())
        });
        let _ = events.send(Event::Loaded(Box::new(loaded)));
    })
    .map(|_| ())
}

/// What the loading screen names: the manifest or folder, or the bundled sample.
pub fn label(source: &PairSource) -> String {
    match source {
        PairSource::Embedded => "the bundled greenhouse sample".into(),
        PairSource::Manifest(p) => p.display().to_string(),
        PairSource::Files(f, _) => f.robot_problem.display().to_string(),
    }
}

const SPINNER: [&str; 10] = ["⠋", "⠙", "⠹", "⠸", "⠼", "⠴", "⠦", "⠧", "⠇", "⠏"];

/// The loading screen: spinner, what is loading, the time so far, and how to quit.
pub fn draw(frame: &mut Frame, theme: &Theme, what: &str, elapsed: Duration) {
    let st = &theme.styles;
    let area = frame.area();
    frame.render_widget(Block::default().style(st.text), area);
    let spin = SPINNER[(elapsed.as_millis() / 100) as usize % SPINNER.len()];
    let lines = vec![
        Line::styled(
            format!(
                "{spin} loading {what}… {}",
                super::ui::human_duration(elapsed)
            ),
            st.busy,
        ),
        Line::styled("q quits", st.muted),
    ];
    let h = (lines.len() as u16).min(area.height);
    let y = area.y + area.height.saturating_sub(h) / 2;
    frame.render_widget(
        Paragraph::new(lines).alignment(Alignment::Center),
        Rect::new(area.x, y, area.width, h),
    );
}
