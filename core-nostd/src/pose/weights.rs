//! Dimension weights, and norms and dot products over a space's
//! dimensions.

use super::Space;
use crate::{Command, MAX_DIMS, Real};

/// The weight of each task dimension in norms, dot products and pulls
/// (SPEC §11, units): 1 for a translational dimension, `rotation_length` (a
/// characteristic length, m/rad) for a rotational one, so that metres and
/// radians mix consistently. With `rotation_length = 1` every weight is 1
/// and weighting changes no bit (multiplying by 1 is exact).
///
/// ```
/// use intent_core::{Space, pose::dimension_weights};
/// let w = dimension_weights(Space::Se2, 0.1_f64);
/// assert_eq!(&w.as_slice()[..3], &[1.0, 1.0, 0.1]);
/// ```
pub fn dimension_weights<R: Real>(space: Space, rotation_length: R) -> Command<R> {
    let mut w = Command::repeat(R::one());
    for k in space.n_translational()..space.n_dims() {
        w[k] = rotation_length;
    }
    w
}

/// `v` with each component multiplied by its weight.
pub fn weigh<R: Real>(v: &Command<R>, w: &Command<R>) -> Command<R> {
    let mut out = *v;
    for (x, &wk) in out.iter_mut().zip(w.iter()) {
        *x *= wk;
    }
    out
}

/// `v` with each component divided by its weight (the inverse of [`weigh`]).
pub fn unweigh<R: Real>(v: &Command<R>, w: &Command<R>) -> Command<R> {
    let mut out = *v;
    for (x, &wk) in out.iter_mut().zip(w.iter()) {
        *x /= wk;
    }
    out
}

/// The Euclidean norm of the first `n` components.
pub fn norm_n<R: Real>(v: &Command<R>, n: usize) -> R {
    let mut s = R::zero();
    for k in 0..n.min(MAX_DIMS) {
        s += v[k] * v[k];
    }
    s.r_sqrt()
}

/// The dot product of the first `n` components.
pub fn dot_n<R: Real>(a: &Command<R>, b: &Command<R>, n: usize) -> R {
    let mut s = R::zero();
    for k in 0..n.min(MAX_DIMS) {
        s += a[k] * b[k];
    }
    s
}
