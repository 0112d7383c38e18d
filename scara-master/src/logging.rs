//! The `log` backend of the master.
//!
//! The importer's FMU logger (`fmi-sys` `callback_log`) turns every FMU message into a
//! `log::Record` with the instance name as target and module path `logger` (docs/design/fmi2-export.md
//! §14: OK → Info, Warning → Warn, Discard → Trace, Error/Fatal → Error). [`init`] installs
//! `env_logger` (filter from `RUST_LOG`, default `warn`, written through `eprint!` so that
//! libtest captures it) and also keeps every FMU message, whatever the filter, so that tests
//! can check what an instance logged with [`take_messages`].

use std::sync::{Mutex, MutexGuard, Once};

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

fn messages() -> MutexGuard<'static, Vec<FmuMessage>> {
    // A panic while holding the lock leaves plain data behind: keep using it.
    MESSAGES.lock().unwrap_or_else(|e| e.into_inner())
}

struct MasterLogger {
    inner: env_logger::Logger,
}

/// The importer's FMU logger sets this module path on its records.
const FMU_MODULE_PATH: &str = "logger";

impl Log for MasterLogger {
    fn enabled(&self, metadata: &Metadata<'_>) -> bool {
        self.inner.enabled(metadata)
    }

    fn log(&self, record: &Record<'_>) {
        if record.module_path() == Some(FMU_MODULE_PATH) {
            messages().push(FmuMessage {
                instance: record.target().to_owned(),
                level: record.level(),
                text: record.args().to_string(),
            });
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

/// Removes and returns the messages the instance `instance` has logged so far.
pub fn take_messages(instance: &str) -> Vec<FmuMessage> {
    let mut all = messages();
    let (mine, rest) = all.drain(..).partition(|m| m.instance == instance);
    *all = rest;
    mine
}
