//! Records the target triple the tool is built for (`OCCUPANT_TARGET`),
//! which a sweep's fingerprint names: parts computed on different
//! platforms are never merged (src/sweep/fingerprint.rs).

fn main() {
    let target = std::env::var("TARGET").unwrap_or_else(|_| "unknown".to_owned());
    println!("cargo:rustc-env=OCCUPANT_TARGET={target}");
    println!("cargo:rerun-if-changed=build.rs");
}
