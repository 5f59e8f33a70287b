//! A study's records as CSV (`trials.csv`, a sweep's `trials.csv`).

use crate::engine::Record;
use crate::engine::layout::Layout;
use anyhow::{Result, anyhow};

/// Records as CSV, each after leading columns of its own (`lead_header`
/// names them; a sweep's cell and factor values): `group column, trial,
/// scheme, inference, n_goals`, the study's own columns, then `steps,
/// reached, onset, total_assistance, accuracy, onset_s, time_to_goal_s,
/// mode_switches` (time to goal empty when not reached). Numbers are
/// written as the shortest text that reads back to the same bits.
pub fn records_csv_with(
    layout: &Layout,
    lead_header: &[String],
    rows: &[(Vec<String>, &Record)],
) -> Result<Vec<u8>> {
    let mut w = RecordsCsv::new(Vec::new(), layout, lead_header)?;
    for (lead, r) in rows {
        w.write(lead, r)?;
    }
    w.finish()
}

/// The writer of [`records_csv_with`], row by row: a study streams its
/// records through it as the trials finish, so the file's bytes are the
/// same whether written at once or as the run goes.
#[derive(Debug)]
pub struct RecordsCsv<W: std::io::Write> {
    w: csv::Writer<W>,
}

impl<W: std::io::Write> RecordsCsv<W> {
    /// Writes the header (`lead_header` first) to `out`.
    pub fn new(out: W, layout: &Layout, lead_header: &[String]) -> Result<Self> {
        let mut w = csv::Writer::from_writer(out);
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
        Ok(Self { w })
    }

    /// Writes one record's row, after `lead`'s columns.
    pub fn write(&mut self, lead: &[String], r: &Record) -> Result<()> {
        let num = |x: f64| ryu::Buffer::new().format(x).to_string();
        let o = &r.outcome;
        let mut row = lead.to_vec();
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
        self.w.write_record(&row)?;
        Ok(())
    }

    /// Flushes every row and gives back the output.
    pub fn finish(self) -> Result<W> {
        self.w.into_inner().map_err(|e| anyhow!("csv: {e}"))
    }
}
