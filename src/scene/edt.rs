//! Exact Euclidean distance transform (Felzenszwalb & Huttenlocher, 2012).
//!
//! Takes a row-major grid of `rows × cols` cells, `true` for sites, and produces for every
//! cell the squared distance, in cells, to the nearest site (`f32::INFINITY` when there is
//! no site at all). Two separable passes of the 1-D lower-envelope-of-parabolas algorithm:
//! O(cells), no allocation inside the loops.

/// Scratch buffers reused across lines and calls.
#[derive(Default)]
pub struct Edt {
    f: Vec<f32>,
    d: Vec<f32>,
    v: Vec<usize>,
    z: Vec<f32>,
}

impl Edt {
    pub fn new() -> Edt {
        Edt::default()
    }

    /// Squared distances in cells² to the nearest `true` cell, written to `out`.
    pub fn squared(&mut self, sites: &[bool], rows: usize, cols: usize, out: &mut Vec<f32>) {
        out.clear();
        out.resize(rows * cols, f32::INFINITY);
        if rows == 0 || cols == 0 {
            return;
        }
        let n = rows.max(cols);
        self.f.resize(n, 0.0);
        self.d.resize(n, 0.0);
        self.v.resize(n, 0);
        self.z.resize(n + 1, 0.0);

        // Pass 1 along columns. For binary sites the 1-D transform is the distance to the
        // nearest site in the column: a downward and an upward running count, done a row
        // at a time for all columns so that memory is read in order (and vectorised);
        // `INFINITY + 1` stays infinite for columns without sites.
        let run = &mut self.d[..cols];
        run.fill(f32::INFINITY);
        for r in 0..rows {
            let (line, row) = (
                &sites[r * cols..(r + 1) * cols],
                &mut out[r * cols..(r + 1) * cols],
            );
            for ((g, &site), o) in run.iter_mut().zip(line).zip(row) {
                *g = if site { 0.0 } else { *g + 1.0 };
                *o = *g;
            }
        }
        run.fill(f32::INFINITY);
        for r in (0..rows).rev() {
            let (line, row) = (
                &sites[r * cols..(r + 1) * cols],
                &mut out[r * cols..(r + 1) * cols],
            );
            for ((g, &site), o) in run.iter_mut().zip(line).zip(row) {
                *g = if site { 0.0 } else { *g + 1.0 };
                let nearest = o.min(*g);
                *o = nearest * nearest;
            }
        }
        // Pass 2 along rows.
        for r in 0..rows {
            let row = &mut out[r * cols..(r + 1) * cols];
            if row.iter().all(|x| x.is_infinite()) {
                continue;
            }
            self.f[..cols].copy_from_slice(row);
            self.line(cols);
            row.copy_from_slice(&self.d[..cols]);
        }
    }

    /// 1-D transform of `self.f[..n]` into `self.d[..n]`; infinite samples carry no parabola.
    fn line(&mut self, n: usize) {
        let (f, d, v, z) = (&self.f, &mut self.d, &mut self.v, &mut self.z);
        let mut k: usize = 0;
        let mut started = false;
        for q in 0..n {
            if f[q].is_infinite() {
                continue;
            }
            if !started {
                v[0] = q;
                z[0] = f32::NEG_INFINITY;
                z[1] = f32::INFINITY;
                started = true;
                continue;
            }
            let fq = f[q] + (q * q) as f32;
            loop {
                let p = v[k];
                let s = (fq - (f[p] + (p * p) as f32)) / (2.0 * (q as f32 - p as f32));
                // z[0] is -inf, so this never pops the first parabola.
                if s <= z[k] {
                    k -= 1;
                    continue;
                }
                k += 1;
                v[k] = q;
                z[k] = s;
                z[k + 1] = f32::INFINITY;
                break;
            }
        }
        if !started {
            d[..n].fill(f32::INFINITY);
            return;
        }
        k = 0;
        for (q, dq) in d.iter_mut().enumerate().take(n) {
            while z[k + 1] < q as f32 {
                k += 1;
            }
            let p = v[k];
            let dx = q as f32 - p as f32;
            *dq = dx * dx + f[p];
        }
    }
}

/// Brute-force reference of [`Edt::squared`], O(cells × sites); for tests only.
pub fn squared_brute_force(sites: &[bool], rows: usize, cols: usize) -> Vec<f32> {
    let pts: Vec<(usize, usize)> = (0..rows * cols)
        .filter(|&i| sites[i])
        .map(|i| (i / cols, i % cols))
        .collect();
    (0..rows * cols)
        .map(|i| {
            let (r, c) = (i / cols, i % cols);
            pts.iter()
                .map(|&(pr, pc)| {
                    let dr = r as f32 - pr as f32;
                    let dc = c as f32 - pc as f32;
                    dr * dr + dc * dc
                })
                .fold(f32::INFINITY, f32::min)
        })
        .collect()
}
