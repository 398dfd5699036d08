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
    v: Vec<usize>,
    z: Vec<f32>,
    /// The envelope segment of the last query.
    k: usize,
}

impl Edt {
    pub fn new() -> Edt {
        Edt::default()
    }

    /// Squared distances in cells² to the nearest `true` cell, written to `out`.
    pub fn squared(&mut self, sites: &[bool], rows: usize, cols: usize, out: &mut Vec<f32>) {
        if !self.columns(sites, rows, cols, out) {
            return;
        }
        for r in 0..rows {
            let row = &mut out[r * cols..(r + 1) * cols];
            self.f[..cols].copy_from_slice(row);
            if self.envelope(cols) {
                for (q, d) in row.iter_mut().enumerate() {
                    *d = self.at(q);
                }
            }
        }
    }

    /// Like [`Edt::squared`], but exact only at the `wanted` cells: the other cells of
    /// `out` hold intermediate values. Distance fields read only the cells some pixel
    /// lands in, a tenth of a typical grid, and skip evaluating the rest.
    pub fn squared_at(
        &mut self,
        sites: &[bool],
        rows: usize,
        cols: usize,
        wanted: &RowCells,
        out: &mut Vec<f32>,
    ) {
        if !self.columns(sites, rows, cols, out) {
            return;
        }
        for r in 0..rows.min(wanted.rows()) {
            let queries = wanted.row(r);
            if queries.is_empty() {
                continue;
            }
            let row = &mut out[r * cols..(r + 1) * cols];
            self.f[..cols].copy_from_slice(row);
            if self.envelope(cols) {
                for &q in queries {
                    row[q as usize] = self.at(q as usize);
                }
            }
        }
    }

    /// Sizes the buffers and runs pass 1, leaving squared column distances in `out`;
    /// `false` when the grid is empty (and so is `out`).
    fn columns(&mut self, sites: &[bool], rows: usize, cols: usize, out: &mut Vec<f32>) -> bool {
        out.clear();
        if rows == 0 || cols == 0 {
            return false;
        }
        let n = rows.max(cols);
        self.f.resize(n, 0.0);
        self.v.resize(n, 0);
        self.z.resize(n + 1, 0.0);
        self.k = 0;

        // Pass 1 along columns. For binary sites the 1-D transform is the distance to the
        // nearest site in the column: a downward and an upward running count, done a row
        // at a time for all columns so that memory is read in order (and vectorised);
        // `INFINITY + 1` stays infinite for columns without sites.
        let run = &mut self.f[..cols];
        run.fill(f32::INFINITY);
        out.reserve(rows * cols);
        for line in sites.chunks_exact(cols).take(rows) {
            for (g, &site) in run.iter_mut().zip(line) {
                *g = if site { 0.0 } else { *g + 1.0 };
            }
            out.extend_from_slice(run);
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
        true
    }

    /// Pass 2 on one line: the lower envelope of the parabolas of `self.f[..n]` (infinite
    /// samples carry none); `false` when there is none, and the line stays infinite.
    fn envelope(&mut self, n: usize) -> bool {
        let (f, v, z) = (&self.f, &mut self.v, &mut self.z);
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
        self.k = 0;
        started
    }

    /// The envelope at `q`; queries must come in increasing order after each envelope.
    #[inline]
    fn at(&mut self, q: usize) -> f32 {
        while self.z[self.k + 1] < q as f32 {
            self.k += 1;
        }
        let p = self.v[self.k];
        let dx = q as f32 - p as f32;
        dx * dx + self.f[p]
    }
}

/// Some cells of a grid, by row: row `r`'s columns, in increasing order.
#[derive(Debug, Clone, Default)]
pub struct RowCells {
    start: Vec<u32>,
    cols: Vec<u32>,
}

impl RowCells {
    /// The `true` cells of a row-major `rows × cols` mask.
    pub fn from_mask(mask: &[bool], rows: usize, cols: usize) -> RowCells {
        let mut out = RowCells {
            start: Vec::with_capacity(rows + 1),
            cols: Vec::new(),
        };
        out.start.push(0);
        for r in 0..rows {
            let line = &mask[r * cols..(r + 1) * cols];
            out.cols
                .extend((0..cols as u32).filter(|&c| line[c as usize]));
            out.start.push(out.cols.len() as u32);
        }
        out
    }

    pub fn rows(&self) -> usize {
        self.start.len().saturating_sub(1)
    }

    /// Row `r`'s columns.
    pub fn row(&self, r: usize) -> &[u32] {
        &self.cols[self.start[r] as usize..self.start[r + 1] as usize]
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
