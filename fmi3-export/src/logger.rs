//! Logging through the importer's `fmi3LogMessageCallback`, gated by the declared log
//! categories (the same `<LogCategories>` as FMI 2.0, [`model_description::LOG_CATEGORIES`]).
//!
//! Rules (FMI 3.0 §2.3.1, §2.3.5): messages go only to the importer's callback (never stderr);
//! errors and warnings are always logged, everything else only when the message's category (or
//! `logAll`) is on (`loggingOn` at instantiation, `fmi3SetDebugLogging`). The message is passed
//! as plain text (no format string in FMI 3.0); NUL bytes are removed.

use std::ffi::{CStr, CString};

pub use fmi2_export::logger::Category;
use model_description::LOG_CATEGORIES;

use crate::ffi::{MasterLogger, fmi3Status};

const N_CATEGORIES: usize = 6;
const _: () = assert!(LOG_CATEGORIES.len() == N_CATEGORIES);

/// The NUL-terminated category names, in [`LOG_CATEGORIES`] order (= [`Category`] order).
const CATEGORY_C_NAMES: [&CStr; N_CATEGORIES] = [
    c"logEvents",
    c"logStatusWarning",
    c"logStatusDiscard",
    c"logStatusError",
    c"logStatusFatal",
    c"logAll",
];

/// The importer's logger with the instance's logging switches.
#[derive(Debug, Clone)]
pub struct Logger {
    master: Option<MasterLogger>,
    enabled: [bool; N_CATEGORIES],
}

impl Logger {
    /// A logger; `logging_on` switches every category on or off.
    pub fn new(master: Option<MasterLogger>, logging_on: bool) -> Logger {
        Logger {
            master,
            enabled: [logging_on; N_CATEGORIES],
        }
    }

    /// `fmi3SetDebugLogging`: switches the listed categories (all if empty) on or off; an
    /// unknown name is an `Err` and nothing changes.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<(), String> {
        let mut enabled = self.enabled;
        if categories.is_empty() {
            enabled = [on; N_CATEGORIES];
        }
        for name in categories {
            match LOG_CATEGORIES.iter().position(|(n, _)| n == name) {
                Some(i) => enabled[i] = on,
                None => {
                    let valid: Vec<&str> = LOG_CATEGORIES.iter().map(|(n, _)| *n).collect();
                    return Err(format!(
                        "unknown log category \"{name}\"; valid categories are: {}",
                        valid.join(", ")
                    ));
                }
            }
        }
        self.enabled = enabled;
        Ok(())
    }

    /// True if a message of `category` would reach the importer: warnings, errors and fatal
    /// errors always, everything else when switched on.
    pub fn enabled(&self, category: Category) -> bool {
        matches!(
            category,
            Category::StatusWarning | Category::StatusError | Category::StatusFatal
        ) || self.enabled[category as usize]
            || self.enabled[Category::All as usize]
    }

    /// Logs `message` with `status` under `category`, if enabled.
    pub fn log(&self, status: fmi3Status, category: Category, message: &str) {
        if !self.enabled(category) {
            return;
        }
        let Some(master) = &self.master else {
            return;
        };
        let text = CString::new(message.replace('\0', "")).unwrap_or_default();
        master.log(status, CATEGORY_C_NAMES[category as usize], &text);
    }
}
