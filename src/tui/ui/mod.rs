//! Drawing. Everything here reads the [`App`] immutably and writes a ratatui frame; what goes
//! where is decided once by [`layout::Areas`].

mod bounds;
pub use bounds::max_scroll;
mod frontier;
pub mod layout;
mod panes;
mod popups;

use super::app::{App, Bound, FrontierState, SearchState};
use super::keys::{self, Action};
use super::source::short_path;
use crate::engine::Status;
use layout::{Areas, MIN_HEIGHT, MIN_WIDTH};
use ratatui::Frame;
use ratatui::layout::{Alignment, Rect};
use ratatui::style::Style;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Borders, Paragraph, Wrap};
use std::time::Duration;

/// Draw the whole screen.
pub fn draw(frame: &mut Frame, app: &App) {
    let area = frame.area();
    let st = &app.theme().styles;
    frame.render_widget(Block::default().style(st.text), area);
    let areas = Areas::compute(area, app);
    if areas.too_small {
        too_small(frame, app, area);
        return;
    }
    header(frame, app, areas.header);
    panes::mods(frame, app, &areas);
    panes::found(frame, app, &areas);
    panes::atoms(frame, app, &areas);
    bounds::bounds(frame, app, areas.bounds);
    match areas.witness_upper {
        Some(upper) => {
            bounds::witness(frame, app, areas.witness, Bound::Lower, true);
            bounds::witness(frame, app, upper, Bound::Upper, true);
        }
        None => bounds::witness(frame, app, areas.witness, app.bound, false),
    }
    if let Some(d) = areas.details {
        panes::details(frame, app, d);
    }
    if let Some(d) = areas.diagnostics {
        popups::diagnostics(frame, app, d);
    }
    status(frame, app, areas.status);
    popups::overlay(frame, app, area);
}

fn too_small(frame: &mut Frame, app: &App, area: Rect) {
    let st = &app.theme().styles;
    let text = vec![
        Line::styled("terminal too small", st.error),
        Line::raw(format!(
            "{}×{} here; the explorer needs at least {MIN_WIDTH}×{MIN_HEIGHT}",
            area.width, area.height
        )),
        Line::raw("(enlarge the window; q quits)"),
    ];
    let h = (text.len() as u16).min(area.height);
    let y = area.y + area.height.saturating_sub(h) / 2;
    frame.render_widget(
        Paragraph::new(text)
            .alignment(Alignment::Center)
            .wrap(Wrap { trim: true }),
        Rect::new(area.x, y, area.width, h),
    );
}

/// A pane's border block, highlighted when it has the keyboard.
pub(crate) fn pane_block<'a>(app: &App, title: Line<'a>, focused: bool) -> Block<'a> {
    let st = &app.theme().styles;
    Block::default()
        .borders(Borders::ALL)
        .border_style(if focused { st.border_focus } else { st.border })
        .title(title)
}

/// A duration as people read it.
pub fn human_duration(d: Duration) -> String {
    let us = d.as_micros();
    if us < 1000 {
        format!("{:.1} ms", us as f64 / 1000.0)
    } else if us < 10_000_000 {
        let ms = us as f64 / 1000.0;
        if ms < 1000.0 {
            format!("{ms:.1} ms")
        } else {
            format!("{:.2} s", ms / 1000.0)
        }
    } else {
        format!("{:.0} s", d.as_secs_f64())
    }
}

fn header(frame: &mut Frame, app: &App, area: Rect) {
    let th = app.theme();
    let (st, sy) = (&th.styles, &th.symbols);
    let pair = app.pair();
    let files = &pair.files;
    let short = |p: &std::path::Path| short_path(p, files);
    let mut l1 = vec![
        Span::styled(format!(" {} ", pair.name), st.title),
        Span::styled(format!(" {} ", sy.robot), st.robot),
        Span::raw(format!(
            "{} + {}",
            short(&files.robot_domain),
            short(&files.robot_problem)
        )),
        Span::styled(format!("  {} ", sy.human), st.human),
        Span::raw(format!(
            "{} + {}",
            short(files.human_domain()),
            short(&files.human_problem)
        )),
    ];
    let used: usize = l1.iter().map(Span::width).sum();
    if app.source.is_embedded() && used + 11 <= area.width as usize {
        l1.push(Span::styled("  (bundled)", st.muted));
    }
    let used: usize = l1.iter().map(Span::width).sum();
    if let Some(d) = &pair.description
        && (area.width as usize).saturating_sub(used) >= 24
    {
        l1.push(Span::styled(format!("  — {d}"), st.muted));
    }
    frame.render_widget(
        Paragraph::new(vec![
            Line::from(l1),
            Line::from(counts_line(app, area.width)),
        ]),
        area,
    );
}

/// The header's second line: |F|, ground actions, final states and states stored per model.
/// Where it would not fit, the states stored go first, then the action counts.
fn counts_line(app: &App, width: u16) -> Vec<Span<'static>> {
    let th = app.theme();
    let (st, sy) = (&th.styles, &th.symbols);
    let per_model = |label: &str, r: String, h: String| {
        vec![
            Span::styled(format!(" · {label} "), st.muted),
            Span::styled(format!("{} ", sy.robot), st.robot),
            Span::raw(format!("{r} ")),
            Span::styled(format!("{} ", sy.human), st.human),
            Span::raw(h),
        ]
    };
    let atoms = vec![
        Span::styled(" |F| ", st.muted),
        Span::raw(format!("{} atoms", app.pair().grounding.table.len())),
    ];
    let actions = per_model(
        "actions",
        app.info.actions[0].to_string(),
        app.info.actions[1].to_string(),
    );
    let (finals, states) = match app.computed().and_then(|c| c.result.as_ref().ok()) {
        Some(b) => {
            let mut finals = per_model(
                "final states",
                count_or_dash(b.robot_final_states),
                count_or_dash(b.human_final_states),
            );
            if b.status != Status::Ok {
                finals.push(Span::styled(format!(" · {}", b.status.name()), st.error));
            }
            let states = per_model(
                "states",
                b.robot_states.to_string(),
                b.human_states.to_string(),
            );
            (finals, states)
        }
        None => (
            vec![
                Span::styled(" · final states ", st.muted),
                Span::styled("…", st.busy),
            ],
            Vec::new(),
        ),
    };
    let fits = |parts: &[&Vec<Span<'static>>]| {
        parts
            .iter()
            .flat_map(|p| p.iter())
            .map(Span::width)
            .sum::<usize>()
            <= width as usize
    };
    let chosen: Vec<&Vec<Span<'static>>> = if fits(&[&atoms, &actions, &finals, &states]) {
        vec![&atoms, &actions, &finals, &states]
    } else if fits(&[&atoms, &actions, &finals]) {
        vec![&atoms, &actions, &finals]
    } else {
        vec![&atoms, &finals]
    };
    let mut line: Vec<Span<'static>> = chosen.into_iter().flatten().cloned().collect();
    // Which engine answered, in the room left (the `e` screen has it in full).
    if let Some(d) = app.engine_description() {
        let room = (width as usize).saturating_sub(line.iter().map(Span::width).sum::<usize>());
        if let Some(text) = engine_labels(d)
            .into_iter()
            .find(|t| t.chars().count() + 3 <= room)
        {
            line.push(Span::styled(" · ", st.muted));
            line.push(Span::styled(text, st.muted));
        }
    }
    line
}

/// [`crate::engine::Engine::describe`] shortened for the header, longest first: e.g.
/// `engine: robot joint (29 nodes), human explicit`, then without the node counts, then the
/// engine's name alone.
pub fn engine_labels(describe: &str) -> Vec<String> {
    let Some((name, sides)) = describe.split_once(": ") else {
        return vec![format!("engine: {describe}")];
    };
    let side = |who: &str| {
        sides
            .split("; ")
            .find_map(|p| p.strip_prefix(who))
            .map(str::trim)
            .unwrap_or("")
            .to_string()
    };
    // (with node counts, without)
    let short = |s: &str| -> (String, String) {
        if let Some(rest) = s.strip_prefix("symbolic-joint") {
            let nodes = rest
                .rsplit_once('(')
                .and_then(|(_, n)| n.strip_suffix(')'))
                .unwrap_or("");
            (format!("joint ({nodes})"), "joint".into())
        } else if s.starts_with("symbolic per design") {
            ("symbolic per design".into(), "symbolic".into())
        } else if s.starts_with("explicit") {
            ("explicit".into(), "explicit".into())
        } else if s.starts_with("not searched") {
            ("…".into(), "…".into())
        } else {
            (s.to_string(), s.to_string())
        }
    };
    let (robot, human) = (short(&side("robot ")), short(&side("human ")));
    let both = |r: &str, h: &str| {
        if r == h {
            format!("engine: {name}, {r} for both")
        } else {
            format!("engine: robot {r}, human {h}")
        }
    };
    let mut out = vec![both(&robot.0, &human.0), both(&robot.1, &human.1)];
    out.push(format!("engine: {name}"));
    out.dedup();
    out
}

fn status(frame: &mut Frame, app: &App, area: Rect) {
    let th = app.theme();
    let st = &th.styles;
    frame.render_widget(Block::default().style(st.status), area);
    let mut left: Vec<Span> = Vec::new();
    match (&app.running, app.search_state()) {
        (Some(r), SearchState::Running { progress, .. }) if r.search => {
            let (tried, tau) = progress
                .as_ref()
                .map_or((0, 0), |p| (p.designs_checked, p.budget));
            left.push(Span::styled(
                format!(
                    " ⟳ searching: {tried} designs tried · budget τ = {tau} · {} · Esc cancels",
                    human_duration(app.clock.since(r.started))
                ),
                st.busy,
            ));
        }
        (Some(r), _)
            if r.search && matches!(app.frontier_state(), FrontierState::Running { .. }) =>
        {
            left.push(Span::styled(
                format!(
                    " ⟳ computing the design frontier · {} · Esc cancels",
                    human_duration(app.clock.since(r.started))
                ),
                st.busy,
            ));
        }
        (Some(r), _) if r.warm => left.push(Span::styled(
            format!(
                " ⟳ preparing the engine for fast toggles ({}) · a toggle goes first",
                human_duration(app.clock.since(r.started))
            ),
            st.busy,
        )),
        (Some(r), _) => left.push(Span::styled(
            format!(
                " ⟳ computing bounds for {} ({})",
                design_label(&app.design_names()),
                human_duration(app.clock.since(r.started))
            ),
            st.busy,
        )),
        (None, state) => match app.last_job {
            Some((true, took)) if matches!(state, SearchState::Failed(_)) => {
                if let SearchState::Failed(msg) = state {
                    left.push(Span::styled(
                        format!(" ✗ search {msg} after {}", human_duration(took)),
                        st.busy,
                    ));
                }
            }
            Some((true, took)) => left.push(Span::styled(
                format!(" ✓ search in {}", human_duration(took)),
                st.ok,
            )),
            _ => {
                if let Some(c) = app.computed() {
                    left.push(Span::styled(
                        format!(" ✓ bounds in {}", human_duration(c.took)),
                        st.ok,
                    ));
                }
            }
        },
    }
    if let Some(m) = app.missing_files() {
        left.push(Span::styled(format!(" · {m}"), st.error));
    }
    if let Some(n) = app.notice() {
        left.push(Span::styled(
            format!(" · {}", n.text),
            if n.error { st.error } else { st.status },
        ));
    }
    let hints = [
        (Action::Toggle, "toggle"),
        (Action::Search, "search"),
        (Action::Undo, "undo"),
        (Action::Write, "write"),
        (Action::Explain, "explain"),
        (Action::Help, "help"),
        (Action::Quit, "quit"),
    ];
    let left_w: usize = left.iter().map(|s| s.width()).sum();
    let room = (area.width as usize).saturating_sub(left_w + 2);
    let mut right: Vec<Span> = Vec::new();
    let mut used = 0;
    for (a, what) in hints {
        let k = keys::label_of(a).split(' ').next().unwrap_or("");
        let w = k.chars().count() + what.len() + 2;
        if used + w > room {
            break;
        }
        used += w;
        right.push(Span::styled(k.to_string(), st.status.patch(st.key)));
        right.push(Span::styled(format!(" {what} "), st.status));
    }
    frame.render_widget(Paragraph::new(Line::from(left)), area);
    frame.render_widget(
        Paragraph::new(Line::from(right)).alignment(Alignment::Right),
        area,
    );
}

/// A design as `{a, b}`, or `none`.
pub fn design_label(names: &[String]) -> String {
    if names.is_empty() {
        "no modification".into()
    } else {
        format!("{{{}}}", names.join(", "))
    }
}

/// Pad or cut `s` to exactly `w` columns (ASCII-oriented: PDDL names are ASCII).
pub(crate) fn fit(s: &str, w: usize) -> String {
    let n = s.chars().count();
    if n <= w {
        format!("{s}{}", " ".repeat(w - n))
    } else if w == 0 {
        String::new()
    } else {
        let mut t: String = s.chars().take(w - 1).collect();
        t.push('…');
        t
    }
}

pub(crate) fn style_if(cond: bool, yes: Style, no: Style) -> Style {
    if cond { yes } else { no }
}

/// A count, or "–" where it was not counted.
fn count_or_dash(n: Option<usize>) -> String {
    n.map_or_else(|| "–".into(), |n| n.to_string())
}
