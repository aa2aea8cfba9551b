//! What tells two sweeps apart: the platform (the target triple and the
//! math library the analytic solver's sin and cos come from), the build of
//! the tool, the bytes of every file a run reads, and every setting of the
//! sweep file that changes a row. `--resume` and `merge` refuse rows of
//! another sweep, and name what differs: the platform, the build or a file
//! (by its name relative to the sweep file).

use crate::io::hex;
pub use crate::io::sha256_hex;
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
    /// The platform ([`platform`]).
    pub platform: String,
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

/// The platform the numbers of a run depend on beside the build: the
/// target triple the tool was built for, and the math library the process
/// runs with (its file name and GNU build ID, or else SHA-256, as mapped
/// into the process: `/proc/self/maps` on Linux), e.g.
/// `x86_64-unknown-linux-gnu, libm.so.6 build-id 1f2e…`. The analytic solver's sin and cos are the platform's
/// (the engine's come from the `libm` crate, built in): one executable on
/// two nodes with different C libraries may compute different bits, so a
/// merge compares the platform too. `libm unknown` where the mapped
/// libraries cannot be read. Computed once per process.
pub fn platform() -> String {
    static PLATFORM: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    PLATFORM
        .get_or_init(|| {
            let target = env!("OCCUPANT_TARGET");
            match math_library() {
                Some((name, identity)) => format!("{target}, {name} {identity}"),
                None => format!("{target}, libm unknown"),
            }
        })
        .clone()
}

/// The math library mapped into this process, by file name and identity
/// (`build-id <hex>`, the GNU build ID its linker wrote from its contents,
/// or `sha256 <hex>` of its bytes when it has none): glibc's `libm`, else
/// (musl, where libc holds the math) the C library.
fn math_library() -> Option<(String, String)> {
    let maps = std::fs::read_to_string("/proc/self/maps").ok()?;
    let mapped: Vec<&Path> = maps
        .lines()
        .filter_map(|line| line.split_whitespace().nth(5))
        .filter(|p| p.starts_with('/'))
        .map(Path::new)
        .collect();
    let named = |prefixes: &[&str]| {
        mapped.iter().find(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| prefixes.iter().any(|pre| n.starts_with(pre)))
        })
    };
    let library =
        named(&["libm.so", "libm-"]).or_else(|| named(&["libc.so", "ld-musl", "libc-"]))?;
    let head = {
        let mut head = Vec::new();
        crate::io::open_regular(library)
            .ok()?
            .take(ELF_HEAD_BYTES)
            .read_to_end(&mut head)
            .ok()?;
        head
    };
    let identity = match gnu_build_id(&head) {
        Some(id) => format!("build-id {}", hex(id)),
        None => format!("sha256 {}", sha256_file(library).ok()?),
    };
    let name = library.file_name()?.to_string_lossy().into_owned();
    Some((name, identity))
}

/// How much of a shared library [`gnu_build_id`] reads: its notes lie just
/// after the program headers, in the first page or two.
const ELF_HEAD_BYTES: u64 = 64 << 10;

/// The GNU build ID (note `NT_GNU_BUILD_ID` of owner "GNU") of a 64-bit
/// little-endian ELF file, from its first bytes `head`; `None` for another
/// kind of file or one without the note within them.
fn gnu_build_id(head: &[u8]) -> Option<&[u8]> {
    let u16_at = |at: usize| -> Option<usize> {
        Some(u16::from_le_bytes(head.get(at..at + 2)?.try_into().ok()?) as usize)
    };
    let u32_at = |at: usize| -> Option<usize> {
        Some(u32::from_le_bytes(head.get(at..at + 4)?.try_into().ok()?) as usize)
    };
    let u64_at = |at: usize| -> Option<usize> {
        usize::try_from(u64::from_le_bytes(head.get(at..at + 8)?.try_into().ok()?)).ok()
    };
    // "\x7fELF", 64-bit, little-endian
    if head.get(..6)? != b"\x7fELF\x02\x01" {
        return None;
    }
    let (phoff, phentsize, phnum) = (u64_at(0x20)?, u16_at(0x36)?, u16_at(0x38)?);
    const PT_NOTE: usize = 4;
    const NT_GNU_BUILD_ID: usize = 3;
    let align4 = |n: usize| n.checked_add(3).map(|n| n & !3);
    for k in 0..phnum {
        let ph = phoff.checked_add(k.checked_mul(phentsize)?)?;
        if u32_at(ph)? != PT_NOTE {
            continue;
        }
        let (offset, size) = (u64_at(ph + 0x08)?, u64_at(ph + 0x20)?);
        let end = offset.checked_add(size)?;
        let mut at = offset;
        while at.checked_add(12)? <= end {
            let (namesz, descsz, kind) = (u32_at(at)?, u32_at(at + 4)?, u32_at(at + 8)?);
            let name_at = at + 12;
            let desc_at = name_at.checked_add(align4(namesz)?)?;
            let next = desc_at.checked_add(align4(descsz)?)?;
            if kind == NT_GNU_BUILD_ID && head.get(name_at..name_at + namesz)? == b"GNU\0" {
                return head.get(desc_at..desc_at.checked_add(descsz)?);
            }
            at = next;
        }
    }
    None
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

/// The first difference between two sweeps' platforms, builds and inputs
/// (each given as (platform, build, inputs)), in words; `None` when they
/// agree (so they differ only in the sweep's settings).
pub fn difference(
    (platform_a, build_a, inputs_a): (&str, &str, &[Input]),
    (platform_b, build_b, inputs_b): (&str, &str, &[Input]),
) -> Option<String> {
    if platform_a != platform_b {
        let name = |p: &str| {
            if p.is_empty() {
                "none recorded".to_owned()
            } else {
                format!("`{p}`")
            }
        };
        return Some(format!(
            "the platform differs ({} against {}): the analytic solver's sin and cos come from the platform's math library, so parts computed on different platforms may differ in their last bits; every part must come from the same platform",
            name(platform_a),
            name(platform_b)
        ));
    }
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
        let p = "x86_64-unknown-linux-gnu, libm.so.6 sha256 00";
        assert_eq!(difference((p, "x", &a), (p, "x", &a)), None);
        assert!(
            difference((p, "x", &a), (p, "y", &a))
                .unwrap()
                .contains("build")
        );
        assert!(
            difference((p, "x", &a), (p, "x", &b))
                .unwrap()
                .contains("`pulse.csv` differs")
        );
        assert!(
            difference((p, "x", &a), (p, "x", &a[..1]))
                .unwrap()
                .contains("pulse.csv")
        );
        // the platform first: another one is named whatever else differs
        let other = "aarch64-unknown-linux-gnu, libm.so.6 sha256 11";
        let d = difference((p, "x", &a), (other, "y", &b)).unwrap();
        assert!(
            d.contains("the platform differs") && d.contains(other),
            "{d}"
        );
        let d = difference(("", "x", &a), (p, "x", &a)).unwrap();
        assert!(d.contains("none recorded"), "{d}");
    }

    #[test]
    fn the_platform_names_the_target_and_the_mapped_math_library() {
        let p = platform();
        assert!(p.starts_with(env!("OCCUPANT_TARGET")), "{p}");
        #[cfg(all(target_os = "linux", target_env = "gnu"))]
        {
            // the libm this process runs with, its build ID found by a
            // plain scan for the note's header (namesz 4, type 3, "GNU\0")
            let maps = std::fs::read_to_string("/proc/self/maps").unwrap();
            let libm = maps
                .lines()
                .filter_map(|l| l.split_whitespace().nth(5))
                .find(|p| p.contains("/libm.so"))
                .expect("glibc's libm is mapped");
            let bytes = std::fs::read(libm).unwrap();
            let at = bytes
                .windows(16)
                .position(|w| w[..4] == [4, 0, 0, 0] && w[8..] == *b"\x03\0\0\0GNU\0")
                .expect("glibc's libm has a build ID");
            let len = u32::from_le_bytes(bytes[at + 4..at + 8].try_into().unwrap()) as usize;
            let want = hex(&bytes[at + 16..at + 16 + len]);
            assert!(
                p.ends_with(&format!("build-id {want}")),
                "{p} against {libm}"
            );
        }
    }

    #[test]
    fn a_build_id_is_read_only_from_a_well_formed_note() {
        // a minimal ELF64 header with one PT_NOTE program header
        let mut elf = vec![0u8; 0x40 + 0x38];
        elf[..6].copy_from_slice(b"\x7fELF\x02\x01");
        elf[0x20..0x28].copy_from_slice(&0x40u64.to_le_bytes()); // e_phoff
        elf[0x36..0x38].copy_from_slice(&0x38u16.to_le_bytes()); // e_phentsize
        elf[0x38..0x3a].copy_from_slice(&1u16.to_le_bytes()); // e_phnum
        let note_at = elf.len() as u64;
        let mut note = Vec::new();
        for v in [4u32, 5, 3] {
            note.extend(v.to_le_bytes());
        }
        note.extend(b"GNU\0");
        note.extend([0xab, 0xcd, 0xef, 0x01, 0x23, 0, 0, 0]); // 5 bytes, padded
        elf[0x40..0x44].copy_from_slice(&4u32.to_le_bytes()); // PT_NOTE
        elf[0x48..0x50].copy_from_slice(&note_at.to_le_bytes());
        elf[0x60..0x68].copy_from_slice(&(note.len() as u64).to_le_bytes());
        elf.extend(&note);
        assert_eq!(
            gnu_build_id(&elf),
            Some(&[0xab, 0xcd, 0xef, 0x01, 0x23][..])
        );
        // another owner, a cut note, another kind of file: none
        let mut other = elf.clone();
        other[note_at as usize + 12] = b'X';
        assert_eq!(gnu_build_id(&other), None);
        assert_eq!(gnu_build_id(&elf[..elf.len() - 6]), None);
        assert_eq!(gnu_build_id(b"#!/bin/sh\n"), None);
        // a note size past the end of the file
        let mut long = elf.clone();
        long[0x60..0x68].copy_from_slice(&u64::MAX.to_le_bytes());
        assert_eq!(gnu_build_id(&long), None);
    }
}
