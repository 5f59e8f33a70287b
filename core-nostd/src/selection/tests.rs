use super::*;
use crate::inference::Evidence;
use crate::pose::{norm_n, weigh};
use crate::sampling::{ProjectionCommands, SplitMix64};
use crate::{ControlMode, PointRobot, Pose, Space};
use nalgebra::Vector2;

// Goals at (0.5, +-0.3) from a robot at the origin: both lie ahead along
// x, so motion along x says nothing about which one is meant, while motion
// along y separates them at once. Every information-theoretic scheme must
// pick mode [2]; GRD toward g* = goal 0 picks [1] (0.5 > 0.3).
fn scene() -> (GoalSet<f64>, Pose<f64>) {
    let goals = GoalSet::new(&[
        Pose::R2(Vector2::new(0.5, 0.3)),
        Pose::R2(Vector2::new(0.5, -0.3)),
    ])
    .unwrap();
    (goals, Pose::R2(Vector2::new(0.0, 0.0)))
}

fn pick(scheme: SelectionScheme, inference: Inference<f64>) -> ModeChoice<f64> {
    pick_with(scheme, inference, &[0.5, 0.5])
}

/// The scene from distribution `p`.
fn pick_with(scheme: SelectionScheme, inference: Inference<f64>, p: &[f64]) -> ModeChoice<f64> {
    let (goals, state) = scene();
    let p = GoalDistribution::from_probabilities(p).unwrap();
    let ctx = SelectionContext {
        kinematics: &PointRobot { space: Space::R2 },
        goals: &goals,
        inference: &inference,
        dt: 0.1,
        params: &SelectionParams::paper(),
        modes: &ModeSet::singles(2).unwrap(),
        greedy_scale: &[[1.0; MAX_DIMS]; MAX_GOALS],
        weights: None,
    };
    select_mode(&ctx, scheme, &p, &state, 0)
}

#[test]
fn information_schemes_pick_the_separating_axis() {
    for inf in [
        Inference::paper_dnf(),
        Inference::paper_bayes(),
        Inference::Directedness,
    ] {
        for scheme in [
            SelectionScheme::Entropy,
            SelectionScheme::Kl,
            SelectionScheme::Heuristic,
        ] {
            let c = pick(scheme, inf);
            assert_eq!(
                c.mode,
                1,
                "{scheme} with {inf:?}: scores {:?}",
                &c.scores[..2]
            );
        }
        // The authors' argmax ENT prefers the uninformative axis.
        assert_eq!(pick(SelectionScheme::EntropyArgmax, inf).mode, 0);
    }
}

#[test]
fn x_axis_projection_keeps_uniform_entropy() {
    // Moving along x keeps both goals symmetric: entropy stays at 1 bit
    // and KL at 0 exactly (the update is symmetric in the two goals).
    let c = pick(SelectionScheme::Entropy, Inference::paper_dnf());
    assert!((c.scores[0] - 1.0).abs() < 1e-12);
    let c = pick(SelectionScheme::Kl, Inference::paper_dnf());
    assert!(c.scores[0].abs() < 1e-12);
    assert!(c.scores[1] > 0.0);
}

#[test]
fn greedy_follows_the_largest_pull() {
    let c = pick(SelectionScheme::Greedy, Inference::paper_dnf());
    assert_eq!(c.mode, 0);
    assert!((c.scores[0] - 0.5).abs() < 1e-15 && (c.scores[1] - 0.3).abs() < 1e-15);
}

/// R3, one goal at (0.1, -0.4, 0.2), modes {[1,2],[3]}, current [3].
fn three_mode_scene(scheme: SelectionScheme) -> ModeChoice<f64> {
    let goals = GoalSet::new(&[Pose::R3(nalgebra::Vector3::new(0.1, -0.4, 0.2))]).unwrap();
    let state = Pose::R3(nalgebra::Vector3::zeros());
    let p = GoalDistribution::uniform(1).unwrap();
    let inf = Inference::paper_dnf();
    let modes = ModeSet::new(
        3,
        &[
            ControlMode::from_dims(&[0, 1]).unwrap(),
            ControlMode::single(2).unwrap(),
        ],
    )
    .unwrap();
    let ctx = SelectionContext {
        kinematics: &PointRobot { space: Space::R3 },
        goals: &goals,
        inference: &inf,
        dt: 0.1,
        params: &SelectionParams::paper(),
        modes: &modes,
        greedy_scale: &[[1.0; MAX_DIMS]; MAX_GOALS],
        weights: None,
    };
    select_mode(&ctx, scheme, &p, &state, 1)
}

#[test]
fn greedy_on_a_three_mode_scene() {
    // Modes {[1,2],[3]} pull 0.5 vs 0.2.
    let c = three_mode_scene(SelectionScheme::Greedy);
    assert_eq!(c.mode, 0);
    assert!((c.scores[0] - 0.5_f64).abs() < 1e-15);
}

fn pick_from(scheme: SelectionScheme, p: &[f64]) -> ModeChoice<f64> {
    pick_with(scheme, Inference::paper_dnf(), p)
}

#[test]
fn adaptive_disambiguates_while_uncertain() {
    // Uniform p: max p n_g = 1 < 1.2, so ADA scores by KL and takes its
    // mode, the separating y axis, where GRD takes x (0.5 > 0.3).
    let ada = pick_from(SelectionScheme::Adaptive, &[0.5, 0.5]);
    let kl = pick_from(SelectionScheme::Kl, &[0.5, 0.5]);
    assert_eq!((ada.mode, kl.mode), (1, 1));
    assert_eq!(ada.scores[..2], kl.scores[..2]);
    assert_eq!(pick_from(SelectionScheme::Greedy, &[0.5, 0.5]).mode, 0);
}

#[test]
fn adaptive_makes_progress_once_confident() {
    // max p n_g = 0.9 x 2 = 1.8 >= 1.2, and exactly 0.6 x 2 = 1.2 (the
    // threshold is inclusive): ADA takes GRD's mode toward g* = goal 0,
    // x (pull 0.5 against 0.3), with GRD's scores.
    for p in [[0.9, 0.1], [0.6, 0.4]] {
        let ada = pick_from(SelectionScheme::Adaptive, &p);
        assert_eq!(ada.mode, 0, "{p:?}");
        assert!((ada.scores[0] - 0.5).abs() < 1e-15 && (ada.scores[1] - 0.3).abs() < 1e-15);
    }
    // Just below: 0.59 x 2 = 1.18 < 1.2, still disambiguating.
    assert_eq!(pick_from(SelectionScheme::Adaptive, &[0.59, 0.41]).mode, 1);
}

#[test]
fn adaptive_takes_greedys_mode_when_every_mode_ties() {
    // One goal: p = (1) is "uncertain" for ADA (1 x 1 < 1.2), but every
    // KL score is 0, so no mode is more informative. KL's tie rule keeps
    // the current mode [3]; ADA takes GRD's [1,2] (pull 0.5 against 0.2).
    let kl = three_mode_scene(SelectionScheme::Kl);
    assert_eq!(kl.mode, 1);
    assert_eq!(kl.scores[..2], [0.0, 0.0]);
    let ada = three_mode_scene(SelectionScheme::Adaptive);
    assert_eq!(ada.mode, 0);
    assert!((ada.scores[0] - 0.5_f64).abs() < 1e-15 && (ada.scores[1] - 0.2).abs() < 1e-15);
}

fn sampled() -> SelectionParams<f64> {
    SelectionParams {
        projection: ProjectionCommands::SampledUser {
            kappa: 20.0,
            samples_per_goal: 5,
            horizon_steps: 40,
        },
        ..SelectionParams::paper()
    }
}

#[test]
fn sampled_users_find_the_separating_axis() {
    // Toward either goal, a user in mode [1] moves +x (both goals lie at
    // x = 0.5), so its projections do not separate them; in mode [2] the
    // users toward goal 0 move +y and toward goal 1 -y. KL picks [2],
    // whatever the seed; ENT (argmin) too.
    let (goals, state) = scene();
    let p = GoalDistribution::uniform(2).unwrap();
    let inference = Inference::paper_dnf();
    let ctx = SelectionContext {
        kinematics: &PointRobot { space: Space::R2 },
        goals: &goals,
        inference: &inference,
        dt: 0.1,
        params: &sampled(),
        modes: &ModeSet::singles(2).unwrap(),
        greedy_scale: &[[1.0; MAX_DIMS]; MAX_GOALS],
        weights: None,
    };
    for seed in 0..5 {
        for scheme in [SelectionScheme::Kl, SelectionScheme::Entropy] {
            let c = select_mode_seeded(&ctx, scheme, &p, &state, 0, seed);
            assert_eq!(c.mode, 1, "{scheme} seed {seed}: {:?}", &c.scores[..2]);
        }
    }
    // 2 modes x 2 goals x 5 samples x 40 steps.
    let steps = SelectionJob::<f64, Pose<f64>>::total_steps(
        SelectionScheme::Kl,
        &sampled(),
        &ModeSet::singles(2).unwrap(),
        2,
    );
    assert_eq!(steps, 800);
}

#[test]
fn every_scheme_chooses_the_same_in_slices() {
    // A job run 7 projection steps at a time does the arithmetic of the
    // one-shot selection, so its choice and scores are identical, for
    // every scheme and for ADA on both sides of its threshold, with
    // either projection.
    let (goals, state) = scene();
    let inference = Inference::paper_dnf();
    for params in [SelectionParams::paper(), sampled()] {
        let modes = ModeSet::singles(2).unwrap();
        let scale = [[1.0; MAX_DIMS]; MAX_GOALS];
        for probs in [[0.5, 0.5], [0.7, 0.3]] {
            let p = GoalDistribution::from_probabilities(&probs).unwrap();
            let kinematics = PointRobot { space: Space::R2 };
            let ctx = SelectionContext {
                kinematics: &kinematics,
                goals: &goals,
                inference: &inference,
                dt: 0.1,
                params: &params,
                modes: &modes,
                greedy_scale: &scale,
                weights: None,
            };
            for scheme in SelectionScheme::ALL {
                let one = select_mode_seeded(&ctx, scheme, &p, &state, 0, 9);
                let mut job = SelectionJob::new(scheme, p, state, 0, 9);
                let mut slices = 0;
                let sliced = loop {
                    slices += 1;
                    if let Some(c) = job.run(&ctx, 7) {
                        break c;
                    }
                };
                assert_eq!(one, sliced, "{scheme} {probs:?}");
                let steps = SelectionJob::<f64, Pose<f64>>::total_steps(scheme, &params, &modes, 2);
                assert!(slices <= steps / 7 + 1, "{scheme}: {slices} slices");
            }
        }
    }
}

#[test]
fn rotation_weights_make_greedy_and_evidence_unit_consistent() {
    // SE(2), one goal 0.3 m ahead along x and 1 rad away in heading. Raw,
    // GRD's pull is 1.0 "m" along the heading against 0.3 along x; with
    // a characteristic length of 0.1 m/rad the heading pulls 0.1 m.
    let goals = GoalSet::new(&[Pose::Se2 {
        position: Vector2::new(0.3, 0.0),
        heading: 1.0,
    }])
    .unwrap();
    let state = Pose::Se2 {
        position: Vector2::new(0.0, 0.0),
        heading: 0.0,
    };
    let p = GoalDistribution::uniform(1).unwrap();
    let inf = Inference::paper_dnf();
    let modes = ModeSet::singles(3).unwrap();
    let pick = |l: f64| {
        let w = crate::pose::dimension_weights(Space::Se2, l);
        let ctx = SelectionContext {
            kinematics: &PointRobot { space: Space::Se2 },
            goals: &goals,
            inference: &inf,
            dt: 0.1,
            params: &SelectionParams::paper(),
            modes: &modes,
            greedy_scale: &[[1.0; MAX_DIMS]; MAX_GOALS],
            weights: Some(&w),
        };
        select_mode(&ctx, SelectionScheme::Greedy, &p, &state, 1)
    };
    let raw = pick(1.0);
    assert_eq!(raw.mode, 2);
    assert_eq!(raw.scores[..3], [0.3, 0.0, 1.0]);
    let weighted = pick(0.1);
    assert_eq!(weighted.mode, 0);
    assert!((weighted.scores[2] - 0.1).abs() < 1e-15);
    // The directedness of a pure x command toward that goal:
    // raw cos = 0.3 / sqrt(0.09 + 1) = 0.2873; weighted, the goal is
    // (0.3, 0, 0.1) and cos = 0.3 / sqrt(0.09 + 0.01) = 0.9487.
    let mut u = Command::zeros();
    u[0] = 0.2;
    let d = state.delta_to(&goals.poses()[0]).unwrap();
    let w = crate::pose::dimension_weights(Space::Se2, 0.1);
    let raw = Evidence::gather(&u, &[d], 3);
    let weighted = Evidence::gather(&weigh(&u, &w), &[weigh(&d, &w)], 3);
    assert!((raw.cos[0].unwrap() - 0.3 / 1.09f64.sqrt()).abs() < 1e-15);
    assert!((weighted.cos[0].unwrap() - 0.3 / 0.1f64.sqrt()).abs() < 1e-15);
}

#[test]
fn only_candidate_modes_are_scored() {
    // The R2 scene: every scheme prefers mode 1 (y separates the goals).
    // With mode 1 not a candidate, it scores NaN and mode 0 is chosen;
    // with every mode a candidate the choice and scores are unchanged.
    let (goals, state) = scene();
    let p = GoalDistribution::uniform(2).unwrap();
    let inference = Inference::paper_dnf();
    let modes = ModeSet::singles(2).unwrap();
    let ctx = SelectionContext {
        kinematics: &PointRobot { space: Space::R2 },
        goals: &goals,
        inference: &inference,
        dt: 0.1,
        params: &SelectionParams::paper(),
        modes: &modes,
        greedy_scale: &[[1.0; MAX_DIMS]; MAX_GOALS],
        weights: None,
    };
    let run = |job: SelectionJob<f64, Pose<f64>>| {
        let mut job = job;
        loop {
            if let Some(c) = job.run(&ctx, u32::MAX) {
                return c;
            }
        }
    };
    for scheme in [
        SelectionScheme::Kl,
        SelectionScheme::Entropy,
        SelectionScheme::Heuristic,
    ] {
        let all = run(SelectionJob::new(scheme, p, state, 0, 0));
        assert_eq!(all.mode, 1, "{scheme:?}");
        let same = run(SelectionJob::new(scheme, p, state, 0, 0).among(u16::MAX));
        assert_eq!(same.mode, all.mode);
        assert_eq!(same.scores[..2], all.scores[..2]);
        let only_x = run(SelectionJob::new(scheme, p, state, 1, 0).among(0b01));
        assert_eq!(only_x.mode, 0, "{scheme:?}");
        assert!(only_x.scores[1].is_nan());
        assert_eq!(only_x.scores[0].to_bits(), all.scores[0].to_bits());
    }
}

#[test]
fn all_tie_hand_worked() {
    assert!(all_tie(&[1.0, 1.0005, 0.9995], 1e-3));
    assert!(!all_tie(&[1.0, 1.002], 1e-3));
    assert!(all_tie::<f64>(&[], 1e-3));
    assert!(all_tie(&[0.0, 0.0], 0.0));
    assert!(all_tie(&[2.0, f64::NAN], 0.0));
}

#[test]
fn tie_rule() {
    // All equal: keep the current mode.
    assert_eq!(choose(&[1.0, 1.0, 1.0], 2, true, 1e-3), 2);
    // Within tolerance of the best: equal.
    assert_eq!(choose(&[1.0, 1.0005, 0.5], 0, true, 1e-3), 0);
    assert_eq!(choose(&[0.5, 1.0, 1.0005], 0, true, 1e-3), 1);
    // Minimising.
    assert_eq!(choose(&[0.5, 0.2, 0.9], 0, false, 1e-3), 1);
    // NaN never wins; all NaN keeps the current mode.
    assert_eq!(choose(&[f64::NAN, 0.1], 0, true, 1e-3), 1);
    assert_eq!(choose(&[f64::NAN, f64::NAN], 1, true, 1e-3), 1);
    // Both zero are equal.
    assert!(ties(0.0, 0.0, 1e-3));
}

#[test]
fn heuristic_metric_hand_worked() {
    // p1 = (0.6, 0.4), p2 = (0.8, 0.2): Gamma 0.6, Omega 0.2, Lambda 0.2,
    // Upsilon |0.2 - (-0.2)| = 0.4; D = 0.5 * 0.024 + 0.5 * 0.4 = 0.212.
    let p1 = GoalDistribution::<f64>::from_weights(&[0.6, 0.4]).unwrap();
    let p2 = GoalDistribution::<f64>::from_weights(&[0.8, 0.2]).unwrap();
    assert!((heuristic_metric(&p1, &p2, 0.5) - 0.212).abs() < 1e-12);
}

#[test]
fn validate_rejects_bad_horizon() {
    let mut s = SelectionParams::<f32>::paper();
    s.heuristic_long_steps = 5;
    assert_eq!(s.validate(), Err(SelectionError::BadHorizon));
    s = SelectionParams::paper();
    s.v_lim = -1.0;
    assert_eq!(s.validate(), Err(SelectionError::BadSpeed));
}

/// A toy scheme, to show that a scheme is a plan and a score function: one
/// rollout per candidate mode, holding the vertex of `U^m` that points at
/// the most probable goal `g*`; each yields the distance from where it ends
/// to `g*`, and the nearest wins.
struct Nearest;

impl Nearest {
    fn to_goal<K: Kinematics<f64>>(
        ctx: &SelectionContext<'_, f64, K>,
        at: &Snapshot<'_, f64, K::State>,
        state: &K::State,
    ) -> Command<f64> {
        let (g_star, _) = at.p0.argmax();
        let pose = ctx.kinematics.pose(state);
        ctx.goals
            .poses()
            .get(g_star)
            .and_then(|g| pose.delta_to(g).ok())
            .unwrap_or(Command::zeros())
    }
}

impl Plan<f64> for Nearest {
    fn groups<K: Kinematics<f64>>(&self, ctx: &SelectionContext<'_, f64, K>) -> usize {
        ctx.modes.len()
    }
    fn rollouts<K: Kinematics<f64>>(
        &self,
        _: &SelectionContext<'_, f64, K>,
        at: &Snapshot<'_, f64, K::State>,
        group: usize,
    ) -> usize {
        usize::from(at.is_candidate(group))
    }
    fn horizon<K: Kinematics<f64>>(&self, ctx: &SelectionContext<'_, f64, K>) -> Horizon {
        Horizon::single(ctx.params.horizon_steps)
    }
    fn command<K: Kinematics<f64>>(
        &self,
        ctx: &SelectionContext<'_, f64, K>,
        at: &Snapshot<'_, f64, K::State>,
        group: usize,
        _: usize,
        _: &mut SplitMix64,
    ) -> Command<f64> {
        let d = Self::to_goal(ctx, at, at.x0);
        let mut u = Command::zeros();
        for k in ctx.modes.get(group).unwrap().dims() {
            u[k] = ctx.params.v_lim.copysign(d[k]);
        }
        u
    }
    fn value<K: Kinematics<f64>>(
        &self,
        ctx: &SelectionContext<'_, f64, K>,
        at: &Snapshot<'_, f64, K::State>,
        rollout: &Rollout<f64, K::State>,
    ) -> f64 {
        let d = Self::to_goal(ctx, at, rollout.state());
        norm_n(&d, ctx.kinematics.space().n_dims())
    }
    fn score<K: Kinematics<f64>>(
        &self,
        ctx: &SelectionContext<'_, f64, K>,
        _: &Snapshot<'_, f64, K::State>,
        totals: &[f64; MAX_MODES],
        scores: &mut [f64; MAX_MODES],
    ) -> bool {
        let n = ctx.modes.len();
        scores[..n].copy_from_slice(&totals[..n]);
        false
    }
}

#[test]
fn a_toy_scheme_runs_through_the_same_sliced_job() {
    // Goals at (0.1, 0.5) and (0.5, 0.1) from the origin, 1 s at 0.2 m/s:
    // along x the robot ends at (0.2, 0), along y at (0, 0.2). Toward goal
    // 0 they end sqrt(0.1^2 + 0.5^2) = 0.5099 and sqrt(0.1^2 + 0.3^2) =
    // 0.3162 away, so y wins; toward goal 1 the mirror image, so x wins.
    let goals = GoalSet::new(&[
        Pose::R2(Vector2::new(0.1, 0.5)),
        Pose::R2(Vector2::new(0.5, 0.1)),
    ])
    .unwrap();
    let state = Pose::R2(Vector2::new(0.0, 0.0));
    let inference = Inference::paper_dnf();
    let modes = ModeSet::singles(2).unwrap();
    let ctx = SelectionContext {
        kinematics: &PointRobot { space: Space::R2 },
        goals: &goals,
        inference: &inference,
        dt: 0.1,
        params: &SelectionParams::paper(),
        modes: &modes,
        greedy_scale: &[[1.0; MAX_DIMS]; MAX_GOALS],
        weights: None,
    };
    let (far, near) = (0.26_f64.sqrt(), 0.1_f64.sqrt());
    for (probs, mode, scores) in [([0.7, 0.3], 1, [far, near]), ([0.3, 0.7], 0, [near, far])] {
        let p = GoalDistribution::from_probabilities(&probs).unwrap();
        let run = |budget: u32, candidates: u16| {
            let mut job =
                SelectionJob::new(SelectionScheme::Greedy, p, state, 0, 0).among(candidates);
            let mut slices = 1;
            loop {
                if let Some(c) = job.run_plan(&Nearest, &ctx, budget) {
                    return (c, slices);
                }
                slices += 1;
            }
        };
        let (one, slices) = run(u32::MAX, u16::MAX);
        assert_eq!(slices, 1);
        assert_eq!(one.mode, mode, "{probs:?}: {:?}", &one.scores[..2]);
        for (s, want) in one.scores.iter().zip(scores) {
            assert!((s - want).abs() < 1e-12, "{probs:?}: {s} against {want}");
        }
        // 2 rollouts x 10 steps: in slices of 3, 7 calls, the same bits.
        for budget in [1, 3, 10] {
            let (sliced, slices) = run(budget, u16::MAX);
            assert_eq!(slices, 20_u32.div_ceil(budget), "budget {budget}");
            assert_eq!(sliced.mode, one.mode);
            for (a, b) in sliced.scores.iter().zip(one.scores) {
                assert_eq!(a.to_bits(), b.to_bits());
            }
        }
        // Only the mode the toy would not pick is a candidate: it is
        // chosen, and the other scores NaN.
        let (only, _) = run(3, 1 << (1 - mode));
        assert_eq!(only.mode, 1 - mode);
        assert!(only.scores[mode].is_nan());
        assert_eq!(
            only.scores[1 - mode].to_bits(),
            one.scores[1 - mode].to_bits()
        );
    }
}

/// Projects each batch back to front: a different order of work, the same
/// rollouts, so a correct projector all the same.
struct BackToFront;

impl<K: Kinematics<f64>> Projector<f64, K> for BackToFront {
    fn project(
        &mut self,
        ctx: &SelectionContext<'_, f64, K>,
        at: &Snapshot<'_, f64, K::State>,
        horizon: Horizon,
        commands: &[Command<f64>],
        emit: &mut Emit<'_, f64, K::State>,
    ) {
        for (i, u) in commands.iter().enumerate().rev() {
            emit(i, &Rollout::run(ctx, u, at.p0, at.x0, horizon));
        }
    }
}

/// Breaks the contract: the last rollout of every batch is never handed
/// on, as a projector that lost a lane would.
struct DropsTheLast;

impl<K: Kinematics<f64>> Projector<f64, K> for DropsTheLast {
    fn project(
        &mut self,
        ctx: &SelectionContext<'_, f64, K>,
        at: &Snapshot<'_, f64, K::State>,
        horizon: Horizon,
        commands: &[Command<f64>],
        emit: &mut Emit<'_, f64, K::State>,
    ) {
        let n = commands.len().saturating_sub(1);
        Serial.project(ctx, at, horizon, &commands[..n], emit);
    }
}

#[test]
fn a_batched_selection_chooses_what_the_sliced_one_does() {
    // The sampled projection has 2 modes x 2 goals x 5 samples = 20
    // rollouts, more than one batch of 16, so batches cross groups; the
    // vertices have 4 (one batch). Every scheme, ADA either side of its
    // threshold, the serial projector and one that works back to front,
    // from a fresh job and from one a slice has started: all give the
    // sliced job's scores bit for bit.
    let (goals, state) = scene();
    let inference = Inference::paper_dnf();
    let modes = ModeSet::singles(2).unwrap();
    let scale = [[1.0; MAX_DIMS]; MAX_GOALS];
    let kinematics = PointRobot { space: Space::R2 };
    for params in [SelectionParams::paper(), sampled()] {
        let ctx = SelectionContext {
            kinematics: &kinematics,
            goals: &goals,
            inference: &inference,
            dt: 0.1,
            params: &params,
            modes: &modes,
            greedy_scale: &scale,
            weights: None,
        };
        for probs in [[0.5, 0.5], [0.7, 0.3]] {
            let p = GoalDistribution::from_probabilities(&probs).unwrap();
            for scheme in SelectionScheme::ALL {
                let sliced = select_mode_seeded(&ctx, scheme, &p, &state, 0, 9);
                let job = SelectionJob::new(scheme, p, state, 0, 9);
                assert_eq!(job.clone().run_with(&ctx, &mut Serial), sliced, "{scheme}");
                assert_eq!(job.clone().run_with(&ctx, &mut BackToFront), sliced);
                let mut started = job;
                let first = started.run(&ctx, 3);
                if first.is_none() {
                    assert_eq!(started.run_with(&ctx, &mut BackToFront), sliced);
                }
                // With mode [1] alone a candidate (SPEC §12): the other is
                // neither projected nor chosen, either way.
                let among = SelectionJob::new(scheme, p, state, 0, 9).among(0b01);
                let mut sliced_among = among;
                let one = loop {
                    if let Some(c) = sliced_among.run(&ctx, 5) {
                        break c;
                    }
                };
                let mut batched_among = among;
                let batched = batched_among.run_with(&ctx, &mut BackToFront);
                // The masked mode scores NaN: compared as a class, by bits.
                assert_eq!(batched.mode, one.mode, "{scheme}");
                assert!(batched.scores[1].is_nan() && one.scores[1].is_nan());
                let bits = |c: &ModeChoice<f64>| {
                    c.scores.map(|x| if x.is_nan() { 0 } else { x.to_bits() })
                };
                assert_eq!(bits(&batched), bits(&one), "{scheme}");
            }
        }
        // The check has teeth: a projector that loses a rollout changes
        // KL's scores (the lost rollout's value stays 0; the others' KL is
        // positive).
        let p = GoalDistribution::uniform(2).unwrap();
        let sliced = select_mode_seeded(&ctx, SelectionScheme::Kl, &p, &state, 0, 9);
        let job = SelectionJob::new(SelectionScheme::Kl, p, state, 0, 9);
        assert_ne!(
            job.clone().run_with(&ctx, &mut DropsTheLast).scores,
            sliced.scores
        );
    }
}
