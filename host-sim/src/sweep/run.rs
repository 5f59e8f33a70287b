//! Running units of a sweep: every cell's study, each unit's trial under
//! every condition.

use crate::engine::{Record, progress_bar, run_trials};
use crate::sweep::grid::Grid;
use crate::sweep::study::SweepStudy;
use anyhow::Result;
use std::ops::Range;

/// One run of a sweep: a record and the cell it belongs to.
#[derive(Debug, Clone)]
pub struct CellRecord {
    /// The cell.
    pub cell: usize,
    /// The record.
    pub record: Record,
}

/// The study of every cell, built once.
pub(crate) fn studies<S: SweepStudy>(grid: &Grid) -> Result<Vec<S>> {
    (0..grid.cells())
        .map(|c| grid.config::<S>(c).map(S::of))
        .collect()
}

/// Runs `units` of the sweep (every condition of each unit's trial), in
/// unit order.
pub fn run_units<S: SweepStudy>(
    grid: &Grid,
    units: Range<u64>,
    quiet: bool,
) -> Result<Vec<CellRecord>> {
    let studies = studies::<S>(grid)?;
    let bar = progress_bar(units.end - units.start, quiet)?;
    let t = u64::from(grid.trials);
    let groups = grid.groups();
    let s = groups.len() as u64;
    let mut out = Vec::new();
    for (cell, study) in studies.iter().enumerate() {
        for (si, &group) in groups.iter().enumerate() {
            let start = (cell as u64 * s + si as u64) * t;
            let lo = units.start.max(start);
            let hi = units.end.min(start + t);
            if lo >= hi {
                continue;
            }
            let range = (lo - start) as u32..(hi - start) as u32;
            let records = run_trials(study, group, range, &bar)?;
            out.extend(
                records
                    .into_iter()
                    .map(|record| CellRecord { cell, record }),
            );
        }
    }
    bar.finish_and_clear();
    Ok(out)
}
