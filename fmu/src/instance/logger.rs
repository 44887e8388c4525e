//! The log categories of modelDescription.xml and the logger an instance reports to.

use crate::status::Status;
use std::ffi::CStr;

/// Log categories of the FMU, as declared in modelDescription.xml.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    /// Informational notes (which parameters were loaded, lifecycle).
    Events,
    /// Reasons for fmi2Warning.
    Warning,
    /// Reasons for fmi2Discard.
    Discard,
    /// Reasons for fmi2Error.
    Error,
    /// Reasons for fmi2Fatal.
    Fatal,
}

impl Category {
    /// Every category, in declaration order.
    pub const ALL: [Category; 5] =
        [Category::Events, Category::Warning, Category::Discard, Category::Error, Category::Fatal];

    /// The category's name (`logEvents`, `logStatusError`, …).
    pub fn name(self) -> &'static str {
        self.as_cstr().to_str().unwrap_or("")
    }

    /// The category's name as a C string, for the logger callback.
    pub fn as_cstr(self) -> &'static CStr {
        match self {
            Category::Events => c"logEvents",
            Category::Warning => c"logStatusWarning",
            Category::Discard => c"logStatusDiscard",
            Category::Error => c"logStatusError",
            Category::Fatal => c"logStatusFatal",
        }
    }

    /// One-line meaning, for the XML.
    pub fn description(self) -> &'static str {
        match self {
            Category::Events => "Informational notes: parameters loaded, lifecycle",
            Category::Warning => "Reasons for fmi2Warning",
            Category::Discard => "Reasons for fmi2Discard",
            Category::Error => "Reasons for fmi2Error",
            Category::Fatal => "Reasons for fmi2Fatal",
        }
    }

    /// The category that explains a status.
    pub fn of(status: Status) -> Category {
        match status {
            Status::Ok | Status::Pending => Category::Events,
            Status::Warning => Category::Warning,
            Status::Discard => Category::Discard,
            Status::Error => Category::Error,
            Status::Fatal => Category::Fatal,
        }
    }
}

/// Where log messages go: the importer's logger callback, or a test's collector.
pub trait Logger {
    /// Delivers one message.
    fn log(&self, instance_name: &str, status: Status, category: Category, message: &str);
}

/// The bit of category `c` in an instance's mask of enabled categories.
pub(super) fn category_bit(c: Category) -> usize {
    Category::ALL.iter().position(|&x| x == c).unwrap_or(0)
}
