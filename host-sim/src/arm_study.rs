//! The robotic-arm study (paper §V-C, SPEC §7): a kinematic Kinova MICO
//! driven through a 1-D discrete interface with idle time, mode switch
//! assistance every 5 s, KL against GRD (ENT and HEU too).

use crate::config::one_line;
use crate::plot::{BoxData, BoxGroup, box_figures, title};
use crate::stats::{RankSum, Summary, rank_sum, summarise};
use crate::study::METRICS;
use crate::world::{ONSET_NEVER, trial_seed};
use anyhow::{Context, Result, anyhow, bail};
use intent_core::arm::{Arm, Joints, mico};
use intent_core::{
    AlphaRamp, Autonomy, Command, Controller, ControllerConfig, DnfParams, GoalSet, Inference,
    Kinematics, ModeSet, Pose, SelectionParams, SelectionScheme, Space,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::Path;

/// Where goals may lie: in front of the arm, within reach.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Workspace {
    /// Nearest distance from the base's vertical axis (m).
    pub min_radius: f64,
    /// Farthest distance from the base's vertical axis (m).
    pub max_radius: f64,
    /// Lowest height (m).
    pub min_z: f64,
    /// Highest height (m).
    pub max_z: f64,
    /// Goals have `y` at most this (m): the side the driver's home pose
    /// (J1 = 275 deg) faces.
    pub max_y: f64,
}

/// Every parameter of the arm study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmConfig {
    /// Study seed.
    pub seed: u64,
    /// Trials per task.
    pub trials: u32,
    /// Control period (s).
    pub dt: f64,
    /// Most control periods per trial (40 s at 0.1 s).
    pub steps: u32,
    /// Mode switch assistance every this many periods (5 s at 0.1 s).
    pub select_every: u16,
    /// The interface's speed: command in {-1, 0, +1} times this (m/s for
    /// the three linear dimensions, rad/s for the three angular ones).
    pub speed: f64,
    /// Distance along a dimension under which the user stops on it.
    pub deadband: f64,
    /// Idle-time fraction is drawn uniformly in `[sparsity_min, sparsity_max]`.
    pub sparsity_min: f64,
    /// See `sparsity_min`.
    pub sparsity_max: f64,
    /// The central start configuration (deg, driver convention).
    pub home_deg: [f64; 6],
    /// Start configuration: home plus uniform noise of this many degrees per joint.
    pub start_spread_deg: f64,
    /// Goal configurations: home plus uniform noise of this many degrees per joint.
    pub goal_spread_deg: f64,
    /// Where goal positions must lie.
    pub workspace: Workspace,
    /// Goals are at least this far apart, and from the start (m).
    pub min_separation: f64,
    /// A trial ends when the position error is at most this (m) ...
    pub reach_distance: f64,
    /// ... and the orientation error at most this (rad).
    pub reach_angle: f64,
    /// Projection and tie parameters.
    pub selection: SelectionParams<f64>,
    /// The autonomy.
    pub autonomy: Autonomy<f64>,
    /// The ramp.
    pub ramp: AlphaRamp<f64>,
    /// The DNF (the authors' arm parameter set by default).
    pub inference: DnfParams<f64>,
}

impl Default for ArmConfig {
    fn default() -> Self {
        let mut selection = SelectionParams::paper();
        selection.v_lim = 0.15;
        Self {
            seed: 2018,
            trials: 1000,
            dt: 0.1,
            steps: 400,
            select_every: 50,
            speed: 0.15,
            deadband: 0.01,
            sparsity_min: 0.2,
            sparsity_max: 0.8,
            home_deg: [275.0, 167.0, 57.0, 241.0, 83.0, 75.0],
            start_spread_deg: 10.0,
            goal_spread_deg: 40.0,
            workspace: Workspace {
                min_radius: 0.2,
                max_radius: 0.6,
                min_z: 0.0,
                max_z: 0.55,
                max_y: -0.1,
            },
            min_separation: 0.1,
            reach_distance: 0.02,
            reach_angle: 0.1,
            selection,
            autonomy: Autonomy {
                repeller_mu: Some(100.0),
                speed_cap: 0.15,
            },
            ramp: AlphaRamp::paper(),
            inference: DnfParams {
                tau_moving: 4.0,
                tau_idle: 100.0,
                lambda: 120.0,
                proximity_radius: Some(0.17),
            },
        }
    }
}

impl ArmConfig {
    /// Reads TOML over the defaults (unknown keys are errors).
    pub fn from_toml_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read config file {}", path.display()))?;
        Self::from_toml_over_default(&text)
            .with_context(|| format!("config file {}", path.display()))
    }

    /// Parses TOML over the defaults.
    pub fn from_toml_over_default(text: &str) -> Result<Self> {
        let overlay: toml::Table =
            toml::from_str(text).map_err(|e| anyhow!("{}", one_line(&e.to_string())))?;
        let mut merged = toml::Table::try_from(Self::default()).map_err(|e| anyhow!("{e}"))?;
        crate::config::merge(&mut merged, overlay);
        let c: Self = toml::Value::Table(merged)
            .try_into()
            .map_err(|e: toml::de::Error| anyhow!("{}", one_line(&e.to_string())))?;
        c.validate()?;
        Ok(c)
    }

    /// Checks every value.
    pub fn validate(&self) -> Result<()> {
        let pos = |x: f64| x.is_finite() && x > 0.0;
        if self.trials == 0 {
            bail!("trials must be at least 1");
        }
        if !pos(self.dt) || !pos(self.speed) || self.steps == 0 {
            bail!("dt, speed and steps must be positive");
        }
        if !(0.0..=1.0).contains(&self.sparsity_min)
            || !(0.0..=1.0).contains(&self.sparsity_max)
            || self.sparsity_min > self.sparsity_max
        {
            bail!("sparsity_min <= sparsity_max must lie in [0, 1]");
        }
        let w = &self.workspace;
        if !(w.min_radius < w.max_radius && w.min_z < w.max_z) {
            bail!("workspace needs min_radius < max_radius and min_z < max_z");
        }
        if self.home_deg.iter().any(|d| !d.is_finite())
            || !self.goal_spread_deg.is_finite()
            || !self.start_spread_deg.is_finite()
        {
            bail!("home_deg and spreads must be finite");
        }
        self.controller(SelectionScheme::Kl)
            .validate()
            .map_err(|e| anyhow!("controller: {e}"))?;
        Ok(())
    }

    /// The controller configuration for one scheme.
    pub fn controller(&self, scheme: SelectionScheme) -> ControllerConfig<f64> {
        ControllerConfig {
            dt: self.dt,
            inference: Inference::Dnf(self.inference),
            scheme,
            selection: self.selection,
            select_every: self.select_every,
            selection_budget: 0,
            autonomy: self.autonomy,
            ramp: self.ramp,
            user_limit: self.speed,
        }
    }
}

/// The two tasks of §V-C.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Task {
    /// Four goals with the same orientation.
    SameOrientation,
    /// Five goals with different orientations.
    DifferentOrientations,
}

impl Task {
    /// Both, in the paper's order.
    pub const ALL: [Task; 2] = [Task::SameOrientation, Task::DifferentOrientations];
    /// Name used in files.
    pub fn name(self) -> &'static str {
        match self {
            Task::SameOrientation => "same_orientation",
            Task::DifferentOrientations => "different_orientations",
        }
    }
    fn n_goals(self) -> usize {
        match self {
            Task::SameOrientation => 4,
            Task::DifferentOrientations => 5,
        }
    }
    fn id(self) -> u32 {
        match self {
            Task::SameOrientation => 0,
            Task::DifferentOrientations => 1,
        }
    }
}

/// One arm trial's initial conditions.
#[derive(Debug, Clone)]
pub struct ArmTrial {
    /// Task.
    pub task: Task,
    /// Index.
    pub index: u32,
    /// Start configuration.
    pub start: Joints<f64, 6>,
    /// Goal poses.
    pub goals: GoalSet<f64>,
    /// Intended goal.
    pub intended: usize,
    /// Idle fraction.
    pub sparsity: f64,
    /// Initial mode.
    pub initial_mode: usize,
    /// Seed of the user's idle-time draws.
    pub user_seed: u64,
}

fn jitter(
    rng: &mut ChaCha8Rng,
    arm: &Arm<f64, 6>,
    home: &[f64; 6],
    spread_deg: f64,
) -> Joints<f64, 6> {
    let q = Joints::<f64, 6>::from_iterator(home.iter().map(|h| {
        let d = if spread_deg > 0.0 {
            rng.random_range(-spread_deg..=spread_deg)
        } else {
            0.0
        };
        (h + d).to_radians()
    }));
    arm.clamp(&q)
}

// Arm trials use stream ids 100+ of the shared seed mix, apart from the
// point-robot study's streams.
fn arm_seed(seed: u64, task: Task, index: u32, stream: u64) -> u64 {
    trial_seed(
        seed,
        Space::Se3,
        index,
        100 + 10 * u64::from(task.id()) + stream,
    )
}

impl ArmTrial {
    /// Draws trial `index` of `task`. Goals are end-effector poses of
    /// random configurations near home (so they are reachable), kept when in
    /// the workspace and separated; task 1 gives every goal the first goal's
    /// orientation.
    pub fn draw(c: &ArmConfig, arm: &Arm<f64, 6>, task: Task, index: u32) -> Result<Self> {
        let mut rng = ChaCha8Rng::seed_from_u64(arm_seed(c.seed, task, index, 0));
        let start = jitter(&mut rng, arm, &c.home_deg, c.start_spread_deg);
        let (start_pos, _) = arm.forward(&start);
        let w = &c.workspace;
        let mut goals: Vec<Pose<f64>> = Vec::new();
        let mut tries = 0;
        while goals.len() < task.n_goals() {
            tries += 1;
            if tries > 100_000 {
                bail!(
                    "cannot place {} goals in the arm workspace; widen workspace or goal_spread_deg",
                    task.n_goals()
                );
            }
            let q = jitter(&mut rng, arm, &c.home_deg, c.goal_spread_deg);
            let (p, r) = arm.forward(&q);
            let radius = (p[0] * p[0] + p[1] * p[1]).sqrt();
            let inside = radius >= w.min_radius
                && radius <= w.max_radius
                && p[2] >= w.min_z
                && p[2] <= w.max_z
                && p[1] <= w.max_y;
            let apart = (p - start_pos).norm() >= c.min_separation
                && goals
                    .iter()
                    .all(|g| (g.position3() - p).norm() >= c.min_separation);
            if inside && apart {
                let rotation = match (task, goals.first()) {
                    (Task::SameOrientation, Some(Pose::Se3 { rotation, .. })) => *rotation,
                    _ => r,
                };
                goals.push(Pose::Se3 {
                    position: p,
                    rotation,
                });
            }
        }
        let intended = rng.random_range(0..goals.len());
        let sparsity = rng.random_range(c.sparsity_min..=c.sparsity_max);
        let initial_mode = rng.random_range(0..6);
        Ok(Self {
            task,
            index,
            start,
            goals: GoalSet::new(&goals).map_err(|e| anyhow!("{e}"))?,
            intended,
            sparsity,
            initial_mode,
            user_seed: arm_seed(c.seed, task, index, 1),
        })
    }
}

/// One row of `arm_trials.csv`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ArmRow {
    /// Task name.
    pub task: &'static str,
    /// Trial index.
    pub trial: u32,
    /// Scheme.
    pub scheme: &'static str,
    /// Inference scheme.
    pub inference: &'static str,
    /// Goal count.
    pub n_goals: usize,
    /// Idle fraction.
    pub sparsity: f64,
    /// Steps run.
    pub steps: u32,
    /// Reached.
    pub reached: bool,
    /// Onset.
    pub onset: f64,
    /// Total assistance.
    pub total_assistance: f64,
    /// Accuracy.
    pub accuracy: f64,
}

/// Runs one arm trial with one scheme.
pub fn run_arm(
    c: &ArmConfig,
    arm: &Arm<f64, 6>,
    t: &ArmTrial,
    scheme: SelectionScheme,
) -> Result<ArmRow> {
    let modes = ModeSet::singles(6).map_err(|e| anyhow!("{e}"))?;
    let mut ctl = Controller::new(
        *arm,
        c.controller(scheme),
        t.goals.clone(),
        modes.clone(),
        t.initial_mode,
        &t.start,
    )
    .map_err(|e| anyhow!("{e}"))?;
    let goal = t.goals.poses()[t.intended];
    let mut rng = ChaCha8Rng::seed_from_u64(t.user_seed);
    let mut q = t.start;
    let (mut steps, mut assisted, mut correct) = (0u32, 0u32, 0u32);
    let mut onset = None;
    let mut reached = false;
    for step in 0..c.steps {
        let d = arm.pose(&q).delta_to(&goal).map_err(|e| anyhow!("{e}"))?;
        let mut u = Command::zeros();
        let idle = rng.random_bool(t.sparsity);
        if !idle && let Some(m) = modes.get(ctl.mode()) {
            for k in m.dims() {
                if d[k].abs() > c.deadband {
                    u[k] = c.speed * d[k].signum();
                }
            }
        }
        let out = ctl.tick(&u, &q).map_err(|e| anyhow!("tick {step}: {e}"))?;
        steps += 1;
        if usize::from(out.goal) == t.intended {
            correct += 1;
            if out.alpha > 0.0 {
                assisted += 1;
                onset.get_or_insert(step);
            }
        }
        q = arm.step(&q, &out.command, c.dt);
        let e = arm.pose(&q).delta_to(&goal).map_err(|e| anyhow!("{e}"))?;
        let pos = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
        let ang = (e[3] * e[3] + e[4] * e[4] + e[5] * e[5]).sqrt();
        if pos <= c.reach_distance && ang <= c.reach_angle {
            reached = true;
            break;
        }
    }
    let n = f64::from(steps.max(1));
    Ok(ArmRow {
        task: t.task.name(),
        trial: t.index,
        scheme: scheme.abbreviation(),
        inference: "dnf",
        n_goals: t.goals.len(),
        sparsity: t.sparsity,
        steps,
        reached,
        onset: onset.map_or(ONSET_NEVER, |s| f64::from(s) / n),
        total_assistance: f64::from(assisted) / n,
        accuracy: f64::from(correct) / n,
    })
}

/// Runs both tasks, every scheme on every trial.
pub fn run_arm_study(c: &ArmConfig) -> Result<Vec<ArmRow>> {
    let arm = mico::<f64>();
    let mut rows = Vec::new();
    for task in Task::ALL {
        let per: Vec<Result<Vec<ArmRow>>> = (0..c.trials)
            .into_par_iter()
            .map(|i| {
                let t = ArmTrial::draw(c, &arm, task, i)?;
                SelectionScheme::STUDY
                    .iter()
                    .map(|&s| run_arm(c, &arm, &t, s))
                    .collect()
            })
            .collect();
        for r in per {
            rows.extend(r?);
        }
    }
    Ok(rows)
}

fn metric(r: &ArmRow, m: &str) -> f64 {
    match m {
        "onset" => r.onset,
        "total_assistance" => r.total_assistance,
        _ => r.accuracy,
    }
}

/// Per task and metric: summaries and KL-vs-GRD (and ENT, HEU vs GRD) rank sums.
#[derive(Debug, Clone, Serialize)]
pub struct ArmMetricStats {
    /// Per scheme.
    pub schemes: BTreeMap<&'static str, Summary>,
    /// KL against GRD.
    pub rank_sum: RankSum,
    /// Every disambiguation scheme against GRD.
    pub rank_sum_vs_grd: BTreeMap<&'static str, RankSum>,
}

/// Statistics keyed task -> metric.
pub fn analyse_arm(
    rows: &[ArmRow],
) -> BTreeMap<&'static str, BTreeMap<&'static str, ArmMetricStats>> {
    let mut out = BTreeMap::new();
    for task in Task::ALL {
        let mut per = BTreeMap::new();
        for m in METRICS {
            let values = |s: &str| -> Vec<f64> {
                rows.iter()
                    .filter(|r| r.task == task.name() && r.scheme == s)
                    .map(|r| metric(r, m))
                    .collect()
            };
            let grd = values("GRD");
            let mut schemes = BTreeMap::new();
            let mut vs = BTreeMap::new();
            for s in SelectionScheme::STUDY {
                let v = values(s.abbreviation());
                schemes.insert(s.abbreviation(), summarise(&v));
                if s != SelectionScheme::Greedy {
                    vs.insert(s.abbreviation(), rank_sum(&v, &grd));
                }
            }
            let kl = vs.get("KL").copied().unwrap_or(rank_sum(&[], &[]));
            per.insert(
                m,
                ArmMetricStats {
                    schemes,
                    rank_sum: kl,
                    rank_sum_vs_grd: vs,
                },
            );
        }
        out.insert(task.name(), per);
    }
    out
}

/// `arm_report.md`: the tables and the three claims of §VI-B.
pub fn arm_report(
    c: &ArmConfig,
    stats: &BTreeMap<&'static str, BTreeMap<&'static str, ArmMetricStats>>,
    seconds: f64,
) -> String {
    let mut r = String::new();
    let _ = writeln!(
        r,
        "# Robotic-arm study: Kinova MICO, 1-D discrete interface\n"
    );
    let _ = writeln!(
        r,
        "Seed {}, {} trials per task, GRD/ENT/KL/HEU on every trial, dt = {} s, up to {} s, mode switch assistance every {} s; {:.1} s wall time.\n",
        c.seed,
        c.trials,
        c.dt,
        f64::from(c.steps) * c.dt,
        f64::from(c.select_every) * c.dt,
        seconds
    );
    for (task, metrics) in stats {
        let _ = writeln!(r, "## Task {task}\n");
        let _ = writeln!(
            r,
            "| metric | scheme | n | median | q1 | q3 | mean | rank-sum vs GRD: z | p |"
        );
        let _ = writeln!(r, "|---|---|---:|---:|---:|---:|---:|---:|---:|");
        for m in METRICS {
            let Some(s) = metrics.get(m) else { continue };
            for scheme in ["GRD", "ENT", "KL", "HEU"] {
                let Some(x) = s.schemes.get(scheme) else {
                    continue;
                };
                let (z, p) = s
                    .rank_sum_vs_grd
                    .get(scheme)
                    .map_or(("-".into(), "-".into()), |t| {
                        (format!("{:.2}", t.z), format!("{:.2e}", t.p))
                    });
                let _ = writeln!(
                    r,
                    "| {m} | {scheme} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {z} | {p} |",
                    x.n, x.median, x.q1, x.q3, x.mean
                );
            }
        }
        let _ = writeln!(r);
    }
    let _ = writeln!(r, "## The paper's claims (§VI-B), KL against GRD\n");
    let _ = writeln!(r, "| claim | task | supported | evidence |");
    let _ = writeln!(r, "|---|---|---|---|");
    for (task, metrics) in stats {
        let get = |m: &str| {
            metrics.get(m).map(|s| {
                (
                    s.rank_sum,
                    s.schemes.get("KL").copied(),
                    s.schemes.get("GRD").copied(),
                )
            })
        };
        if let Some((t, Some(kl), Some(grd))) = get("onset") {
            let ok = t.p < 0.05 && t.z < 0.0;
            let _ = writeln!(
                r,
                "| onset earlier with KL (p < 0.05) | {task} | {} | KL median {:.3} vs GRD {:.3}, z = {:.2}, p = {:.2e} |",
                yes(ok),
                kl.median,
                grd.median,
                t.z,
                t.p
            );
        }
        if let Some((t, Some(kl), Some(grd))) = get("accuracy") {
            let ok = t.p < 0.001 && t.z > 0.0;
            let _ = writeln!(
                r,
                "| accuracy higher with KL (p < 0.001) | {task} | {} | KL median {:.3} vs GRD {:.3}, z = {:.2}, p = {:.2e} |",
                yes(ok),
                kl.median,
                grd.median,
                t.z,
                t.p
            );
        }
        if let Some((t, Some(kl), Some(grd))) = get("total_assistance") {
            // The paper: slightly higher, not significantly. Supported when
            // the direction holds; the evidence says whether it is significant.
            let ok = kl.mean >= grd.mean;
            let sig = if t.p < 0.05 {
                "significant"
            } else {
                "not significant"
            };
            let _ = writeln!(
                r,
                "| total assistance higher with KL (paper: slightly, not significantly) | {task} | {} | KL mean {:.3} vs GRD {:.3}, z = {:.2}, p = {:.2e} ({sig}) |",
                yes(ok),
                kl.mean,
                grd.mean,
                t.z,
                t.p
            );
        }
    }
    r
}

fn yes(b: bool) -> &'static str {
    if b { "yes" } else { "no" }
}

/// The paper's Fig. 6: one box-plot figure per metric, tasks as groups.
pub fn arm_figures(
    rows: &[ArmRow],
    stats: &BTreeMap<&'static str, BTreeMap<&'static str, ArmMetricStats>>,
) -> Result<Vec<(String, Vec<u8>)>> {
    let figures: Vec<(String, String, Vec<BoxGroup>)> = METRICS
        .iter()
        .map(|m| {
            let groups = Task::ALL
                .iter()
                .map(|task| BoxGroup {
                    label: match task {
                        Task::SameOrientation => "4 goals, same orientation".into(),
                        Task::DifferentOrientations => "5 goals, different orientations".into(),
                    },
                    boxes: SelectionScheme::STUDY
                        .iter()
                        .map(|s| {
                            let name = s.abbreviation();
                            BoxData {
                                scheme: name,
                                values: rows
                                    .iter()
                                    .filter(|r| r.task == task.name() && r.scheme == name)
                                    .map(|r| metric(r, m))
                                    .collect(),
                                p_vs_grd: stats
                                    .get(task.name())
                                    .and_then(|x| x.get(m))
                                    .and_then(|x| x.rank_sum_vs_grd.get(name))
                                    .map(|t| t.p),
                            }
                        })
                        .collect(),
                })
                .collect();
            (format!("fig6_{m}"), format!("Arm: {}", title(m)), groups)
        })
        .collect();
    box_figures(&figures)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trials_put_goals_in_the_workspace() {
        let c = ArmConfig::default();
        let arm = mico::<f64>();
        for task in Task::ALL {
            for i in 0..20 {
                let t = ArmTrial::draw(&c, &arm, task, i).unwrap();
                assert_eq!(t.goals.len(), task.n_goals());
                assert!(arm.validate(&t.start).is_ok());
                assert!((c.sparsity_min..=c.sparsity_max).contains(&t.sparsity));
                let first = t.goals.poses()[0];
                for g in t.goals.poses() {
                    let p = g.position3();
                    let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
                    assert!((0.2..=0.6).contains(&r) && p[1] <= -0.1, "{p}");
                    if task == Task::SameOrientation {
                        // Same orientation: the rotational difference is zero.
                        let d = first.delta_to(g).unwrap();
                        assert!(d[3].abs() + d[4].abs() + d[5].abs() < 1e-12);
                    }
                }
            }
        }
    }

    #[test]
    fn a_lone_reachable_goal_is_reached_by_greedy() {
        // One goal at a pose the arm can reach, no idle time: GRD steers the
        // user through the dimensions until the trial ends reached.
        let c = ArmConfig {
            sparsity_min: 0.0,
            sparsity_max: 0.0,
            ..ArmConfig::default()
        };
        let arm = mico::<f64>();
        let mut t = ArmTrial::draw(&c, &arm, Task::DifferentOrientations, 3).unwrap();
        let g = t.goals.poses()[t.intended];
        t.goals = GoalSet::new(&[g]).unwrap();
        t.intended = 0;
        let row = run_arm(&c, &arm, &t, SelectionScheme::Greedy).unwrap();
        assert!(row.reached, "{row:?}");
        assert_eq!(row.accuracy, 1.0);
    }

    #[test]
    fn unknown_arm_config_key_is_named() {
        let e = ArmConfig::from_toml_over_default("bogus = 1\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("bogus"), "{e}");
    }
}
