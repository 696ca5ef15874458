//! `gsd design`.

use super::args::PairArgs;
use super::commands::{Failure, load};
use gsd::design::{self, Method, Outcome, SearchConfig, SearchError, SearchResult};
use gsd::diag::Diagnostic;
use gsd::engine::{ExplicitEngine, Limits};
use gsd::pair::{Limit, Pair};
use serde_json::json;
use std::sync::Arc;

fn limit(flag: Option<&str>, manifest: Option<Limit>, name: &str) -> Result<Limit, Failure> {
    match flag {
        Some(s) => Limit::parse(s).ok_or_else(|| {
            Diagnostic::plain(format!(
                "{name} expects a non-negative integer or `any`, found `{s}`"
            ))
            .into()
        }),
        None => Ok(manifest.unwrap_or(Limit::AtMost(0))),
    }
}

pub fn run(
    args: &PairArgs,
    l: Option<&str>,
    k: Option<&str>,
    method: &str,
    all: bool,
    plans: &str,
    json: bool,
) -> Result<(), Failure> {
    let plans = super::commands::plan_set(plans)?;
    let pair = load(args)?;
    let cfg = SearchConfig {
        max_lower: limit(l, pair.max_lower, "--max-lower")?,
        max_upper: limit(k, pair.max_upper, "--max-upper")?,
        method: Method::parse(method)
            .ok_or_else(|| Diagnostic::plain(format!("unknown method `{method}`")))?,
        all,
        ..Default::default()
    };
    let engine = ExplicitEngine::new(
        Arc::new(pair),
        Limits {
            plans,
            ..super::commands::limits(args)
        },
    );
    let result = design::search(&engine, &cfg, &mut |_| {}).map_err(|e| match e {
        SearchError::Compile(m) => Failure::Input(Diagnostic::plain(m).into()),
        other => Failure::Limit(other.to_string()),
    })?;
    let pair = gsd::engine::Engine::pair(&engine);
    if json {
        println!(
            "{}",
            serde_json::to_string(&result_json(pair, &result)).unwrap_or_default()
        );
    } else {
        print_result(pair, &cfg, &result);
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

fn print_result(pair: &Pair, cfg: &SearchConfig, r: &SearchResult) {
    println!(
        "pair {}  limits MnGD ≤ {}, MxGD ≤ {}  method {}",
        pair.name,
        cfg.max_lower,
        cfg.max_upper,
        r.method.name()
    );
    match &r.outcome {
        Outcome::Found { cost, designs } => {
            println!("cheapest cost {cost}: {} design(s)", designs.len());
            for f in designs {
                let names = pair.design_names(&f.design);
                println!(
                    "  {{{}}}  MnGD {}  MxGD {}",
                    if names.is_empty() {
                        "no change".into()
                    } else {
                        names.join(", ")
                    },
                    f.lower,
                    f.upper
                );
            }
        }
        Outcome::None(reason) => match reason {
            design::NoneReason::Bounds => println!(
                "no design: some designs give both models a plan, none brings the bounds within the limits"
            ),
            design::NoneReason::Unsolvable => println!(
                "no design: no subset of the {} candidate modifications gives both models a plan",
                pair.modifications.len()
            ),
        },
    }
    println!(
        "{} designs checked in {:.1} ms",
        r.designs_checked,
        r.elapsed.as_secs_f64() * 1e3
    );
}
