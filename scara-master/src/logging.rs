//! The `log` backend of the master.
//!
//! The importer's FMU logger (`fmi-sys` `callback_log`) turns every FMU message into a
//! `log::Record` with the instance name as target and module path `logger` (docs/design/fmi2-export.md
//! §14: OK → Info, Warning → Warn, Discard → Trace, Error/Fatal → Error). [`init`] installs
//! a logger that
//!
//! - prints every FMU message of status Warning, Discard, Error or Fatal to stderr, whatever
//!   `RUST_LOG` says: `<instance> [<status>]: <message>` ([`fmu_line`]), e.g. `plant
//!   [Discard]: fmi2DoStep: step from t = 0.2 with h = 0.02 failed: …`;
//! - hands everything else (the FMUs' OK messages, the `fmi` crate's own records) to
//!   `env_logger` (filter from `RUST_LOG`, default `warn`);
//! - keeps every FMU message, whatever the filter, so that tests can check what an instance
//!   logged with [`take_messages`], and the command line can quote it ([`last_failure`]).
//!
//! A message of status Discard (the FMU refused a step: a closed loop that diverged) is held
//! back until the next FMU message or [`flush_pending`]: the command line's one-line failure
//! quotes it ([`quote_last_failure`]), and then it is not printed a second time.
//!
//! Both write through `eprint!`, so that libtest captures them.
//!
//! The `fmi` crate's FMI 3.0 logger (`fmi::fmi3::logger::callback_log`) makes its records
//! differently: module path `fmu`, the log category as target, Discard as Warn, and no
//! instance name (the importer passes no instance environment). Its records are FMU messages
//! too: Warning and Discard told apart by the category (`fmi3_message`), the instance the one
//! whose FMI 3.0 call is running on this thread
//! (`in_fmi3_call`, which the slaves wrap around each call: an FMU logs only from inside a
//! call).

use std::{
    cell::{Cell, RefCell},
    sync::{
        Mutex, MutexGuard, Once,
        atomic::{AtomicBool, Ordering},
    },
};

use log::{Level, LevelFilter, Log, Metadata, Record};

/// One message an FMU instance sent to the master's logger.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FmuMessage {
    /// The instance name the FMU logged under.
    pub instance: String,
    /// The status mapped to a level by the importer.
    pub level: Level,
    pub text: String,
}

static MESSAGES: Mutex<Vec<FmuMessage>> = Mutex::new(Vec::new());

/// Whether the FMUs' warnings and failures are printed on stderr (see [`set_fmu_lines`]).
static FMU_LINES: AtomicBool = AtomicBool::new(true);

/// Switches the stderr lines of the FMUs' messages (`<instance> [<status>]: …`) on (the
/// default) or off. Off, the messages are only kept ([`take_all_messages`]): `scara-master
/// batch` puts a failed point's messages into its answer, and a long sweep's stderr stays
/// empty (a client that does not read it cannot block the process).
pub fn set_fmu_lines(on: bool) {
    FMU_LINES.store(on, Ordering::Relaxed);
}

/// The stderr line of the last Discard message, not printed yet (see the module comment).
static PENDING: Mutex<Option<String>> = Mutex::new(None);

fn pending() -> MutexGuard<'static, Option<String>> {
    PENDING.lock().unwrap_or_else(|e| e.into_inner())
}

/// Prints the held-back Discard line, if any.
pub fn flush_pending() {
    if let Some(line) = pending().take() {
        eprintln!("{line}");
    }
}

fn messages() -> MutexGuard<'static, Vec<FmuMessage>> {
    // A panic while holding the lock leaves plain data behind: keep using it.
    MESSAGES.lock().unwrap_or_else(|e| e.into_inner())
}

struct MasterLogger {
    inner: env_logger::Logger,
}

/// The importer's FMU logger sets this module path on its records.
const FMU_MODULE_PATH: &str = "logger";
/// The importer's FMI 3.0 FMU logger sets this module path on its records.
const FMI3_MODULE_PATH: &str = "fmu";

thread_local! {
    /// The instance whose FMI 3.0 call runs on this thread (empty: none).
    static FMI3_INSTANCE: RefCell<String> = const { RefCell::new(String::new()) };
    /// How many FMI 3.0 calls are running on this thread (more than one only if a call is made
    /// from inside another, e.g. from a logger).
    static FMI3_DEPTH: Cell<u32> = const { Cell::new(0) };
}

/// Runs `call`, an FMI 3.0 call of the instance `instance`, so that what the FMU logs from
/// inside it is kept under that instance's name.
///
/// The name is copied into the thread's buffer in place (`clear` + `push_str` keep its
/// capacity), so an outermost call allocates nothing once the buffer has held the longest
/// name: this wraps every FMI 3.0 call of the master's loop. Only a call nested in another
/// one saves the outer name (a copy) and restores it after.
pub(crate) fn in_fmi3_call<T>(instance: &str, call: impl FnOnce() -> T) -> T {
    let depth = FMI3_DEPTH.get();
    let outer = (depth > 0).then(|| FMI3_INSTANCE.with(|c| c.borrow().clone()));
    FMI3_INSTANCE.with(|c| {
        let mut name = c.borrow_mut();
        name.clear();
        name.push_str(instance);
    });
    FMI3_DEPTH.set(depth + 1);
    let result = call();
    FMI3_DEPTH.set(depth);
    FMI3_INSTANCE.with(|c| {
        let mut name = c.borrow_mut();
        name.clear();
        if let Some(outer) = &outer {
            name.push_str(outer);
        }
    });
    result
}

/// An FMI 3.0 record as an [`FmuMessage`], its level that of the FMI 2.0 records (OK → Info,
/// Warning → Warn, Discard → Trace, Error and Fatal → Error) and its instance the one of the
/// running call. The importer gives Warning and Discard the one level Warn; the category tells
/// them apart: a Warn record under `logStatusDiscard`, `logStatusError` or `logStatusFatal`
/// is a Discard (an FMU may log its Discard under the error category), under any other a
/// Warning.
fn fmi3_message(record: &Record<'_>) -> FmuMessage {
    let failure_category = matches!(
        record.target(),
        "logStatusDiscard" | "logStatusError" | "logStatusFatal"
    );
    let level = match record.level() {
        Level::Warn if failure_category => Level::Trace,
        level => level,
    };
    let instance = FMI3_INSTANCE.with(|c| c.borrow().clone());
    FmuMessage {
        instance,
        level,
        text: record.args().to_string(),
    }
}

impl Log for MasterLogger {
    fn enabled(&self, metadata: &Metadata<'_>) -> bool {
        self.inner.enabled(metadata)
    }

    fn log(&self, record: &Record<'_>) {
        let message = match record.module_path() {
            Some(FMU_MODULE_PATH) => Some(FmuMessage {
                instance: record.target().to_owned(),
                level: record.level(),
                text: record.args().to_string(),
            }),
            Some(FMI3_MODULE_PATH) => Some(fmi3_message(record)),
            _ => None,
        };
        if let Some(message) = message {
            let line = fmu_line(&message);
            let discard = message.level == Level::Trace;
            messages().push(message);
            if !FMU_LINES.load(Ordering::Relaxed) {
                return;
            }
            if let Some(line) = line {
                flush_pending();
                if discard {
                    *pending() = Some(line);
                } else {
                    eprintln!("{line}");
                }
                return;
            }
        }
        if self.inner.matches(record) {
            self.inner.log(record);
        }
    }

    fn flush(&self) {
        self.inner.flush();
    }
}

/// Installs the master's logger once per process. If another logger is already installed,
/// that one stays and [`take_messages`] sees nothing.
pub fn init() {
    static INIT: Once = Once::new();
    INIT.call_once(|| {
        let inner = env_logger::Builder::new()
            .filter_level(LevelFilter::Warn)
            .parse_env(env_logger::Env::default())
            .is_test(true)
            .build();
        // The FMU logger calls `log::logger().log` directly, past the max level, so FMU
        // messages are kept whatever the filter.
        let filter = inner.filter();
        if log::set_boxed_logger(Box::new(MasterLogger { inner })).is_ok() {
            log::set_max_level(filter);
        }
    });
}

/// The FMI status the importer mapped to `level` (OK → Info, Warning → Warn, Discard →
/// Trace, Error and Fatal → Error).
fn status_name(level: Level) -> &'static str {
    match level {
        Level::Info | Level::Debug => "OK",
        Level::Warn => "Warning",
        Level::Trace => "Discard",
        Level::Error => "Error",
    }
}

/// Whether the message is a warning or a failure (status Warning, Discard, Error, Fatal).
pub fn is_failure_or_warning(m: &FmuMessage) -> bool {
    matches!(m.level, Level::Warn | Level::Trace | Level::Error)
}

/// The line stderr gets for an FMU message of status Warning, Discard, Error or Fatal:
/// `<instance> [<status>]: <message>` (Fatal shows as Error: the importer maps both to one
/// level); `None` for the others (status OK, printed only as `RUST_LOG` asks).
pub fn fmu_line(m: &FmuMessage) -> Option<String> {
    is_failure_or_warning(m)
        .then(|| format!("{} [{}]: {}", m.instance, status_name(m.level), m.text))
}

/// The text of the last message of status Warning, Discard, Error or Fatal that `instance`
/// has logged so far (the messages stay kept).
pub fn last_failure(instance: &str) -> Option<String> {
    messages()
        .iter()
        .rev()
        .find(|m| m.instance == instance && is_failure_or_warning(m))
        .map(|m| m.text.clone())
}

/// [`last_failure`] for a message that the caller prints itself: when it is the held-back
/// Discard line, that line is dropped (else it is printed first, as it would have been).
pub fn quote_last_failure(instance: &str) -> Option<String> {
    let text = last_failure(instance);
    let mut held = pending();
    match (&text, held.take()) {
        (Some(t), Some(line)) if line.starts_with(instance) && line.ends_with(t.as_str()) => {}
        (_, Some(line)) => eprintln!("{line}"),
        _ => {}
    }
    text
}

/// Removes and returns the messages the instance `instance` has logged so far.
pub fn take_messages(instance: &str) -> Vec<FmuMessage> {
    let mut all = messages();
    let (mine, rest) = all.drain(..).partition(|m| m.instance == instance);
    *all = rest;
    mine
}

/// Removes and returns every message kept so far, of every instance, in the order logged.
pub fn take_all_messages() -> Vec<FmuMessage> {
    std::mem::take(&mut *messages())
}
