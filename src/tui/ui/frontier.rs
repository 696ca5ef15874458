//! The frontier overlay (`f`): a chart of cost against MnGD and MxGD beside the list of
//! frontier points. The step lines show, at each cost, the best bound a frontier design of at
//! most that cost reaches; the current design's point is marked on both.

use super::popups::{centered, popup};
use super::{design_label, fit, human_duration};
use crate::design::frontier::{Frontier, dominates};
use crate::engine::Status;
use crate::tui::app::{App, FrontierState};
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{
    Axis, Block, Borders, Chart, Dataset, GraphType, LegendPosition, Paragraph, Wrap,
};

/// Draw the overlay with point `sel` selected.
pub fn overlay(frame: &mut Frame, app: &App, area: Rect, sel: usize) {
    let st = &app.theme().styles;
    let rect = centered(area, 110, area.height.saturating_sub(2));
    let inner = popup(
        frame,
        app,
        rect,
        "Design frontier",
        "↑↓ select · Enter applies the point's first design · Esc closes",
    );
    let message =
        |text: String, style| Paragraph::new(Line::styled(text, style)).wrap(Wrap { trim: true });
    let f = match (app.frontier(), app.frontier_state()) {
        (Some(f), _) => f,
        (
            None,
            FrontierState::Running {
                started, progress, ..
            },
        ) => {
            let (n, tau) = progress
                .as_ref()
                .map_or((0, 0), |p| (p.designs_checked, p.budget));
            let text = format!(
                "⟳ computing the frontier: {n} designs checked · cost {tau} · {} · Esc cancels",
                human_duration(app.clock.since(*started))
            );
            frame.render_widget(message(text, st.busy), inner);
            return;
        }
        (None, FrontierState::Failed(m)) => {
            let text = format!("✗ frontier {m} (Esc closes; f then computes it again)");
            frame.render_widget(message(text, st.error), inner);
            return;
        }
        (None, _) => {
            let text =
                "the pair changed since the frontier was computed: Esc, then f computes it again";
            frame.render_widget(message(text.into(), st.muted), inner);
            return;
        }
    };
    let [head, body] = Layout::vertical([Constraint::Length(3), Constraint::Min(0)]).areas(inner);
    frame.render_widget(
        Paragraph::new(summary(app, f)).wrap(Wrap { trim: true }),
        head,
    );
    if !f.solvable {
        let text = format!(
            "no subset of the {} candidate modifications gives both models a plan",
            app.pair().modifications.len()
        );
        frame.render_widget(message(text, st.error), body);
        return;
    }
    // Side by side where the list has room for a design's names, else one above the other.
    let [left, right] = if body.width >= 90 {
        Layout::horizontal([Constraint::Percentage(55), Constraint::Percentage(45)]).areas(body)
    } else {
        Layout::vertical([Constraint::Percentage(50), Constraint::Percentage(50)]).areas(body)
    };
    let sel = sel.min(f.points.len().saturating_sub(1));
    chart(frame, app, f, left, sel);
    list(frame, app, f, right, sel);
}

/// The current design's point, once its bounds are known and both models have a plan.
fn current_point(app: &App) -> Option<(u64, usize, usize)> {
    let b = app.bounds().filter(|b| b.status == Status::Ok)?;
    Some((
        app.pair().design_cost(app.design()),
        b.lower_value()?,
        b.upper_value()?,
    ))
}

/// Two lines: what was checked, and where the current design stands.
fn summary(app: &App, f: &Frontier) -> Vec<Line<'static>> {
    let st = &app.theme().styles;
    // The explorer's clock (frozen in tests), not the library's own timing.
    let took = match app.frontier_state() {
        FrontierState::Done { took, .. } => *took,
        _ => f.elapsed,
    };
    let n = app.pair().modifications.len();
    let total = u32::try_from(n)
        .ok()
        .and_then(|n| 1u64.checked_shl(n))
        .map_or(format!("2^{n}"), |t| t.to_string());
    let pruned = if f.pruned {
        " · the others cost more than a point with MnGD = MxGD = 0"
    } else {
        ""
    };
    let first = Line::styled(
        format!(
            "{} point{} · {} of {total} designs checked in {}{pruned}",
            f.points.len(),
            if f.points.len() == 1 { "" } else { "s" },
            f.designs_checked,
            human_duration(took)
        ),
        st.muted,
    );
    let label = design_label(&app.design_names());
    let second = match current_point(app) {
        Some(c @ (cost, lo, hi)) => {
            let here = format!("◆ this design {label}: cost {cost} · MnGD {lo} · MxGD {hi} · ");
            let verdict = match f
                .points
                .iter()
                .find(|p| dominates((p.cost, p.lower, p.upper), c))
            {
                Some(p) => Span::styled(
                    format!(
                        "dominated by cost {} (MnGD {}, MxGD {})",
                        p.cost, p.lower, p.upper
                    ),
                    st.worse,
                ),
                None => Span::styled("on the frontier", st.better),
            };
            Line::from(vec![Span::styled(here, st.text), verdict])
        }
        None => Line::styled(
            format!("this design {label}: a model has no plan, so it has no point"),
            st.muted,
        ),
    };
    vec![first, second]
}

fn chart(frame: &mut Frame, app: &App, f: &Frontier, area: Rect, sel: usize) {
    let st = &app.theme().styles;
    let first = f.points.first().map_or(0, |p| p.cost);
    let end = f.points.last().map_or(1, |p| p.cost.saturating_add(1));
    let top = f.points.iter().map(|p| p.upper).max().unwrap_or(1).max(1);
    let line = |v: Vec<(u64, usize)>| -> Vec<(f64, f64)> {
        v.into_iter().map(|(x, y)| (x as f64, y as f64)).collect()
    };
    let upper = line(f.steps(|p| p.upper, end));
    let lower = line(f.steps(|p| p.lower, end));
    let current: Vec<(f64, f64)> = current_point(app)
        .map(|(c, lo, hi)| vec![(c as f64, lo as f64), (c as f64, hi as f64)])
        .unwrap_or_default();
    let selected: Vec<(f64, f64)> = f
        .points
        .get(sel)
        .map(|p| {
            vec![
                (p.cost as f64, p.lower as f64),
                (p.cost as f64, p.upper as f64),
            ]
        })
        .unwrap_or_default();
    let datasets = vec![
        Dataset::default()
            .name("MxGD (upper)")
            .marker(Marker::Braille)
            .graph_type(GraphType::Line)
            .style(st.upper)
            .data(&upper),
        Dataset::default()
            .name("MnGD (lower)")
            .marker(Marker::Braille)
            .graph_type(GraphType::Line)
            .style(st.lower)
            .data(&lower),
        Dataset::default()
            .name("• selected")
            .marker(Marker::Dot)
            .graph_type(GraphType::Scatter)
            .style(st.text)
            .data(&selected),
        Dataset::default()
            .name("█ this design")
            .marker(Marker::Block)
            .graph_type(GraphType::Scatter)
            .style(st.key)
            .data(&current),
    ];
    // Every cost as a label where they fit (ratatui spaces labels evenly), else the ends.
    let xs: Vec<String> = if end - first <= u64::from(area.width / 6) {
        (first..=end).map(|c| c.to_string()).collect()
    } else {
        vec![first.to_string(), end.to_string()]
    };
    let ys: Vec<String> = if top <= usize::from(area.height / 3) {
        (0..=top).map(|v| v.to_string()).collect()
    } else {
        vec!["0".into(), top.to_string()]
    };
    let block = Block::default()
        .borders(Borders::TOP)
        .border_style(st.muted)
        .title(Span::styled(
            " design cost → · atoms that differ ↑ ",
            st.muted,
        ));
    let chart = Chart::new(datasets)
        .block(block)
        .x_axis(
            Axis::default()
                .style(st.muted)
                .bounds([first as f64, end as f64])
                .labels(xs),
        )
        .y_axis(
            Axis::default()
                .style(st.muted)
                .bounds([0.0, top as f64])
                .labels(ys),
        )
        .legend_position(Some(LegendPosition::TopRight))
        .hidden_legend_constraints((Constraint::Ratio(1, 1), Constraint::Ratio(1, 1)));
    frame.render_widget(chart, area);
}

/// The points, cheapest first; below them, every design of the selected point.
fn list(frame: &mut Frame, app: &App, f: &Frontier, area: Rect, sel: usize) {
    let st = &app.theme().styles;
    let pair = app.pair();
    let mine = app.frontier_point_of_design();
    let w = area.width.saturating_sub(1) as usize;
    let mut lines = vec![Line::styled(
        fit(" cost MnGD MxGD  first design", w),
        st.title,
    )];
    let rows = (area.height as usize).saturating_sub(4).max(1);
    let start = super::layout::offset(sel, f.points.len(), rows as u16);
    for (i, p) in f.points.iter().enumerate().skip(start).take(rows) {
        let names = p
            .designs
            .first()
            .map(|d| pair.design_names(d))
            .unwrap_or_default();
        let more = match p.designs.len() {
            0 | 1 => String::new(),
            n => format!(" +{}", n - 1),
        };
        let text = format!(
            "{}{:>4} {:>4} {:>4}  {{{}}}{more}{}",
            if i == sel { "▸" } else { " " },
            p.cost,
            p.lower,
            p.upper,
            names.join(", "),
            if mine == Some(i) { " ◆" } else { "" }
        );
        let style = if i == sel { st.selected } else { st.text };
        lines.push(Line::styled(fit(&text, w), style));
    }
    if let Some(p) = f.points.get(sel) {
        lines.push(Line::raw(""));
        lines.push(Line::styled(
            format!(
                "{} design{} at cost {} · MnGD {} · MxGD {}:",
                p.designs.len(),
                if p.designs.len() == 1 { "" } else { "s" },
                p.cost,
                p.lower,
                p.upper
            ),
            st.muted,
        ));
        for d in &p.designs {
            lines.push(Line::raw(format!(
                "  {{{}}}",
                pair.design_names(d).join(", ")
            )));
        }
    }
    frame.render_widget(Paragraph::new(lines).wrap(Wrap { trim: false }), area);
}
