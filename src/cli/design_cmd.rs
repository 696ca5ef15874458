//! `gsd design`.

use super::args::{DesignArgs, SearchLimits};
use super::commands::{Failure, engine_limits, load};
use gsd::design::{self, Outcome, SearchConfig, SearchError, SearchResult};
use gsd::diag::Diagnostic;
use gsd::engine::ExplicitEngine;
use gsd::pair::{Limit, Pair};
use serde_json::json;
use std::io::Write;
use std::sync::Arc;

pub fn run(out: &mut dyn Write, args: &DesignArgs, limits: &SearchLimits) -> Result<(), Failure> {
    let pair = load(&args.pair)?;
    let cfg = SearchConfig {
        max_lower: args
            .max_lower
            .or(pair.max_lower)
            .unwrap_or(Limit::AtMost(0)),
        max_upper: args
            .max_upper
            .or(pair.max_upper)
            .unwrap_or(Limit::AtMost(0)),
        method: args.method.into(),
        all: args.all,
        cancel: None,
        max_designs: args.max_designs,
        memory: limits.memory(),
        max_states: limits.states(),
        ..SearchConfig::default()
    };
    let engine = ExplicitEngine::new(
        Arc::new(pair),
        engine_limits(&args.pair, limits, args.plans.plans),
    );
    let result = design::search(&engine, &cfg, &mut |_| {}).map_err(|e| match e {
        SearchError::Compile(m) => Failure::Input(Diagnostic::plain(m).into()),
        SearchError::Limit(hit) => Failure::Limit(hit),
        SearchError::Engine(e) => Failure::from(e),
    })?;
    let pair = gsd::engine::Engine::pair(&engine);
    if args.json {
        let mut v = result_json(pair, &result);
        v["engine"] = serde_json::json!(gsd::engine::Engine::describe(&engine));
        writeln!(out, "{}", serde_json::to_string(&v).unwrap_or_default())?;
    } else {
        print_result(out, pair, &cfg, &result)?;
        if gsd::engine::Engine::describe(&engine) != "explicit" {
            writeln!(out, "engine {}", gsd::engine::Engine::describe(&engine))?;
        }
    }
    Ok(())
}

pub fn result_json(pair: &Pair, r: &SearchResult) -> serde_json::Value {
    match &r.outcome {
        Outcome::Found { cost, designs } => json!({
            "status": "found",
            "cost": cost,
            "designs": designs.iter().map(|f| pair.design_names(&f.design)).collect::<Vec<_>>(),
            "bounds": designs.iter().map(|f| json!({"lower": f.lower, "upper": f.upper})).collect::<Vec<_>>(),
            "method": r.method.name(),
            "designs_checked": r.designs_checked,
        }),
        Outcome::None(reason) => json!({
            "status": "none",
            "reason": reason.name(),
            "cost": null,
            "designs": [],
            "bounds": [],
            "method": r.method.name(),
            "designs_checked": r.designs_checked,
        }),
    }
}

fn print_result(
    out: &mut dyn Write,
    pair: &Pair,
    cfg: &SearchConfig,
    r: &SearchResult,
) -> Result<(), Failure> {
    writeln!(
        out,
        "pair {}  limits MnGD ≤ {}, MxGD ≤ {}  method {}",
        pair.name,
        cfg.max_lower,
        cfg.max_upper,
        r.method.name()
    )?;
    match &r.outcome {
        Outcome::Found { cost, designs } => {
            writeln!(out, "cheapest cost {cost}: {} design(s)", designs.len())?;
            for f in designs {
                let names = pair.design_names(&f.design);
                writeln!(
                    out,
                    "  {{{}}}  MnGD {}  MxGD {}",
                    if names.is_empty() {
                        "no change".into()
                    } else {
                        names.join(", ")
                    },
                    f.lower,
                    f.upper
                )?;
            }
        }
        Outcome::None(reason) => match reason {
            design::NoneReason::Bounds => writeln!(
                out,
                "no design: some designs give both models a plan, none brings the bounds within the limits"
            )?,
            design::NoneReason::Unsolvable => writeln!(
                out,
                "no design: no subset of the {} candidate modifications gives both models a plan",
                pair.modifications.len()
            )?,
        },
    }
    writeln!(
        out,
        "{} designs checked in {:.1} ms",
        r.designs_checked,
        r.elapsed.as_secs_f64() * 1e3
    )?;
    Ok(())
}
