//! File helpers shared by every command that writes: writes are atomic, so an
//! interrupted command never leaves a half-written program, scene or image behind.

use std::io::Write;
use std::path::Path;

/// Writes `bytes` to `path` by writing a temporary file in the same directory and
/// renaming it over the target.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let mut builder = tempfile::Builder::new();
    builder.prefix(".synapse-").suffix(".tmp");
    // A temporary file is private (0600); the result should not be. A new file gets the
    // mode `std::fs::write` would give it (0666 less the umask), a replaced one keeps its own.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    let mut tmp = builder.tempfile_in(&dir)?;
    if let Ok(existing) = std::fs::metadata(path) {
        tmp.as_file().set_permissions(existing.permissions())?;
    }
    tmp.write_all(bytes)?;
    tmp.as_file().sync_all()?;
    tmp.persist(path).map_err(|e| e.error)?;
    Ok(())
}

/// Reads a text file, telling apart "cannot read" (an I/O problem) from "not UTF-8"
/// (a problem with the file's content).
pub enum ReadText {
    Text(String),
    NotUtf8 { valid_up_to: usize },
}

pub fn read_text(path: &Path) -> std::io::Result<ReadText> {
    let bytes = std::fs::read(path)?;
    Ok(match String::from_utf8(bytes) {
        Ok(s) => ReadText::Text(s),
        Err(e) => ReadText::NotUtf8 {
            valid_up_to: e.utf8_error().valid_up_to(),
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(unix)]
    #[test]
    fn atomic_writes_give_new_files_the_usual_mode_and_keep_an_existing_one() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
        let plain = dir.path().join("plain.txt");
        std::fs::write(&plain, "x").unwrap();
        let atomic = dir.path().join("atomic.txt");
        write_atomic(&atomic, b"x").unwrap();
        assert_eq!(
            mode(&atomic),
            mode(&plain),
            "as std::fs::write would create it"
        );
        std::fs::set_permissions(&atomic, std::fs::Permissions::from_mode(0o640)).unwrap();
        write_atomic(&atomic, b"y").unwrap();
        assert_eq!(mode(&atomic), 0o640);
        assert_eq!(std::fs::read(&atomic).unwrap(), b"y");
    }

    #[test]
    fn atomic_write_replaces_content() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.syn");
        write_atomic(&path, b"one").unwrap();
        write_atomic(&path, b"two").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "two");
        // No temporary file is left behind.
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}

/// `to` as a path relative to the directory `from` (`../demos/clicks.toml`), so that a file
/// written in `from` can name `to` in a way that survives moving both together. When they
/// share nothing but the file system's root the absolute path reads better; when either
/// cannot be resolved, `to` is returned as given.
pub fn relative_to(from: &Path, to: &Path) -> std::path::PathBuf {
    let resolve = |p: &Path| {
        let p = if p.as_os_str().is_empty() {
            Path::new(".")
        } else {
            p
        };
        p.canonicalize().ok()
    };
    let (Some(base), Some(target)) = (resolve(from), resolve(to)) else {
        return to.to_path_buf();
    };
    let (a, b): (Vec<_>, Vec<_>) = (base.components().collect(), target.components().collect());
    let common = a.iter().zip(&b).take_while(|(x, y)| x == y).count();
    if common == 0 {
        return to.to_path_buf();
    }
    if common == 1 && a.len() > 1 {
        return target;
    }
    let mut out = std::path::PathBuf::new();
    for _ in common..a.len() {
        out.push("..");
    }
    for c in &b[common..] {
        out.push(c.as_os_str());
    }
    out
}

#[cfg(test)]
mod relative_tests {
    use super::relative_to;
    use std::path::Path;

    #[test]
    fn paths_relative_to_a_directory() {
        let tmp = tempfile::tempdir().unwrap();
        let root = tmp.path();
        std::fs::create_dir_all(root.join("prog")).unwrap();
        std::fs::create_dir_all(root.join("data/clicks")).unwrap();
        std::fs::write(root.join("data/clicks/demos.toml"), "").unwrap();
        assert_eq!(
            relative_to(&root.join("prog"), &root.join("data/clicks/demos.toml")),
            Path::new("../data/clicks/demos.toml")
        );
        assert_eq!(
            relative_to(
                &root.join("data/clicks"),
                &root.join("data/clicks/demos.toml")
            ),
            Path::new("demos.toml")
        );
        // Something that does not exist is left as given.
        assert_eq!(
            relative_to(root, Path::new("nowhere/x.toml")),
            Path::new("nowhere/x.toml")
        );
    }
}
