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

use super::grid::{Compiled, Kind, Tri};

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
    let mut soft = vec![0i128; len + 1];
    let mut hard = vec![0i64; len + 1];
    let mut lo = point.to_vec();
    let mut hi = point.to_vec();
    let mut cuts: Vec<u32> = Vec::new();
    for &ci in &c.by_hole[h] {
        let con = c.cons[ci as usize];
        lo[h] = blo;
        hi[h] = bhi;
        let whole = c.eval3(con.root, &lo, &hi);
        let mut add = |from: u32, to_excl: u32| {
            let (a, b) = ((from - blo) as usize, (to_excl - blo) as usize);
            if con.hard {
                hard[a] += 1;
                hard[b] -= 1;
            } else {
                soft[a] += i128::from(con.weight);
                soft[b] -= i128::from(con.weight);
            }
        };
        match whole {
            Tri::False => {}
            Tri::True => add(blo, bhi + 1),
            Tri::Unknown => {
                // The constraint changes truth only where one of its atoms on `h` does:
                // cut the range there and evaluate one cell per segment.
                cuts.clear();
                cuts.push(blo);
                collect_cuts(c, con.root, h as u32, blo, bhi, &mut cuts);
                cuts.sort_unstable();
                cuts.dedup();
                for (j, &s) in cuts.iter().enumerate() {
                    let end = cuts.get(j + 1).copied().unwrap_or(bhi + 1);
                    lo[h] = s;
                    hi[h] = s;
                    if c.eval3(con.root, &lo, &hi) == Tri::True {
                        add(s, end);
                    }
                }
            }
        }
    }
    let (mut s, mut k) = (0i128, 0i64);
    (0..len)
        .map(|i| {
            s += soft[i];
            k += hard[i];
            // Both running sums count satisfied constraints, so they are never negative.
            key(k.max(0) as u64, s.clamp(0, i128::from(u64::MAX)) as u64)
        })
        .collect()
}

/// Pushes the cells in `(blo, bhi]` where an atom of hole `h` under `n` changes truth.
fn collect_cuts(c: &Compiled, n: u32, h: u32, blo: u32, bhi: u32, cuts: &mut Vec<u32>) {
    let node = c.nodes[n as usize];
    let mut cut = |t: u32| {
        if t > blo && t <= bhi {
            cuts.push(t);
        }
    };
    match node.kind {
        Kind::Below | Kind::AtLeast if node.a == h => cut(node.b),
        Kind::Is | Kind::IsNot if node.a == h => {
            cut(node.b);
            cut(node.b + 1);
        }
        Kind::And | Kind::Or => {
            for &k in &c.kids[node.a as usize..(node.a + node.b) as usize] {
                collect_cuts(c, k, h, blo, bhi, cuts);
            }
        }
        _ => {}
    }
}

/// Coordinate ascent from `point`: each hole in turn moves to the best cell of its profile
/// (staying put on ties, else the lowest best cell), until a full round changes nothing or
/// `rounds` rounds are done. Returns the final point.
pub fn ascend(c: &Compiled, mut point: Vec<u32>, rounds: usize) -> Vec<u32> {
    for _ in 0..rounds {
        let mut moved = false;
        for h in 0..c.holes() {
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
