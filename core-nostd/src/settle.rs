//! Settled dimensions (SPEC §12): which controllable dimensions the user
//! has finished with, read from the user's own commands only, so that mode
//! selection can stop choosing modes whose every dimension is done.
//!
//! The point-robot study's schemes stall in finished modes: projecting a
//! vertex past the goal coordinate separates goals, but the real user can
//! only oscillate there. A [`SettleFilter`] watches, per dimension and over
//! each selection window, the commands the user sends while the dimension
//! is in the active mode, and decides at each selection which dimensions
//! are *settled*:
//!
//! * **Oscillation**: among the window's non-zero commands on `k` (at least
//!   two), the last two reverse sign, or the commands change sign and net at
//!   most one step (`|sum u_k| <= s v`, `s = 1` step by default). Settled at
//!   once.
//! * **A small net displacement without a reversal**: settles only when the
//!   previous window also showed evidence of settling (a user crawling in one
//!   direction is not done).
//! * **Minor components**: a non-zero command on `k` smaller than half the
//!   tick's largest component in the mode (`minor_share`) is a command
//!   along another dimension whose `k` part is noise: it is no evidence (not
//!   a move, not a zero). A vertex user's components are all equal, so this
//!   never applies to it; it keeps a noisy user's sign flips about a minor
//!   component from reading as oscillation.
//! * **Zeros**: a run of `r >= 2` consecutive zero commands on `k` while it
//!   is in the mode settles it when `f^r <= 0.01`, with `f = (idle + 1) /
//!   (ticks + 2)` the user's observed rate of wholly idle ticks (an idle user
//!   sends zeros without being done); a zero on `k` while another dimension
//!   of the mode moves is deliberate, and `r = 2` suffices.
//! * **Release**: a settled dimension is unsettled when the robot's blended
//!   motion along it since it settled exceeds two steps (`|sum u_f,k| >
//!   d v`, `d = 2` steps by default): the goal has moved away along it.
//! * **A mode button** ([`SettleFilter::switch_away`]) settles every
//!   dimension of the mode being left.
//!
//! [`SettleFilter::candidates`] turns the settled set into the modes worth
//! scoring. Everything is additions, multiplications and comparisons on
//! fixed arrays: no heap, bounded work per tick.

use crate::{Command, ControlMode, MAX_DIMS, MAX_MODES, ModeSet, Real};
use serde::{Deserialize, Serialize};

/// The largest `f^r` at which a run of zeros settles a dimension.
const ZERO_RUN_CONFIDENCE: f64 = 0.01;

/// One dimension's evidence.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(bound = "R: Real")]
struct Dimension<R: Real> {
    /// Sum of the window's non-zero commands.
    sum: R,
    /// The window's non-zero commands.
    moves: u16,
    /// The last two non-zero commands of the window (latest second).
    last: [R; 2],
    /// Whether consecutive non-zero commands of the window changed sign.
    flipped: bool,
    /// The current run of zero commands while in the mode.
    zeros: u16,
    /// The current run of zeros while another dimension of the mode moved.
    deliberate: u16,
    /// The longest run of zeros that ended or continued in this window, and
    /// the longest deliberate one.
    longest_zeros: u16,
    longest_deliberate: u16,
    /// Whether the previous window showed evidence of settling.
    previous_evidence: bool,
    /// Blended motion along the dimension since it settled.
    since_settled: R,
}

impl<R: Real> Dimension<R> {
    fn new() -> Self {
        Self {
            sum: R::zero(),
            moves: 0,
            last: [R::zero(); 2],
            flipped: false,
            zeros: 0,
            deliberate: 0,
            longest_zeros: 0,
            longest_deliberate: 0,
            previous_evidence: false,
            since_settled: R::zero(),
        }
    }

    fn reset_window(&mut self) {
        self.sum = R::zero();
        self.moves = 0;
        self.last = [R::zero(); 2];
        self.flipped = false;
        // A run that goes on counts in the next window too.
        self.longest_zeros = self.zeros;
        self.longest_deliberate = self.deliberate;
    }
}

/// The settled dimensions of one run, and the window's evidence (SPEC §12).
///
/// ```
/// use intent_core::{Command, ControlMode, ModeSet, settle::SettleFilter};
/// let modes = ModeSet::singles(2).unwrap();
/// let x = ControlMode::single(0).unwrap();
/// let mut f = SettleFilter::<f64>::new(0.2);
/// // The user oscillates about the goal's x: +0.2, -0.2.
/// for u0 in [0.2, -0.2] {
///     let mut u = Command::zeros();
///     u[0] = u0;
///     f.observe(x, &u, &u);
/// }
/// f.close_window(2);
/// assert_eq!(f.settled(), 0b01);
/// // Only the mode with y left is worth scoring.
/// assert_eq!(f.candidates(&modes), 0b10);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(bound = "R: Real")]
pub struct SettleFilter<R: Real> {
    /// The settle threshold `s v`: one step of the user's command (the
    /// interface's limit `v`) by default.
    small: R,
    /// The release distance `d v`: two steps by default.
    release: R,
    /// The share of a tick's largest component under which a component is
    /// minor (0.5 by default).
    minor_share: R,
    dims: [Dimension<R>; MAX_DIMS],
    /// Bit `k`: dimension `k` is settled.
    settled: u8,
    /// Ticks observed, and those whose whole command was zero.
    ticks: u32,
    idle: u32,
}

impl<R: Real> SettleFilter<R> {
    /// A filter for a user whose commands are at most `step` per dimension
    /// (the controller's `user_limit`), with SPEC §12's thresholds (settle
    /// within one step, release beyond two); nothing settled.
    pub fn new(step: R) -> Self {
        Self::with_thresholds(step, R::one(), R::lit(2.0), R::lit(0.5))
    }

    /// As [`new`](Self::new) with the settle threshold and the release
    /// distance in steps and the minor components' share
    /// (`SelectionParams::settle_steps`, `release_steps`, `minor_share`).
    /// The thresholds 1 and 2 give SPEC §12's limits bit for bit: `v * 1 =
    /// v` and `v * 2 = v + v` are exact; a share of 0 makes no component
    /// minor.
    pub fn with_thresholds(step: R, settle_steps: R, release_steps: R, minor_share: R) -> Self {
        Self {
            small: step * settle_steps,
            release: step * release_steps,
            minor_share,
            dims: [Dimension::new(); MAX_DIMS],
            settled: 0,
            ticks: 0,
            idle: 0,
        }
    }

    /// The settled dimensions, bit `k` for dimension `k`.
    pub fn settled(&self) -> u8 {
        self.settled
    }

    /// One tick: the user's command `u` (clamped to the active `mode`) and
    /// the blended command `u_f` sent to the robot.
    pub fn observe(&mut self, mode: ControlMode, u: &Command<R>, u_f: &Command<R>) {
        let zero = R::zero();
        let idle = u.iter().all(|&x| x == zero);
        self.ticks = self.ticks.saturating_add(1);
        if idle {
            self.idle = self.idle.saturating_add(1);
        }
        let moving = mode.dims().filter(|&k| u[k] != zero).count();
        let largest = mode.dims().fold(zero, |a, k| a.r_max(u[k].r_abs()));
        let minor = largest * self.minor_share;
        for (k, d) in self.dims.iter_mut().enumerate() {
            let bit = 1u8 << k;
            if self.settled & bit != 0 {
                d.since_settled += u_f[k];
                if d.since_settled.r_abs() > self.release {
                    self.settled &= !bit;
                    d.since_settled = zero;
                }
            }
            if !mode.contains(k) {
                // Out of the mode: no evidence, and a zero run ends.
                d.zeros = 0;
                d.deliberate = 0;
                continue;
            }
            let x = u[k];
            if x == zero {
                d.zeros = d.zeros.saturating_add(1);
                d.deliberate = if moving > 0 {
                    d.deliberate.saturating_add(1)
                } else {
                    0
                };
                d.longest_zeros = d.longest_zeros.max(d.zeros);
                d.longest_deliberate = d.longest_deliberate.max(d.deliberate);
            } else if x.r_abs() < minor {
                // Mostly a command along another dimension: the sign of its
                // part here is noise about that motion, not a reversal.
                d.zeros = 0;
                d.deliberate = 0;
            } else {
                d.zeros = 0;
                d.deliberate = 0;
                if d.moves > 0 && (x > zero) != (d.last[1] > zero) {
                    d.flipped = true;
                }
                d.sum += x;
                d.moves = d.moves.saturating_add(1);
                d.last = [d.last[1], x];
            }
        }
    }

    /// Whether a run of `run` zeros is unlikely to be idling: `f^run <=
    /// 0.01` for the observed idle rate `f`, `run >= 2`.
    fn zeros_settle(&self, run: u16) -> bool {
        if run < 2 {
            return false;
        }
        let f = R::lit(f64::from(self.idle) + 1.0) / R::lit(f64::from(self.ticks) + 2.0);
        let limit = R::lit(ZERO_RUN_CONFIDENCE);
        let mut power = R::one();
        for _ in 0..run {
            power *= f;
            if power <= limit {
                return true;
            }
        }
        false
    }

    /// The selection's decision over the window of `n_dims` dimensions:
    /// settles the dimensions with evidence, then starts a new window.
    pub fn close_window(&mut self, n_dims: usize) {
        let zero = R::zero();
        for k in 0..n_dims.min(MAX_DIMS) {
            let Some(&d) = self.dims.get(k) else {
                continue;
            };
            let bit = 1u8 << k;
            let small = d.moves >= 2 && d.sum.r_abs() <= self.small;
            let reversal = d.moves >= 2 && (d.last[0] > zero) != (d.last[1] > zero);
            let oscillation = reversal || (small && d.flipped);
            let zeros = d.longest_deliberate >= 2 || self.zeros_settle(d.longest_zeros);
            let settle = oscillation || zeros || (small && d.previous_evidence);
            if settle && self.settled & bit == 0 {
                self.settled |= bit;
                if let Some(m) = self.dims.get_mut(k) {
                    m.since_settled = zero;
                }
            }
            if let Some(m) = self.dims.get_mut(k) {
                m.previous_evidence = oscillation || zeros || small;
                m.reset_window();
            }
        }
    }

    /// The user pressed the mode button, leaving `mode`: its dimensions are
    /// settled.
    pub fn switch_away(&mut self, mode: ControlMode) {
        for k in mode.dims() {
            let bit = 1u8 << k;
            if self.settled & bit == 0 {
                self.settled |= bit;
                if let Some(d) = self.dims.get_mut(k) {
                    d.since_settled = R::zero();
                }
            }
        }
    }

    /// The modes worth scoring, bit `i` for mode `i`: those with an
    /// unsettled dimension, less any whose unsettled dimensions are a proper
    /// subset of another candidate's; every mode when none is left.
    pub fn candidates(&self, modes: &ModeSet) -> u16 {
        let mut open = [0u8; MAX_MODES];
        for (o, m) in open.iter_mut().zip(modes.modes()) {
            *o = m.bits() & !self.settled;
        }
        let n = modes.len().min(MAX_MODES);
        let open = open.get(..n).unwrap_or(&[]);
        let mut mask = 0u16;
        for (i, &a) in open.iter().enumerate() {
            let dominated = open.iter().any(|&b| b != a && a & b == a);
            if a != 0 && !dominated {
                mask |= 1 << i;
            }
        }
        if mask == 0 {
            // Every dimension settled: nothing to prefer.
            mask = if n >= 16 { u16::MAX } else { (1u16 << n) - 1 };
        }
        mask
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const V: f64 = 0.2;

    fn single(k: usize) -> ControlMode {
        ControlMode::single(k).unwrap()
    }

    fn cmd(values: &[f64]) -> Command<f64> {
        let mut u = Command::zeros();
        for (k, &x) in values.iter().enumerate() {
            u[k] = x;
        }
        u
    }

    /// Feeds `commands` on dimension 0 in mode {0} (blended = user) and
    /// closes the window.
    fn window(f: &mut SettleFilter<f64>, commands: &[f64]) {
        for &x in commands {
            let u = cmd(&[x]);
            f.observe(single(0), &u, &u);
        }
        f.close_window(2);
    }

    #[test]
    fn oscillation_settles_at_once() {
        // +v, -v: the last two reverse (SPEC §12's paper user at its goal).
        let mut f = SettleFilter::new(V);
        window(&mut f, &[V, -V]);
        assert_eq!(f.settled(), 0b01);
        // +v, +v, -v, +v: nets 2v, but the last two reverse.
        let mut f = SettleFilter::new(V);
        window(&mut f, &[V, V, -V, V]);
        assert_eq!(f.settled(), 0b01);
    }

    #[test]
    fn steady_progress_does_not_settle() {
        // Four steps the same way net 4v > v, no reversal.
        let mut f = SettleFilter::new(V);
        window(&mut f, &[V, V, V, V]);
        assert_eq!(f.settled(), 0);
    }

    #[test]
    fn a_crawl_settles_only_on_the_second_window() {
        // Two small commands the same way: |0.05 + 0.05| = 0.1 <= v, no sign
        // change. Evidence, but not enough alone (SPEC §12, repair 3).
        let mut f = SettleFilter::new(V);
        window(&mut f, &[0.05, 0.05]);
        assert_eq!(f.settled(), 0);
        window(&mut f, &[0.05, 0.05]);
        assert_eq!(f.settled(), 0b01);
    }

    #[test]
    fn one_move_decides_nothing() {
        // A window with fewer than two non-zero commands on k (repair 1).
        let mut f = SettleFilter::new(V);
        window(&mut f, &[V]);
        assert_eq!(f.settled(), 0);
    }

    #[test]
    fn zeros_of_an_idle_user_do_not_settle() {
        // Half the ticks so far wholly idle: f = (idle + 1)/(ticks + 2).
        // After 10 idle of 20 ticks f = 11/22 = 0.5, and 0.5^r <= 0.01 needs
        // r >= 7 (0.5^6 = 0.0156, 0.5^7 = 0.0078).
        let mut f = SettleFilter::new(V);
        for i in 0..20 {
            let u = if i % 2 == 0 {
                cmd(&[0.0, V])
            } else {
                cmd(&[0.0, 0.0])
            };
            // Mode {1}: dimension 0's evidence is untouched.
            f.observe(single(1), &u, &u);
        }
        f.close_window(2);
        assert_eq!((f.ticks, f.idle), (20, 10));
        // Six zeros in mode {0}: not enough (f is now 17/28 after them, and
        // (17/28)^6 = 0.050 > 0.01).
        window(&mut f, &[0.0; 6]);
        assert_eq!(f.settled() & 1, 0);
        assert!(!f.zeros_settle(6));
    }

    #[test]
    fn zeros_of_a_busy_user_settle() {
        // A user who has always moved: after 30 moving ticks, two zeros make
        // f = (2 + 1)/(32 + 2) = 0.088, f^2 = 0.0078 <= 0.01.
        let mut f = SettleFilter::new(V);
        for _ in 0..30 {
            let u = cmd(&[0.0, V]);
            f.observe(single(1), &u, &u);
        }
        f.close_window(2);
        window(&mut f, &[0.0, 0.0]);
        assert_eq!(f.settled() & 1, 1);
    }

    #[test]
    fn a_deliberate_zero_settles_after_two_ticks() {
        // Mode {0, 1}: y moves while x is held at zero for two ticks; an
        // idle rate near 1 would not matter (repair 2's r = 2).
        let mut f = SettleFilter::new(V);
        for _ in 0..50 {
            f.observe(single(1), &cmd(&[0.0, 0.0]), &cmd(&[0.0, 0.0]));
        }
        let both = ControlMode::from_dims(&[0, 1]).unwrap();
        for _ in 0..2 {
            let u = cmd(&[0.0, V]);
            f.observe(both, &u, &u);
        }
        f.close_window(2);
        assert_eq!(f.settled(), 0b01);
    }

    #[test]
    fn blended_motion_of_two_steps_releases() {
        let mut f = SettleFilter::new(V);
        window(&mut f, &[V, -V]);
        assert_eq!(f.settled(), 0b01);
        // The robot moves along x (the autonomy, say) while in mode {1}:
        // 0.15 + 0.15 = 0.3 <= 2v = 0.4 keeps it; a third 0.15 releases.
        for i in 0..3 {
            let u = cmd(&[0.0, V]);
            let u_f = cmd(&[0.15, V]);
            f.observe(single(1), &u, &u_f);
            assert_eq!(f.settled() & 1, u8::from(i < 2), "tick {i}");
        }
    }

    #[test]
    fn the_thresholds_scale_with_their_steps() {
        // Settle threshold 0.25 steps = 0.05: +0.03, +0.03 in each of two
        // windows net 0.06 > 0.05, so they are no crawl.
        let mut f = SettleFilter::with_thresholds(V, 0.25, 2.0, 0.5);
        window(&mut f, &[0.03, 0.03]);
        window(&mut f, &[0.03, 0.03]);
        assert_eq!(f.settled(), 0);
        // The same crawl at the default threshold (0.06 <= 0.2) settles on
        // the second window, as in `a_crawl_settles_only_on_the_second_window`.
        let mut f = SettleFilter::with_thresholds(V, 1.0, 2.0, 0.5);
        window(&mut f, &[0.03, 0.03]);
        window(&mut f, &[0.03, 0.03]);
        assert_eq!(f.settled(), 0b01);
        // Release distance 1 step = 0.2: 0.15 keeps the dimension settled,
        // 0.15 + 0.15 = 0.3 > 0.2 releases it on the second tick.
        let mut f = SettleFilter::with_thresholds(V, 1.0, 1.0, 0.5);
        window(&mut f, &[V, -V]);
        for i in 0..2 {
            let u_f = cmd(&[0.15, V]);
            f.observe(single(1), &cmd(&[0.0, V]), &u_f);
            assert_eq!(f.settled() & 1, u8::from(i < 1), "tick {i}");
        }
    }

    #[test]
    fn the_default_thresholds_are_new_bit_for_bit() {
        for step in [0.2, 0.15, 1.0 / 3.0, f64::MIN_POSITIVE, 1e300] {
            // `new` is the filter of SelectionParams::paper()'s thresholds.
            let p = crate::SelectionParams::<f64>::paper();
            assert_eq!(
                SettleFilter::with_thresholds(step, p.settle_steps, p.release_steps, p.minor_share),
                SettleFilter::new(step)
            );
            let f = SettleFilter::new(step);
            assert_eq!((f.small, f.release), (step, step + step));
        }
    }

    /// Feeds commands with x part `xs[i]` and y at `+v` in mode {0, 1}
    /// (blended = user), leaving the window open.
    fn beside_y(f: &mut SettleFilter<f64>, xs: &[f64]) {
        let both = ControlMode::from_dims(&[0, 1]).unwrap();
        for &x in xs {
            let u = cmd(&[x, V]);
            f.observe(both, &u, &u);
        }
    }

    #[test]
    fn minor_components_are_no_evidence() {
        // Mode {0, 1}: the user moves along y at 0.2 while its x part flips
        // +0.05, -0.05, +0.05, -0.05 (a quarter of 0.2, under half): the
        // flips would be a reversal and a small net, but they are minor.
        let mut f = SettleFilter::new(V);
        beside_y(&mut f, &[0.05, -0.05, 0.05, -0.05]);
        // None of them was a move on x; y's four were.
        assert_eq!((f.dims[0].moves, f.dims[1].moves), (0, 4));
        f.close_window(2);
        assert_eq!(f.settled(), 0);
        // With a share of 0 (SPEC §12's rule as first written) they count,
        // and the last two reverse: x settles.
        let mut f = SettleFilter::with_thresholds(V, 1.0, 2.0, 0.0);
        beside_y(&mut f, &[0.05, -0.05, 0.05, -0.05]);
        f.close_window(2);
        assert_eq!(f.settled(), 0b01);
        // At exactly half (0.1 of 0.2) a part is not minor: the same flips
        // settle x, and y (four moves of +0.2, netting 0.8) stays open.
        let mut f = SettleFilter::new(V);
        beside_y(&mut f, &[0.1, -0.1, 0.1, -0.1]);
        f.close_window(2);
        assert_eq!(f.settled(), 0b01);
        // A vertex user's components are equal (+-v): none is minor, so its
        // oscillation on x beside steady y settles x as before.
        let mut f = SettleFilter::new(V);
        beside_y(&mut f, &[V, -V]);
        f.close_window(2);
        assert_eq!(f.settled(), 0b01);
        // A minor part ends a run of zeros: 0, 0.05 (minor), 0 is two runs
        // of one zero, and a deliberate run needs two.
        let mut f = SettleFilter::new(V);
        beside_y(&mut f, &[0.0, 0.05, 0.0]);
        f.close_window(2);
        assert_eq!(f.settled(), 0);
    }

    #[test]
    fn the_mode_button_settles_the_mode_left() {
        let mut f = SettleFilter::<f64>::new(V);
        f.switch_away(ControlMode::from_dims(&[0, 2]).unwrap());
        assert_eq!(f.settled(), 0b101);
    }

    #[test]
    fn candidates_drop_finished_and_dominated_modes() {
        // SE(3)'s {[1,2],[1,3],[4,5],[6]} from 0: {0,1}, {0,2}, {3,4}, {5}.
        let m = |d: &[usize]| ControlMode::from_dims(d).unwrap();
        let modes = ModeSet::new(6, &[m(&[0, 1]), m(&[0, 2]), m(&[3, 4]), m(&[5])]).unwrap();
        let mut f = SettleFilter::<f64>::new(V);
        assert_eq!(f.candidates(&modes), 0b1111);
        // 1, 3, 4, 5 settled: open parts {0}, {0, 2}, {}, {}; {0} is a proper
        // subset of {0, 2}, so only mode 1 is left.
        f.settled = 0b11_1010;
        assert_eq!(f.candidates(&modes), 0b0010);
        // Equal open parts are both kept: 1, 2 and 5 settled leaves {0} in
        // modes 0 and 1, and {3, 4} in mode 2.
        f.settled = 0b10_0110;
        assert_eq!(f.candidates(&modes), 0b0111);
        // Everything settled: every mode.
        f.settled = 0b11_1111;
        assert_eq!(f.candidates(&modes), 0b1111);
    }
}
