//! Link arguments of the package's binaries (`asmc`, `asmc-controller`, `asmc-plant`).
//!
//! `-no-pie`: the binaries are linked at a fixed address, so the dynamic loader applies none
//! of the ~2,800 relative relocations a position-independent `asmc` carries (its vtables,
//! string tables and clap's static data) and the process copies fewer of its pages on write.
//! A whole `asmc run` costs ~40 K fewer instructions and ~14 fewer page faults (README,
//! "Against scipy"). The code is compiled as before (position-independent, so only the link
//! changes); the cost is address-space randomisation of the binary's own image (the libraries,
//! stack and heap are still randomised). The library, tests and benches are unaffected.
fn main() {
    if std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("linux") {
        println!("cargo:rustc-link-arg-bins=-no-pie");
    }
}
