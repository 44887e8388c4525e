//! The FMI 3.0 C ABI: the common, Co-Simulation and Model Exchange functions (fmi3Functions.h),
//! exported from the same library as the FMI 2.0 functions and over the same instances.
//!
//! Every export is a one-line call into a boundary helper. The functions of capabilities
//! this FMU does not declare (Scheduled Execution, clocks, configuration mode, event mode in
//! Co-Simulation, output derivatives, variable dependencies) and the getters and setters of
//! types it has no variables of return fmi3Error with the reason logged.
//!
//! The exports by function group, one file each: [`lifecycle`], [`values`], [`states`],
//! [`derivatives`], [`model_exchange`], [`co_simulation`] and the [`unsupported`] ones; this
//! file re-exports them with the C types.
#![allow(non_snake_case)]

mod co_simulation;
mod derivatives;
mod lifecycle;
mod model_exchange;
mod states;
mod unsupported;
mod values;

pub use super::types::*;
pub use co_simulation::*;
pub use derivatives::*;
pub use lifecycle::*;
pub use model_exchange::*;
pub use states::*;
pub use unsupported::*;
pub use values::*;
