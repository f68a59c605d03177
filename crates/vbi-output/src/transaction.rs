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
//!    moves the earlier `manifest.json` aside into the staging directory, then every
//!    vbi-owned file of the earlier run (the files its manifest lists with their recorded
//!    SHA-256, and the names vbi writes, [`KNOWN_OUTPUTS`], [`NUMBERED_FIGURES`]), moves
//!    the new files in, and the new `manifest.json` last. If any step fails, the new files
//!    go back and the earlier ones return, their manifest last: a failure leaves the
//!    earlier complete result. The lock file is removed before the lock is released, so a
//!    finished directory holds exactly the listed files and the manifest.
//!
//! A run killed at any point leaves either a complete directory (its `manifest.json`
//! vouches by SHA-256 for every file it lists) or no `manifest.json` and its earlier
//! files in a `.vbi-partial-*` directory, which the next run into `DIR` moves back (the
//! earlier result is complete again) and removes. SIGINT, SIGTERM and SIGHUP remove the
//! staging directory before the process exits (after a publish in progress has
//! finished).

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
    "vehicle_position.svg",
    "vehicle_position.png",
    "maximum.csv",
    "part.json",
    "part_samples.csv",
    "part_envelope.bin",
    "sweep_part.json",
    "sweep_part.csv",
    "sweep_part.md",
];

/// Stems of the figures of `vbi plot` that carry a probe's number (`sweep_impact_factor_<k>`,
/// `impact_factor_histogram_<k>`).
pub const NUMBERED_FIGURES: &[&str] = &["sweep_impact_factor_", "impact_factor_histogram_"];

/// Whether `name` is a figure of `vbi plot` with a numbered stem ([`NUMBERED_FIGURES`]).
pub fn is_numbered_figure(name: &str) -> bool {
    let Some(stem) = name.strip_suffix(".svg").or_else(|| name.strip_suffix(".png")) else { return false };
    NUMBERED_FIGURES
        .iter()
        .any(|prefix| stem.strip_prefix(prefix).is_some_and(|k| !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit())))
}

/// Where a publish puts the earlier run's files while it moves the new ones in, inside
/// the staging directory (so on the same filesystem): a failure moves them back.
const PREVIOUS_DIR: &str = ".previous";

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
        if dead {
            restore_previous(dir, &entry.path().join(PREVIOUS_DIR));
            if fs::remove_dir_all(entry.path()).is_ok() {
                removed += 1;
            }
        }
    }
    Ok(removed)
}

/// A run killed while it published leaves the earlier run's files in its staging
/// directory's `.previous`. When `dir` has no manifest (the kill came before the new one
/// was in), they are moved back, the manifest last, so the directory holds the earlier
/// complete result again; otherwise (the new result is complete) they are left to go
/// with the debris.
fn restore_previous(dir: &Path, previous: &Path) {
    let earlier_manifest = previous.join(MANIFEST);
    if dir.join(MANIFEST).exists() || !earlier_manifest.is_file() {
        return;
    }
    let Ok(entries) = fs::read_dir(previous) else { return };
    for entry in entries.flatten() {
        let name = entry.file_name();
        if name != MANIFEST {
            let _ = fs::rename(entry.path(), dir.join(&name));
        }
    }
    let _ = fs::rename(&earlier_manifest, dir.join(MANIFEST));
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
    pub fn publish(self, scenario_text: Option<&str>, seed: Option<u64>) -> io::Result<()> {
        self.publish_failing_at(scenario_text, seed, None)
    }

    /// [`Self::publish`], with a test's injected failure at step `fail_at` of the swap.
    fn publish_failing_at(
        mut self,
        scenario_text: Option<&str>,
        seed: Option<u64>,
        fail_at: Option<usize>,
    ) -> io::Result<()> {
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
        self.swap_in(&staged_manifest, fail_at)?;
        if let Ok(d) = File::open(&self.target) {
            let _ = d.sync_all();
        }
        self.published = true;
        self.remove_staging();
        Ok(())
    }

    /// Under the lock: move the earlier run's files aside into the staging directory
    /// (its manifest first), move the new files in, and the new manifest last. When any
    /// step fails, what was moved in goes back to the staging directory and the earlier
    /// files come back (their manifest last), so a failure leaves the earlier complete
    /// result, and success the new one (issue 29: a removal that failed mid-way had
    /// already deleted the earlier manifest and files).
    ///
    /// The earlier files are those its manifest lists and that still have the SHA-256
    /// it records (so a manifest copied or planted into `DIR` cannot make vbi delete
    /// files it did not write), and the names vbi writes ([`KNOWN_OUTPUTS`],
    /// [`NUMBERED_FIGURES`]). A directory (or anything but a file or a link) where one of
    /// them, or a new file, would go is refused before anything moves.
    ///
    /// `fail_at`: a test's injected failure at step k (0 = the first move).
    fn swap_in(&self, staged_manifest: &Path, fail_at: Option<usize>) -> io::Result<()> {
        let target = &self.target;
        let old_manifest = target.join(MANIFEST);
        let new: BTreeSet<&str> = self.files.iter().map(String::as_str).collect();
        let mut earlier: BTreeSet<String> = authentic_earlier_files(&old_manifest, target).into_iter().collect();
        earlier.extend(KNOWN_OUTPUTS.iter().map(|s| s.to_string()));
        for entry in fs::read_dir(target)? {
            let name = entry?.file_name().to_string_lossy().into_owned();
            if is_numbered_figure(&name) {
                earlier.insert(name);
            }
        }
        earlier.remove(MANIFEST);
        for name in earlier.iter().map(String::as_str).chain(new.iter().copied()).chain([MANIFEST]) {
            let path = target.join(name);
            if let Ok(m) = fs::symlink_metadata(&path)
                && !(m.is_file() || m.file_type().is_symlink())
            {
                return Err(io::Error::new(
                    io::ErrorKind::InvalidInput,
                    format!(
                        "`{}` is not a file, and vbi writes or replaces its own file `{name}` there: move it away and run again",
                        path.display()
                    ),
                ));
            }
        }
        let aside = self.staging.join(PREVIOUS_DIR);
        fs::create_dir_all(&aside).map_err(|e| at(&aside, "cannot create", e))?;
        let present = |path: &Path| fs::symlink_metadata(path).is_ok();
        let mut moved: Vec<&str> = Vec::new();
        let mut placed: Vec<&str> = Vec::new();
        let mut step = 0usize;
        let mut act = |from: &Path, to: &Path| -> io::Result<()> {
            let k = step;
            step += 1;
            if fail_at == Some(k) {
                return Err(io::Error::other(format!("injected failure at step {k}")));
            }
            fs::rename(from, to).map_err(|e| at(to, "cannot publish", e))
        };
        let mut result = Ok(());
        // The earlier manifest first: a directory without one is incomplete, so a kill
        // between two renames never leaves a manifest vouching for a mixture.
        // And any file where a new one goes (a rollback must give it back).
        let aside_set: BTreeSet<&str> = earlier.iter().map(String::as_str).chain(new.iter().copied()).collect();
        let aside_names = std::iter::once(MANIFEST).chain(aside_set.iter().copied());
        for name in aside_names {
            if !present(&target.join(name)) {
                continue;
            }
            if let Err(e) = act(&target.join(name), &aside.join(name)) {
                result = Err(e);
                break;
            }
            moved.push(name);
        }
        if result.is_ok() {
            for name in self.files.iter().map(String::as_str) {
                if let Err(e) = act(&self.staging.join(name), &target.join(name)) {
                    result = Err(e);
                    break;
                }
                placed.push(name);
            }
        }
        if result.is_ok() {
            match act(staged_manifest, &old_manifest) {
                Ok(()) => return Ok(()),
                Err(e) => result = Err(e),
            }
        }
        // Roll back: the new files out, then the earlier ones in, their manifest last.
        for name in placed.iter().rev() {
            let _ = fs::rename(target.join(name), self.staging.join(name));
        }
        for name in moved.iter().rev() {
            let _ = fs::rename(aside.join(name), target.join(name));
        }
        result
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

/// The files the manifest at `path` lists (plain names only) that are regular files in
/// `dir` with the SHA-256 and length it records: the files that run wrote, unchanged.
/// Empty when there is no readable manifest.
fn authentic_earlier_files(path: &Path, dir: &Path) -> Vec<String> {
    let Ok(bytes) = read_regular_no_follow(path, MANIFEST_LIMIT) else { return Vec::new() };
    let Ok(v) = serde_json::from_slice::<serde_json::Value>(&bytes) else { return Vec::new() };
    let Some(files) = v["files"].as_array() else { return Vec::new() };
    files
        .iter()
        .filter_map(|f| f.as_str())
        .filter(|n| is_plain_name(n))
        .filter(|n| {
            let (Some(hash), Some(len)) = (v["file_sha256"][*n].as_str(), v["file_bytes"][*n].as_u64()) else {
                return false;
            };
            sha256_regular_file(&dir.join(n), len).is_ok_and(|(h, l)| h == hash && l == len)
        })
        .map(str::to_string)
        .collect()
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

    /// The directory's visible files and their bytes.
    fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
        let mut out: Vec<(String, Vec<u8>)> = fs::read_dir(dir)
            .unwrap()
            .flatten()
            .filter(|e| !e.file_name().to_string_lossy().starts_with('.'))
            .map(|e| (e.file_name().to_string_lossy().into_owned(), fs::read(e.path()).unwrap_or_default()))
            .collect();
        out.sort();
        out
    }

    fn staged(dir: &Path, files: &[(&str, &str)]) -> OutputDir {
        let mut out = OutputDir::create(dir).unwrap();
        for (name, text) in files {
            out.write(name, text.as_bytes()).unwrap();
        }
        out
    }

    /// Issue 29, item 2: a publish that failed mid-way (a removal refused) had already
    /// deleted the earlier manifest and files. A failure injected at every step of the swap
    /// leaves the earlier complete result byte for byte; without one the new result is
    /// published; a user's file is never lost, and an unlisted stale vbi file goes.
    #[test]
    fn issue_29_a_failure_at_any_step_of_publishing_keeps_the_earlier_result() {
        let dir = std::env::temp_dir().join(format!("vbi-swap-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        staged(&dir, &[("summary.json", "old summary"), ("history.csv", "old history"), ("covariance.csv", "old cov")])
            .publish(Some("scenario"), Some(1))
            .unwrap();
        fs::write(dir.join("notes.txt"), "mine").unwrap();
        let earlier = snapshot(&dir);
        let new = [("summary.json", "new summary"), ("history.csv", "new history"), ("samples.csv", "new samples")];
        // 4 earlier entries (manifest + 3) move aside, 3 new files and the manifest move in.
        let steps = 8;
        for k in 0..steps {
            let err = staged(&dir, &new).publish_failing_at(Some("scenario"), Some(2), Some(k)).unwrap_err();
            assert!(err.to_string().contains(&format!("step {k}")), "{err}");
            assert_eq!(snapshot(&dir), earlier, "after a failure at step {k}");
        }
        staged(&dir, &new).publish(Some("scenario"), Some(2)).unwrap();
        let now: Vec<String> = snapshot(&dir).into_iter().map(|(n, _)| n).collect();
        assert_eq!(now, ["history.csv", "manifest.json", "notes.txt", "samples.csv", "summary.json"]);
        assert_eq!(fs::read_to_string(dir.join("summary.json")).unwrap(), "new summary");
        assert!(staged(&dir, &new).publish_failing_at(None, None, Some(steps)).is_ok(), "there are {steps} steps");
        let _ = fs::remove_dir_all(&dir);
    }

    /// Issue 29: a directory named like one of vbi's files (`DIR/index.html`) made the
    /// removal fail after the manifest was gone. It is refused before anything moves. A
    /// planted manifest that lists the user's files (with wrong hashes) deletes nothing.
    #[test]
    fn issue_29_a_directory_in_the_way_or_a_planted_manifest_changes_nothing() {
        let dir = std::env::temp_dir().join(format!("vbi-swap-dir-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        staged(&dir, &[("summary.json", "old")]).publish(None, None).unwrap();
        fs::create_dir_all(dir.join("index.html")).unwrap();
        let earlier = snapshot(&dir);
        let err = staged(&dir, &[("summary.json", "new"), ("index.html", "page")]).publish(None, None).unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::InvalidInput, "{err}");
        assert!(err.to_string().contains("index.html"), "{err}");
        assert_eq!(snapshot(&dir), earlier);
        fs::remove_dir_all(dir.join("index.html")).unwrap();
        fs::write(dir.join("thesis.tex"), "my thesis").unwrap();
        let planted =
            json!({"files": ["thesis.tex"], "file_sha256": {"thesis.tex": "00"}, "file_bytes": {"thesis.tex": 9}});
        fs::write(dir.join(MANIFEST), planted.to_string()).unwrap();
        staged(&dir, &[("summary.json", "new")]).publish(None, None).unwrap();
        assert_eq!(fs::read_to_string(dir.join("thesis.tex")).unwrap(), "my thesis");
        let _ = fs::remove_dir_all(&dir);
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
