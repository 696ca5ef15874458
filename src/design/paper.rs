//! Algorithm 1 of the paper (`Main`), with the inner step planned in `M^λ_U`.

use super::{Found, Outcome, SearchConfig, SearchError, Ticker};
use crate::engine::Engine;

pub(crate) fn main(
    _engine: &dyn Engine,
    _cfg: &SearchConfig,
    _flat: bool,
    _t: &mut Ticker,
) -> Result<Outcome, SearchError> {
    let _: Vec<Found> = Vec::new();
    Err(SearchError::Compile(
        "the paper's method needs the design compilation".into(),
    ))
}
