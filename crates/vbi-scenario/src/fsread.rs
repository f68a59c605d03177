//! Bounded reads of input files (docs/robustness.md, "Size limits").
//!
//! Every file vbi reads goes through [`read_bounded`]: it opens without blocking (a
//! FIFO would otherwise wait for a writer forever), refuses anything but a regular file
//! (FIFOs, devices such as `/dev/zero`, sockets, directories), checks the length
//! against a limit before reading, and reads at most the limit (a file that grows while
//! it is read is refused too).

use std::fmt;
use std::fs::{File, OpenOptions};
use std::io::{self, Read};
use std::os::unix::fs::OpenOptionsExt;
use std::path::Path;

/// Largest scenario file, bytes (16 MiB).
pub const SCENARIO_LIMIT: u64 = 16 << 20;
/// Largest road profile file (`road.profile_file`), bytes (256 MiB: about 7 million
/// `x,elevation` lines as `vbi road` writes them).
pub const PROFILE_LIMIT: u64 = 256 << 20;

/// Why a file was not read.
#[derive(Debug)]
pub enum ReadError {
    /// Not a regular file: what it is.
    NotRegular(&'static str),
    /// Longer than the limit.
    TooLarge {
        /// Its length (or at least this much), bytes.
        len: u64,
        /// The limit, bytes.
        limit: u64,
    },
    /// The system refused.
    Io(io::Error),
}

impl fmt::Display for ReadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotRegular(kind) => write!(f, "it is {kind}, not a regular file"),
            Self::TooLarge { len, limit } => {
                write!(f, "it is {} long, above the limit of {} for this file", human_bytes(*len), human_bytes(*limit))
            }
            Self::Io(e) => write!(f, "{e}"),
        }
    }
}

/// A byte count for messages: "3.2 GB (3 200 000 000 bytes)" style, short.
pub fn human_bytes(n: u64) -> String {
    let x = n as f64;
    if n < 1 << 10 {
        format!("{n} bytes")
    } else if n < 1 << 20 {
        format!("{:.1} KiB", x / 1024.0)
    } else if n < 1 << 30 {
        format!("{:.1} MiB", x / 1048576.0)
    } else {
        format!("{:.2} GiB", x / 1073741824.0)
    }
}

/// Open `path` for reading without blocking, and check that it is a regular file.
pub fn open_regular(path: &Path) -> Result<(File, u64), ReadError> {
    // Refuse by the path first (no open at all of a device), then again by the handle
    // (the path may have been swapped in between).
    let meta = std::fs::metadata(path).map_err(ReadError::Io)?;
    if !meta.is_file() {
        return Err(ReadError::NotRegular(kind_of(&meta)));
    }
    let file = OpenOptions::new().read(true).custom_flags(libc::O_NONBLOCK).open(path).map_err(ReadError::Io)?;
    let meta = file.metadata().map_err(ReadError::Io)?;
    if !meta.is_file() {
        return Err(ReadError::NotRegular(kind_of(&meta)));
    }
    Ok((file, meta.len()))
}

/// Read a regular file of at most `limit` bytes.
pub fn read_bounded(path: &Path, limit: u64) -> Result<Vec<u8>, ReadError> {
    let (file, len) = open_regular(path)?;
    if len > limit {
        return Err(ReadError::TooLarge { len, limit });
    }
    let mut bytes = Vec::with_capacity(len as usize);
    file.take(limit + 1).read_to_end(&mut bytes).map_err(ReadError::Io)?;
    if bytes.len() as u64 > limit {
        return Err(ReadError::TooLarge { len: bytes.len() as u64, limit });
    }
    Ok(bytes)
}

/// Read a regular UTF-8 text file of at most `limit` bytes.
pub fn read_text_bounded(path: &Path, limit: u64) -> Result<String, ReadError> {
    let bytes = read_bounded(path, limit)?;
    String::from_utf8(bytes)
        .map_err(|e| ReadError::Io(io::Error::new(io::ErrorKind::InvalidData, format!("not valid UTF-8 ({e})"))))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `/dev/zero` once made `vbi run` take 8–12 GB (issue 17): it is refused unread.
    #[test]
    fn devices_are_refused_unread() {
        let e = read_bounded(Path::new("/dev/zero"), 10).unwrap_err();
        assert!(matches!(e, ReadError::NotRegular("a character device")), "{e}");
    }

    #[test]
    fn limit_is_checked_before_reading() {
        let path = std::env::temp_dir().join(format!("vbi-fsread-{}", std::process::id()));
        std::fs::write(&path, b"0123456789").unwrap();
        assert!(matches!(read_bounded(&path, 9), Err(ReadError::TooLarge { len: 10, limit: 9 })));
        assert_eq!(read_bounded(&path, 10).unwrap(), b"0123456789");
        let _ = std::fs::remove_file(&path);
    }
}

/// What kind of thing `meta` describes, for messages.
pub fn kind_of(meta: &std::fs::Metadata) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    let t = meta.file_type();
    if t.is_file() {
        "a regular file"
    } else if t.is_dir() {
        "a directory"
    } else if t.is_fifo() {
        "a FIFO (named pipe)"
    } else if t.is_char_device() {
        "a character device"
    } else if t.is_block_device() {
        "a block device"
    } else if t.is_socket() {
        "a socket"
    } else {
        "not a regular file"
    }
}
