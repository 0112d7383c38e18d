//! Capture of the FMU's log messages.
//!
//! The FMU calls the importer's C variadic logger (`fmi2-loader`, which `vsnprintf`s the
//! message as real importers do); the driver's instances pass a NULL (or opaque)
//! `componentEnvironment`, so every message lands in the importer's log of the calling
//! thread, which keeps the tests of one binary (run in parallel threads) apart. Each record
//! gets the `log` level an importer gives its status (as `fmi-sys` does: fmi2OK Info,
//! fmi2Warning Warn, fmi2Discard Trace, fmi2Error and fmi2Fatal Error).

use fmi2_loader::Status;

/// One message as the master received it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Record {
    pub level: log::Level,
    /// The instance name the FMU passed.
    pub target: String,
    pub message: String,
}

/// Nothing to install: the importer's logger writes into the thread's log. Kept for the
/// driver's setup check.
pub(crate) fn install() -> bool {
    true
}

/// The messages logged on this thread since the last call. An empty message is not counted
/// as logged (no importer shows it; `fmi-sys`'s logger drops it).
pub(crate) fn take() -> Vec<Record> {
    fmi2_loader::take_thread_log()
        .into_iter()
        .filter(|r| !r.message.is_empty())
        .map(|r| Record {
            level: match r.status {
                Status::Ok => log::Level::Info,
                Status::Warning => log::Level::Warn,
                Status::Discard => log::Level::Trace,
                Status::Error | Status::Fatal => log::Level::Error,
                Status::Pending | Status::Other(_) => log::Level::Debug,
            },
            target: r.instance,
            message: r.message,
        })
        .collect()
}
