//! A small reader for NumPy `.npy` files holding a 2-D float array (depth maps).
//!
//! Takes the file's bytes; produces `(rows, cols, values as f32)` in row-major order.
//! Accepts format versions 1.0–3.0, dtypes `<f4`, `<f8` (and big-endian `>f4`/`>f8`),
//! C or Fortran order. Anything else is an error message, never a panic.

/// A decoded 2-D array.
#[derive(Debug, Clone, PartialEq)]
pub struct NpyArray {
    pub rows: usize,
    pub cols: usize,
    pub data: Vec<f32>,
}

const MAGIC: &[u8] = b"\x93NUMPY";

pub fn parse_npy(bytes: &[u8]) -> Result<NpyArray, String> {
    if bytes.len() < 10 || &bytes[..6] != MAGIC {
        return Err("not a .npy file (bad magic bytes)".into());
    }
    let major = bytes[6];
    let (header_len, header_start) = match major {
        1 => (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10usize),
        2 | 3 => {
            if bytes.len() < 12 {
                return Err("truncated .npy header".into());
            }
            let n = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]);
            (n as usize, 12)
        }
        v => return Err(format!("unsupported .npy format version {v}")),
    };
    let header_end = header_start
        .checked_add(header_len)
        .filter(|&e| e <= bytes.len())
        .ok_or("truncated .npy header")?;
    let header = std::str::from_utf8(&bytes[header_start..header_end])
        .map_err(|_| "the .npy header is not text")?;
    let descr = dict_value(header, "descr").ok_or("the .npy header has no `descr`")?;
    let fortran = match dict_value(header, "fortran_order") {
        Some(v) if v.starts_with("True") => true,
        Some(v) if v.starts_with("False") => false,
        _ => return Err("the .npy header has no valid `fortran_order`".into()),
    };
    let shape = parse_shape(header)?;
    let (rows, cols) = match shape.as_slice() {
        [r, c] => (*r, *c),
        [r, c, 1] => (*r, *c),
        other => return Err(format!("expected a 2-D array, found shape {other:?}")),
    };
    let (width, big_endian) = match descr {
        "<f4" | "=f4" | "|f4" => (4, false),
        ">f4" => (4, true),
        "<f8" | "=f8" | "|f8" => (8, false),
        ">f8" => (8, true),
        other => {
            return Err(format!(
                "unsupported dtype `{other}` (expected float32 or float64)"
            ))
        }
    };
    let count = rows.checked_mul(cols).ok_or("array too large")?;
    let body = &bytes[header_end..];
    let needed = count.checked_mul(width).ok_or("array too large")?;
    if body.len() < needed {
        return Err(format!(
            "truncated data: {rows}×{cols} values need {needed} bytes, the file has {}",
            body.len()
        ));
    }
    let mut data = Vec::with_capacity(count);
    for chunk in body[..needed].chunks_exact(width) {
        let v = if width == 4 {
            let b = [chunk[0], chunk[1], chunk[2], chunk[3]];
            if big_endian {
                f32::from_be_bytes(b)
            } else {
                f32::from_le_bytes(b)
            }
        } else {
            let mut b = [0u8; 8];
            b.copy_from_slice(chunk);
            (if big_endian {
                f64::from_be_bytes(b)
            } else {
                f64::from_le_bytes(b)
            }) as f32
        };
        data.push(v);
    }
    if fortran {
        let mut c_order = vec![0.0; count];
        for c in 0..cols {
            for r in 0..rows {
                c_order[r * cols + c] = data[c * rows + r];
            }
        }
        data = c_order;
    }
    Ok(NpyArray { rows, cols, data })
}

/// Writes a little-endian float32 C-order `.npy` (version 1.0).
pub fn write_npy(rows: usize, cols: usize, data: &[f32]) -> Vec<u8> {
    let mut header =
        format!("{{'descr': '<f4', 'fortran_order': False, 'shape': ({rows}, {cols}), }}");
    // Pad so that the data starts on a 64-byte boundary, ending the header with '\n'.
    let unpadded = MAGIC.len() + 4 + header.len() + 1;
    header.push_str(&" ".repeat((64 - unpadded % 64) % 64));
    header.push('\n');
    let mut out = Vec::with_capacity(MAGIC.len() + 4 + header.len() + data.len() * 4);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&[1, 0]);
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    for v in data {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out
}

/// The value after `'key':` in the header dict: a quoted string without its quotes, a
/// parenthesised tuple with its parentheses, or a bare word.
fn dict_value<'a>(header: &'a str, key: &str) -> Option<&'a str> {
    let pat1 = format!("'{key}'");
    let pat2 = format!("\"{key}\"");
    let at = header.find(&pat1).or_else(|| header.find(&pat2))?;
    let rest = &header[at + pat1.len()..];
    let rest = rest.trim_start().strip_prefix(':')?.trim_start();
    let first = rest.chars().next()?;
    match first {
        '\'' | '"' => {
            let body = &rest[1..];
            body.find(first).map(|end| &body[..end])
        }
        '(' => rest.find(')').map(|end| &rest[..=end]),
        _ => {
            let end = rest.find([',', '}']).unwrap_or(rest.len());
            Some(rest[..end].trim())
        }
    }
}

fn parse_shape(header: &str) -> Result<Vec<usize>, String> {
    let rest = dict_value(header, "shape").ok_or("the .npy header has no `shape`")?;
    let inner = rest
        .strip_prefix('(')
        .and_then(|r| r.split(')').next())
        .ok_or("the .npy `shape` is not a tuple")?;
    inner
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| {
            s.trim_end_matches('L')
                .parse::<usize>()
                .map_err(|_| format!("bad dimension `{s}` in the .npy shape"))
        })
        .collect()
}
