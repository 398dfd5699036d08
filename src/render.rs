//! Pictures of label maps: the label PNG (for machines), an overlay on the camera image
//! (for people), and a small coloured preview for terminals (the REPL's `:show`).
//!
//! Label PNG encoding: 8-bit grey, value `k + 1` for the k-th label of the preference
//! (in the order of its `-> {…}` set), 0 for pixels no rule labels. Demonstration masks
//! use the same encoding, so a label map can be edited into a demonstration.

use image::{GrayImage, Luma, Rgb, RgbImage};

use crate::eval::{LabelMap, NO_LABEL};

/// Colour of the k-th label: the first (usually the "good" one) green, the second red,
/// then blue, yellow, magenta, cyan.
pub fn label_colour(k: usize) -> [u8; 3] {
    const PALETTE: [[u8; 3]; 6] = [
        [40, 200, 80],
        [230, 50, 40],
        [50, 110, 240],
        [240, 210, 40],
        [210, 60, 200],
        [40, 210, 220],
    ];
    PALETTE[k % PALETTE.len()]
}

pub fn label_png(map: &LabelMap) -> GrayImage {
    GrayImage::from_fn(map.width as u32, map.height as u32, |x, y| {
        let v = map.pixels[y as usize * map.width + x as usize];
        Luma([if v == NO_LABEL {
            0
        } else {
            v.saturating_add(1)
        }])
    })
}

/// The camera image with each pixel's label colour blended over it; pixels with no
/// label stay as they are.
pub fn overlay(image: &RgbImage, map: &LabelMap, alpha: f32) -> RgbImage {
    let mut out = image.clone();
    for (x, y, px) in out.enumerate_pixels_mut() {
        let i = y as usize * map.width + x as usize;
        let Some(&v) = map.pixels.get(i) else {
            continue;
        };
        if v == NO_LABEL {
            continue;
        }
        let c = label_colour(v as usize);
        let Rgb(p) = *px;
        *px =
            Rgb([0, 1, 2]
                .map(|k| (p[k] as f32 * (1.0 - alpha) + c[k] as f32 * alpha).round() as u8));
    }
    out
}

/// A `columns`-wide preview of the label map in 24-bit ANSI colour, two pixel rows per
/// character (upper half block).
pub fn terminal_preview(map: &LabelMap, columns: usize) -> String {
    terminal_preview_marked(map, columns, None)
}

/// Draws a marker on `image` around pixel (`x`, `y`): a white ring with a black rim, so it
/// shows on any label colour.
pub fn mark(image: &mut RgbImage, x: u32, y: u32) {
    let radius = (image.width().max(image.height()) as f32 / 60.0).max(4.0);
    let (cx, cy) = (x as f32, y as f32);
    let reach = (radius + 3.0).ceil() as i64;
    for dy in -reach..=reach {
        for dx in -reach..=reach {
            let (px, py) = (x as i64 + dx, y as i64 + dy);
            if px < 0 || py < 0 || px >= image.width() as i64 || py >= image.height() as i64 {
                continue;
            }
            let d = ((px as f32 - cx).powi(2) + (py as f32 - cy).powi(2)).sqrt();
            let colour = if (d - radius).abs() <= 1.0 {
                Some([255, 255, 255])
            } else if (d - radius).abs() <= 2.2 {
                Some([0, 0, 0])
            } else {
                None
            };
            if let Some(c) = colour {
                image.put_pixel(px as u32, py as u32, image::Rgb(c));
            }
        }
    }
}

/// [`terminal_preview`] with the cell holding pixel `mark` drawn white.
pub fn terminal_preview_marked(map: &LabelMap, columns: usize, mark: Option<(u32, u32)>) -> String {
    let columns = columns.clamp(8, 200).min(map.width.max(1));
    let step = map.width as f64 / columns as f64;
    let rows = ((map.height as f64 / step) / 2.0).ceil().max(1.0) as usize;
    let sample = |cx: usize, cy: usize| -> [u8; 3] {
        let x = ((cx as f64 + 0.5) * step) as usize;
        let y = ((cy as f64 + 0.5) * step) as usize;
        let v = map
            .pixels
            .get(
                y.min(map.height.saturating_sub(1)) * map.width
                    + x.min(map.width.saturating_sub(1)),
            )
            .copied()
            .unwrap_or(NO_LABEL);
        if v == NO_LABEL {
            [60, 60, 60]
        } else {
            label_colour(v as usize)
        }
    };
    let marked = mark.map(|(x, y)| {
        (
            ((x as f64 / step) as usize).min(columns - 1),
            (y as f64 / step) as usize,
        )
    });
    let cell = |c: usize, half_row: usize| -> [u8; 3] {
        if marked == Some((c, half_row)) {
            [255, 255, 255]
        } else {
            sample(c, half_row)
        }
    };
    let mut out = String::new();
    for r in 0..rows {
        for c in 0..columns {
            let top = cell(c, 2 * r);
            let bottom = cell(c, 2 * r + 1);
            out.push_str(&format!(
                "\x1b[38;2;{};{};{}m\x1b[48;2;{};{};{}m▀",
                top[0], top[1], top[2], bottom[0], bottom[1], bottom[2]
            ));
        }
        out.push_str("\x1b[0m\n");
    }
    out
}

/// Encodes an image as PNG bytes (for atomic writes).
pub fn png_bytes<P, C>(img: &image::ImageBuffer<P, C>) -> Result<Vec<u8>, image::ImageError>
where
    P: image::PixelWithColorType,
    [P::Subpixel]: image::EncodableLayout,
    C: std::ops::Deref<Target = [P::Subpixel]>,
{
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )?;
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn label_png_encodes_k_plus_one() {
        let map = LabelMap {
            width: 3,
            height: 1,
            labels: vec!["a".into(), "b".into()],
            pixels: vec![0, 1, NO_LABEL],
        };
        let png = label_png(&map);
        assert_eq!(png.as_raw(), &vec![1, 2, 0]);
        let img = RgbImage::from_pixel(3, 1, Rgb([0, 0, 0]));
        let o = overlay(&img, &map, 1.0);
        assert_eq!(o.get_pixel(0, 0).0, label_colour(0));
        assert_eq!(o.get_pixel(2, 0).0, [0, 0, 0]);
        assert!(terminal_preview(&map, 8).contains('▀'));
    }
}
