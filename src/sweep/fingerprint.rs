//! What tells two sweeps apart: the build of the tool, the bytes of every
//! file a run reads, and every setting of the sweep file that changes a
//! row. `--resume` and `merge` refuse rows of another sweep, and name what
//! differs: a file (by its name relative to the sweep file) or the build.

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::io::Read;
use std::path::{Path, PathBuf};

/// The largest input file hashed \[bytes\]: far above what any reader of
/// the tool takes (64 MiB at most), so a file that passed its reader and
/// is larger now changed since.
pub const MAX_HASHED_BYTES: u64 = 1 << 30;
/// The largest executable hashed for the build \[bytes\].
pub const MAX_EXECUTABLE_BYTES: u64 = 4 << 30;

/// The fingerprint of a sweep and what it covers.
#[derive(Clone, Debug, PartialEq)]
pub struct Fingerprint {
    /// SHA-256 (hex) of the build, the inputs' bytes and the sweep's
    /// settings: see [`SweepSummary::fingerprint`](super::summary::SweepSummary::fingerprint).
    pub value: String,
    /// SHA-256 of the running executable.
    pub build: String,
    /// Every file the sweep and its runs read, in the order first read.
    pub inputs: Vec<Input>,
    /// Where each input was read, for checking it again after the runs.
    pub paths: Vec<PathBuf>,
}

/// One file a run reads, as `summary.json` lists it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Input {
    /// The file as the sweep reaches it, relative to the sweep file's
    /// folder (the sweep file by its own name).
    pub file: String,
    /// SHA-256 of its bytes, lower-case hex.
    pub sha256: String,
}

/// SHA-256 of everything `reader` yields, at most `cap` bytes, in hex;
/// `None` when there is more.
fn sha256_capped(reader: impl Read, cap: u64) -> std::io::Result<Option<String>> {
    let mut hasher = Sha256::new();
    let mut reader = reader.take(cap + 1);
    let mut buffer = vec![0u8; 1 << 16];
    let mut total = 0u64;
    loop {
        let n = reader.read(&mut buffer)?;
        if n == 0 {
            break;
        }
        total += n as u64;
        hasher.update(&buffer[..n]);
    }
    if total > cap {
        return Ok(None);
    }
    Ok(Some(hex(&hasher.finalize())))
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// SHA-256 of `text`, in hex.
pub fn sha256_hex(text: &[u8]) -> String {
    hex(&Sha256::digest(text))
}

/// SHA-256 of a regular file's bytes, in hex (a FIFO or device is refused
/// by [`crate::io::open_regular`]).
pub fn sha256_file(path: &Path) -> std::io::Result<String> {
    let file = crate::io::open_regular(path)?;
    sha256_capped(file, MAX_HASHED_BYTES)?.ok_or_else(|| {
        std::io::Error::other(format!(
            "larger than {MAX_HASHED_BYTES} bytes: it grew after it was read"
        ))
    })
}

/// The build of the running tool: SHA-256 of its executable, as the
/// process runs it (`/proc/self/exe` on Linux, so a binary replaced on disk
/// meanwhile is not the one hashed), computed once per process.
pub fn build() -> Result<String, String> {
    static BUILD: std::sync::OnceLock<Result<String, String>> = std::sync::OnceLock::new();
    BUILD
        .get_or_init(|| {
            let exe = if Path::new("/proc/self/exe").exists() {
                PathBuf::from("/proc/self/exe")
            } else {
                std::env::current_exe().map_err(|e| format!("cannot find the executable: {e}"))?
            };
            let file = std::fs::File::open(&exe)
                .map_err(|e| format!("{}: cannot read the executable: {e}", exe.display()))?;
            sha256_capped(file, MAX_EXECUTABLE_BYTES)
                .map_err(|e| format!("{}: cannot read the executable: {e}", exe.display()))?
                .ok_or_else(|| {
                    format!(
                        "{}: the executable is larger than {MAX_EXECUTABLE_BYTES} bytes",
                        exe.display()
                    )
                })
        })
        .clone()
}

/// `path` as `summary.json` names it: relative to the sweep file's folder
/// `root` when it is under it (so shards run from different folders name
/// their inputs alike).
pub fn input_name(path: &Path, root: &Path) -> String {
    let rel = if root.as_os_str().is_empty() {
        path
    } else {
        path.strip_prefix(root).unwrap_or(path)
    };
    rel.to_string_lossy().into_owned()
}

/// The first difference between two sweeps' builds and inputs, in words;
/// `None` when they agree (so they differ only in the sweep's settings).
pub fn difference(
    (build_a, inputs_a): (&str, &[Input]),
    (build_b, inputs_b): (&str, &[Input]),
) -> Option<String> {
    if build_a != build_b {
        return Some(format!(
            "the build differs (the executable's SHA-256 {} against {}): every part must come from the same build of the tool",
            short(build_a),
            short(build_b)
        ));
    }
    for (a, b) in inputs_a.iter().zip(inputs_b) {
        if a.file != b.file {
            return Some(format!(
                "the inputs differ: `{}` against `{}`",
                a.file, b.file
            ));
        }
        if a.sha256 != b.sha256 {
            return Some(format!(
                "the file `{}` differs (SHA-256 {} against {})",
                a.file,
                short(&a.sha256),
                short(&b.sha256)
            ));
        }
    }
    if inputs_a.len() != inputs_b.len() {
        let (longer, extra) = if inputs_a.len() > inputs_b.len() {
            ("the first", &inputs_a[inputs_b.len()])
        } else {
            ("the second", &inputs_b[inputs_a.len()])
        };
        return Some(format!(
            "the inputs differ: only {longer} reads `{}`",
            extra.file
        ));
    }
    None
}

/// The first 16 hex digits of a hash, for messages.
fn short(hash: &str) -> &str {
    hash.get(..16).unwrap_or(hash)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sha256_matches_the_fips_180_2_example() {
        // FIPS 180-2, appendix B.1: SHA-256("abc")
        assert_eq!(
            sha256_capped(&b"abc"[..], 3).unwrap().unwrap(),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
        assert_eq!(
            sha256_capped(&b"abcd"[..], 3).unwrap(),
            None,
            "over the cap"
        );
    }

    #[test]
    fn the_first_difference_is_named() {
        let i = |f: &str, h: &str| Input {
            file: f.to_owned(),
            sha256: h.to_owned(),
        };
        let a = [i("sweep.toml", "11"), i("pulse.csv", "22")];
        let b = [i("sweep.toml", "11"), i("pulse.csv", "33")];
        assert_eq!(difference(("x", &a), ("x", &a)), None);
        assert!(difference(("x", &a), ("y", &a)).unwrap().contains("build"));
        assert!(
            difference(("x", &a), ("x", &b))
                .unwrap()
                .contains("`pulse.csv` differs")
        );
        assert!(
            difference(("x", &a), ("x", &a[..1]))
                .unwrap()
                .contains("pulse.csv")
        );
    }
}
