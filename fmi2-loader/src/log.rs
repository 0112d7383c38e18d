//! FMI 2.0 statuses as a Rust enum, the record of what an FMU logged through the importer's
//! C logger, and the error of a failed call (safe code).
//!
//! Where a message goes is decided by the `componentEnvironment` the importer passed to
//! `fmi2Instantiate` (`call.rs`): the [`Log`] of the instance (what [`crate::Instance`]s made
//! by [`crate::Library::instantiate`] use), or the calling thread's log
//! ([`take_thread_log`]; the raw escape hatch's [`crate::raw::Environment::Thread`] and
//! [`crate::raw::Environment::Opaque`]).

use std::cell::RefCell;
use std::fmt;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use fmi2_export::ffi::{self, fmi2Status};

/// An `fmi2Status` (FMI 2.0.4 §2.1.3); `Other` for a value outside the enumeration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Status {
    /// `fmi2OK`.
    Ok,
    /// `fmi2Warning`.
    Warning,
    /// `fmi2Discard`.
    Discard,
    /// `fmi2Error`.
    Error,
    /// `fmi2Fatal`.
    Fatal,
    /// `fmi2Pending`.
    Pending,
    /// A value that is no `fmi2Status`.
    Other(u32),
}

impl Status {
    /// The status for the C value.
    #[inline]
    pub fn from_raw(s: fmi2Status) -> Status {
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

    /// The C value.
    pub fn to_raw(self) -> fmi2Status {
        match self {
            Status::Ok => ffi::fmi2OK,
            Status::Warning => ffi::fmi2Warning,
            Status::Discard => ffi::fmi2Discard,
            Status::Error => ffi::fmi2Error,
            Status::Fatal => ffi::fmi2Fatal,
            Status::Pending => ffi::fmi2Pending,
            Status::Other(n) => n,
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

/// One call of the logger, with the message formatted by the C logger (`vsnprintf`); a NULL
/// string of the FMU is `(NULL)`, text that is not UTF-8 is converted lossily.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LogRecord {
    /// The status the FMU passed.
    pub status: Status,
    /// The log category.
    pub category: String,
    /// The instance name the FMU passed.
    pub instance: String,
    /// The formatted message.
    pub message: String,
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

/// The messages logged for one instance, in order. Shared between the FMU's callbacks (its
/// `componentEnvironment` points to it) and whoever inspects it.
#[derive(Debug, Default)]
pub struct Log {
    records: Mutex<Vec<LogRecord>>,
    /// `records.len()`, readable without the lock (one load per call of an [`crate::Instance`],
    /// to know where "the log since the call" starts).
    len: AtomicUsize,
}

impl Log {
    /// Appends a record (called by the logger sink; never panics).
    pub fn push(&self, record: LogRecord) {
        let mut records = self
            .records
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        records.push(record);
        self.len.store(records.len(), Ordering::Release);
    }

    /// A copy of every record so far.
    pub fn records(&self) -> Vec<LogRecord> {
        self.since(0)
    }

    /// A copy of the records after the first `from`.
    pub fn since(&self, from: usize) -> Vec<LogRecord> {
        let records = self
            .records
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        records.get(from..).map_or_else(Vec::new, <[_]>::to_vec)
    }

    /// The records so far, removed from the log.
    pub fn take(&self) -> Vec<LogRecord> {
        let mut records = self
            .records
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        self.len.store(0, Ordering::Release);
        std::mem::take(&mut *records)
    }

    /// The number of records so far.
    #[inline]
    pub fn len(&self) -> usize {
        self.len.load(Ordering::Acquire)
    }

    /// True if nothing was logged (or everything was taken).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The records after the first `from`, one per line, indented, for error messages;
    /// `  (nothing logged)` if there are none.
    pub fn text_since(&self, from: usize) -> String {
        show(&self.since(from))
    }
}

/// `records` one per line, indented; `  (nothing logged)` if there are none.
pub fn show(records: &[LogRecord]) -> String {
    if records.is_empty() {
        return "  (nothing logged)".to_owned();
    }
    let lines: Vec<String> = records.iter().map(|r| format!("  {r}")).collect();
    lines.join("\n")
}

thread_local! {
    static THREAD_LOG: RefCell<Vec<LogRecord>> = const { RefCell::new(Vec::new()) };
}

/// Appends to the calling thread's log (messages logged while the thread-local is being torn
/// down are dropped).
pub(crate) fn push_thread(record: LogRecord) {
    let _ = THREAD_LOG.try_with(|v| v.borrow_mut().push(record));
}

/// The messages logged on this thread, through instances whose environment is
/// [`crate::raw::Environment::Thread`] or [`crate::raw::Environment::Opaque`], since the last
/// call; oldest first. (The FMUs log on the thread that called them.)
pub fn take_thread_log() -> Vec<LogRecord> {
    THREAD_LOG.with(|v| std::mem::take(&mut *v.borrow_mut()))
}

/// A call of an FMU that did not return `fmi2OK` (or could not be made): the instance, the
/// function, the status and what the FMU logged for the instance from the start of the call.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CallError(Box<CallErrorInner>);

#[derive(Debug, Clone, PartialEq, Eq)]
struct CallErrorInner {
    instance: String,
    function: &'static str,
    status: Option<Status>,
    detail: String,
    log: Vec<LogRecord>,
}

impl CallError {
    /// The error of `function` on `instance`: the status it returned (`None`: it returned NULL
    /// or was not called, `detail` says why) and the messages logged since the call began.
    pub fn new(
        instance: &str,
        function: &'static str,
        status: Option<Status>,
        detail: String,
        log: Vec<LogRecord>,
    ) -> CallError {
        CallError(Box::new(CallErrorInner {
            instance: instance.to_owned(),
            function,
            status,
            detail,
            log,
        }))
    }

    /// The instance name.
    pub fn instance(&self) -> &str {
        &self.0.instance
    }

    /// The FMI function, e.g. `fmi2DoStep`.
    pub fn function(&self) -> &'static str {
        self.0.function
    }

    /// The status the function returned; `None` if it returned NULL (`fmi2Instantiate`) or was
    /// not called (an argument the importer refused, e.g. an FMU state of another instance).
    pub fn status(&self) -> Option<Status> {
        self.0.status
    }

    /// What the FMU logged for the instance since the call began.
    pub fn log(&self) -> &[LogRecord] {
        &self.0.log
    }
}

impl fmt::Display for CallError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let e = &self.0;
        write!(f, "{}: {}", e.instance, e.function)?;
        match e.status {
            Some(s) => write!(f, " returned {s}")?,
            None => write!(f, " failed")?,
        }
        if !e.detail.is_empty() {
            write!(f, " ({})", e.detail)?;
        }
        write!(f, "; logged:\n{}", show(&e.log))
    }
}

impl std::error::Error for CallError {}

/// The error's text ([`fmt::Display`]), for callers whose errors are `String`s.
impl From<CallError> for String {
    fn from(e: CallError) -> String {
        e.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statuses_round_trip_and_print_their_c_names() {
        for (raw, name) in [
            (0, "fmi2OK"),
            (1, "fmi2Warning"),
            (2, "fmi2Discard"),
            (3, "fmi2Error"),
            (4, "fmi2Fatal"),
            (5, "fmi2Pending"),
            (6, "fmi2Status(6)"),
        ] {
            let s = Status::from_raw(raw);
            assert_eq!(s.to_raw(), raw);
            assert_eq!(s.to_string(), name);
        }
    }

    #[test]
    fn a_call_error_names_instance_function_status_and_log() {
        let log = Log::default();
        log.push(LogRecord {
            status: Status::Ok,
            category: "logAll".into(),
            instance: "p".into(),
            message: "before".into(),
        });
        let from = log.len();
        log.push(LogRecord {
            status: Status::Error,
            category: "logStatusError".into(),
            instance: "p".into(),
            message: "fmi2DoStep: h = 0".into(),
        });
        let e = CallError::new(
            "p",
            "fmi2DoStep",
            Some(Status::Error),
            String::new(),
            log.since(from),
        );
        assert_eq!(
            e.to_string(),
            "p: fmi2DoStep returned fmi2Error; logged:\n  [fmi2Error logStatusError p] fmi2DoStep: h = 0"
        );
        assert_eq!(log.take().len(), 2);
        assert!(log.is_empty());
        let e = CallError::new("q", "fmi2Instantiate", None, "returned NULL".into(), vec![]);
        assert_eq!(
            e.to_string(),
            "q: fmi2Instantiate failed (returned NULL); logged:\n  (nothing logged)"
        );
    }
}
