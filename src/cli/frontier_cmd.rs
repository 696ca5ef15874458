//! `gsd frontier`: every undominated point `(cost, MnGD, MxGD)` of the design problem
//! (SPEC §7), as text, JSON, and optionally an SVG plot.

use super::args::{FrontierArgs, SearchLimits};
use super::commands::{Failure, engine_limits, load};
use gsd::design::SearchError;
use gsd::design::frontier::{self, Frontier, FrontierConfig};
use gsd::diag::Diagnostic;
use gsd::engine::{Engine, ExplicitEngine};
use gsd::pair::Pair;
use serde_json::json;
use std::io::Write;
use std::sync::Arc;

pub fn run(out: &mut dyn Write, args: &FrontierArgs, limits: &SearchLimits) -> Result<(), Failure> {
    let pair = load(&args.pair)?;
    let cfg = FrontierConfig {
        cancel: None,
        max_designs: args.max_designs,
        memory: limits.memory(),
    };
    let engine = ExplicitEngine::new(
        Arc::new(pair),
        engine_limits(&args.pair, limits, args.plans.plans),
    );
    let f = if args.symbolic {
        frontier::on_diagram(&engine, &cfg)
    } else {
        frontier::frontier(&engine, &cfg, &mut |_| {})
    };
    let f = f.map_err(|e| match e {
        SearchError::Compile(m) => Failure::Input(Diagnostic::plain(m).into()),
        SearchError::Limit(hit) => Failure::Limit(hit),
        SearchError::Engine(e) => Failure::from(e),
    })?;
    let pair = engine.pair();
    // The plot first, so that a file that cannot be written fails before any output.
    let plotted = match &args.plot {
        Some(path) => {
            let svg = super::frontier_plot::svg(pair, &f).map_err(|m| {
                Failure::Input(Diagnostic::plain(format!("cannot draw the plot: {m}")).into())
            })?;
            write_atomic(path, &svg).map_err(|e| {
                Failure::Input(
                    Diagnostic::plain(format!("cannot write {}: {e}", path.display())).into(),
                )
            })?;
            Some(path)
        }
        None => None,
    };
    if args.json {
        let mut v = frontier_json(pair, &f);
        if let (Some(p), Some(map)) = (plotted, v.as_object_mut()) {
            map.insert("plot".into(), json!(p.display().to_string()));
        }
        writeln!(out, "{}", serde_json::to_string(&v).unwrap_or_default())?;
    } else {
        print_frontier(out, pair, &f, args.symbolic)?;
        if let Some(p) = plotted {
            writeln!(out, "plot written to {}", p.display())?;
        }
    }
    Ok(())
}

/// `{"points": [{"cost", "lower", "upper", "designs": [[names…], …]}, …], …}`.
pub fn frontier_json(pair: &Pair, f: &Frontier) -> serde_json::Value {
    json!({
        "points": f.points.iter().map(|p| json!({
            "cost": p.cost,
            "lower": p.lower,
            "upper": p.upper,
            "designs": p.designs.iter().map(|d| pair.design_names(d)).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "solvable": f.solvable,
        "designs_checked": f.designs_checked,
        "pruned": f.pruned,
        "upper_skipped": f.skipped_upper,
    })
}

fn print_frontier(
    out: &mut dyn Write,
    pair: &Pair,
    f: &Frontier,
    on_diagram: bool,
) -> Result<(), Failure> {
    let n = pair.modifications.len();
    writeln!(
        out,
        "pair {}  frontier over {n} candidate modification{}",
        pair.name,
        if n == 1 { "" } else { "s" }
    )?;
    if !f.solvable {
        writeln!(
            out,
            "no design: no subset of the {n} candidate modifications gives both models a plan"
        )?;
    } else {
        let w = f
            .points
            .iter()
            .map(|p| p.cost.to_string().len())
            .max()
            .unwrap_or(1)
            .max(4);
        writeln!(out, "{:>w$}  MnGD  MxGD  designs", "cost")?;
        for p in &f.points {
            let designs: Vec<String> = p
                .designs
                .iter()
                .map(|d| format!("{{{}}}", pair.design_names(d).join(", ")))
                .collect();
            writeln!(
                out,
                "{:>w$}  {:>4}  {:>4}  {}",
                p.cost,
                p.lower,
                p.upper,
                designs.join(" ")
            )?;
        }
    }
    let pruned = if f.pruned {
        " (a point with MnGD = MxGD = 0 dominates every costlier design: those were skipped)"
    } else {
        ""
    };
    let checked = if on_diagram {
        "pairs of final-state sets bounded on the diagrams"
    } else {
        "designs checked"
    };
    writeln!(
        out,
        "{} {checked} in {:.1} ms{pruned}",
        f.designs_checked,
        f.elapsed.as_secs_f64() * 1e3
    )?;
    Ok(())
}

/// Write `text` to a temporary file beside `path`, then rename it over `path`: a reader
/// never sees half a plot, and a failed write leaves the old file as it was.
fn write_atomic(path: &std::path::Path, text: &str) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let name = path
        .file_name()
        .map_or_else(|| "plot".into(), |n| n.to_string_lossy().into_owned());
    let tmp = dir.join(format!(".{name}.gsd-{}.tmp", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(text.as_bytes())?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}
