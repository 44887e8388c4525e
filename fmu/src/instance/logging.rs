//! Logging: what an instance reports to its logger, and fmi2SetDebugLogging's filter.

use super::lifecycle::Instance;
use super::logger::{Category, category_bit};
use crate::error::FmiError;
use crate::status::Status;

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::instance::lifecycle::tests::{Collect, new_instance};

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
