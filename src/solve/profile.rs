//! One-hole profiles: the objective as a function of one hole's cell, the others fixed.
//!
//! Takes a [`Compiled`] problem and a point (one cell per hole) and produces, for a chosen
//! hole, the objective on every cell its bounds allow. The objective is a [`Key`]: the
//! number of satisfied hard constraints first, the satisfied soft weight second, so a
//! larger key is better and any key with every hard constraint satisfied beats one without.
//! Only constraints that mention the hole are scanned; the rest add the same amount to every
//! cell, so profiles are *relative* (comparable across the cells of one hole only).
//!
//! Profiles drive the coordinate ascent that seeds the exact search, the polishing of z3's
//! model, and the intervals reported to the user.

use std::time::Instant;

use super::grid::{Compiled, Tri};
use super::segments::Segmenter;

/// Profiles over at least this many constraints are computed on two threads.
const PARALLEL_FROM: usize = 1 << 16;

/// `hard_satisfied << 64 | soft_weight`.
pub type Key = u128;

pub fn key(hard: u64, soft: u64) -> Key {
    (u128::from(hard) << 64) | u128::from(soft)
}

pub fn soft_part(k: Key) -> u64 {
    (k & u128::from(u64::MAX)) as u64
}

pub fn hard_part(k: Key) -> u64 {
    (k >> 64) as u64
}

/// The objective at `point` over every non-constant constraint.
pub fn objective(c: &Compiled, point: &[u32]) -> Key {
    let (mut hard, mut soft) = (0u64, 0u64);
    for con in &c.cons {
        if c.eval3(con.root, point, point) == Tri::True {
            if con.hard {
                hard += 1;
            } else {
                soft = soft.saturating_add(con.weight);
            }
        }
    }
    key(hard, soft)
}

/// Relative objective of every allowed cell of hole `h`, others at `point`; entry `i` is
/// cell `bounds[h].0 + i`.
pub fn profile(c: &Compiled, h: usize, point: &[u32]) -> Vec<Key> {
    let (blo, bhi) = c.bounds[h];
    let len = (bhi - blo + 1) as usize;
    // Differences wrap modulo 2^64; every prefix sum is a true weight in 0..=u64::MAX, so
    // wrapping arithmetic gives it exactly with half the memory of i128.
    let diffs = |cons: &[u32]| {
        let mut soft = vec![0u64; len + 1];
        let mut hard = vec![0u64; len + 1];
        let mut seg = Segmenter::new(point, point);
        for &ci in cons {
            let con = c.cons[ci as usize];
            seg.scan(c, &con, h, (blo, bhi), &mut |from, to, t| {
                if t != Tri::True {
                    return;
                }
                let (a, b) = ((from - blo) as usize, (to - blo) as usize);
                let (arr, w) = if con.hard {
                    (&mut hard, 1)
                } else {
                    (&mut soft, con.weight)
                };
                arr[a] = arr[a].wrapping_add(w);
                arr[b] = arr[b].wrapping_sub(w);
            });
        }
        (soft, hard)
    };
    let cons = &c.by_hole[h];
    let (soft, hard) = if cons.len() >= PARALLEL_FROM {
        // Two halves on two threads; differences add.
        let (left, right) = cons.split_at(cons.len() / 2);
        let ((mut soft, mut hard), (s2, h2)) = rayon::join(|| diffs(left), || diffs(right));
        for (x, y) in soft.iter_mut().zip(s2).chain(hard.iter_mut().zip(h2)) {
            *x = x.wrapping_add(y);
        }
        (soft, hard)
    } else {
        diffs(cons)
    };
    let (mut s, mut k) = (0u64, 0u64);
    (0..len)
        .map(|i| {
            s = s.wrapping_add(soft[i]);
            k = k.wrapping_add(hard[i]);
            key(k, s)
        })
        .collect()
}

/// Coordinate ascent from `point`: each hole in turn moves to the best cell of its profile
/// (staying put on ties, else the lowest best cell), until a full round changes nothing or
/// `rounds` rounds are done, or the deadline passes. Returns the final point.
pub fn ascend(c: &Compiled, mut point: Vec<u32>, rounds: usize, deadline: Instant) -> Vec<u32> {
    for _ in 0..rounds {
        let mut moved = false;
        for h in 0..c.holes() {
            if Instant::now() >= deadline {
                return point;
            }
            let prof = profile(c, h, &point);
            let blo = c.bounds[h].0;
            let here = prof[(point[h] - blo) as usize];
            let (best_i, best) =
                prof.iter()
                    .enumerate()
                    .fold((0, 0), |acc, (i, &k)| if k > acc.1 { (i, k) } else { acc });
            if best > here {
                point[h] = blo + best_i as u32;
                moved = true;
            }
        }
        if !moved {
            break;
        }
    }
    point
}
