//! `host-sim bench`: trials per second for each group and condition of
//! both studies, through the same engine the studies use.

use crate::engine::Study;
use crate::engine::branch::take_tick_counts;
use crate::engine::projection::take_memo_counts;
use crate::studies::arm::ArmStudy;
use crate::studies::arm::config::ArmConfig;
use crate::studies::point::PointStudy;
use crate::studies::point::config::{Preset, StudyConfig};
use anyhow::Result;
use rayon::prelude::*;
use std::time::Instant;

/// Flags of `bench`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Trials per group.
    #[arg(long, default_value_t = 500)]
    pub trials: u32,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
}

/// Runs it.
pub fn run(a: Args) -> Result<()> {
    crate::engine::config::validate_trials(a.trials).map_err(|e| anyhow::anyhow!("--{e}"))?;
    let pool = super::pool(a.threads)?;
    say!(
        "{} threads, {} trials per group and condition (default configurations)",
        pool.current_num_threads(),
        a.trials
    );
    say!(
        "projection: {}; memo {}",
        crate::engine::projection::path().describe(),
        if crate::engine::projection::memo_on() {
            "on"
        } else {
            "off"
        }
    );
    say!("group                           scheme  trials/s   ms/trial");
    let points = PointStudy::new(StudyConfig::preset(Preset::Paper));
    time_study(&pool, &points, a.trials, "study")?;
    time_study(
        &pool,
        &ArmStudy::mico(ArmConfig::default()),
        a.trials,
        "arm study",
    )?;
    Ok(())
}

/// Times every condition of every group of `study` over `trials` trials,
/// prints a row each, and the time the default run would take.
fn time_study<S: Study>(
    pool: &rayon::ThreadPool,
    study: &S,
    trials: u32,
    name: &str,
) -> Result<()> {
    let mut total = 0.0;
    for g in study.groups() {
        let setups: Vec<S::Trial> = (0..trials)
            .map(|i| study.draw(g, i))
            .collect::<Result<_>>()?;
        for c in study.conditions() {
            let t0 = Instant::now();
            pool.install(|| {
                setups
                    .par_iter()
                    .map(|t| study.run(t, c, false).map(|_| ()))
                    .collect::<Result<Vec<()>>>()
            })?;
            let dt = t0.elapsed().as_secs_f64();
            total += dt;
            let n = setups.len() as f64;
            say!(
                "{:<31} {:<6} {:>9.0} {:>10.3}",
                g.title(),
                c.name(),
                n / dt,
                1000.0 * dt / n
            );
        }
    }
    // As the study runs them: a trial's conditions on one thread, so they
    // share the memo and the ticks they have in common.
    say!(
        "group                           every condition  ms/trial  rollouts found in the memo  ticks shared"
    );
    for g in study.groups() {
        let setups: Vec<S::Trial> = (0..trials)
            .map(|i| study.draw(g, i))
            .collect::<Result<_>>()?;
        let conditions = study.conditions();
        take_memo_counts();
        take_tick_counts();
        let t0 = Instant::now();
        pool.install(|| {
            setups
                .par_iter()
                .map(|t| study.run_conditions(t, &conditions, false).map(|_| ()))
                .collect::<Result<Vec<()>>>()
        })?;
        let dt = t0.elapsed().as_secs_f64();
        let share = |(all, part): (u64, u64)| {
            if all > 0 {
                format!("{:.1} % of {all}", 100.0 * part as f64 / all as f64)
            } else {
                "-".to_string()
            }
        };
        let rate = share(take_memo_counts());
        let ticks = share(take_tick_counts());
        say!(
            "{:<31} {:>15} {:>9.3}  {rate:<26}  {ticks}",
            g.title(),
            conditions.len(),
            1000.0 * dt / setups.len() as f64
        );
    }
    say!(
        "projected default {name} ({} trials x {} groups x {} conditions): {:.1} s",
        study.trials(),
        study.groups().len(),
        study.conditions().len(),
        total * f64::from(study.trials()) / f64::from(trials)
    );
    Ok(())
}
