//! Resizing an RGB image with a separable triangle filter, into `f32` samples.
//!
//! Takes an `RgbImage` and a target size; produces interleaved RGB values in `0..=255`,
//! row-major. The filter is bilinear when enlarging and widens to cover every source
//! pixel when shrinking (antialiased, like PIL's bilinear resize the usual model
//! pre-processing uses). It exists because the general `image::imageops::resize` is the
//! slowest step of perception; here the weights are computed once per axis and the two
//! passes are plain loops over contiguous rows.

use image::RgbImage;

/// For each destination index: the first source index and the normalised weights.
fn axis_weights(src: u32, dst: u32) -> Vec<(usize, Vec<f32>)> {
    let scale = src as f32 / dst as f32;
    let support = scale.max(1.0);
    (0..dst)
        .map(|i| {
            let centre = (i as f32 + 0.5) * scale;
            let lo = ((centre - support).floor().max(0.0)) as usize;
            let hi = ((centre + support).ceil() as usize).min(src as usize);
            let mut w: Vec<f32> = (lo..hi)
                .map(|j| (1.0 - ((j as f32 + 0.5 - centre) / support).abs()).max(0.0))
                .collect();
            let sum: f32 = w.iter().sum();
            if sum > 0.0 {
                w.iter_mut().for_each(|v| *v /= sum);
            } else {
                // Cannot happen for src, dst > 0 (the nearest pixel always has weight);
                // fall back to it rather than produce black.
                w = vec![1.0];
            }
            (lo.min(src as usize - 1), w)
        })
        .collect()
}

/// The image at `width × height`, interleaved RGB `f32` in `0..=255`.
pub fn resize_rgb(image: &RgbImage, width: u32, height: u32) -> Vec<f32> {
    let (iw, ih) = image.dimensions();
    let src = image.as_raw();
    if (iw, ih) == (width, height) {
        return src.iter().map(|&v| v as f32).collect();
    }
    let (w, h) = (width as usize, height as usize);
    let cols = axis_weights(iw, width);
    let rows = axis_weights(ih, height);
    // Horizontal pass: every source row to the new width.
    let mut tmp = vec![0.0f32; ih as usize * w * 3];
    for (y, out) in tmp.chunks_exact_mut(w * 3).enumerate() {
        let row = &src[y * iw as usize * 3..][..iw as usize * 3];
        for (x, (start, weights)) in cols.iter().enumerate() {
            let mut acc = [0.0f32; 3];
            for (k, wt) in weights.iter().enumerate() {
                let p = &row[(start + k) * 3..][..3];
                acc[0] += wt * p[0] as f32;
                acc[1] += wt * p[1] as f32;
                acc[2] += wt * p[2] as f32;
            }
            out[x * 3..][..3].copy_from_slice(&acc);
        }
    }
    // Vertical pass: weighted sums of whole rows.
    let mut out = vec![0.0f32; h * w * 3];
    for (dst, (start, weights)) in out.chunks_exact_mut(w * 3).zip(&rows) {
        for (k, wt) in weights.iter().enumerate() {
            let row = &tmp[(start + k) * w * 3..][..w * 3];
            for (d, s) in dst.iter_mut().zip(row) {
                *d += wt * s;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::Rgb;

    #[test]
    fn same_size_is_exact() {
        let img = RgbImage::from_fn(3, 2, |x, y| Rgb([x as u8, y as u8, 7]));
        let v = resize_rgb(&img, 3, 2);
        assert_eq!(v.len(), 18);
        assert_eq!(&v[..6], &[0.0, 0.0, 7.0, 1.0, 0.0, 7.0]);
    }

    #[test]
    fn constant_images_stay_constant() {
        let img = RgbImage::from_pixel(37, 23, Rgb([10, 200, 99]));
        for (w, h) in [(8, 8), (100, 51), (37, 5)] {
            let v = resize_rgb(&img, w, h);
            assert_eq!(v.len(), (w * h * 3) as usize);
            for px in v.chunks(3) {
                assert!((px[0] - 10.0).abs() < 1e-3 && (px[1] - 200.0).abs() < 1e-3);
                assert!((px[2] - 99.0).abs() < 1e-3);
            }
        }
    }

    #[test]
    fn halving_averages_pairs() {
        // Columns 0, 100, 200, 300 → two samples, each mostly its own pair's mean.
        let img = RgbImage::from_fn(4, 1, |x, _| Rgb([(x * 60) as u8, 0, 0]));
        let v = resize_rgb(&img, 2, 1);
        assert!(v[0] < v[3], "{v:?}");
        assert!(
            (v[0] - 45.0).abs() < 10.0 && (v[3] - 135.0).abs() < 10.0,
            "{v:?}"
        );
    }
}
