//! What every study's configuration shares: the controller's arithmetic
//! ([`Precision`]), the limits every file is checked against, the
//! conditions a list of schemes makes, and reading TOML (with overlays and
//! one-line errors).

use crate::engine::catalog::Condition;
use anyhow::{Context, Result, bail};
use intent_core::{AlphaRamp, SelectionScheme};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The controller's arithmetic in a study: `f64` (the default) or `f32`, the
/// type a Cortex-M4F runs. In `f32` the configuration, goals and start are
/// rounded to it, and the world integrates in it (the episode loop is
/// generic over the precision, as for the golden traces).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Precision {
    /// Single precision.
    F32,
    /// Double precision.
    #[default]
    F64,
}

/// The most trials per group a study accepts (a 2-core machine runs about
/// 5000 point-robot trials a second; a million is hours, not weeks, and
/// their records fit in memory).
pub const MAX_TRIALS: u32 = 1_000_000;

/// The largest translational workspace half-width (m).
pub const MAX_WORKSPACE: f64 = 100.0;

/// The largest config file read (bytes).
pub const MAX_CONFIG_BYTES: u64 = 1 << 20;

/// The shortest control period accepted (s): 10 kHz.
pub const MIN_DT: f64 = 1e-4;
/// The longest control period accepted (s).
pub const MAX_DT: f64 = 1.0;

/// Checks a control period against [[`MIN_DT`], [`MAX_DT`]].
pub fn validate_dt(key: &str, dt: f64) -> Result<()> {
    if !(MIN_DT..=MAX_DT).contains(&dt) {
        bail!("{key} must lie in [{MIN_DT:e}, {MAX_DT}] s (got {dt:e})");
    }
    Ok(())
}

/// Checks a trial count against 1..=[`MAX_TRIALS`].
pub fn validate_trials(trials: u32) -> Result<()> {
    if trials == 0 {
        bail!("trials must be at least 1");
    }
    if trials > MAX_TRIALS {
        bail!("trials must be at most {MAX_TRIALS} per group (got {trials})");
    }
    Ok(())
}

/// Checks a study's scheme list: not empty, GRD among them, no repeats.
pub fn validate_schemes(schemes: &[SelectionScheme]) -> Result<()> {
    if !schemes.contains(&SelectionScheme::Greedy) {
        bail!("schemes must include GRD, the baseline of every comparison");
    }
    for (i, s) in schemes.iter().enumerate() {
        if schemes[..i].contains(s) {
            bail!("schemes names {s:?} twice");
        }
    }
    Ok(())
}

/// Checks a list of stall-aware schemes: each at most once.
pub fn validate_stall_aware(schemes: &[SelectionScheme]) -> Result<()> {
    for (i, s) in schemes.iter().enumerate() {
        if schemes[..i].contains(s) {
            bail!("stall_aware_schemes names {s:?} twice");
        }
    }
    Ok(())
}

/// The stall-aware schemes both studies run by default: GRD-S and ADA-S.
pub fn default_stall_aware() -> Vec<SelectionScheme> {
    vec![SelectionScheme::Greedy, SelectionScheme::Adaptive]
}

/// The ramp a condition runs with: the user alone gets `rho3 = 0`, so
/// `alpha` is always 0.
pub fn ramp_for(ramp: AlphaRamp<f64>, condition: Condition) -> AlphaRamp<f64> {
    if condition.assisted() {
        ramp
    } else {
        AlphaRamp { rho3: 0.0, ..ramp }
    }
}

/// The schemes in the order given (GRD first), their stall-aware forms in
/// the order given, then the no-assistance control when asked for.
pub fn conditions(
    schemes: &[SelectionScheme],
    stall_aware: &[SelectionScheme],
    control: bool,
) -> Vec<Condition> {
    let mut out = vec![Condition::BASELINE];
    out.extend(
        schemes
            .iter()
            .filter(|s| **s != SelectionScheme::Greedy)
            .map(|&s| Condition::Scheme(s)),
    );
    out.extend(stall_aware.iter().map(|&s| Condition::StallAware(s)));
    if control {
        out.push(Condition::Unassisted);
    }
    out
}

/// Parses TOML text into a table, with the parser's message on one line.
pub fn parse_table(text: &str) -> Result<toml::Table> {
    toml::from_str(text).map_err(|e| anyhow::anyhow!("{}", toml_error(&e)))
}

/// `base` with the keys of `overlay` replaced: tables merge key by key,
/// anything else replaces, and enums (a table with `kind`, or one
/// `Variant = ...` key) replace whole, so switching variant never leaves the
/// old variant's fields behind. A key `base` does not have is an error naming it.
pub fn overlay<T: Serialize + DeserializeOwned>(base: &T, overlay: toml::Table) -> Result<T> {
    let mut merged = toml::Table::try_from(base).map_err(|e| anyhow::anyhow!("{e}"))?;
    merge(&mut merged, overlay);
    toml::Value::Table(merged)
        .try_into()
        .map_err(|e: toml::de::Error| anyhow::anyhow!("{}", toml_error(&e)))
}

/// Whether a table is an externally tagged enum value (`{ Variant = ... }`:
/// one key, a Rust variant name), which must replace whole.
fn is_variant(t: &toml::Table) -> bool {
    t.len() == 1
        && t.keys()
            .all(|k| k.starts_with(|c: char| c.is_ascii_uppercase()))
}

fn merge(base: &mut toml::Table, overlay: toml::Table) {
    for (k, v) in overlay {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o))
                if !o.contains_key("kind") && !is_variant(&o) =>
            {
                merge(b, o)
            }
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// Reads a config file as UTF-8 text, naming it in the error; a file over
/// [`MAX_CONFIG_BYTES`] (or an endless stream such as `/dev/urandom`) is
/// refused after reading that much.
pub fn read_text(path: &Path) -> Result<String> {
    use std::io::Read;
    let f = std::fs::File::open(path)
        .with_context(|| format!("cannot read config file {}", path.display()))?;
    let mut bytes = Vec::new();
    f.take(MAX_CONFIG_BYTES + 1)
        .read_to_end(&mut bytes)
        .with_context(|| format!("cannot read config file {}", path.display()))?;
    if bytes.len() as u64 > MAX_CONFIG_BYTES {
        bail!(
            "config file {} is larger than {MAX_CONFIG_BYTES} bytes",
            path.display()
        );
    }
    String::from_utf8(bytes)
        .map_err(|_| anyhow::anyhow!("config file {} is not UTF-8 text", path.display()))
}

/// The longest piece of a TOML file a parser message quotes.
const QUOTE_CHARS: usize = 60;

/// A TOML parser message on one line, its quote of the offending line cut
/// to 60 characters (a 10 KB line is not echoed whole).
pub fn toml_error(e: &toml::de::Error) -> String {
    one_line(&e.to_string())
        .split(' ')
        .map(|w| {
            if w.chars().count() > QUOTE_CHARS {
                let head: String = w.chars().take(QUOTE_CHARS).collect();
                format!("{head}...")
            } else {
                w.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// Squeezes a multi-line parser message onto one line.
pub fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use intent_core::SelectionParams;

    #[test]
    fn a_selection_table_without_the_filters_keys_gets_the_papers_defaults() {
        // A configuration written before the settle filter's thresholds were
        // keys: serde's defaults must be SelectionParams::paper()'s (1, 2,
        // 0.5 steps), which SettleFilter::new also uses (core test).
        let text = r#"
            v_lim = 0.2
            horizon_steps = 10
            heuristic_long_steps = 20
            heuristic_weight = 0.5
            tie_tolerance = 0.001
            greedy_normalised = false
            projection = "Vertices"
            adaptive_metric = "KL"
            adaptive_confidence = 1.2
        "#;
        let p: SelectionParams<f64> = toml::from_str(text).unwrap();
        assert_eq!(p, SelectionParams::paper());
        assert_eq!(
            (p.settle_steps, p.release_steps, p.minor_share),
            (1.0, 2.0, 0.5)
        );
    }
}
