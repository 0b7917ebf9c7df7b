//! Link arguments of the package's binaries (`asmc`, `asmc-controller`, `asmc-plant`), for a
//! shorter process start-up (README, "Against scipy"); the library, tests and benches, and the
//! crates that depend on this one, are linked as before.
//!
//! - `-no-pie`: the binaries are linked at a fixed address, so the dynamic loader applies none
//!   of the ~2,800 relative relocations a position-independent `asmc` carries (its vtables,
//!   string tables and clap's static data) and the process copies fewer of its pages on write:
//!   ~40 K instructions and ~14 page faults fewer per `asmc run`. The code is compiled as
//!   before (position-independent); the cost is address-space randomisation of the binary's
//!   own image (the libraries, stack and heap are still randomised).
//! - The unwinder linked statically (GNU toolchain): std asks for `-lgcc_s`, the shared
//!   unwinder, whose loading and CPU-feature constructor cost ~0.08 ms per process on the
//!   virtual machine of the measurements (its CPUID instructions trap to the hypervisor). A
//!   directory searched first holds the toolchain's static unwinder, `libgcc_eh.a`, under the
//!   name `libgcc_s.a`, so `-lgcc_s` links it into the binary (what `-static-libgcc` does for a
//!   C program; Rust's `crt-static` links the same archive). Where the toolchain has no
//!   `libgcc_eh.a` the binaries keep the shared one.
use std::path::PathBuf;
use std::process::Command;

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed=CC");
    let var = |k: &str| std::env::var(k).unwrap_or_default();
    if var("CARGO_CFG_TARGET_OS") != "linux" {
        return;
    }
    println!("cargo:rustc-link-arg-bins=-no-pie");
    if var("CARGO_CFG_TARGET_ENV") == "gnu" {
        if let Some(dir) = static_unwinder_dir() {
            println!("cargo:rustc-link-arg-bins=-L{}", dir.display());
        }
    }
}

/// A directory holding the C toolchain's `libgcc_eh.a` as `libgcc_s.a`, or `None` if the
/// toolchain does not say where it is.
fn static_unwinder_dir() -> Option<PathBuf> {
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let out = Command::new(cc)
        .arg("-print-file-name=libgcc_eh.a")
        .output()
        .ok()?;
    let archive = PathBuf::from(String::from_utf8(out.stdout).ok()?.trim());
    // The compiler prints the bare name when it has no such file.
    if !out.status.success() || !archive.is_absolute() || !archive.is_file() {
        return None;
    }
    let dir = PathBuf::from(std::env::var_os("OUT_DIR")?).join("static-unwinder");
    std::fs::create_dir_all(&dir).ok()?;
    std::fs::copy(&archive, dir.join("libgcc_s.a")).ok()?;
    Some(dir)
}
