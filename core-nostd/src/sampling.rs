//! The sampled-user projection (SPEC §4, the variant the authors' scripts
//! call): instead of the hypercube vertices, forward projection holds
//! commands drawn from a model of the user toward each goal. Randomness
//! enters through `rand_core`'s [`RngCore`]; the controller seeds a
//! [`SplitMix64`] per selection from its configuration and tick count, so a
//! run is reproducible on every target and independent of threads.

use crate::{Command, ControlMode, Real};
use rand_core::RngCore;
use serde::{Deserialize, Serialize};

/// SplitMix64 (Steele, Lea and Flood 2014): a 64-bit state, one add and a
/// bijective mix per output. Small, `Copy`, and the same bits everywhere.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator from a seed.
    pub const fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The seed of the `n`-th stream of `seed` (one output of a generator
    /// seeded with `seed ^ n`, so nearby streams do not overlap).
    pub fn stream(seed: u64, n: u64) -> u64 {
        Self::new(seed ^ n.wrapping_mul(0xD1B5_4A32_D192_ED03)).next_u64()
    }
}

impl RngCore for SplitMix64 {
    fn next_u32(&mut self) -> u32 {
        (self.next_u64() >> 32) as u32
    }

    fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    fn fill_bytes(&mut self, dst: &mut [u8]) {
        rand_core::impls::fill_bytes_via_next(self, dst)
    }
}

/// The commands forward projection holds for one mode.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(bound = "R: Real")]
pub enum ProjectionCommands<R: Real> {
    /// The `2^|m|` vertices of `U^m` for `horizon_steps` (the paper).
    Vertices,
    /// For each goal, `samples_per_goal` commands of speed `v_lim` whose
    /// direction is the direction to the goal restricted to the mode,
    /// perturbed by von Mises-Fisher noise of concentration `kappa`, each
    /// held for `horizon_steps`; goals weigh equally (the authors' scripts:
    /// kappa 20, 5 samples, 4 s).
    SampledUser {
        /// Concentration of the direction noise.
        kappa: R,
        /// Commands per goal (1..=16).
        samples_per_goal: u8,
        /// Periods each is held (1..=1000).
        horizon_steps: u16,
    },
}

/// A uniform draw in `[0, 1)` with 53 random bits (exact in f64, rounded
/// once to `R`).
fn uniform<R: Real, G: RngCore>(rng: &mut G) -> R {
    R::lit((rng.next_u64() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0))
}

/// A standard normal draw (Box-Muller, the cosine branch; `libm` for the
/// logarithm, square root and cosine).
pub fn standard_normal<R: Real, G: RngCore>(rng: &mut G) -> R {
    // 1 - u lies in (0, 1], so the logarithm is finite.
    let u1 = R::one() - uniform::<R, G>(rng);
    let u2: R = uniform(rng);
    let two_pi = R::lit(2.0) * crate::real::pi::<R>();
    (R::lit(-2.0) * u1.r_ln()).r_sqrt() * (two_pi * u2).r_cos()
}

/// One sampled command: the direction `to_goal` restricted to `mode`,
/// perturbed by a tangent-plane Gaussian of variance `1/kappa` per
/// component (the small-angle form of von Mises-Fisher, as the host's noisy
/// user), renormalised to speed `v`. Zero when the goal lies on none of the
/// mode's dimensions (that user would not move in this mode). Draws
/// `|m|` normals either way, so the stream does not depend on the geometry.
///
/// ```
/// use intent_core::{Command, ControlMode};
/// use intent_core::sampling::{SplitMix64, sample_command};
/// let mut rng = SplitMix64::new(7);
/// let mut d = Command::zeros();
/// d[0] = 0.3;
/// d[1] = -0.4;
/// let u = sample_command(&mut rng, &d, ControlMode::from_dims(&[0, 1]).unwrap(), 1e12_f64, 0.2);
/// // With almost no noise the command points at the goal at speed 0.2.
/// assert!((u[0] - 0.12).abs() < 1e-6 && (u[1] + 0.16).abs() < 1e-6);
/// ```
pub fn sample_command<R: Real, G: RngCore>(
    rng: &mut G,
    to_goal: &Command<R>,
    mode: ControlMode,
    kappa: R,
    v: R,
) -> Command<R> {
    let dir = mode.restrict(to_goal);
    let mut n2 = R::zero();
    for k in mode.dims() {
        n2 += dir[k] * dir[k];
    }
    let n = n2.r_sqrt();
    let sd = (R::one() / kappa).r_sqrt();
    let mut u = Command::zeros();
    for k in mode.dims() {
        let z: R = standard_normal(rng);
        if n > R::zero() {
            u[k] = dir[k] / n + sd * z;
        }
    }
    let mut un2 = R::zero();
    for k in mode.dims() {
        un2 += u[k] * u[k];
    }
    let un = un2.r_sqrt();
    // NaN-safe: a NaN direction or norm fails every comparison.
    let usable = n > R::zero() && un > R::zero() && un.r_is_finite();
    if !usable {
        return Command::zeros();
    }
    for k in mode.dims() {
        u[k] = u[k] * v / un;
    }
    u
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix_matches_the_reference_sequence() {
        // SplitMix64 seeded with 1234567 (the reference implementation by
        // Vigna, splitmix64.c): the first outputs.
        let mut r = SplitMix64::new(1_234_567);
        assert_eq!(r.next_u64(), 6_457_827_717_110_365_317);
        assert_eq!(r.next_u64(), 3_203_168_211_198_807_973);
        assert_eq!(r.next_u64(), 9_817_491_932_198_370_423);
    }

    #[test]
    fn normals_have_unit_variance() {
        // 20 000 draws: mean within 4 standard errors (4 / sqrt(20000) =
        // 0.028) of 0, variance within 0.05 of 1.
        let mut r = SplitMix64::new(3);
        let n = 20_000;
        let (mut s, mut s2) = (0.0, 0.0);
        for _ in 0..n {
            let z: f64 = standard_normal(&mut r);
            s += z;
            s2 += z * z;
        }
        let mean = s / n as f64;
        let var = s2 / n as f64 - mean * mean;
        assert!(mean.abs() < 0.028, "{mean}");
        assert!((var - 1.0).abs() < 0.05, "{var}");
    }

    #[test]
    fn a_goal_off_the_mode_gives_no_command() {
        let mut r = SplitMix64::new(1);
        let mut d = Command::<f64>::zeros();
        d[2] = 1.0;
        let u = sample_command(
            &mut r,
            &d,
            ControlMode::from_dims(&[0, 1]).unwrap(),
            20.0,
            0.2,
        );
        assert_eq!(u, Command::zeros());
        // Speed v otherwise, whatever the noise.
        d[0] = 0.5;
        let u = sample_command(
            &mut r,
            &d,
            ControlMode::from_dims(&[0, 1]).unwrap(),
            20.0,
            0.2,
        );
        assert!((u.norm() - 0.2).abs() < 1e-15);
    }
}
