//! Per-tick logs of point-robot trials: `ticks.csv` (every tick of every
//! scheme: time, pose, the user's, the autonomy's and the blended command,
//! mode, alpha, g* and the goal distribution) and `trial.json` (the trial's
//! goals, start, intended goal and each scheme's outcome), enough to redraw
//! Fig. 2 or study any tick without this program.
//!
//! The autonomy's command `u_r` is not part of the core's [`TickOutput`](intent_core::TickOutput)
//! (which is on the wire and in the golden traces); it is recomputed here
//! with the core's public [`Autonomy::command`](intent_core::Autonomy::command)
//! from the same inputs the controller used (the tick's pose, the goals, g*,
//! the dimension weights), so it is the controller's own `u_r`, bit for bit
//! (a test checks that blending it with the user's command gives the
//! logged `u_f` exactly).

use crate::engine::Study;
use crate::engine::catalog::{Condition, Group};
use crate::engine::config::Precision;
use crate::engine::episode::{Episode, TickRecord, narrow, narrow_episode, run_episode};
use crate::engine::outcome::Outcome;
use crate::engine::user::SimulatedUser;
use crate::render::output::Artifact;
use crate::studies::point::{PointStudy, TrialSetup};
use anyhow::{Result, anyhow, bail};
use intent_core::pose::{dimension_weights, unweigh, weigh};
use intent_core::{Command, Kinematics, MAX_GOALS, PointRobot, Pose, Real, Space};
use std::fmt::Write as _;

/// One tick of one scheme, widened to f64.
#[derive(Debug, Clone, PartialEq)]
pub struct Tick {
    /// Tick index (0-based).
    pub tick: u32,
    /// The pose the tick saw.
    pub pose: Pose<f64>,
    /// The user's command `u_h`, as the simulated user gave it.
    pub user: Command<f64>,
    /// The autonomy's command `u_r` toward g*.
    pub autonomy: Command<f64>,
    /// The blended command `u_f` sent to the robot.
    pub blended: Command<f64>,
    /// The mode the user was in during the tick.
    pub mode: u8,
    /// The mode the controller chose for the next tick.
    pub next_mode: u8,
    /// The blending weight.
    pub alpha: f64,
    /// g*, the most probable goal.
    pub goal: u8,
    /// The goal distribution after the tick.
    pub distribution: Vec<f64>,
}

/// One scheme's run of a trial, tick by tick.
#[derive(Debug, Clone, PartialEq)]
pub struct Logged {
    /// The scheme.
    pub condition: Condition,
    /// Its outcome (path recorded).
    pub outcome: Outcome,
    /// Every tick.
    pub ticks: Vec<Tick>,
    /// The pose after the last tick's step, where the trial ended.
    pub end: Pose<f64>,
}

/// The controller's `u_r` for a tick at `pose` with g* = `goal`: what
/// `Controller::tick` computes, from the same public pieces.
pub fn autonomy_command<R: Real>(
    ep: &Episode<R, PointRobot>,
    pose: &Pose<R>,
    goal: usize,
) -> Result<Command<R>> {
    let n_dims = ep.modes.n_dims();
    let mut deltas = [Command::<R>::zeros(); MAX_GOALS];
    let n = ep
        .goals
        .deltas_from(pose, &mut deltas)
        .map_err(|e| anyhow!("{e}"))?;
    let weights = (ep.config.rotation_length != R::one())
        .then(|| dimension_weights(ep.kinematics.space, ep.config.rotation_length));
    if let Some(w) = &weights {
        for d in deltas.iter_mut().take(n) {
            *d = weigh(d, w);
        }
    }
    let u_r = ep.config.autonomy.command(goal, &deltas[..n], n_dims);
    Ok(match &weights {
        Some(w) => unweigh(&u_r, w),
        None => u_r,
    })
}

/// `p` with every number widened exactly to f64.
fn widen_pose<R: Real>(p: &Pose<R>) -> Pose<f64> {
    let w = |x: R| x.to_f64();
    match p {
        Pose::R2(v) => Pose::R2(v.map(w)),
        Pose::R3(v) => Pose::R3(v.map(w)),
        Pose::Se2 { position, heading } => Pose::Se2 {
            position: position.map(w),
            heading: w(*heading),
        },
        Pose::Se3 { position, rotation } => Pose::Se3 {
            position: position.map(w),
            rotation: rotation.map(w),
        },
    }
}

fn log_in<R: Real>(
    ep: &Episode<R, PointRobot>,
    user: &mut SimulatedUser,
) -> Result<(Outcome, Vec<Tick>, Pose<f64>)> {
    let mut ticks = Vec::new();
    let mut mode =
        u8::try_from(ep.initial_mode).map_err(|_| anyhow!("initial mode out of range"))?;
    let mut last: Option<Pose<R>> = None;
    let mut failure: Option<anyhow::Error> = None;
    let outcome = run_episode(ep, user, true, |r: TickRecord<'_, R, PointRobot>| {
        if failure.is_some() {
            return;
        }
        // A mode-button press just before the tick changed the mode it
        // ran in.
        if let Some(m) = r.pressed {
            mode = m;
        }
        let out = r.output;
        match autonomy_command(ep, r.state, usize::from(out.goal)) {
            Ok(u_r) => ticks.push(Tick {
                tick: ticks.len() as u32,
                pose: widen_pose(r.state),
                user: r.user.map(|x| x.to_f64()),
                autonomy: u_r.map(|x| x.to_f64()),
                blended: out.command.map(|x| x.to_f64()),
                mode,
                next_mode: out.mode,
                alpha: out.alpha.to_f64(),
                goal: out.goal,
                distribution: out
                    .distribution
                    .probabilities()
                    .iter()
                    .map(|p| p.to_f64())
                    .collect(),
            }),
            Err(e) => failure = Some(e),
        }
        mode = out.mode;
        // The world's own step (the loop's next state), to know where the
        // trial ended.
        last = Some(ep.kinematics.step(r.state, &out.command, ep.config.dt));
    })?;
    if let Some(e) = failure {
        return Err(e);
    }
    let end = widen_pose(&last.unwrap_or(ep.start));
    Ok((outcome, ticks, end))
}

/// Runs `setup` under `condition` exactly as the study does (same
/// precision, same user seed), logging every tick. Not for a study whose
/// controller runs on a board.
pub fn log_run(study: &PointStudy, setup: &TrialSetup, condition: Condition) -> Result<Logged> {
    let mut user = study.user(setup);
    let ep = study.episode(setup, condition);
    let (outcome, ticks, end) = match study.config.precision {
        Precision::F64 => log_in(&ep, &mut user)?,
        Precision::F32 => {
            let ep32 = narrow_episode::<f32, _, _>(
                &ep,
                PointRobot { space: setup.space },
                narrow(&setup.start)?,
            )?;
            let (o, t, e) = log_in(&ep32, &mut user)?;
            (
                Outcome {
                    dt: ep.config.dt,
                    ..o
                },
                t,
                e,
            )
        }
    };
    Ok(Logged {
        condition,
        outcome,
        ticks,
        end,
    })
}

/// The pose columns of a space.
pub fn pose_columns(space: Space) -> Vec<String> {
    let names: &[&str] = match space {
        Space::R2 => &["x", "y"],
        Space::R3 => &["x", "y", "z"],
        Space::Se2 => &["x", "y", "heading"],
        Space::Se3 => &[
            "x", "y", "z", "r00", "r01", "r02", "r10", "r11", "r12", "r20", "r21", "r22",
        ],
    };
    names.iter().map(|s| s.to_string()).collect()
}

/// A pose's values in [`pose_columns`] order (metres, radians; SE(3)'s
/// rotation matrix row by row, body to world).
pub fn pose_values(p: &Pose<f64>) -> Vec<f64> {
    match p {
        Pose::R2(v) => vec![v[0], v[1]],
        Pose::R3(v) => vec![v[0], v[1], v[2]],
        Pose::Se2 { position, heading } => vec![position[0], position[1], *heading],
        Pose::Se3 { position, rotation } => {
            let mut out = vec![position[0], position[1], position[2]];
            for i in 0..3 {
                for j in 0..3 {
                    out.push(rotation[(i, j)]);
                }
            }
            out
        }
    }
}

/// A tick's time, `tick x dt` rounded to the nanosecond (so tick 3 at
/// 0.1 s is 0.3, not 0.30000000000000004).
pub fn time(tick: u32, dt: f64) -> f64 {
    (f64::from(tick) * dt * 1e9).round() / 1e9
}

/// The header of `ticks.csv` for a trial in `space` with `n_goals` goals.
pub fn header(space: Space, n_goals: usize) -> Vec<String> {
    let n = space.n_dims();
    let mut h: Vec<String> = ["scheme", "tick", "time_s"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    h.extend(pose_columns(space));
    for prefix in ["u_h", "u_r", "u_f"] {
        h.extend((0..n).map(|k| format!("{prefix}_{k}")));
    }
    h.extend(
        ["mode", "next_mode", "alpha", "g_star"]
            .iter()
            .map(|s| s.to_string()),
    );
    h.extend((0..n_goals).map(|i| format!("p_{i}")));
    h.push("intended_goal".into());
    for i in 0..n_goals {
        h.extend(pose_columns(space).iter().map(|c| format!("goal{i}_{c}")));
    }
    h
}

/// `ticks.csv`: one row per tick and scheme, then per scheme one last row
/// (the pose where the trial ended, its `tick` the number of ticks run)
/// whose command, mode and distribution fields are empty. Every row ends
/// with the intended goal and every goal's pose, so the file alone is
/// enough to redraw Fig. 2 (the start is each scheme's first row). Numbers
/// are the shortest text that reads back to the same f64.
pub fn ticks_csv(setup: &TrialSetup, runs: &[Logged]) -> Result<Vec<u8>> {
    let space = setup.space;
    let n_goals = setup.goals.len();
    let n = space.n_dims();
    let mut goals = format!(",{}", setup.intended);
    for g in setup.goals.poses() {
        for v in pose_values(g) {
            let _ = write!(goals, ",{v}");
        }
    }
    let head = header(space, n_goals);
    let mut s = head.join(",");
    s.push('\n');
    let num = |s: &mut String, x: f64| {
        let _ = write!(s, ",{x}");
    };
    for run in runs {
        let dt = run.outcome.dt;
        for t in &run.ticks {
            if t.distribution.len() != n_goals {
                bail!(
                    "tick {} has {} probabilities for {n_goals} goals",
                    t.tick,
                    t.distribution.len()
                );
            }
            let _ = write!(s, "{},{}", run.condition.name(), t.tick);
            num(&mut s, time(t.tick, dt));
            for v in pose_values(&t.pose) {
                num(&mut s, v);
            }
            for c in [&t.user, &t.autonomy, &t.blended] {
                for &x in c.iter().take(n) {
                    num(&mut s, x);
                }
            }
            let _ = write!(s, ",{},{}", t.mode, t.next_mode);
            num(&mut s, t.alpha);
            let _ = write!(s, ",{}", t.goal);
            for &p in &t.distribution {
                num(&mut s, p);
            }
            s.push_str(&goals);
            s.push('\n');
        }
        let steps = run.ticks.len() as u32;
        let _ = write!(s, "{},{steps}", run.condition.name());
        num(&mut s, time(steps, dt));
        for v in pose_values(&run.end) {
            num(&mut s, v);
        }
        for _ in 0..(3 * n + 4 + n_goals) {
            s.push(',');
        }
        s.push_str(&goals);
        s.push('\n');
    }
    Ok(s.into_bytes())
}

/// `trial.json`: the trial (space, seed, index, mode set, inference, goals,
/// start, intended goal) and each scheme's outcome, with its path and the
/// pose where it ended.
pub fn trial_json(seed: u64, setup: &TrialSetup, runs: &[Logged]) -> Result<Vec<u8>> {
    let rows: Vec<serde_json::Value> = runs
        .iter()
        .map(|r| {
            let o = &r.outcome;
            serde_json::json!({
                "scheme": r.condition.name(), "steps": o.steps, "reached": o.reached,
                "onset": o.onset(), "total_assistance": o.total_assistance(),
                "accuracy": o.accuracy(), "onset_s": o.onset_seconds(),
                "time_to_goal_s": o.time_to_goal(), "mode_switches": o.mode_switches,
                "end_pose": pose_values(&r.end),
                "path": o.path,
            })
        })
        .collect();
    let goals: Vec<Vec<f64>> = setup.goals.poses().iter().map(pose_values).collect();
    Ok(serde_json::to_vec_pretty(&serde_json::json!({
        "space": setup.space.name(), "seed": seed, "trial": setup.index,
        "pose_columns": pose_columns(setup.space),
        "goals": goals,
        "start": pose_values(&setup.start),
        "intended_goal": setup.intended,
        "mode_set": setup.modes.to_string(),
        "initial_mode": setup.initial_mode,
        "inference": setup.inference.name(),
        "dt_s": runs.first().map(|r| r.outcome.dt),
        "outcomes": rows,
    }))?)
}

/// Every condition of `study` on trial `index` of `space`, logged.
pub fn log_trial(
    study: &PointStudy,
    space: Space,
    index: u32,
) -> Result<(TrialSetup, Vec<Logged>)> {
    let setup = study.draw(Group::Space(space), index)?;
    let runs = study
        .conditions()
        .into_iter()
        .map(|c| log_run(study, &setup, c))
        .collect::<Result<Vec<_>>>()?;
    Ok((setup, runs))
}

/// The files of `study --log-ticks` for one trial:
/// `ticks_SPACE_TRIAL.csv` and `trial_SPACE_TRIAL.json`.
pub fn trial_artifacts(study: &PointStudy, space: Space, index: u32) -> Result<Vec<Artifact>> {
    let (setup, runs) = log_trial(study, space, index)?;
    let stem = format!("{}_{index}", space.name());
    Ok(vec![
        Artifact {
            name: format!("ticks_{stem}.csv"),
            bytes: ticks_csv(&setup, &runs)?,
        },
        Artifact {
            name: format!("trial_{stem}.json"),
            bytes: trial_json(study.config.seed, &setup, &runs)?,
        },
    ])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::studies::point::config::{Preset, StudyConfig};
    use intent_core::blend::blend;

    fn study(precision: Precision) -> PointStudy {
        let mut c = StudyConfig::preset(Preset::Paper);
        c.trials = 4;
        c.precision = precision;
        PointStudy::new(c)
    }

    #[test]
    fn logged_runs_are_the_studys_runs_and_u_r_is_the_controllers() {
        for precision in [Precision::F64, Precision::F32] {
            let study = study(precision);
            for space in [Space::R2, Space::Se2, Space::Se3] {
                let (setup, runs) = log_trial(&study, space, 1).unwrap();
                assert_eq!(runs.len(), study.conditions().len());
                for run in &runs {
                    // The same outcome the study records for this trial.
                    let o = study.run(&setup, run.condition, true).unwrap();
                    assert_eq!(run.outcome, o, "{space} {}", run.condition.name());
                    assert_eq!(run.ticks.len() as u32, o.steps);
                    let ep = study.episode(&setup, run.condition);
                    for t in &run.ticks {
                        // u_f = alpha u_r + (1 - alpha) u_h (u_h restricted to
                        // the mode and clamped, as the controller does),
                        // exactly. In f32 the controller's numbers are f32:
                        // the check is then in f32.
                        let mode = ep.modes.get(usize::from(t.mode)).unwrap();
                        let lim = ep.config.user_limit;
                        let u_h = mode.restrict(&t.user).map(|x| x.clamp(-lim, lim));
                        match precision {
                            Precision::F64 => {
                                let u_f = blend(t.alpha, &t.autonomy, &u_h);
                                assert_eq!(u_f, t.blended, "{space} tick {}", t.tick);
                            }
                            Precision::F32 => {
                                let n = |v: &Command<f64>| v.map(|x| x as f32);
                                let u_f = blend(t.alpha as f32, &n(&t.autonomy), &n(&u_h));
                                assert_eq!(u_f, n(&t.blended), "{space} tick {}", t.tick);
                            }
                        }
                        let sum: f64 = t.distribution.iter().sum();
                        assert!((sum - 1.0).abs() < 1e-5, "{sum}");
                    }
                    // Where the trial ended is the path's last point.
                    let last = o.path.last().unwrap();
                    let end = run.end.position3();
                    for k in 0..3 {
                        assert_eq!(end[k], last[k], "{space} end");
                    }
                }
            }
        }
    }

    #[test]
    fn ticks_csv_has_its_columns_and_ends_where_trial_json_does() {
        let study = study(Precision::F64);
        let (setup, runs) = log_trial(&study, Space::R2, 0).unwrap();
        let csv = String::from_utf8(ticks_csv(&setup, &runs).unwrap()).unwrap();
        let mut lines = csv.lines();
        let head: Vec<&str> = lines.next().unwrap().split(',').collect();
        let n = setup.goals.len();
        // scheme, tick, time_s, x, y, 2 x 3 commands, 4 fields, n
        // probabilities, the intended goal, 2 coordinates per goal.
        assert_eq!(head.len(), 3 + 2 + 6 + 4 + n + 1 + 2 * n);
        assert_eq!(&head[..5], ["scheme", "tick", "time_s", "x", "y"]);
        assert_eq!(
            &head[5..11],
            ["u_h_0", "u_h_1", "u_r_0", "u_r_1", "u_f_0", "u_f_1"]
        );
        assert_eq!(&head[11..15], ["mode", "next_mode", "alpha", "g_star"]);
        assert_eq!(head[15], "p_0");
        assert_eq!(head[15 + n], "intended_goal");
        assert_eq!(head[16 + n], "goal0_x");
        let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
        assert!(rows.iter().all(|r| r.len() == head.len()));
        let total: u32 = runs.iter().map(|r| r.outcome.steps + 1).sum();
        assert_eq!(rows.len() as u32, total);
        let json: serde_json::Value =
            serde_json::from_slice(&trial_json(2018, &setup, &runs).unwrap()).unwrap();
        assert_eq!(json["intended_goal"], setup.intended);
        assert_eq!(json["goals"].as_array().unwrap().len(), n);
        assert_eq!(json["start"].as_array().unwrap().len(), 2);
        for (run, out) in runs.iter().zip(json["outcomes"].as_array().unwrap()) {
            let name = run.condition.name();
            let mine: Vec<&Vec<&str>> = rows.iter().filter(|r| r[0] == name).collect();
            let last = mine.last().unwrap();
            assert_eq!(last[1], run.outcome.steps.to_string());
            assert!(
                last[5..15 + n].iter().all(|f| f.is_empty()),
                "the end row has no commands"
            );
            assert_eq!(last[15 + n], setup.intended.to_string());
            // Goal 0's coordinates, as trial.json has them.
            let g0: Vec<f64> = last[16 + n..18 + n]
                .iter()
                .map(|x| x.parse().unwrap())
                .collect();
            let j0: Vec<f64> = json["goals"][0]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            assert_eq!(g0, j0);
            let end: Vec<f64> = last[3..5].iter().map(|x| x.parse().unwrap()).collect();
            let path = out["path"].as_array().unwrap();
            let json_end: Vec<f64> = path.last().unwrap().as_array().unwrap()[..2]
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            // The CSV's numbers read back to the same f64 as the JSON's.
            assert_eq!(end, json_end, "{name}");
            // And the first row is the start.
            let first: Vec<f64> = mine[0][3..5].iter().map(|x| x.parse().unwrap()).collect();
            let start: Vec<f64> = json["start"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            assert_eq!(first, start);
        }
    }
}
