//! Probing: shrink one hole's range in a box to the cells that can still beat the incumbent.
//!
//! Takes a box (cell ranges, its undecided constraints and the weight already satisfied),
//! a hole and the incumbent's objective, and produces the smallest sub-range of that hole's
//! cells outside which no cell can beat the incumbent. For every cell of the hole (the other
//! holes keeping their full ranges) the upper bound is the satisfied weight plus the weight
//! of constraints true or undecided there; a cell where a hard constraint is false is out.
//! One pass over the box's constraints suffices, since a constraint's status only changes
//! at its own thresholds on the hole. The exact search uses it at the root, where splitting
//! alone would need many levels over very long work lists to learn the same thing.

use super::grid::{Compiled, Tri};
use super::segments::Segmenter;

/// The trimmed range of hole `h`, or `None` when no cell of it can beat `best`.
pub fn trim(
    c: &Compiled,
    lo: &[u32],
    hi: &[u32],
    list: &[u32],
    sat: u64,
    h: usize,
    best: u64,
) -> Option<(u32, u32)> {
    let (blo, bhi) = (lo[h], hi[h]);
    let len = (bhi - blo + 1) as usize;
    // Wrapping differences: every prefix sum is a true weight (see `profile`).
    let mut ub = vec![0u64; len + 1];
    let mut out = vec![0u32; len + 1];
    let mut base = sat;
    let bit = 1u64 << (h % 64);
    let mut seg = Segmenter::new(lo, hi);
    for &i in list {
        let con = c.cons[i as usize];
        if con.mask & bit == 0 {
            // Undecided in the box and independent of `h`: undecided on every cell.
            if !con.hard {
                base = base.saturating_add(con.weight);
            }
            continue;
        }
        seg.scan(c, &con, h, (blo, bhi), &mut |from, to, t| {
            let (a, b) = ((from - blo) as usize, (to - blo) as usize);
            match (t, con.hard) {
                (Tri::False, true) => {
                    out[a] = out[a].wrapping_add(1);
                    out[b] = out[b].wrapping_sub(1);
                }
                (Tri::False, false) | (_, true) => {}
                (_, false) => {
                    ub[a] = ub[a].wrapping_add(con.weight);
                    ub[b] = ub[b].wrapping_sub(con.weight);
                }
            }
        });
    }
    let (mut bound, mut excluded) = (base, 0u32);
    let mut first = None;
    let mut last = None;
    for i in 0..len {
        bound = bound.wrapping_add(ub[i]);
        excluded = excluded.wrapping_add(out[i]);
        if excluded == 0 && bound > best {
            first.get_or_insert(i);
            last = Some(i);
        }
    }
    Some((blo + first? as u32, blo + last? as u32))
}
