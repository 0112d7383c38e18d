//! FMI 2.0 statuses and the record of what an FMU logged through the master's logger.

use std::fmt;
use std::sync::Mutex;

use fmi2_export::ffi::{self, fmi2Status};

/// An `fmi2Status` (FMI 2.0.4 §2.1.3); `Other` for a value outside the enumeration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
    Pending,
    Other(u32),
}

impl Status {
    /// The status for the C value.
    pub(crate) fn from_raw(s: fmi2Status) -> Status {
        match s {
            ffi::fmi2OK => Status::Ok,
            ffi::fmi2Warning => Status::Warning,
            ffi::fmi2Discard => Status::Discard,
            ffi::fmi2Error => Status::Error,
            ffi::fmi2Fatal => Status::Fatal,
            ffi::fmi2Pending => Status::Pending,
            other => Status::Other(other),
        }
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Status::Ok => f.write_str("fmi2OK"),
            Status::Warning => f.write_str("fmi2Warning"),
            Status::Discard => f.write_str("fmi2Discard"),
            Status::Error => f.write_str("fmi2Error"),
            Status::Fatal => f.write_str("fmi2Fatal"),
            Status::Pending => f.write_str("fmi2Pending"),
            Status::Other(n) => write!(f, "fmi2Status({n})"),
        }
    }
}

/// One call of the logger, with the message formatted by the C logger (`vsnprintf`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct LogRecord {
    pub(crate) status: Status,
    pub(crate) category: String,
    pub(crate) instance: String,
    pub(crate) message: String,
}

impl fmt::Display for LogRecord {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "[{} {} {}] {}",
            self.status, self.category, self.instance, self.message
        )
    }
}

/// The messages logged for one `componentEnvironment`, in order. Shared between the
/// instance (whose `componentEnvironment` points to it) and whoever inspects it.
#[derive(Debug, Default)]
pub(crate) struct Log(Mutex<Vec<LogRecord>>);

impl Log {
    /// Appends a record (called by the logger sink; never panics).
    pub(crate) fn push(&self, record: LogRecord) {
        self.0
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .push(record);
    }

    /// A copy of every record so far.
    pub(crate) fn records(&self) -> Vec<LogRecord> {
        self.0
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .clone()
    }

    /// The number of records so far.
    pub(crate) fn len(&self) -> usize {
        self.0
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .len()
    }

    /// The records after the first `from`, one per line, for error messages.
    pub(crate) fn since(&self, from: usize) -> String {
        let records = self.records();
        let lines: Vec<String> = records
            .iter()
            .skip(from)
            .map(|r| format!("  {r}"))
            .collect();
        if lines.is_empty() {
            "  (nothing logged)".to_owned()
        } else {
            lines.join("\n")
        }
    }
}
