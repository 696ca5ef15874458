//! `gsd frontier --plot`: the frontier as an SVG picture (plotters, SVG backend only).
//!
//! Cost on x; MnGD and MxGD as two step lines (at each cost, the best bound a frontier
//! design of at most that cost reaches), each frontier point marked on both lines.

use gsd::design::frontier::Frontier;
use gsd::pair::Pair;
use plotters::prelude::*;

const SIZE: (u32, u32) = (800, 500);
const LOWER: RGBColor = RGBColor(0x1f, 0x77, 0xb4);
const UPPER: RGBColor = RGBColor(0xd6, 0x27, 0x28);

/// The SVG text of the plot.
pub fn svg(pair: &Pair, f: &Frontier) -> Result<String, String> {
    let mut buf = String::new();
    draw(&mut buf, pair, f).map_err(|e| e.to_string())?;
    Ok(buf)
}

type DrawResult = Result<(), DrawingAreaErrorKind<std::io::Error>>;

fn draw(buf: &mut String, pair: &Pair, f: &Frontier) -> DrawResult {
    let root = SVGBackend::with_string(buf, SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let first = f.points.first().map_or(0, |p| p.cost);
    // One unit past the costliest point, so its last step shows.
    let end = f.points.last().map_or(1, |p| p.cost.saturating_add(1));
    let top = f
        .points
        .iter()
        .map(|p| p.upper as u64)
        .max()
        .unwrap_or(1)
        .max(1);
    let caption = if f.solvable {
        format!("Design frontier of {}", pair.name)
    } else {
        format!("{}: no design gives both models a plan", pair.name)
    };
    let mut chart = ChartBuilder::on(&root)
        .caption(caption, ("sans-serif", 22))
        .margin(16)
        .x_label_area_size(44)
        .y_label_area_size(56)
        .build_cartesian_2d(first..end, 0u64..top + 1)?;
    chart
        .configure_mesh()
        .x_desc("design cost")
        .y_desc("divergence (atoms of F)")
        .draw()?;
    let line = |v: Vec<(u64, usize)>| -> Vec<(u64, u64)> {
        v.into_iter().map(|(x, y)| (x, y as u64)).collect()
    };
    chart
        .draw_series(LineSeries::new(
            line(f.steps(|p| p.upper, end)),
            UPPER.stroke_width(2),
        ))?
        .label("MxGD (upper)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], UPPER.stroke_width(2)));
    chart
        .draw_series(LineSeries::new(
            line(f.steps(|p| p.lower, end)),
            LOWER.stroke_width(2),
        ))?
        .label("MnGD (lower)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], LOWER.stroke_width(2)));
    chart.draw_series(
        f.points
            .iter()
            .map(|p| TriangleMarker::new((p.cost, p.upper as u64), 6, UPPER.filled())),
    )?;
    chart.draw_series(
        f.points
            .iter()
            .map(|p| Circle::new((p.cost, p.lower as u64), 5, LOWER.filled())),
    )?;
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}
