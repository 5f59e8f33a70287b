//! A study report's sensitivity section as sweeps: the small grids a study
//! declares ([`Study::sensitivity`]) over its own configuration, each run
//! through the same grid, runner and per-cell statistics as any sweep.

use crate::analysis::analyse_runs;
use crate::analysis::runs::RunTable;
use crate::engine::catalog::Condition;
use crate::engine::{SensitivityGrid, Study};
use crate::render::report::Sensitivity;
use crate::sweep::grid::{Factor, Grid, insert, level_text};
use crate::sweep::run::{run_units, studies};
use crate::sweep::study::SweepStudy;
use anyhow::{Result, anyhow, bail};

/// The grids of `study`'s sensitivity section, in the order it declares
/// them: each with its configuration as the base of every cell, the
/// declared keys over it, its seed and groups, the declared trials and
/// factors.
pub fn sensitivity_grids<S: SweepStudy>(study: &S) -> Result<Vec<Grid>> {
    study
        .sensitivity()
        .iter()
        .map(|spec| sensitivity_grid(study, spec))
        .collect()
}

fn sensitivity_grid<S: SweepStudy>(study: &S, spec: &SensitivityGrid) -> Result<Grid> {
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
    Ok(grid)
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

/// Runs `study`'s sensitivity grids (on the current pool) and analyses
/// each cell, grid by grid in cell order; empty when it declares none.
///
/// `done` is the study's own runs, when it has run: a cell whose
/// configuration is the study's but for the keys that only choose the
/// conditions and the trial count ([`SweepStudy::RUN_SET_KEYS`]) would run
/// exactly the first trials of those conditions again, so it reads them
/// from `done` (when it has every one of them) instead. In the default
/// studies that is the middle cell of every grid.
pub fn sensitivity<S: SweepStudy>(study: &S, done: Option<&RunTable>) -> Result<Vec<Sensitivity>> {
    let mut out = Vec::new();
    for grid in sensitivity_grids(study)? {
        out.extend(run_grid(study, &grid, done)?);
    }
    Ok(out)
}

/// One grid's cells, each read from `done` or run, and analysed.
fn run_grid<S: SweepStudy>(
    study: &S,
    grid: &Grid,
    done: Option<&RunTable>,
) -> Result<Vec<Sensitivity>> {
    let conditions: Vec<Vec<Condition>> =
        studies::<S>(grid)?.iter().map(Study::conditions).collect();
    let groups = grid.groups();
    let trials = grid.trials as usize;
    let units_per_cell = groups.len() as u64 * u64::from(grid.trials);
    let mut out = Vec::new();
    for (cell, conditions) in conditions.into_iter().enumerate() {
        // A configuration that cannot be compared is run.
        let reused = match done {
            Some(d) if same_runs::<S>(study.config(), grid, cell).unwrap_or(false) => {
                d.prefix(&groups, &conditions, trials)
            }
            _ => None,
        };
        let table = match reused {
            Some(t) => t,
            None => {
                let first = cell as u64 * units_per_cell;
                let records = run_units::<S>(grid, first..first + units_per_cell, true)?;
                RunTable::from_records(records.iter().map(|r| &r.record), &groups, &conditions)?
            }
        };
        out.push(Sensitivity {
            label: label(grid, cell),
            trials: grid.trials,
            conditions,
            stats: analyse_runs(&table),
        });
    }
    Ok(out)
}

/// Whether `cell` of `grid` is `config` but for the keys that choose only
/// the conditions and the trial count. Compared as printed TOML, so that
/// every number is compared by its digits (a `-0.0` is not a `0.0`).
fn same_runs<S: SweepStudy>(config: &S::Config, grid: &Grid, cell: usize) -> Result<bool> {
    let strip = |c: &S::Config| -> Result<String> {
        let mut t = toml::Table::try_from(c).map_err(|e| anyhow!("{e}"))?;
        for key in S::RUN_SET_KEYS {
            t.remove(*key);
        }
        toml::to_string(&t).map_err(|e| anyhow!("{e}"))
    };
    Ok(strip(&grid.config::<S>(cell)?)? == strip(config)?)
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
    /// GRD (and ADA when `ada`) with GRD-S and ADA-S, no control, at most
    /// 500 trials, one parameter changed.
    fn point_variant(c: &StudyConfig, ada: bool, set: impl Fn(&mut StudyConfig)) -> StudyConfig {
        let mut v = c.clone();
        v.trials = v.trials.min(500);
        v.schemes = vec![SelectionScheme::Greedy];
        if ada {
            v.schemes.push(SelectionScheme::Adaptive);
        }
        v.stall_aware_schemes = vec![SelectionScheme::Greedy, SelectionScheme::Adaptive];
        v.no_assistance_control = false;
        set(&mut v);
        v
    }

    #[test]
    fn the_declared_grids_resolve_to_the_studies_variants() {
        let mut c = StudyConfig::preset(Preset::AuthorsCode);
        c.trials = 800;
        c.spaces = vec![SpaceName::Se2];
        c.no_assistance_control = true;
        // A configuration without stall-aware conditions still gets them in
        // the filter's rows, which are about them.
        c.stall_aware_schemes = Vec::new();
        let point = PointStudy::new(c.clone());
        let grids = sensitivity_grids(&point).unwrap();
        assert_eq!(grids.len(), 3);
        assert!(grids.iter().all(|g| g.cells() == 3));
        for (cell, t) in [1.1, 1.2, 1.4].into_iter().enumerate() {
            let want = point_variant(&c, true, |v| v.controller.selection.adaptive_confidence = t);
            assert_eq!(grids[0].config::<PointStudy>(cell).unwrap(), want);
            assert_eq!(label(&grids[0], cell), format!("adaptive_confidence = {t}"));
        }
        for (cell, s) in [0.5, 1.0, 2.0].into_iter().enumerate() {
            let want = point_variant(&c, false, |v| v.controller.selection.settle_steps = s);
            assert_eq!(grids[1].config::<PointStudy>(cell).unwrap(), want);
            assert_eq!(label(&grids[1], cell), format!("settle_steps = {s}"));
        }
        for (cell, d) in [1.0, 2.0, 4.0].into_iter().enumerate() {
            let want = point_variant(&c, false, |v| v.controller.selection.release_steps = d);
            assert_eq!(grids[2].config::<PointStudy>(cell).unwrap(), want);
            assert_eq!(label(&grids[2], cell), format!("release_steps = {d}"));
        }
        let arm = ArmStudy::mico(ArmConfig::default());
        let grids = sensitivity_grids(&arm).unwrap();
        assert_eq!(grids.len(), 3);
        for (cell, l) in [0.1, 0.2, 1.0].into_iter().enumerate() {
            let want = ArmConfig {
                trials: 200,
                rotation_length: l,
                ..ArmConfig::default()
            };
            assert_eq!(grids[0].config::<ArmStudy>(cell).unwrap(), want);
            assert_eq!(label(&grids[0], cell), format!("rotation_length = {l}"));
        }
        assert_eq!(label(&grids[0], 2), "rotation_length = 1");
        let filter = |set: &dyn Fn(&mut ArmConfig)| {
            let mut want = ArmConfig {
                trials: 200,
                schemes: vec![SelectionScheme::Greedy],
                stall_aware_schemes: vec![SelectionScheme::Greedy, SelectionScheme::Adaptive],
                no_assistance_control: false,
                ..ArmConfig::default()
            };
            set(&mut want);
            want
        };
        for (cell, s) in [0.5, 1.0, 2.0].into_iter().enumerate() {
            let want = filter(&|w| w.selection.settle_steps = s);
            assert_eq!(grids[1].config::<ArmStudy>(cell).unwrap(), want);
        }
        for (cell, d) in [1.0, 2.0, 4.0].into_iter().enumerate() {
            let want = filter(&|w| w.selection.release_steps = d);
            assert_eq!(grids[2].config::<ArmStudy>(cell).unwrap(), want);
        }
    }

    #[test]
    fn the_section_is_each_variant_run_as_a_study() {
        let mut c = StudyConfig::preset(Preset::Paper);
        c.trials = 5;
        c.spaces = vec![SpaceName::R2, SpaceName::Se3];
        let got = sensitivity(&PointStudy::new(c.clone()), None).unwrap();
        assert_eq!(got.len(), 9);
        type Set = fn(&mut StudyConfig);
        let variants: [(bool, Set); 9] = [
            (true, |v| v.controller.selection.adaptive_confidence = 1.1),
            (true, |v| v.controller.selection.adaptive_confidence = 1.2),
            (true, |v| v.controller.selection.adaptive_confidence = 1.4),
            (false, |v| v.controller.selection.settle_steps = 0.5),
            (false, |v| v.controller.selection.settle_steps = 1.0),
            (false, |v| v.controller.selection.settle_steps = 2.0),
            (false, |v| v.controller.selection.release_steps = 1.0),
            (false, |v| v.controller.selection.release_steps = 2.0),
            (false, |v| v.controller.selection.release_steps = 4.0),
        ];
        for (v, (ada, set)) in got.iter().zip(variants) {
            let study = PointStudy::new(point_variant(&c, ada, set));
            let records = run_study(&study, true).unwrap();
            let stats = analyse(&records, &study.groups(), &study.conditions()).unwrap();
            assert_eq!(v.trials, 5);
            assert_eq!(v.conditions, study.conditions());
            assert_eq!(format!("{:?}", v.stats), format!("{stats:?}"));
        }
    }

    #[test]
    fn the_cells_that_are_the_study_read_its_runs() {
        // Each grid's middle cell (ADA's confidence 1.2, settling after 1
        // and releasing after 2 user steps) is the paper's configuration
        // but for the conditions and the trials. Given the study's own
        // runs, the section is the same as when every cell runs. Given the
        // runs of another seed instead, exactly those three cells show that
        // seed's statistics (so they read the table, and no other cell
        // does).
        let mut c = StudyConfig::preset(Preset::Paper);
        c.trials = 6;
        c.spaces = vec![SpaceName::R2];
        let study = PointStudy::new(c.clone());
        let runs_of = |study: &PointStudy| {
            let records = run_study(study, true).unwrap();
            RunTable::from_records(&records, &study.groups(), &study.conditions()).unwrap()
        };
        let fresh = sensitivity(&study, None).unwrap();
        let own = sensitivity(&study, Some(&runs_of(&study))).unwrap();
        assert_eq!(format!("{own:?}"), format!("{fresh:?}"));

        let other = runs_of(&PointStudy::new(StudyConfig {
            seed: c.seed + 1,
            ..c.clone()
        }));
        let mixed = sensitivity(&study, Some(&other)).unwrap();
        assert_eq!(mixed.len(), 9);
        for (cell, (m, f)) in mixed.iter().zip(&fresh).enumerate() {
            if cell % 3 == 1 {
                let table = other.prefix(&study.groups(), &m.conditions, 6).unwrap();
                assert_eq!(
                    format!("{:?}", m.stats),
                    format!("{:?}", analyse_runs(&table))
                );
                assert_ne!(
                    format!("{:?}", m.stats),
                    format!("{:?}", f.stats),
                    "cell {cell}"
                );
            } else {
                assert_eq!(
                    format!("{:?}", m.stats),
                    format!("{:?}", f.stats),
                    "cell {cell}"
                );
            }
        }
    }
}
