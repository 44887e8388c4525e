//! Writes the Furuta pendulum FMU around the built `furuta-fmu` library.
//!
//! The FMU's binary (the `furuta-fmu` cdylib) links only what it runs; this
//! crate holds what only the packer needs: [`model_description`] and
//! [`model_description_fmi3`] (the FMI 2.0 and FMI 3.0 XML, generated from the variable
//! table and with the GUID the binary checks) and [`pack`] / [`pack_library_version`] (the
//! .fmu archive of either version, built in memory, with parameters baked in). Both
//! descriptions are one walk over the variable table (`walk`), each version spelling it its own way.
//! Writing the archive to disk is the caller's (atomically, e.g. through
//! `furuta_ident::report::write_file`).
//!
//! ```no_run
//! let params = furuta_model::table1();
//! let fmu = furuta_fmu_pack::pack("target/release/libfuruta_fmu.so".as_ref(), &params)?;
//! # Ok::<(), furuta_fmu_pack::PackError>(())
//! ```

#![warn(clippy::unwrap_used, clippy::expect_used)]
#![cfg_attr(test, allow(clippy::unwrap_used))]

mod description;
mod description3;
mod embedded;
mod package;
mod walk;

pub use description::model_description;
pub use description3::{fmi3_type_name, model_description_fmi3};
pub use package::{FmiVersion, PackError, pack, pack_library, pack_library_version};
