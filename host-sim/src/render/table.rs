//! A study's records as CSV (`trials.csv`, a sweep's `trials.csv`).

use crate::engine::Record;
use crate::engine::layout::Layout;
use anyhow::{Result, anyhow};

/// The records of a study as CSV: `group column, trial, scheme, inference,
/// n_goals`, the study's own columns, then `steps, reached, onset,
/// total_assistance, accuracy, onset_s, time_to_goal_s, mode_switches`
/// (time to goal empty when not reached). Numbers are written as the
/// shortest text that reads back to the same bits.
pub fn records_csv(layout: &Layout, records: &[&Record]) -> Result<Vec<u8>> {
    let rows: Vec<(Vec<String>, &Record)> = records.iter().map(|r| (Vec::new(), *r)).collect();
    records_csv_with(layout, &[], &rows)
}

/// [`records_csv`] with leading columns of its own before each record's
/// (a sweep's cell and factor values).
pub fn records_csv_with(
    layout: &Layout,
    lead_header: &[String],
    rows: &[(Vec<String>, &Record)],
) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header: Vec<&str> = lead_header.iter().map(String::as_str).collect();
    header.extend([
        layout.group_column,
        "trial",
        "scheme",
        "inference",
        "n_goals",
    ]);
    header.extend(layout.descriptor_columns);
    header.extend([
        "steps",
        "reached",
        "onset",
        "total_assistance",
        "accuracy",
        "onset_s",
        "time_to_goal_s",
        "mode_switches",
    ]);
    w.write_record(&header)?;
    let num = |x: f64| ryu::Buffer::new().format(x).to_string();
    for (lead, r) in rows {
        let o = &r.outcome;
        let mut row = lead.clone();
        row.extend([
            r.group.name().to_string(),
            r.trial.to_string(),
            r.condition.name().to_string(),
            r.info.inference.to_string(),
            r.info.n_goals.to_string(),
        ]);
        row.extend(r.info.columns.iter().cloned());
        row.extend([
            o.steps.to_string(),
            o.reached.to_string(),
            num(o.onset()),
            num(o.total_assistance()),
            num(o.accuracy()),
            num(o.onset_seconds()),
            o.time_to_goal().map_or(String::new(), num),
            o.mode_switches.to_string(),
        ]);
        w.write_record(&row)?;
    }
    w.into_inner().map_err(|e| anyhow!("csv: {e}"))
}
