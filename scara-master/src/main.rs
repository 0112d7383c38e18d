//! `scara-master`: runs the packaged FMUs through the `fmi` crate's importer and prints CSV
//! (the command line: [`scara_master::cli`], `scara-master --help`).

fn main() -> std::process::ExitCode {
    scara_master::cli::main()
}
