//! File helpers shared by every command that writes: writes are atomic, so an
//! interrupted command never leaves a half-written program, scene or image behind.
//!
//! What a write does depends on what the path names:
//! * nothing yet, or a regular file: a temporary file in the same directory, renamed over
//!   the target (atomic). A replaced file keeps its mode; a new one gets 0666 less the umask;
//! * a symbolic link: the link is followed (through any chain) and its target written as
//!   above, so the link stays a link and its target gets the content;
//! * a device, FIFO or socket (`-o /dev/null`, `-o >(…)`): written directly — renaming a
//!   file over it would replace the device node;
//! * a regular file with other hard links: replaced atomically like any other, which
//!   detaches this name from the others (they keep the old content); [`Written`] says so,
//!   and the commands print it;
//! * a directory: an error.

use std::io::Write;
use std::path::{Path, PathBuf};

/// What a write did besides writing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[must_use]
pub struct Written {
    /// Other names of the replaced file, which still show the old content.
    pub other_links: u64,
}

impl Written {
    /// A warning for the user, when there is something to say.
    pub fn note(&self, path: &Path) -> Option<String> {
        (self.other_links > 0).then(|| {
            format!(
                "{} had {} other hard link{}; {} the old content (the new file is a name of its own)",
                path.display(),
                self.other_links,
                if self.other_links == 1 { "" } else { "s" },
                if self.other_links == 1 { "it keeps" } else { "they keep" },
            )
        })
    }

    /// Prints the note, if any, as a warning on stderr.
    pub fn report(self, path: &Path) {
        if let Some(note) = self.note(path) {
            eprintln!("warning: {}", crate::printable::escape(&note));
        }
    }
}

/// Symbolic links a path may go through before it is refused as a loop.
const MAX_LINKS: usize = 40;

/// The path a write to `path` should go to: `path` itself, or the end of its chain of
/// symbolic links (which need not exist yet).
fn resolve_links(path: &Path) -> std::io::Result<PathBuf> {
    let mut at = path.to_path_buf();
    for _ in 0..MAX_LINKS {
        match std::fs::symlink_metadata(&at) {
            Ok(m) if m.file_type().is_symlink() => {
                let target = std::fs::read_link(&at)?;
                at = if target.is_absolute() {
                    target
                } else {
                    at.parent().unwrap_or(Path::new(".")).join(target)
                };
            }
            _ => return Ok(at),
        }
    }
    Err(std::io::Error::other(format!(
        "{} goes through more than {MAX_LINKS} symbolic links",
        path.display()
    )))
}

/// Writes `bytes` to `path` (see the module docs for what each kind of path gets).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<Written> {
    let target = resolve_links(path)?;
    let existing = std::fs::metadata(&target).ok();
    if let Some(m) = &existing {
        if m.is_dir() {
            return Err(std::io::Error::other(format!(
                "{} is a directory",
                path.display()
            )));
        }
        if !m.is_file() {
            // A device, FIFO or socket: write into it, as a shell redirection would.
            let mut f = std::fs::OpenOptions::new().write(true).open(&target)?;
            f.write_all(bytes)?;
            return Ok(Written::default());
        }
    }
    let dir = match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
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
    if let Some(m) = &existing {
        tmp.as_file().set_permissions(m.permissions())?;
    }
    tmp.write_all(bytes)?;
    tmp.as_file().sync_all()?;
    tmp.persist(&target).map_err(|e| e.error)?;
    Ok(Written {
        other_links: existing.map_or(0, |m| links(&m).saturating_sub(1)),
    })
}

#[cfg(unix)]
fn links(m: &std::fs::Metadata) -> u64 {
    use std::os::unix::fs::MetadataExt;
    m.nlink()
}

#[cfg(not(unix))]
fn links(_: &std::fs::Metadata) -> u64 {
    1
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
        let _ = write_atomic(&atomic, b"x").unwrap();
        assert_eq!(
            mode(&atomic),
            mode(&plain),
            "as std::fs::write would create it"
        );
        std::fs::set_permissions(&atomic, std::fs::Permissions::from_mode(0o640)).unwrap();
        let _ = write_atomic(&atomic, b"y").unwrap();
        assert_eq!(mode(&atomic), 0o640);
        assert_eq!(std::fs::read(&atomic).unwrap(), b"y");
    }

    #[test]
    fn atomic_write_replaces_content() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.syn");
        let _ = write_atomic(&path, b"one").unwrap();
        let _ = write_atomic(&path, b"two").unwrap();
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

/// Writes a whole directory: `fill` writes into a fresh directory beside `target`, which
/// then takes `target`'s place (the old one is moved aside, then removed), so `target`
/// never mixes old files with new ones and an interrupted write leaves the old directory
/// as it was (plus a `.synapse-new-*` directory beside it).
pub fn replace_dir<E>(
    target: &Path,
    fill: impl FnOnce(&Path) -> Result<(), E>,
    io: impl Fn(std::io::Error) -> E,
) -> Result<(), E> {
    let parent = match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&parent).map_err(&io)?;
    let fresh = tempfile::Builder::new()
        .prefix(".synapse-new-")
        .tempdir_in(&parent)
        .map_err(&io)?;
    fill(fresh.path())?;
    let fresh = fresh.keep();
    if std::fs::symlink_metadata(target).is_err() {
        return std::fs::rename(&fresh, target).map_err(&io);
    }
    let old = tempfile::Builder::new()
        .prefix(".synapse-old-")
        .tempdir_in(&parent)
        .map_err(&io)?
        .keep();
    // `old` exists (empty); a directory renames over an empty one.
    std::fs::rename(target, &old).map_err(&io)?;
    if let Err(e) = std::fs::rename(&fresh, target) {
        // Put the old directory back; the new one stays beside it for inspection.
        let _ = std::fs::rename(&old, target);
        return Err(io(e));
    }
    let _ = std::fs::remove_dir_all(&old);
    Ok(())
}

#[cfg(test)]
mod replace_dir_tests {
    use super::replace_dir;

    #[test]
    fn a_directory_is_replaced_whole() {
        let tmp = tempfile::tempdir().unwrap();
        let target = tmp.path().join("scene");
        std::fs::create_dir_all(target.join("masks")).unwrap();
        std::fs::write(target.join("masks/old.png"), b"old").unwrap();
        replace_dir(
            &target,
            |dir| std::fs::write(dir.join("scene.toml"), b"new"),
            |e| e,
        )
        .unwrap();
        assert!(!target.join("masks/old.png").exists());
        assert_eq!(std::fs::read(target.join("scene.toml")).unwrap(), b"new");
        // Nothing is left beside it.
        let left: Vec<_> = std::fs::read_dir(tmp.path()).unwrap().collect();
        assert_eq!(left.len(), 1);
        // A failing fill leaves the old directory as it was.
        let err = replace_dir(&target, |_| Err(std::io::Error::other("no")), |e| e);
        assert!(err.is_err());
        assert_eq!(std::fs::read(target.join("scene.toml")).unwrap(), b"new");
    }
}
