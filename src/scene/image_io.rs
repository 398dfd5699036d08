//! Decoding images under the scene's limits.
//!
//! Takes an image file's bytes and, for a map of a scene, the size it must have; produces
//! the decoded image. The size in the file's header is checked first — against
//! [`MAX_PIXELS`] and against the expected size — so that a small file claiming a huge
//! image (a 514 KB PNG of 23000×23000 zeros) is refused before its pixels are allocated,
//! and the decoder is then held to the header's size. The image crate's default
//! allocation limit (512 MiB for the decoded pixels) also stays in force.
//!
//! Decoding can be cancelled: the decoder reads its input through [`Polled`], which hands
//! it out in pieces and fails once stopping was asked for, so a PNG (decoded as it is read)
//! stops within one piece. A JPEG is read whole first and then decoded in one call.

use std::fmt;
use std::io::{self, BufRead, Cursor, Read, Seek, SeekFrom};
use std::path::Path;

use image::{DynamicImage, ImageError, ImageReader, Limits};

use super::parts::check_pixel_count;
use super::{SceneError, MAX_PIXELS};
use crate::cancel::Cancel;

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
    /// Stopping was asked for while it was decoded.
    Interrupted,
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
            ImageRefusal::Interrupted => f.write_str("decoding it was interrupted"),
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
            ImageRefusal::Interrupted => SceneError::Interrupted {
                path: path.to_path_buf(),
            },
            other => SceneError::invalid(path, other.to_string()),
        }
    }
}

fn reader<'a>(
    bytes: &'a [u8],
    cancel: &'a Cancel,
) -> Result<ImageReader<Polled<'a>>, ImageRefusal> {
    ImageReader::new(Polled {
        bytes: Cursor::new(bytes),
        cancel,
    })
    .with_guessed_format()
    .map_err(|e| ImageRefusal::Unreadable(e.to_string()))
}

/// The most bytes the decoder gets at a time: a poll of the cancel per 64 KiB of file.
const PIECE: usize = 64 * 1024;

/// A file's bytes as the decoder reads them, in pieces of at most [`PIECE`]; once `cancel`
/// is requested every read fails with [`crate::cancel::Cancelled`] inside the I/O error.
struct Polled<'a> {
    bytes: Cursor<&'a [u8]>,
    cancel: &'a Cancel,
}

impl Polled<'_> {
    fn poll(&self) -> io::Result<()> {
        self.cancel.check().map_err(io::Error::other)
    }
}

impl Read for Polled<'_> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        self.poll()?;
        let n = buf.len().min(PIECE);
        self.bytes.read(&mut buf[..n])
    }
}

impl BufRead for Polled<'_> {
    fn fill_buf(&mut self) -> io::Result<&[u8]> {
        self.poll()?;
        let available = self.bytes.fill_buf()?;
        Ok(&available[..available.len().min(PIECE)])
    }

    fn consume(&mut self, amount: usize) {
        self.bytes.consume(amount);
    }
}

impl Seek for Polled<'_> {
    fn seek(&mut self, to: SeekFrom) -> io::Result<u64> {
        self.bytes.seek(to)
    }
}

/// The width and height the file's header declares; nothing else is decoded.
pub fn header_dimensions(bytes: &[u8]) -> Result<(u32, u32), ImageRefusal> {
    reader(bytes, &Cancel::never())?
        .into_dimensions()
        .map_err(|e| ImageRefusal::Unreadable(e.to_string()))
}

/// Decodes the image when its header's size is within [`MAX_PIXELS`] and, when
/// `expected` is given, exactly that size.
pub fn decode_checked(
    bytes: &[u8],
    expected: Option<(u32, u32)>,
) -> Result<DynamicImage, ImageRefusal> {
    decode_checked_cancellable(bytes, expected, &Cancel::never())
}

/// [`decode_checked`] that stops with [`ImageRefusal::Interrupted`] once `cancel` is
/// requested (see the module docs for how soon).
pub fn decode_checked_cancellable(
    bytes: &[u8],
    expected: Option<(u32, u32)>,
    cancel: &Cancel,
) -> Result<DynamicImage, ImageRefusal> {
    let decoded = decode_polled(bytes, expected, cancel);
    // Whatever error a stopped read turned into on its way through the decoder.
    if cancel.is_requested() {
        return Err(ImageRefusal::Interrupted);
    }
    decoded
}

fn decode_polled(
    bytes: &[u8],
    expected: Option<(u32, u32)>,
    cancel: &Cancel,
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
    let mut reader = reader(bytes, cancel)?;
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

    #[test]
    fn a_requested_cancel_stops_decoding() {
        let bytes = png(300, 200);
        let cancel = Cancel::new();
        assert!(decode_checked_cancellable(&bytes, None, &cancel).is_ok());
        cancel.request();
        assert_eq!(
            decode_checked_cancellable(&bytes, None, &cancel),
            Err(ImageRefusal::Interrupted)
        );
    }
}
