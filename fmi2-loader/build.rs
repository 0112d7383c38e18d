//! Compiles the C variadic FMI logger (`src/logger.c`) with the `cc` crate, which picks the
//! target's C compiler (`x86_64-w64-mingw32-gcc` for `x86_64-pc-windows-gnu`).

fn main() {
    println!("cargo::rerun-if-changed=src/logger.c");
    let mut build = cc::Build::new();
    build
        .file("src/logger.c")
        .warnings(true)
        .extra_warnings(true);
    if std::env::var("CARGO_CFG_TARGET_ENV").as_deref() == Ok("gnu")
        && std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("windows")
    {
        // The C99 vsnprintf of mingw-w64 (returns the needed length), not msvcrt's.
        build.define("__USE_MINGW_ANSI_STDIO", "1");
    }
    build.compile("fmi2_loader_logger");
}
