//! Logging: the categories of modelDescription.xml, the logger an instance
//! reports to, and fmi2SetDebugLogging's filter.

use super::Instance;
use crate::error::FmiError;
use crate::fmi2::types::Status;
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

impl Instance {
    /// Logs `message` with `status` (errors always; notes only with logging on).
    pub fn log(&self, status: Status, message: &str) {
        let category = Category::of(status);
        let enabled = self.logging_on && self.categories & (1 << category_bit(category)) != 0;
        if status > Status::Warning || enabled {
            self.logger.log(&self.name, status, category, message);
        }
    }

    pub(super) fn note(&self, message: &str) {
        self.log(Status::Ok, message);
    }

    /// fmi2SetDebugLogging: switches logging, for the named categories or (none named) all.
    ///
    /// # Errors
    /// [`FmiError::UnknownCategory`]; nothing changes then.
    pub fn set_debug_logging<'a>(
        &mut self,
        on: bool,
        categories: impl ExactSizeIterator<Item = &'a str>,
    ) -> Result<(), FmiError> {
        let mut mask = 0u8;
        let all = categories.len() == 0;
        for name in categories {
            let c = Category::ALL
                .iter()
                .find(|c| c.name() == name)
                .ok_or_else(|| FmiError::UnknownCategory { name: name.to_string() })?;
            mask |= 1 << category_bit(*c);
        }
        if all {
            self.logging_on = on;
            self.categories = u8::MAX;
        } else if on {
            self.logging_on = true;
            self.categories |= mask;
        } else {
            self.categories &= !mask;
        }
        Ok(())
    }
}

fn category_bit(c: Category) -> usize {
    Category::ALL.iter().position(|&x| x == c).unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::instance::tests::{Collect, new_instance};

    #[test]
    fn category_names_are_the_declared_ones() {
        assert_eq!(Category::of(Status::Error).name(), "logStatusError");
        assert_eq!(Category::ALL.iter().filter(|c| c.name().starts_with("log")).count(), 5);
    }

    #[test]
    fn debug_logging_filters_notes_but_never_errors() {
        let log = Collect::default();
        let mut inst = new_instance(&log);
        log.0.borrow_mut().clear();
        inst.set_debug_logging(false, [].into_iter()).unwrap();
        inst.note("hidden");
        inst.log(Status::Error, "shown");
        assert!(inst.set_debug_logging(true, ["logNothing"].into_iter()).is_err());
        inst.set_debug_logging(true, ["logEvents"].into_iter()).unwrap();
        inst.note("visible");
        let msgs: Vec<_> = log.0.borrow().iter().map(|m| m.2.clone()).collect();
        assert_eq!(msgs, ["shown", "visible"]);
    }
}
