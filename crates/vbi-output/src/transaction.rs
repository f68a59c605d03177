//! Output directories: a run's files are published as one transaction.
//!
//! 1. [`OutputDir::create`] runs before any computation: it checks the target (a
//!    directory, or absent; never a file, a device, a dangling symlink or a loop),
//!    creates it, and, under the directory's lock, removes the staging directories of
//!    dead processes and creates this run's `DIR/.vbi-partial-<pid>/`. The staging
//!    directory holds a lock file (`.owner`) locked for the life of the run, which is
//!    how a later run tells debris (lock free) from a live run's staging (locked).
//! 2. Files are written into the staging directory.
//! 3. [`OutputDir::publish`] takes the directory's exclusive advisory lock
//!    (`DIR/.vbi-lock`; a second run that wants it **waits**, saying so on stderr),
//!    removes the earlier `manifest.json`, then every vbi-owned file of the earlier run
//!    (the files its manifest lists and the names vbi writes, [`KNOWN_OUTPUTS`]), renames
//!    the new files in, and renames the new `manifest.json` in last. The lock file is
//!    removed before the lock is released, so a finished directory holds exactly the
//!    listed files and the manifest.
//!
//! A run killed at any point leaves either a complete directory (its `manifest.json`
//! vouches by SHA-256 for every file it lists) or no `manifest.json`, and at most a
//! `.vbi-partial-*` directory that the next run into `DIR` removes. SIGINT, SIGTERM and
//! SIGHUP remove the staging directory before the process exits (after a publish in
//! progress has finished).

use std::collections::BTreeSet;
use std::fs::{self, File, OpenOptions};
use std::io::{self, Read, Write};
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use serde_json::json;
use sha2::{Digest, Sha256};

/// The lock file of an output directory (exists only while a run holds the lock).
pub const LOCK_FILE: &str = ".vbi-lock";
/// The manifest of a complete output directory.
pub const MANIFEST: &str = "manifest.json";
/// Prefix of staging directories.
pub const STAGING_PREFIX: &str = ".vbi-partial-";
/// The lock file inside a staging directory, locked by its owner while it lives.
const OWNER_FILE: &str = ".owner";
/// Largest manifest read back (it holds the scenario text twice, each ≤ 16 MiB).
pub const MANIFEST_LIMIT: u64 = 64 << 20;

/// File names vbi writes into output directories (`vbi run`, `vbi sweep`, and the
/// figures of `vbi plot`): removed before a new run is published even when the earlier
/// manifest is missing or does not list them.
pub const KNOWN_OUTPUTS: &[&str] = &[
    "summary.json",
    "history.csv",
    "samples.csv",
    "envelope.csv",
    "covariance.csv",
    "sweep.csv",
    "sweep.md",
    "index.html",
    "deflection_history.svg",
    "deflection_history.png",
    "contact_forces.svg",
    "contact_forces.png",
    "deflection_envelope.svg",
    "deflection_envelope.png",
];

/// Whether `name` is a figure of `vbi plot` with a numbered stem (`sweep_impact_factor_<k>`).
fn is_numbered_figure(name: &str) -> bool {
    let Some(stem) = name.strip_suffix(".svg").or_else(|| name.strip_suffix(".png")) else { return false };
    stem.strip_prefix("sweep_impact_factor_").is_some_and(|k| !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit()))
}

/// A name that may be listed in a manifest: one plain, visible file name in the
/// directory (no separator, no `..`, not hidden).
pub fn is_plain_name(name: &str) -> bool {
    !name.is_empty() && !name.starts_with('.') && !name.contains('/') && !name.contains('\0')
}

/// Staging directories of this process, removed by the signal handler; the publish
/// guard is held while a directory is being published, so that a signal waits for it.
/// Each entry: the staging directory, and the target when this run created it.
static ACTIVE: Mutex<Vec<(PathBuf, Option<PathBuf>)>> = Mutex::new(Vec::new());
static PUBLISHING: Mutex<()> = Mutex::new(());
static HANDLER: std::sync::Once = std::sync::Once::new();

/// On SIGINT, SIGTERM or SIGHUP: wait for a publish in progress, remove this process's
/// staging directories, and exit with 128 + the signal number.
fn install_signal_cleanup() {
    HANDLER.call_once(|| {
        use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
        let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else { return };
        std::thread::spawn(move || {
            if let Some(sig) = signals.forever().next() {
                let _publishing = PUBLISHING.lock().unwrap_or_else(|e| e.into_inner());
                let active = ACTIVE.lock().unwrap_or_else(|e| e.into_inner());
                for (staging, created) in active.iter() {
                    let _ = fs::remove_dir_all(staging);
                    if let Some(target) = created {
                        let _ = fs::remove_dir(target);
                    }
                }
                std::process::exit(128 + sig);
            }
        });
    });
}

/// An `io::Error` whose message names `path`.
fn at(path: &Path, what: &str, e: io::Error) -> io::Error {
    io::Error::new(e.kind(), format!("{what} `{}`: {e}", path.display()))
}

/// Check that `target` can be an output directory: absent (it will be created) or a
/// directory. Everything else is named in the error.
pub fn check_target(target: &Path) -> io::Result<()> {
    let bad = |what: String| {
        Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "cannot write results into `{}`: {what}; --out must name a directory or a new path",
                target.display()
            ),
        ))
    };
    match fs::symlink_metadata(target) {
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(at(target, "cannot inspect", e)),
        Ok(link) => match fs::metadata(target) {
            Ok(m) if m.is_dir() => Ok(()),
            Ok(m) => bad(format!("it is {}", vbi_scenario::fsread::kind_of(&m))),
            Err(e) if link.file_type().is_symlink() && e.raw_os_error() == Some(libc::ELOOP) => {
                bad("it is a symbolic link loop".into())
            }
            Err(e) if link.file_type().is_symlink() && e.kind() == io::ErrorKind::NotFound => {
                bad("it is a dangling symbolic link".into())
            }
            Err(e) => Err(at(target, "cannot inspect", e)),
        },
    }
}

/// The exclusive advisory lock of an output directory, on `DIR/.vbi-lock`.
///
/// The lock file is removed when the lock is released (before closing it). A process
/// that waited on a file that has since been removed finds, once it holds the lock,
/// that the path names another file (or none), and starts over on the new one: so at
/// most one process at a time holds the lock of the path.
pub struct DirLock {
    path: PathBuf,
    _file: File,
}

impl DirLock {
    /// Take the lock, waiting (with one line on stderr) while another process holds it.
    ///
    /// The lock file is opened without following a symbolic link (`O_NOFOLLOW`) and must
    /// be a regular file: a link planted as `DIR/.vbi-lock` would never name the locked
    /// file (so the loop below would spin), and through a dangling link `O_CREAT` would
    /// create its target anywhere (issue 29). Either is refused with
    /// [`io::ErrorKind::InvalidInput`], naming the path: bad input, not a failure.
    pub fn acquire(dir: &Path) -> io::Result<Self> {
        use std::os::unix::fs::OpenOptionsExt;
        let path = dir.join(LOCK_FILE);
        let refuse = |what: &str| {
            io::Error::new(
                io::ErrorKind::InvalidInput,
                format!(
                    "`{}` is {what}, not vbi's lock file: vbi neither locks nor creates files through it; remove it and run again",
                    path.display()
                ),
            )
        };
        let mut said = false;
        loop {
            let file = match OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .custom_flags(libc::O_NOFOLLOW | libc::O_CLOEXEC | libc::O_NONBLOCK)
                .open(&path)
            {
                Ok(f) => f,
                Err(e) if e.raw_os_error() == Some(libc::ELOOP) => return Err(refuse("a symbolic link")),
                Err(e) => return Err(at(&path, "cannot create the lock file", e)),
            };
            if !file.metadata()?.is_file() {
                return Err(refuse("not a regular file"));
            }
            match file.try_lock() {
                Ok(()) => {}
                Err(fs::TryLockError::WouldBlock) => {
                    if !said {
                        eprintln!("waiting for another vbi process to finish publishing into `{}` …", dir.display());
                        said = true;
                    }
                    file.lock().map_err(|e| at(&path, "cannot lock", e))?;
                }
                Err(fs::TryLockError::Error(e)) => return Err(at(&path, "cannot lock", e)),
            }
            let held = file.metadata()?;
            match fs::symlink_metadata(&path) {
                Ok(now) if now.ino() == held.ino() && now.dev() == held.dev() => {
                    return Ok(Self { path, _file: file });
                }
                Ok(_) => continue,
                Err(e) if e.kind() == io::ErrorKind::NotFound => continue,
                Err(e) => return Err(at(&path, "cannot inspect", e)),
            }
        }
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        // Remove, then unlock (by closing): see the type's doc.
        let _ = fs::remove_file(&self.path);
    }
}

/// Remove the staging directories of dead processes in `dir` (call with the lock held).
/// A staging directory whose `.owner` can be locked, or that has none, is debris.
fn remove_debris(dir: &Path, keep: &Path) -> io::Result<usize> {
    let mut removed = 0;
    for entry in fs::read_dir(dir).map_err(|e| at(dir, "cannot list", e))? {
        let entry = entry?;
        let name = entry.file_name();
        let Some(name) = name.to_str() else { continue };
        if !name.starts_with(STAGING_PREFIX) || entry.path() == keep {
            continue;
        }
        if !entry.file_type()?.is_dir() {
            continue;
        }
        let owner = entry.path().join(OWNER_FILE);
        let dead = match File::open(&owner) {
            Ok(f) => f.try_lock().is_ok(),
            Err(e) if e.kind() == io::ErrorKind::NotFound => true,
            Err(_) => false,
        };
        if dead && fs::remove_dir_all(entry.path()).is_ok() {
            removed += 1;
        }
    }
    Ok(removed)
}

/// Collects a run's files and publishes them together.
pub struct OutputDir {
    target: PathBuf,
    staging: PathBuf,
    files: Vec<String>,
    created_target: bool,
    published: bool,
    provenance: Option<serde_json::Value>,
    _owner: File,
}

impl OutputDir {
    /// Check `target`, create it if missing, clean the debris of dead runs, and create
    /// this run's staging directory. Call this before any long computation.
    pub fn create(target: &Path) -> io::Result<Self> {
        check_target(target)?;
        install_signal_cleanup();
        let created_target = !target.exists();
        fs::create_dir_all(target).map_err(|e| at(target, "cannot create the output directory", e))?;
        let staging = target.join(format!("{STAGING_PREFIX}{}", std::process::id()));
        let owner = {
            let _lock = DirLock::acquire(target)?;
            remove_debris(target, &staging)?;
            if staging.exists() {
                fs::remove_dir_all(&staging).map_err(|e| at(&staging, "cannot remove", e))?;
            }
            fs::create_dir_all(&staging).map_err(|e| at(&staging, "cannot create the staging directory", e))?;
            let owner = File::create(staging.join(OWNER_FILE))?;
            owner.lock()?;
            owner
        };
        ACTIVE
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push((staging.clone(), created_target.then(|| target.to_path_buf())));
        Ok(Self {
            target: target.to_path_buf(),
            staging,
            files: Vec::new(),
            created_target,
            published: false,
            provenance: None,
            _owner: owner,
        })
    }

    /// The directory results go to.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Record what the command line changed and the scenario that was run:
    /// `overrides` (e.g. `{"samples": 3000}`) and the effective scenario text (the
    /// scenario with the overrides applied). Both go into the manifest.
    pub fn set_provenance(&mut self, overrides: serde_json::Value, effective_scenario: Option<String>) {
        self.provenance = Some(json!({
            "overrides": overrides,
            "effective_scenario_sha256": effective_scenario.as_deref().map(sha256_hex),
            "effective_scenario": effective_scenario,
        }));
    }

    /// The effective scenario text recorded by [`Self::set_provenance`], if any.
    pub fn effective_scenario(&self) -> Option<String> {
        self.provenance.as_ref()?.get("effective_scenario")?.as_str().map(str::to_string)
    }

    /// Stage one file.
    pub fn write(&mut self, name: &str, bytes: &[u8]) -> io::Result<()> {
        if !is_plain_name(name) || name == MANIFEST {
            return Err(io::Error::new(io::ErrorKind::InvalidInput, format!("`{name}` is not an output file name")));
        }
        let path = self.staging.join(name);
        let mut f = File::create(&path).map_err(|e| at(&path, "cannot write", e))?;
        f.write_all(bytes).map_err(|e| at(&path, "cannot write", e))?;
        f.sync_all()?;
        if !self.files.iter().any(|n| n == name) {
            self.files.push(name.to_string());
        }
        Ok(())
    }

    /// Publish the staged files (see the module doc): under the directory's lock, the
    /// earlier run's files go, the new files come in, and `manifest.json` (file list,
    /// SHA-256 of every file, scenario text and hash, vbi version, seed, and the
    /// provenance of [`Self::set_provenance`]) comes last.
    pub fn publish(mut self, scenario_text: Option<&str>, seed: Option<u64>) -> io::Result<()> {
        let mut file_sha256 = serde_json::Map::new();
        let mut file_bytes = serde_json::Map::new();
        for name in &self.files {
            let path = self.staging.join(name);
            let (hash, len) = sha256_file(&path).map_err(|e| at(&path, "cannot read", e))?;
            file_sha256.insert(name.clone(), json!(hash));
            file_bytes.insert(name.clone(), json!(len));
        }
        let mut manifest = json!({
            "vbi_version": env!("CARGO_PKG_VERSION"),
            "files": self.files,
            "file_sha256": file_sha256,
            "file_bytes": file_bytes,
            "seed": seed,
            "scenario_sha256": scenario_text.map(sha256_hex),
            "scenario": scenario_text,
        });
        if let (Some(serde_json::Value::Object(p)), Some(m)) = (self.provenance.take(), manifest.as_object_mut()) {
            m.extend(p);
        }
        let text = serde_json::to_string_pretty(&manifest).map_err(io::Error::other)?;
        let staged_manifest = self.staging.join(MANIFEST);
        {
            let mut f = File::create(&staged_manifest)?;
            f.write_all(text.as_bytes())?;
            f.sync_all()?;
        }

        let _publishing = PUBLISHING.lock().unwrap_or_else(|e| e.into_inner());
        let _lock = DirLock::acquire(&self.target)?;
        // The earlier manifest goes first: a directory without one is incomplete, so a
        // kill between two renames never leaves a manifest vouching for a mixture.
        let old_manifest = self.target.join(MANIFEST);
        let earlier = earlier_files(&old_manifest);
        remove_if_present(&old_manifest)?;
        let new: BTreeSet<&str> = self.files.iter().map(String::as_str).collect();
        let mut stale: BTreeSet<String> = earlier.into_iter().collect();
        stale.extend(KNOWN_OUTPUTS.iter().map(|s| s.to_string()));
        for entry in fs::read_dir(&self.target)? {
            let name = entry?.file_name().to_string_lossy().into_owned();
            if is_numbered_figure(&name) {
                stale.insert(name);
            }
        }
        for name in stale.iter().filter(|n| !new.contains(n.as_str())) {
            remove_if_present(&self.target.join(name))?;
        }
        for name in &self.files {
            fs::rename(self.staging.join(name), self.target.join(name))
                .map_err(|e| at(&self.target.join(name), "cannot publish", e))?;
        }
        fs::rename(&staged_manifest, &old_manifest).map_err(|e| at(&old_manifest, "cannot publish", e))?;
        if let Ok(d) = File::open(&self.target) {
            let _ = d.sync_all();
        }
        self.published = true;
        self.remove_staging();
        Ok(())
    }

    fn remove_staging(&self) {
        let _ = fs::remove_dir_all(&self.staging);
        ACTIVE.lock().unwrap_or_else(|e| e.into_inner()).retain(|(p, _)| p != &self.staging);
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        // On an error path the staging directory is removed, and a directory this run
        // created is removed again if nothing else is in it.
        self.remove_staging();
        if !self.published && self.created_target {
            let _ = fs::remove_dir(&self.target);
        }
    }
}

fn remove_if_present(path: &Path) -> io::Result<()> {
    match fs::remove_file(path) {
        Err(e) if e.kind() != io::ErrorKind::NotFound => Err(at(path, "cannot remove", e)),
        _ => Ok(()),
    }
}

/// The files the manifest at `path` lists (plain names only); empty when there is no
/// readable manifest.
fn earlier_files(path: &Path) -> Vec<String> {
    let Ok(bytes) = vbi_scenario::fsread::read_bounded(path, MANIFEST_LIMIT) else { return Vec::new() };
    let Ok(v) = serde_json::from_slice::<serde_json::Value>(&bytes) else { return Vec::new() };
    v["files"]
        .as_array()
        .map(|a| a.iter().filter_map(|f| f.as_str()).filter(|n| is_plain_name(n)).map(str::to_string).collect())
        .unwrap_or_default()
}

/// Write `bytes` to `path` through a temporary file in the same directory and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut f = File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// SHA-256 of a text, hex.
pub fn sha256_hex(text: &str) -> String {
    sha256_hex_bytes(text.as_bytes())
}

/// SHA-256 of bytes, hex.
pub fn sha256_hex_bytes(bytes: &[u8]) -> String {
    hex(&Sha256::digest(bytes))
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Open a file of an input directory for reading: without following a symbolic link
/// (`O_NOFOLLOW`), without blocking on a FIFO or a device (`O_NONBLOCK`), and only if it
/// is a regular file (issue 29: merge hung on a FIFO part file and followed a link to
/// `/etc/shadow`). Refusals are [`io::ErrorKind::InvalidInput`].
pub fn open_regular_no_follow(path: &Path) -> io::Result<File> {
    use std::os::unix::fs::OpenOptionsExt;
    let file = match OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK | libc::O_CLOEXEC)
        .open(path)
    {
        Ok(f) => f,
        Err(e) if e.raw_os_error() == Some(libc::ELOOP) => {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                "it is a symbolic link, which vbi does not follow here",
            ));
        }
        Err(e) => return Err(e),
    };
    if !file.metadata()?.is_file() {
        return Err(io::Error::new(io::ErrorKind::InvalidInput, "it is not a regular file"));
    }
    Ok(file)
}

/// At most `limit` bytes of a regular file opened by [`open_regular_no_follow`]; a longer
/// file is refused ([`io::ErrorKind::InvalidData`]) after reading `limit + 1` bytes.
pub fn read_regular_no_follow(path: &Path, limit: u64) -> io::Result<Vec<u8>> {
    let file = open_regular_no_follow(path)?;
    let mut bytes = Vec::new();
    file.take(limit.saturating_add(1)).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(io::Error::new(io::ErrorKind::InvalidData, format!("it is longer than the {limit} bytes allowed")));
    }
    Ok(bytes)
}

/// SHA-256 (hex) and length of a regular file of at most `limit` bytes, opened by
/// [`open_regular_no_follow`] and read in blocks, never more than `limit + 1` bytes.
pub fn sha256_regular_file(path: &Path, limit: u64) -> io::Result<(String, u64)> {
    let mut f = open_regular_no_follow(path)?.take(limit.saturating_add(1));
    let mut hasher = Sha256::new();
    let mut buf = vec![0u8; 1 << 16];
    let mut len = 0u64;
    loop {
        let n = f.read(&mut buf)?;
        if n == 0 {
            break;
        }
        len += n as u64;
        hasher.update(&buf[..n]);
    }
    if len > limit {
        return Err(io::Error::new(
            io::ErrorKind::InvalidData,
            format!("it is longer than the {limit} bytes its manifest gives"),
        ));
    }
    Ok((hex(&hasher.finalize()), len))
}

/// SHA-256 (hex) and length of a file, read in blocks.
pub fn sha256_file(path: &Path) -> io::Result<(String, u64)> {
    let mut f = File::open(path)?;
    let mut hasher = Sha256::new();
    let mut buf = vec![0u8; 1 << 16];
    let mut len = 0u64;
    loop {
        let n = f.read(&mut buf)?;
        if n == 0 {
            break;
        }
        len += n as u64;
        hasher.update(&buf[..n]);
    }
    Ok((hex(&hasher.finalize()), len))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// FIPS 180-4 test vectors ("abc" and the empty string): the crate is wired right.
    #[test]
    fn sha256_matches_fips_vectors() {
        assert_eq!(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
        assert_eq!(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    }

    /// The lock excludes a second holder until it is released, and the lock file is gone
    /// afterwards (a waiter on the removed file starts over on a new one).
    #[test]
    fn dir_lock_excludes_and_leaves_no_file() {
        let dir = std::env::temp_dir().join(format!("vbi-dirlock-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let first = DirLock::acquire(&dir).unwrap();
        let (tx, rx) = std::sync::mpsc::channel();
        let d = dir.clone();
        let waiter = std::thread::spawn(move || {
            let second = DirLock::acquire(&d).unwrap();
            tx.send(()).unwrap();
            drop(second);
        });
        std::thread::sleep(std::time::Duration::from_millis(200));
        assert!(rx.try_recv().is_err(), "a second holder while the first holds the lock");
        drop(first);
        rx.recv_timeout(std::time::Duration::from_secs(10)).expect("the waiter gets the lock");
        waiter.join().unwrap();
        assert!(!dir.join(LOCK_FILE).exists());
        fs::remove_dir_all(&dir).unwrap();
    }

    /// Manifest names that could reach outside the directory are never used.
    #[test]
    fn manifest_names_are_plain() {
        for bad in ["", "../x", "a/b", ".vbi-lock", "/etc/passwd"] {
            assert!(!is_plain_name(bad), "{bad}");
        }
        assert!(is_plain_name("summary.json"));
        assert!(is_numbered_figure("sweep_impact_factor_12.svg"));
        assert!(!is_numbered_figure("sweep_impact_factor_.svg"));
    }
}
