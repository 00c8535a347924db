//! `OUT/.lock`: the advisory lock (`flock`) that keeps the writers of one output
//! directory out of each other's way. Every batch a run adds to its tables holds it
//! shared (shards add parts side by side); replacing rows (`output::replace`: `--retry`,
//! extending a run) and rewriting the manifest hold it exclusively, so no part lands in a
//! table directory while it is being swapped. Local file systems and NFS (which emulates
//! `flock` with POSIX locks) honour it; on a Lustre mount without `flock` it is a no-op
//! and concurrent `--retry` of one directory must be avoided.

use std::fs::File;
use std::os::fd::AsRawFd;
use std::path::{Path, PathBuf};

/// A held lock; released on drop.
#[derive(Debug)]
pub struct Held {
    file: File,
}

impl Drop for Held {
    fn drop(&mut self) {
        // SAFETY: the descriptor is open for the lifetime of `self.file`.
        unsafe { libc::flock(self.file.as_raw_fd(), libc::LOCK_UN) };
    }
}

/// The lock file of the output directory `root`.
pub fn path(root: &Path) -> PathBuf {
    root.join(".lock")
}

fn take(root: &Path, operation: libc::c_int) -> std::io::Result<Held> {
    let file = File::options()
        .create(true)
        .truncate(false)
        .write(true)
        .open(path(root))?;
    loop {
        // SAFETY: a valid open descriptor; flock has no memory effects.
        if unsafe { libc::flock(file.as_raw_fd(), operation) } == 0 {
            return Ok(Held { file });
        }
        let error = std::io::Error::last_os_error();
        match error.raw_os_error() {
            Some(libc::EINTR) => continue,
            // A file system without flock: run unlocked (documented above).
            Some(libc::ENOLCK) | Some(libc::EOPNOTSUPP) => return Ok(Held { file }),
            _ => return Err(error),
        }
    }
}

/// Shared: adding parts to tables.
pub fn shared(root: &Path) -> std::io::Result<Held> {
    take(root, libc::LOCK_SH)
}

/// Exclusive: replacing rows, rewriting the manifest.
pub fn exclusive(root: &Path) -> std::io::Result<Held> {
    take(root, libc::LOCK_EX)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exclusive_waits_for_shared_and_shared_locks_share() {
        let dir = tempfile::tempdir().unwrap();
        let a = shared(dir.path()).unwrap();
        let b = shared(dir.path()).unwrap(); // two shared holders at once
        let f = File::options().write(true).open(path(dir.path())).unwrap();
        // SAFETY: a valid descriptor.
        let try_ex =
            |f: &File| unsafe { libc::flock(f.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) };
        assert_ne!(
            try_ex(&f),
            0,
            "an exclusive lock must wait for the shared holders"
        );
        drop((a, b));
        assert_eq!(try_ex(&f), 0, "free once they are released");
    }
}
