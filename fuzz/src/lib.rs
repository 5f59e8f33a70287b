//! Turning fuzzer bytes into the core's inputs: a reader that never fails
//! (past the end it yields zeros), and builders for every kind of input,
//! including NaN, infinities and out-of-range values.

use intent_core::{
    AlphaRamp, Autonomy, BayesParams, Command, ControlMode, ControllerConfig, DnfParams,
    GoalDistribution, Inference, InformationMetric, Likelihood, ModeSet, Pose, ProjectionCommands,
    Real, SelectionScheme, Space,
};
use nalgebra::{Matrix3, Vector2, Vector3};

/// Reads fuzzer bytes.
pub struct Input<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Input<'a> {
    /// A reader over `bytes`.
    pub fn new(bytes: &'a [u8]) -> Self {
        Self { bytes, at: 0 }
    }
    /// Whether the bytes are used up.
    pub fn done(&self) -> bool {
        self.at >= self.bytes.len()
    }
    /// One byte (0 past the end).
    pub fn u8(&mut self) -> u8 {
        let b = self.bytes.get(self.at).copied().unwrap_or(0);
        self.at += 1;
        b
    }
    /// Two bytes.
    pub fn u16(&mut self) -> u16 {
        u16::from_le_bytes([self.u8(), self.u8()])
    }
    /// Eight bytes.
    pub fn u64(&mut self) -> u64 {
        let mut b = [0u8; 8];
        for x in &mut b {
            *x = self.u8();
        }
        u64::from_le_bytes(b)
    }
    /// A float: mostly a plausible value, sometimes any bit pattern.
    pub fn f64(&mut self) -> f64 {
        match self.u8() % 8 {
            0 => f64::from_bits(self.u64()),
            1 => [
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
                0.0,
                -0.0,
                1e308,
                -1e-300,
            ][self.u8() as usize % 7],
            _ => f64::from(self.u16() as i16) / 8192.0,
        }
    }
    /// A float in precision `R`.
    pub fn real<R: Real>(&mut self) -> R {
        R::lit(self.f64())
    }
    /// A pose of `space`.
    pub fn pose<R: Real>(&mut self, space: Space) -> Pose<R> {
        let (x, y, z) = (self.real(), self.real(), self.real());
        match space {
            Space::R2 => Pose::R2(Vector2::new(x, y)),
            Space::R3 => Pose::R3(Vector3::new(x, y, z)),
            Space::Se2 => Pose::Se2 {
                position: Vector2::new(x, y),
                heading: self.real(),
            },
            Space::Se3 => {
                let rotation = if self.u8() % 4 == 0 {
                    Matrix3::from_fn(|_, _| self.real())
                } else {
                    let w = Vector3::new(self.real(), self.real(), self.real());
                    intent_core::rotation::exp_so3(&w)
                };
                Pose::Se3 {
                    position: Vector3::new(x, y, z),
                    rotation,
                }
            }
        }
    }
    /// A command.
    pub fn command<R: Real>(&mut self) -> Command<R> {
        Command::from_fn(|_, _| self.real())
    }
    /// One of the four spaces.
    pub fn space(&mut self) -> Space {
        Space::ALL[self.u8() as usize % 4]
    }
    /// A mode set over `n` dimensions (the singles when the bytes do not
    /// make a valid one, so that most inputs reach the controller).
    pub fn modes(&mut self, n: usize) -> ModeSet {
        let count = 1 + self.u8() as usize % 6;
        let mut modes = Vec::new();
        for _ in 0..count {
            if let Ok(m) = ControlMode::from_bits(self.u8()) {
                modes.push(m);
            }
        }
        ModeSet::new(n, &modes)
            .or_else(|_| ModeSet::singles(n))
            .unwrap_or_else(|_| unreachable!())
    }
    /// A scheme.
    pub fn scheme(&mut self) -> SelectionScheme {
        SelectionScheme::ALL[self.u8() as usize % SelectionScheme::ALL.len()]
    }
    /// An inference scheme with fuzzed parameters.
    pub fn inference<R: Real>(&mut self) -> Inference<R> {
        match self.u8() % 4 {
            0 => Inference::Proximity {
                radius: self.real(),
            },
            1 => Inference::Directedness,
            2 => Inference::Bayes(BayesParams {
                likelihood: if self.u8() % 2 == 0 {
                    Likelihood::AngleGaussian { sigma: self.real() }
                } else {
                    Likelihood::Boltzmann { beta: self.real() }
                },
                mix_uniform: self.real(),
            }),
            _ => Inference::Dnf(DnfParams {
                tau_moving: self.real(),
                tau_idle: self.real(),
                lambda: self.real(),
                proximity_radius: (self.u8() % 2 == 0).then(|| self.real()),
            }),
        }
    }
    /// A controller configuration: the paper's, with some fields fuzzed.
    pub fn config<R: Real>(&mut self) -> ControllerConfig<R> {
        let inference = self.inference();
        let mut c = ControllerConfig::paper(inference, self.scheme());
        let flags = self.u16();
        let pick = |bit: u16, x: &mut R, input: &mut Self| {
            if flags & (1 << bit) != 0 {
                *x = input.real();
            }
        };
        pick(0, &mut c.dt, self);
        pick(1, &mut c.user_limit, self);
        pick(2, &mut c.rotation_length, self);
        pick(3, &mut c.ramp.rho1_ng, self);
        pick(4, &mut c.selection.v_lim, self);
        pick(5, &mut c.selection.tie_tolerance, self);
        pick(6, &mut c.selection.adaptive_confidence, self);
        pick(7, &mut c.autonomy.speed_cap, self);
        pick(11, &mut c.selection.settle_steps, self);
        pick(12, &mut c.selection.release_steps, self);
        pick(14, &mut c.selection.minor_share, self);
        c.selection.stall_aware = flags & (1 << 13) != 0;
        c.select_every = u16::from(self.u8() % 12);
        c.selection_budget = u32::from(self.u8() % 64);
        c.selection.horizon_steps = 1 + u16::from(self.u8() % 12);
        c.selection.heuristic_long_steps = c.selection.horizon_steps + u16::from(self.u8() % 12);
        c.selection.adaptive_metric = [
            InformationMetric::Kl,
            InformationMetric::Entropy,
            InformationMetric::Heuristic,
        ][self.u8() as usize % 3];
        if flags & (1 << 8) != 0 {
            c.autonomy = Autonomy {
                repeller_mu: Some(self.real()),
                speed_cap: c.autonomy.speed_cap,
            };
        }
        if flags & (1 << 9) != 0 {
            c.ramp = AlphaRamp {
                rho1_ng: self.real(),
                rho2_ng: self.real(),
                rho3: self.real(),
            };
        }
        if flags & (1 << 10) != 0 {
            c.selection.projection = ProjectionCommands::SampledUser {
                kappa: self.real(),
                samples_per_goal: self.u8() % 4,
                horizon_steps: u16::from(self.u8() % 8),
            };
        }
        c.sampling_seed = self.u64();
        c
    }
    /// A distribution over `n` goals from fuzzed weights (uniform when they
    /// do not make one).
    pub fn distribution<R: Real>(&mut self, n: usize) -> Option<GoalDistribution<R>> {
        let w: Vec<R> = (0..n).map(|_| self.real()).collect();
        GoalDistribution::from_weights(&w).ok()
    }
}

/// Checks what an accepted tick returned: a distribution over the goals,
/// a mode of the set, the goal an index, alpha in `[0, 1]`, a finite
/// command.
pub fn check_output<R: intent_core::Real>(
    out: &intent_core::TickOutput<R>,
    n_goals: usize,
    n_modes: usize,
) {
    let p = out.distribution.probabilities();
    assert_eq!(p.len(), n_goals);
    let sum: f64 = p.iter().map(|x| x.to_f64()).sum();
    assert!((sum - 1.0).abs() < 1e-3, "sum {sum}");
    assert!(p.iter().all(|x| x.to_f64() >= 0.0));
    assert!(usize::from(out.mode) < n_modes);
    assert!(usize::from(out.goal) < n_goals);
    let a = out.alpha.to_f64();
    assert!((0.0..=1.0).contains(&a), "alpha {a}");
    assert!(out.command.iter().all(|x| x.r_is_finite()));
}

/// `body` as one frame with a valid CRC: `body ++ crc32(body)` (the CRC as
/// a postcard varint), COBS-framed with its zero terminator, so that
/// mutations get past the checksum into decoding and validation. `None`
/// when the encoder refuses it.
pub fn crc_framed(body: &[u8]) -> Option<Vec<u8>> {
    let mut plain = body.to_vec();
    let mut crc = intent_core::frame::crc32(body);
    loop {
        let byte = (crc & 0x7f) as u8;
        crc >>= 7;
        if crc == 0 {
            plain.push(byte);
            break;
        }
        plain.push(byte | 0x80);
    }
    let mut framed = vec![0u8; plain.len() + plain.len() / 254 + 2];
    let mut f =
        postcard::ser_flavors::Cobs::try_new(postcard::ser_flavors::Slice::new(&mut framed))
            .ok()?;
    use postcard::ser_flavors::Flavor;
    f.try_extend(&plain).ok()?;
    let n = f.finalize().ok()?.len();
    framed.truncate(n);
    Some(framed)
}
