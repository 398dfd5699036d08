//! Where inside its optimal interval a hole's value probably is: a posterior over the
//! interval, from a hole's [`ValueEvidence`].
//!
//! The interval is cut at the breakpoints that lie strictly inside it (values at which an
//! unlabelled pixel of a demonstrated scene changes label) into [`Segment`]s. Every value
//! of a segment labels the demonstrated scenes alike, so a segment is the unit of belief.
//! Its posterior weight is prior × likelihood:
//!
//! * the **prior** is one of two ([`Prior`]). Between two demonstrations (both ends of the
//!   interval are values some labelled pixel has), the boundary is equally likely to pass
//!   between any two neighbouring pixels, so a segment's prior is the pixel weight of the
//!   breakpoints that bound it (half of each): [`Prior::Pixels`]. Between a demonstration
//!   and a declared or implied bound (`0 m` for a distance), no pixel marks the other side,
//!   and the prior is uniform in the hole's own unit: [`Prior::Values`]. An interval open
//!   to infinity has no scale but the scene's, and takes the pixels' prior again.
//! * the **likelihood** is the evidence's (how well the segment explains the clicks, the
//!   size principle: see `learn::evidence`), flat when there are no clicks, times a bump
//!   around each value a sentence states ([`stated_factor`]).
//!
//! The value rule takes the posterior median (the expected number of pixels mislabelled
//! is smallest there, whatever each pixel costs); active queries use the whole posterior.

use super::problem::{Interval, ValueEvidence};

/// A run of values between neighbouring breakpoints, with its posterior weight (the
/// weights of one posterior sum to 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    pub lo: f64,
    pub hi: f64,
    pub mass: f64,
}

/// See the module docs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Prior {
    Pixels,
    Values,
}

impl Prior {
    /// The prior for an interval whose ends are, or are not, values of labelled pixels
    /// (`*_real`); an end that is not is a bound or infinite.
    pub fn for_interval(iv: &Interval, lo_real: bool, hi_real: bool) -> Prior {
        let lo_bound = iv.lo.is_finite() && !lo_real;
        let hi_bound = iv.hi.is_finite() && !hi_real;
        if (lo_bound && hi_real) || (hi_bound && lo_real) {
            Prior::Values
        } else {
            Prior::Pixels
        }
    }
}

/// The posterior over the segments of `iv`; empty when no breakpoint lies strictly inside
/// (then the evidence says nothing about where in the interval the value is).
pub fn posterior(e: &ValueEvidence, iv: &Interval, prior: Prior) -> Vec<Segment> {
    let b = &e.breakpoints;
    // A breakpoint within rounding of an end is that end: pixels are read in f32, while an
    // end may be a demonstration's value in full precision.
    let near = |end: f64| {
        if end.is_finite() {
            1e-6 * end.abs().max(1.0)
        } else {
            0.0
        }
    };
    let from = b.partition_point(|(v, _)| *v <= iv.lo + near(iv.lo));
    let to = b.partition_point(|(v, _)| *v < iv.hi - near(iv.hi));
    if from >= to {
        return Vec::new();
    }
    // Segment j (from..=to) lies between breakpoint j-1 and j, cut to the interval.
    let ends = |j: usize| {
        let lo = if j == from { iv.lo } else { b[j - 1].0 };
        let hi = if j == to { iv.hi } else { b[j].0 };
        (lo, hi)
    };
    // An infinite end of the interval is replaced by the outermost breakpoint for the
    // prior by value, so the last segment does not take infinite weight.
    let hull = (
        if iv.lo.is_finite() { iv.lo } else { b[from].0 },
        if iv.hi.is_finite() {
            iv.hi
        } else {
            b[to - 1].0
        },
    );
    let prior_of = |j: usize| match prior {
        Prior::Values => {
            let (lo, hi) = ends(j);
            (hi.min(hull.1) - lo.max(hull.0)).max(0.0)
        }
        Prior::Pixels => {
            let w = |i: usize| if (from..to).contains(&i) { b[i].1 } else { 0.0 };
            (if j > 0 { w(j - 1) } else { 0.0 } + w(j)) / 2.0
        }
    };
    let ll = |j: usize| e.log_likelihood.get(j).copied().unwrap_or(0.0);
    let top = (from..=to).map(ll).fold(f64::NEG_INFINITY, f64::max);
    let mut out: Vec<Segment> = (from..=to)
        .map(|j| {
            let (lo, hi) = ends(j);
            let likelihood = if top.is_finite() {
                (ll(j) - top).exp()
            } else {
                1.0
            };
            Segment {
                lo,
                hi,
                mass: prior_of(j) * likelihood * stated_factor(&e.stated, lo, hi),
            }
        })
        .collect();
    let total: f64 = out.iter().map(|s| s.mass).sum();
    if !(total > 0.0 && total.is_finite()) {
        return Vec::new();
    }
    for s in &mut out {
        s.mass /= total;
    }
    out
}

/// How much a stated value's relative precision is trusted: a person who says "3 metres"
/// means about 3 m, give or take a quarter (σ of the log of the value).
pub const STATED_SPREAD: f64 = 0.25;

/// The likelihood factor of the values stated for a hole on the run `lo..hi`: a bump in
/// log scale around each stated value, read at the point of the run nearest to it (so the
/// run containing the stated value gets the full factor).
pub fn stated_factor(stated: &[f64], lo: f64, hi: f64) -> f64 {
    stated
        .iter()
        .map(|&s| {
            let at = s.clamp(lo, hi);
            if s <= 0.0 || at <= 0.0 {
                return if at == s { 1.0 } else { f64::MIN_POSITIVE };
            }
            let r = (at / s).ln() / STATED_SPREAD;
            (-r * r / 2.0).exp()
        })
        .product()
}

/// The posterior median: the middle of the segment where the weight below reaches half
/// (a segment open to infinity gives its finite end moved inwards by `margin`).
pub fn median(segments: &[Segment], margin: impl Fn(f64) -> f64) -> Option<f64> {
    let mut below = 0.0;
    let s = segments.iter().find(|s| {
        below += s.mass;
        below >= 0.5 && s.mass > 0.0
    })?;
    Some(match (s.lo.is_finite(), s.hi.is_finite()) {
        (true, true) => s.lo / 2.0 + s.hi / 2.0,
        (true, false) => s.lo + margin(s.lo),
        (false, true) => s.hi - margin(s.hi),
        (false, false) => 0.0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn iv(lo: f64, hi: f64) -> Interval {
        Interval {
            lo,
            hi,
            lo_closed: true,
            hi_closed: false,
        }
    }

    fn evidence(points: &[(f64, f64)]) -> ValueEvidence {
        ValueEvidence {
            breakpoints: points.to_vec(),
            ..ValueEvidence::default()
        }
    }

    #[test]
    fn the_pixel_prior_splits_the_open_pixels_in_half() {
        // Nine pixels at 1..=9 inside [0, 10): the median cut falls between 4 and 5 or 5
        // and 6, never near an end.
        let e = evidence(&(1..=9).map(|v| (v as f64, 1.0)).collect::<Vec<_>>());
        let p = posterior(&e, &iv(0.0, 10.0), Prior::Pixels);
        let total: f64 = p.iter().map(|s| s.mass).sum();
        assert!((total - 1.0).abs() < 1e-12);
        let m = median(&p, |_| 1.0).unwrap();
        assert!((4.0..=6.0).contains(&m), "{m}");
    }

    #[test]
    fn the_value_prior_ignores_where_the_pixels_crowd() {
        // Pixels crowd near the demonstration at 10; from the bound 0 the value prior
        // still puts the median near the middle of [0, 10).
        let e = evidence(&[(1.0, 1.0), (8.0, 50.0), (9.0, 50.0), (9.5, 50.0)]);
        let by_value = median(&posterior(&e, &iv(0.0, 10.0), Prior::Values), |_| 1.0).unwrap();
        let by_pixels = median(&posterior(&e, &iv(0.0, 10.0), Prior::Pixels), |_| 1.0).unwrap();
        assert!((1.0..=8.0).contains(&by_value), "{by_value}");
        assert!(by_pixels > 8.0, "{by_pixels}");
    }

    #[test]
    fn breakpoints_outside_or_on_the_ends_say_nothing() {
        let e = evidence(&[(0.0, 5.0), (10.0, 5.0), (12.0, 5.0)]);
        assert!(posterior(&e, &iv(0.0, 10.0), Prior::Pixels).is_empty());
    }

    #[test]
    fn the_likelihood_moves_the_median() {
        let mut e = evidence(&(1..=9).map(|v| (v as f64, 1.0)).collect::<Vec<_>>());
        // Segments 0..=9; the upper ones explain the clicks far better.
        e.log_likelihood = (0..=9).map(|j| if j >= 7 { 0.0 } else { -20.0 }).collect();
        let m = median(&posterior(&e, &iv(0.0, 10.0), Prior::Pixels), |_| 1.0).unwrap();
        assert!(m > 7.0, "{m}");
    }

    #[test]
    fn an_interval_between_a_bound_and_a_demonstration_takes_the_value_prior() {
        assert_eq!(
            Prior::for_interval(&iv(0.0, 7.6), false, true),
            Prior::Values
        );
        assert_eq!(
            Prior::for_interval(&iv(1.2, 7.6), true, true),
            Prior::Pixels
        );
        assert_eq!(
            Prior::for_interval(&iv(1.4, f64::INFINITY), true, false),
            Prior::Pixels
        );
    }
}
