//! Where the image sits inside a model's input tensor, and sampling model outputs back at
//! image pixels.
//!
//! A [`Frame`] records the resize: the image (`image_w × image_h`) is scaled into the
//! rectangle `content` of the `tensor_w × tensor_h` input (the whole tensor for stretch and
//! native size, a centred rectangle for letterbox). Coordinates are continuous with pixel
//! `(u, v)` covering `[u, u+1) × [v, v+1)`, so its centre is `(u + 0.5, v + 0.5)`. An
//! output map of any size `out_w × out_h` is assumed to cover the tensor the same way.

/// The resize from image to input tensor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    pub image_w: u32,
    pub image_h: u32,
    pub tensor_w: u32,
    pub tensor_h: u32,
    /// The image's rectangle in tensor pixels: x0, y0, width, height.
    pub content: [f32; 4],
}

impl Frame {
    /// A frame whose content fills the whole tensor.
    pub fn stretch(image_w: u32, image_h: u32, tensor_w: u32, tensor_h: u32) -> Frame {
        Frame {
            image_w,
            image_h,
            tensor_w,
            tensor_h,
            content: [0.0, 0.0, tensor_w as f32, tensor_h as f32],
        }
    }

    /// A frame keeping the aspect ratio, centred, with integer content size and offset.
    pub fn letterbox(image_w: u32, image_h: u32, tensor_w: u32, tensor_h: u32) -> Frame {
        let s = (tensor_w as f32 / image_w as f32).min(tensor_h as f32 / image_h as f32);
        let cw = ((image_w as f32 * s).round() as u32).clamp(1, tensor_w);
        let ch = ((image_h as f32 * s).round() as u32).clamp(1, tensor_h);
        Frame {
            image_w,
            image_h,
            tensor_w,
            tensor_h,
            content: [
                ((tensor_w - cw) / 2) as f32,
                ((tensor_h - ch) / 2) as f32,
                cw as f32,
                ch as f32,
            ],
        }
    }

    /// The content rectangle in whole tensor pixels: x0, y0, width, height.
    pub fn content_pixels(&self) -> [u32; 4] {
        self.content.map(|v| v.round().max(0.0) as u32)
    }

    /// Image coordinates of a tensor-pixel point (continuous, not clamped).
    pub fn tensor_to_image(&self, x: f32, y: f32) -> [f32; 2] {
        let [x0, y0, cw, ch] = self.content;
        [
            (x - x0) * self.image_w as f32 / cw,
            (y - y0) * self.image_h as f32 / ch,
        ]
    }

    /// For every image column (or row), the two output samples around its centre and the
    /// weight of the second: bilinear interpolation, separable per axis.
    pub fn taps(&self, out_w: usize, out_h: usize) -> (Vec<Tap>, Vec<Tap>) {
        let [x0, y0, cw, ch] = self.content;
        let cols = axis_taps(self.image_w, x0, cw, self.tensor_w, out_w);
        let rows = axis_taps(self.image_h, y0, ch, self.tensor_h, out_h);
        (cols, rows)
    }
}

/// Bilinear sampling positions along one axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tap {
    pub i0: usize,
    pub i1: usize,
    /// Weight of `i1`; `i0` gets `1 - w`.
    pub w: f32,
    /// The output sample nearest to the pixel centre.
    pub nearest: usize,
}

fn axis_taps(n_image: u32, start: f32, len: f32, n_tensor: u32, n_out: usize) -> Vec<Tap> {
    let last = n_out.saturating_sub(1);
    let to_out = n_out as f32 / n_tensor as f32;
    (0..n_image)
        .map(|u| {
            let t = start + (u as f32 + 0.5) * len / n_image as f32;
            // Output sample k has its centre at k + 0.5 in output pixels.
            let o = (t * to_out - 0.5).clamp(0.0, last as f32);
            let i0 = o.floor() as usize;
            let i1 = (i0 + 1).min(last);
            Tap {
                i0,
                i1,
                w: o - i0 as f32,
                nearest: (o.round() as usize).min(last),
            }
        })
        .collect()
}

/// Samples a row-major `out_h × out_w` map at every image pixel, bilinearly.
pub fn sample_bilinear(frame: &Frame, map: &[f32], out_w: usize, out_h: usize) -> Vec<f32> {
    let (cols, rows) = frame.taps(out_w, out_h);
    let mut out = Vec::with_capacity(cols.len() * rows.len());
    for r in &rows {
        let (a, b) = (&map[r.i0 * out_w..][..out_w], &map[r.i1 * out_w..][..out_w]);
        for c in &cols {
            let top = a[c.i0] + (a[c.i1] - a[c.i0]) * c.w;
            let bottom = b[c.i0] + (b[c.i1] - b[c.i0]) * c.w;
            out.push(top + (bottom - top) * r.w);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identity_frame_samples_exactly() {
        let f = Frame::stretch(3, 2, 3, 2);
        let map = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        assert_eq!(sample_bilinear(&f, &map, 3, 2), map.to_vec());
    }

    #[test]
    fn upsampling_interpolates_between_centres() {
        // A 2-wide output stretched over a 4-wide image: its sample centres fall at image
        // x = 1 and 3, so columns 0 and 3 clamp to the ends and 1 and 2 blend.
        let f = Frame::stretch(4, 1, 2, 1);
        let v = sample_bilinear(&f, &[0.0, 1.0], 2, 1);
        assert_eq!(v, vec![0.0, 0.25, 0.75, 1.0]);
    }

    #[test]
    fn letterbox_centres_the_content() {
        let f = Frame::letterbox(200, 100, 64, 64);
        assert_eq!(f.content, [0.0, 16.0, 64.0, 32.0]);
        assert_eq!(f.tensor_to_image(32.0, 16.0), [100.0, 0.0]);
        assert_eq!(f.tensor_to_image(64.0, 48.0), [200.0, 100.0]);
        // Rows of the image sample only the content band of a full-size output.
        let (_, rows) = f.taps(64, 64);
        assert!(rows.iter().all(|t| (16..48).contains(&t.nearest)));
    }
}
