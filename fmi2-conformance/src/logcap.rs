//! Capture of the FMU's log messages.
//!
//! The FMU calls fmi-sys's C `callback_logger_handler` (which `vsnprintf`s the message as
//! real importers do) and that forwards to the `log` crate, on the calling thread. A
//! thread-local buffer keeps the tests of one binary (run in parallel threads) apart.

use std::cell::RefCell;
use std::sync::Once;

/// One message as the master received it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Record {
    pub level: log::Level,
    /// The instance name the FMU passed.
    pub target: String,
    pub message: String,
}

thread_local! {
    static RECORDS: RefCell<Vec<Record>> = const { RefCell::new(Vec::new()) };
}

struct Capture;

impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata<'_>) -> bool {
        true
    }
    fn log(&self, record: &log::Record<'_>) {
        let r = Record {
            level: record.level(),
            target: record.target().to_string(),
            message: record.args().to_string(),
        };
        // Ignore messages logged while the thread-local is being torn down.
        let _ = RECORDS.try_with(|v| v.borrow_mut().push(r));
    }
    fn flush(&self) {}
}

static CAPTURE: Capture = Capture;
static INSTALL: Once = Once::new();

/// Installs the capture as the process's logger (once; another logger already installed by
/// the host test is a setup error the driver reports).
pub(crate) fn install() -> bool {
    INSTALL.call_once(|| {
        if log::set_logger(&CAPTURE).is_ok() {
            log::set_max_level(log::LevelFilter::Trace);
        }
    });
    log::max_level() == log::LevelFilter::Trace
}

/// The messages logged on this thread since the last call.
pub(crate) fn take() -> Vec<Record> {
    RECORDS.with(|v| std::mem::take(&mut *v.borrow_mut()))
}
