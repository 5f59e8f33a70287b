//! A study report's sensitivity section as a sweep: the small grid a study
//! declares ([`Study::sensitivity`]) over its own configuration, run
//! through the same grid, runner and per-cell statistics as any sweep.

use crate::engine::Study;
use crate::engine::catalog::Condition;
use crate::render::report::Sensitivity;
use crate::sweep::grid::{Factor, Grid, insert, level_text};
use crate::sweep::run::{run_units, studies};
use crate::sweep::study::SweepStudy;
use crate::sweep::{analyse_cells, records_by_cell};
use anyhow::{Result, anyhow, bail};

/// The grid of `study`'s sensitivity section, when it declares one: its
/// configuration as the base of every cell, the declared keys over it, its
/// seed and groups, the declared trials and factors.
pub fn sensitivity_grid<S: SweepStudy>(study: &S) -> Result<Option<Grid>> {
    let Some(spec) = study.sensitivity() else {
        return Ok(None);
    };
    let config = study.config();
    let mut base = toml::Table::try_from(config).map_err(|e| anyhow!("{e}"))?;
    for (key, value) in &spec.set {
        insert(&mut base, key, value.clone());
    }
    let (seed, _, spaces) = S::run_of(config);
    let mut factors: Vec<Factor> = spec
        .factors
        .iter()
        .map(|(key, values)| Factor {
            key: (*key).to_string(),
            values: values.clone(),
        })
        .collect();
    factors.sort_by(|a, b| a.key.cmp(&b.key));
    let grid = Grid {
        study: S::NAME,
        preset: S::preset_of(config),
        base: Some(base),
        spaces,
        trials: spec.trials,
        seed,
        factors,
    };
    grid.check::<S>()?;
    // Every cell is the study's own configuration with the declared keys
    // and its levels: nothing the preset has and the study had not.
    for cell in 0..grid.cells() {
        let mut over = toml::Table::new();
        for (key, value) in &spec.set {
            insert(&mut over, key, value.clone());
        }
        for (f, l) in grid.factors.iter().zip(grid.levels(cell)) {
            insert(&mut over, &f.key, f.values[l].clone());
        }
        let mut want: S::Config = crate::engine::config::overlay(config, over)?;
        S::set_run(&mut want, &grid);
        if grid.config::<S>(cell)? != want {
            bail!(
                "the sensitivity grid's cell {cell} ({}) is not the study's configuration with its levels",
                grid.describe(cell)
            );
        }
    }
    Ok(Some(grid))
}

/// A cell's label: each factor's last key segment and its level
/// (`adaptive_confidence = 1.1`), numbers as Rust prints them.
fn label(grid: &Grid, cell: usize) -> String {
    grid.factors
        .iter()
        .zip(grid.levels(cell))
        .map(|(f, l)| {
            let short = f.key.rsplit('.').next().unwrap_or(&f.key);
            let value = match &f.values[l] {
                toml::Value::Float(x) => x.to_string(),
                v => level_text(v),
            };
            format!("{short} = {value}")
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// Runs `study`'s sensitivity grid (every unit, on the current pool) and
/// analyses each cell, in cell order; empty when it declares none.
pub fn sensitivity<S: SweepStudy>(study: &S) -> Result<Vec<Sensitivity>> {
    let Some(grid) = sensitivity_grid(study)? else {
        return Ok(Vec::new());
    };
    let records = run_units::<S>(&grid, 0..grid.units(), true)?;
    let conditions: Vec<Vec<Condition>> =
        studies::<S>(&grid)?.iter().map(Study::conditions).collect();
    let by_cell = records_by_cell(&grid, &records);
    let cell_stats = analyse_cells(&grid.groups(), &by_cell, &conditions)?;
    Ok(conditions
        .into_iter()
        .enumerate()
        .map(|(cell, conditions)| Sensitivity {
            label: label(&grid, cell),
            trials: grid.trials,
            conditions,
            stats: cell_stats
                .iter()
                .filter(|c| c.cell == cell)
                .map(|c| c.stats.clone())
                .collect(),
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::analyse;
    use crate::engine::run_study;
    use crate::studies::arm::ArmStudy;
    use crate::studies::arm::config::ArmConfig;
    use crate::studies::point::PointStudy;
    use crate::studies::point::config::{Preset, SpaceName, StudyConfig};
    use intent_core::SelectionScheme;

    /// The point-robot study's variants as a study spelt them out by hand:
    /// GRD and ADA only, no control, at most 500 trials, one threshold.
    fn point_variant(c: &StudyConfig, t: f64) -> StudyConfig {
        let mut v = c.clone();
        v.trials = v.trials.min(500);
        v.schemes = vec![SelectionScheme::Greedy, SelectionScheme::Adaptive];
        v.no_assistance_control = false;
        v.controller.selection.adaptive_confidence = t;
        v
    }

    #[test]
    fn the_declared_grids_resolve_to_the_studies_variants() {
        let mut c = StudyConfig::preset(Preset::AuthorsCode);
        c.trials = 800;
        c.spaces = vec![SpaceName::Se2];
        c.no_assistance_control = true;
        let point = PointStudy::new(c.clone());
        let grid = sensitivity_grid(&point).unwrap().unwrap();
        assert_eq!(grid.cells(), 3);
        for (cell, t) in [1.1, 1.2, 1.4].into_iter().enumerate() {
            assert_eq!(
                grid.config::<PointStudy>(cell).unwrap(),
                point_variant(&c, t)
            );
            assert_eq!(label(&grid, cell), format!("adaptive_confidence = {t}"));
        }
        let arm = ArmStudy::mico(ArmConfig::default());
        let grid = sensitivity_grid(&arm).unwrap().unwrap();
        for (cell, l) in [0.1, 0.2, 1.0].into_iter().enumerate() {
            let want = ArmConfig {
                trials: 200,
                rotation_length: l,
                ..ArmConfig::default()
            };
            assert_eq!(grid.config::<ArmStudy>(cell).unwrap(), want);
            assert_eq!(label(&grid, cell), format!("rotation_length = {l}"));
        }
        assert_eq!(label(&grid, 2), "rotation_length = 1");
    }

    #[test]
    fn the_section_is_each_variant_run_as_a_study() {
        let mut c = StudyConfig::preset(Preset::Paper);
        c.trials = 5;
        c.spaces = vec![SpaceName::R2, SpaceName::Se3];
        let got = sensitivity(&PointStudy::new(c.clone())).unwrap();
        assert_eq!(got.len(), 3);
        for (v, t) in got.iter().zip([1.1, 1.2, 1.4]) {
            let study = PointStudy::new(point_variant(&c, t));
            let records = run_study(&study, true).unwrap();
            let stats = analyse(&records, &study.groups(), &study.conditions()).unwrap();
            assert_eq!(v.trials, 5);
            assert_eq!(v.conditions, study.conditions());
            assert_eq!(format!("{:?}", v.stats), format!("{stats:?}"));
        }
    }
}
