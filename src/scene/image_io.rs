//! Decoding images under the scene's limits.
//!
//! Takes an image file's bytes and, for a map of a scene, the size it must have; produces
//! the decoded image. The size in the file's header is checked first — against
//! [`MAX_PIXELS`] and against the expected size — so that a small file claiming a huge
//! image (a 514 KB PNG of 23000×23000 zeros) is refused before its pixels are allocated,
//! and the decoder is then held to the header's size. The image crate's default
//! allocation limit (512 MiB for the decoded pixels) also stays in force.

use std::fmt;
use std::io::Cursor;
use std::path::Path;

use image::{DynamicImage, ImageError, ImageReader, Limits};

use super::parts::check_pixel_count;
use super::{SceneError, MAX_PIXELS};

/// Why an image was not decoded.
#[derive(Debug, Clone, PartialEq)]
pub enum ImageRefusal {
    /// Not a PNG or JPEG the decoder can read (the decoder's message).
    Unreadable(String),
    /// The header claims more than [`MAX_PIXELS`] pixels.
    TooLarge { width: u32, height: u32 },
    /// The header's size is not the one required.
    WrongSize {
        found: (u32, u32),
        expected: (u32, u32),
    },
}

impl fmt::Display for ImageRefusal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ImageRefusal::Unreadable(message) => {
                write!(f, "not a readable PNG or JPEG image: {message}")
            }
            ImageRefusal::TooLarge { width, height } => write!(
                f,
                "its header declares {width}×{height} = {} pixels; images of more than \
                 {MAX_PIXELS} (256 megapixels) are not supported, so it was not decoded",
                *width as u64 * *height as u64
            ),
            ImageRefusal::WrongSize { found, expected } => write!(
                f,
                "its header declares {}×{} pixels but the scene's image is {}×{}",
                found.0, found.1, expected.0, expected.1
            ),
        }
    }
}

impl ImageRefusal {
    /// The scene error for the file at `path`.
    pub fn into_scene_error(self, path: &Path) -> SceneError {
        match self {
            ImageRefusal::WrongSize { found, expected } => SceneError::SizeMismatch {
                path: path.to_path_buf(),
                expected,
                found,
            },
            other => SceneError::invalid(path, other.to_string()),
        }
    }
}

fn reader(bytes: &[u8]) -> Result<ImageReader<Cursor<&[u8]>>, ImageRefusal> {
    ImageReader::new(Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| ImageRefusal::Unreadable(e.to_string()))
}

/// The width and height the file's header declares; nothing else is decoded.
pub fn header_dimensions(bytes: &[u8]) -> Result<(u32, u32), ImageRefusal> {
    reader(bytes)?
        .into_dimensions()
        .map_err(|e| ImageRefusal::Unreadable(e.to_string()))
}

/// Decodes the image when its header's size is within [`MAX_PIXELS`] and, when
/// `expected` is given, exactly that size.
pub fn decode_checked(
    bytes: &[u8],
    expected: Option<(u32, u32)>,
) -> Result<DynamicImage, ImageRefusal> {
    let (width, height) = header_dimensions(bytes)?;
    if check_pixel_count(width, height).is_err() {
        return Err(ImageRefusal::TooLarge { width, height });
    }
    if let Some(expected) = expected {
        if (width, height) != expected {
            return Err(ImageRefusal::WrongSize {
                found: (width, height),
                expected,
            });
        }
    }
    let mut reader = reader(bytes)?;
    let mut limits = Limits::default();
    limits.max_image_width = Some(width);
    limits.max_image_height = Some(height);
    reader.limits(limits);
    reader.decode().map_err(|e| match e {
        ImageError::Limits(_) => ImageRefusal::Unreadable(format!(
            "its {width}×{height} pixels would take more than 512 MiB to decode \
             (the decoder's limit: about 178 megapixels of 8-bit RGB)"
        )),
        other => ImageRefusal::Unreadable(other.to_string()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn png(w: u32, h: u32) -> Vec<u8> {
        let mut out = Vec::new();
        image::GrayImage::new(w, h)
            .write_to(&mut Cursor::new(&mut out), image::ImageFormat::Png)
            .unwrap();
        out
    }

    #[test]
    fn the_header_is_checked_before_decoding() {
        let bytes = png(6, 4);
        assert_eq!(header_dimensions(&bytes), Ok((6, 4)));
        assert!(decode_checked(&bytes, Some((6, 4))).is_ok());
        assert_eq!(
            decode_checked(&bytes, Some((4, 6))),
            Err(ImageRefusal::WrongSize {
                found: (6, 4),
                expected: (4, 6)
            })
        );
        assert!(matches!(
            decode_checked(b"not an image", None),
            Err(ImageRefusal::Unreadable(_))
        ));
    }
}
