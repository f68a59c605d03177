//! Output directories: every file is written atomically, and a run's files appear
//! only when the run is complete.
//!
//! Files are first written into a staging directory beside the target,
//! `DIR/.vbi-partial-<pid>/`. When every result is computed they are renamed into
//! `DIR` one by one (a rename is atomic on one filesystem), with `manifest.json` last.
//! The `manifest.json` of an earlier run is removed before the first rename, and the new
//! one lists the SHA-256 of every file. A run that is killed therefore leaves no
//! truncated file: at most a `.vbi-partial-*` directory, clearly marked partial, and
//! either no `manifest.json` or the earlier one with the earlier files untouched.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use serde_json::json;

/// Collects a run's files and publishes them together.
pub struct OutputDir {
    target: PathBuf,
    staging: PathBuf,
    files: Vec<String>,
}

impl OutputDir {
    /// Prepare `target` (created if missing) and a fresh staging directory inside it.
    pub fn create(target: &Path) -> std::io::Result<Self> {
        fs::create_dir_all(target)?;
        let staging = target.join(format!(".vbi-partial-{}", std::process::id()));
        if staging.exists() {
            fs::remove_dir_all(&staging)?;
        }
        fs::create_dir_all(&staging)?;
        Ok(Self { target: target.to_path_buf(), staging, files: Vec::new() })
    }

    /// Stage one file.
    pub fn write(&mut self, name: &str, bytes: &[u8]) -> std::io::Result<()> {
        let path = self.staging.join(name);
        let mut f = fs::File::create(&path)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        if !self.files.iter().any(|n| n == name) {
            self.files.push(name.to_string());
        }
        Ok(())
    }

    /// Move every staged file into place, then write `manifest.json` (atomically) with
    /// the file list, the scenario text and hash, the vbi version and the seed.
    pub fn publish(self, scenario_text: Option<&str>, seed: Option<u64>) -> std::io::Result<()> {
        // A manifest of an earlier run must not vouch for a mix of its files and ours if
        // we are killed between two renames: remove it first (a directory without
        // manifest.json is incomplete).
        match fs::remove_file(self.target.join("manifest.json")) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(e),
            _ => {}
        }
        let mut file_sha256 = serde_json::Map::new();
        for name in &self.files {
            let bytes = fs::read(self.staging.join(name))?;
            file_sha256.insert(name.clone(), json!(sha256_hex_bytes(&bytes)));
        }
        for name in &self.files {
            fs::rename(self.staging.join(name), self.target.join(name))?;
        }
        let manifest = json!({
            "vbi_version": env!("CARGO_PKG_VERSION"),
            "files": self.files,
            "file_sha256": file_sha256,
            "seed": seed,
            "scenario_sha256": scenario_text.map(sha256_hex),
            "scenario": scenario_text,
        });
        let text = serde_json::to_string_pretty(&manifest).expect("JSON of plain values");
        write_atomic(&self.target.join("manifest.json"), text.as_bytes())?;
        let _ = fs::remove_dir_all(&self.staging);
        Ok(())
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        // On an error path the staging directory is removed; on a kill it stays,
        // clearly named partial.
        let _ = fs::remove_dir_all(&self.staging);
    }
}

/// Write `bytes` to `path` through a temporary file in the same directory and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    fs::rename(&tmp, path)
}

/// SHA-256 of a text, hex (a small self-contained implementation, FIPS 180-4).
pub fn sha256_hex(text: &str) -> String {
    sha256_hex_bytes(text.as_bytes())
}

/// SHA-256 of bytes, hex.
pub fn sha256_hex_bytes(bytes: &[u8]) -> String {
    const K: [u32; 64] = [
        0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4, 0xab1c5ed5, 0xd807aa98,
        0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe, 0x9bdc06a7, 0xc19bf174, 0xe49b69c1, 0xefbe4786,
        0x0fc19dc6, 0x240ca1cc, 0x2de92c6f, 0x4a7484aa, 0x5cb0a9dc, 0x76f988da, 0x983e5152, 0xa831c66d, 0xb00327c8,
        0xbf597fc7, 0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967, 0x27b70a85, 0x2e1b2138, 0x4d2c6dfc, 0x53380d13,
        0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85, 0xa2bfe8a1, 0xa81a664b, 0xc24b8b70, 0xc76c51a3, 0xd192e819,
        0xd6990624, 0xf40e3585, 0x106aa070, 0x19a4c116, 0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a,
        0x5b9cca4f, 0x682e6ff3, 0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7,
        0xc67178f2,
    ];
    let mut h: [u32; 8] =
        [0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a, 0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19];
    let mut msg = bytes.to_vec();
    let bit_len = (msg.len() as u64).wrapping_mul(8);
    msg.push(0x80);
    while msg.len() % 64 != 56 {
        msg.push(0);
    }
    msg.extend_from_slice(&bit_len.to_be_bytes());
    for chunk in msg.chunks(64) {
        let mut w = [0u32; 64];
        for i in 0..16 {
            w[i] = u32::from_be_bytes([chunk[4 * i], chunk[4 * i + 1], chunk[4 * i + 2], chunk[4 * i + 3]]);
        }
        for i in 16..64 {
            let s0 = w[i - 15].rotate_right(7) ^ w[i - 15].rotate_right(18) ^ (w[i - 15] >> 3);
            let s1 = w[i - 2].rotate_right(17) ^ w[i - 2].rotate_right(19) ^ (w[i - 2] >> 10);
            w[i] = w[i - 16].wrapping_add(s0).wrapping_add(w[i - 7]).wrapping_add(s1);
        }
        let mut v = h;
        for i in 0..64 {
            let s1 = v[4].rotate_right(6) ^ v[4].rotate_right(11) ^ v[4].rotate_right(25);
            let ch = (v[4] & v[5]) ^ (!v[4] & v[6]);
            let t1 = v[7].wrapping_add(s1).wrapping_add(ch).wrapping_add(K[i]).wrapping_add(w[i]);
            let s0 = v[0].rotate_right(2) ^ v[0].rotate_right(13) ^ v[0].rotate_right(22);
            let maj = (v[0] & v[1]) ^ (v[0] & v[2]) ^ (v[1] & v[2]);
            let t2 = s0.wrapping_add(maj);
            v = [t1.wrapping_add(t2), v[0], v[1], v[2], v[3].wrapping_add(t1), v[4], v[5], v[6]];
        }
        for i in 0..8 {
            h[i] = h[i].wrapping_add(v[i]);
        }
    }
    h.iter().map(|x| format!("{x:08x}")).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// FIPS 180-4 test vectors ("abc" and the empty string).
    #[test]
    fn sha256_matches_fips_vectors() {
        assert_eq!(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
        assert_eq!(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    }
}
