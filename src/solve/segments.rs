//! The truth of one constraint along one hole's cells, the other holes held in a box.
//!
//! Takes a compiled constraint, a hole `h`, a range of `h`'s cells and ranges for the other
//! holes, and produces consecutive segments covering the range, each with the constraint's
//! three-valued truth on it. A constraint changes truth only at its own thresholds on `h`,
//! so the segments are few. Conjunctions and disjunctions of `<`/`>=`-type atoms (nearly
//! everything partial evaluation produces) are handled in one pass over their atoms; other
//! shapes cut the range at their thresholds and evaluate each piece. Profiles and probing
//! are both built on this.

use super::grid::{join, Compiled, Constraint, Kind, Shape, Tri};

pub struct Segmenter {
    /// The box for the other holes; the entries for the scanned hole are overwritten.
    pub lo: Vec<u32>,
    pub hi: Vec<u32>,
    cuts: Vec<u32>,
}

impl Segmenter {
    pub fn new(lo: &[u32], hi: &[u32]) -> Segmenter {
        Segmenter {
            lo: lo.to_vec(),
            hi: hi.to_vec(),
            cuts: Vec::new(),
        }
    }

    /// Calls `emit(from, to_exclusive, truth)` for consecutive segments covering
    /// `blo..=bhi` of hole `h`.
    pub fn scan(
        &mut self,
        c: &Compiled,
        con: &Constraint,
        h: usize,
        (blo, bhi): (u32, u32),
        emit: &mut impl FnMut(u32, u32, Tri),
    ) {
        let flat = match con.shape {
            Shape::All { start, len } => Some((start, len, true)),
            Shape::Any { start, len } => Some((start, len, false)),
            Shape::Tree => None,
        };
        if let Some((start, len, conj)) = flat {
            if self.scan_flat(c, start, len, conj, h, (blo, bhi), emit) {
                return;
            }
        }
        self.lo[h] = blo;
        self.hi[h] = bhi;
        let whole = c.eval3(con.root, &self.lo, &self.hi);
        if whole != Tri::Unknown {
            emit(blo, bhi + 1, whole);
            return;
        }
        self.cuts.clear();
        self.cuts.push(blo);
        collect_cuts(c, con.root, h as u32, blo, bhi, &mut self.cuts);
        self.cuts.sort_unstable();
        self.cuts.dedup();
        for j in 0..self.cuts.len() {
            let s = self.cuts[j];
            let end = self.cuts.get(j + 1).copied().unwrap_or(bhi + 1);
            self.lo[h] = s;
            self.hi[h] = s;
            emit(s, end, c.eval3(con.root, &self.lo, &self.hi));
        }
    }

    /// The one-pass case; returns false (having emitted nothing) when an `==`/`!=` atom on
    /// `h` needs the general path.
    #[allow(clippy::too_many_arguments)]
    fn scan_flat(
        &self,
        c: &Compiled,
        start: u32,
        len: u32,
        conj: bool,
        h: usize,
        (blo, bhi): (u32, u32),
        emit: &mut impl FnMut(u32, u32, Tri),
    ) -> bool {
        let stop = if conj { Tri::False } else { Tri::True };
        let go = if conj { Tri::True } else { Tri::False };
        let mut others = go;
        // On `h`: the atoms `cell < t` and `cell >= t`.
        let (mut below_min, mut below_max) = (u32::MAX, 0u32);
        let (mut atleast_min, mut atleast_max) = (u32::MAX, 0u32);
        for node in &c.nodes[start as usize..(start + len) as usize] {
            if node.a as usize == h && node.kind.is_atom() {
                match node.kind {
                    Kind::Below => {
                        below_min = below_min.min(node.b);
                        below_max = below_max.max(node.b);
                    }
                    Kind::AtLeast => {
                        atleast_min = atleast_min.min(node.b);
                        atleast_max = atleast_max.max(node.b);
                    }
                    _ => return false,
                }
            } else {
                let a = node.a as usize;
                others = join(
                    others,
                    super::grid::atom3(node, self.lo[a], self.hi[a]),
                    stop,
                );
            }
        }
        let end = bhi + 1;
        let clamp = |t: u32| t.clamp(blo, end);
        let mut put = |from: u32, to: u32, t: Tri| {
            if from < to {
                emit(from, to, t);
            }
        };
        if others == stop {
            put(blo, end, stop);
        } else if conj {
            // True exactly on [max AtLeast, min Below), elsewhere false.
            let from = clamp(atleast_max.max(blo));
            let to = clamp(below_min).max(from);
            put(blo, from, Tri::False);
            put(from, to, others);
            put(to, end, Tri::False);
        } else {
            // True below max Below and from min AtLeast on; elsewhere as the other atoms.
            let p = if below_max == 0 {
                blo
            } else {
                clamp(below_max)
            };
            let q = clamp(atleast_min).max(p);
            put(blo, p, Tri::True);
            put(p, q, others);
            put(q, end, Tri::True);
        }
        true
    }
}

/// Pushes the cells in `(blo, bhi]` where an atom of hole `h` under `n` changes truth.
pub fn collect_cuts(c: &Compiled, n: u32, h: u32, blo: u32, bhi: u32, cuts: &mut Vec<u32>) {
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
