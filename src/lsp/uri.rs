//! `file:` URIs ↔ file-system paths.
//!
//! Editors name documents by URI; the loader resolves imports relative to a directory.
//! Only `file:` URIs have a path: any other scheme (`untitled:`) is a document without
//! one, checked in memory with imports resolved from the library directories only.
//! Paths are percent-decoded byte-wise, so non-UTF-8 and reserved characters survive.

use std::path::{Path, PathBuf};
use std::str::FromStr;

use lsp_types::Uri;

/// The path of a `file:` URI with an empty or `localhost` authority.
pub fn to_path(uri: &Uri) -> Option<PathBuf> {
    let rest = strip_scheme(uri.as_str())?;
    let rest = rest.strip_prefix("//")?;
    let slash = rest.find('/')?;
    let (authority, path) = rest.split_at(slash);
    if !(authority.is_empty() || authority.eq_ignore_ascii_case("localhost")) {
        return None;
    }
    // A query or fragment is not part of the path.
    let path = path.split(['?', '#']).next().unwrap_or(path);
    let bytes = percent_decode(path)?;
    bytes_to_path(bytes)
}

/// The `file:` URI of an absolute path.
pub fn from_path(path: &Path) -> Option<Uri> {
    if !path.is_absolute() {
        return None;
    }
    let mut out = String::from("file://");
    let text = path_to_uri_path(path)?;
    for &b in &text {
        if b.is_ascii_alphanumeric() || b"/-._~:".contains(&b) {
            out.push(char::from(b));
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    Uri::from_str(&out).ok()
}

fn strip_scheme(uri: &str) -> Option<&str> {
    let (scheme, rest) = uri.split_once(':')?;
    scheme.eq_ignore_ascii_case("file").then_some(rest)
}

fn percent_decode(text: &str) -> Option<Vec<u8>> {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = text.get(i + 1..i + 3)?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    Some(out)
}

#[cfg(unix)]
fn bytes_to_path(bytes: Vec<u8>) -> Option<PathBuf> {
    use std::os::unix::ffi::OsStringExt;
    Some(PathBuf::from(std::ffi::OsString::from_vec(bytes)))
}

#[cfg(not(unix))]
fn bytes_to_path(bytes: Vec<u8>) -> Option<PathBuf> {
    let text = String::from_utf8(bytes).ok()?;
    // `/C:/dir/file.syn` names `C:/dir/file.syn` on Windows.
    let text = match text.as_bytes() {
        [b'/', _, b':', ..] => text[1..].to_string(),
        _ => text,
    };
    Some(PathBuf::from(text))
}

#[cfg(unix)]
fn path_to_uri_path(path: &Path) -> Option<Vec<u8>> {
    use std::os::unix::ffi::OsStrExt;
    Some(path.as_os_str().as_bytes().to_vec())
}

#[cfg(not(unix))]
fn path_to_uri_path(path: &Path) -> Option<Vec<u8>> {
    let text = path.to_str()?.replace('\\', "/");
    Some(format!("/{text}").into_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_uris_decode_to_paths() {
        let uri = Uri::from_str("file:///tmp/a%20b/caf%C3%A9.syn").unwrap();
        assert_eq!(to_path(&uri), Some(PathBuf::from("/tmp/a b/café.syn")));
        let localhost = Uri::from_str("file://localhost/x.syn").unwrap();
        assert_eq!(to_path(&localhost), Some(PathBuf::from("/x.syn")));
        let untitled = Uri::from_str("untitled:Untitled-1").unwrap();
        assert_eq!(to_path(&untitled), None);
    }

    #[cfg(unix)]
    #[test]
    fn paths_round_trip_through_uris() {
        let path = Path::new("/tmp/synapse tests/#1/été?.syn");
        let uri = from_path(path).unwrap();
        assert!(uri
            .as_str()
            .starts_with("file:///tmp/synapse%20tests/%231/"));
        assert_eq!(to_path(&uri).as_deref(), Some(path));
        assert_eq!(from_path(Path::new("relative.syn")), None);
    }
}
