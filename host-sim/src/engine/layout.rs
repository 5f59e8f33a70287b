//! What differs between studies in their outputs: file names, columns and
//! the paper's claims a study's report gives a verdict on. Each study
//! declares its [`Layout`]; the runner and the writers read it.

use crate::engine::catalog::Metric;
use intent_core::SelectionScheme;

/// Significance level of every claim check (before any stricter level a
/// claim states).
pub const ALPHA: f64 = 0.05;

/// Which unpaired test the paper used for a study.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unpaired {
    /// Kruskal-Wallis, then Tukey-Kramer on mean ranks (point robots).
    TukeyKramer,
    /// Wilcoxon rank-sum against GRD (the arm).
    RankSum,
}

/// One claim of the paper: a metric is better with disambiguation than
/// with GRD.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Claim {
    /// The metric.
    pub metric: Metric,
    /// The claim in words.
    pub text: &'static str,
    /// The scheme the claim is about; `None` for any disambiguation scheme.
    pub scheme: Option<SelectionScheme>,
    /// Significance level the claim needs.
    pub alpha: f64,
    /// Whether the claim is of a significant difference (else of the
    /// direction alone, its significance reported).
    pub significant: bool,
}

/// What differs between studies in their outputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layout {
    /// Report title.
    pub title: &'static str,
    /// Name of the group column (`space`, `task`).
    pub group_column: &'static str,
    /// Key of the per-group object in the summary (`spaces`, `tasks`).
    pub group_key: &'static str,
    /// The study's own columns after `n_goals`.
    pub descriptor_columns: &'static [&'static str],
    /// Records file.
    pub trials_file: &'static str,
    /// Summary file.
    pub summary_file: &'static str,
    /// Report file.
    pub report_file: &'static str,
    /// Figure stems of the paper's three metrics.
    pub paper_figures: [&'static str; 3],
    /// Figure stem of the success-rate bars.
    pub success_figure: &'static str,
    /// Figure stem of the time-to-goal boxes.
    pub time_figure: &'static str,
    /// The paper's unpaired test.
    pub unpaired: Unpaired,
    /// The paper's section with the claims.
    pub claims_section: &'static str,
    /// The claims.
    pub claims: &'static [Claim],
}
