//! Logging through the master's `fmi2CallbackLogger`, gated by the declared log categories.
//!
//! Rules (FMI 2.0.4 §2.1.5, §2.1.7): messages go only to the master's logger (never stderr);
//! warnings and errors are always logged, everything else only when logging is on and the message's
//! category (or `logAll`) is enabled by `fmi2SetDebugLogging`. The message is formatted in
//! Rust and passed as the format string with every `%` doubled and no variadic arguments;
//! NUL bytes are removed. Category and instance name are never NULL.

use std::ffi::{CStr, CString};

use model_description::LOG_CATEGORIES;

use crate::ffi::{LogMessage, MasterLogger, fmi2Status};

/// A log category, by its index in [`LOG_CATEGORIES`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    Events = 0,
    StatusWarning = 1,
    StatusDiscard = 2,
    StatusError = 3,
    StatusFatal = 4,
    All = 5,
}

const N_CATEGORIES: usize = 6;
const _: () = assert!(LOG_CATEGORIES.len() == N_CATEGORIES);

/// The NUL-terminated category names handed to the logger, in [`LOG_CATEGORIES`] order.
const CATEGORY_C_NAMES: [&CStr; N_CATEGORIES] = [
    c"logEvents",
    c"logStatusWarning",
    c"logStatusDiscard",
    c"logStatusError",
    c"logStatusFatal",
    c"logAll",
];

/// The master's logger with the instance's logging switches.
#[derive(Debug, Clone)]
pub struct Logger {
    /// The master's logger (`None`: nothing is logged).
    master: Option<MasterLogger>,
    instance_name: CString,
    /// Which categories are switched on; logging is "on" while any is.
    enabled: [bool; N_CATEGORIES],
}

impl Logger {
    /// A logger for `instance_name` (NUL bytes removed). `logging_on` switches all categories
    /// on or off (as `fmi2SetDebugLogging(c, logging_on, 0, NULL)` would).
    pub fn new(master: Option<MasterLogger>, instance_name: &str, logging_on: bool) -> Logger {
        Logger {
            master,
            instance_name: to_c_string(instance_name),
            enabled: [logging_on; N_CATEGORIES],
        }
    }

    /// `fmi2SetDebugLogging`: switches the listed categories on or off; an empty list means
    /// all categories. An unknown name is returned as `Err` and nothing is changed.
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

    /// True if a message of `category` would reach the master: warnings, errors and fatal
    /// errors always (they come with the status the call returns, and `loggingOn` switches
    /// *debug* logging, FMI 2.0.4 §2.1.5), everything else when enabled.
    pub fn enabled(&self, category: Category) -> bool {
        matches!(
            category,
            Category::StatusWarning | Category::StatusError | Category::StatusFatal
        ) || self.enabled[category as usize]
            || self.enabled[Category::All as usize]
    }

    /// Logs `message` with `status` under `category`, if enabled.
    pub fn log(&self, status: fmi2Status, category: Category, message: &str) {
        if !self.enabled(category) {
            return;
        }
        let Some(master) = &self.master else {
            return;
        };
        master.log(
            &self.instance_name,
            status,
            CATEGORY_C_NAMES[category as usize],
            &LogMessage::new(message),
        );
    }
}

/// A `CString` of `s` with any NUL bytes removed.
fn to_c_string(s: &str) -> CString {
    CString::new(s.replace('\0', "")).unwrap_or_default()
}
