//! What the fuzz driver knows of an instance or an FMU state ([`Known`]): its FMI 2.0
//! Co-Simulation state ([`Mode`]), its stop time and its FMU's structure, also as read from
//! serialized bytes.

use furuta_fmu::Structure;
use furuta_model::DriveKind;

/// The FMI 2.0 Co-Simulation states this FMU has.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Mode {
    Instantiated,
    Init,
    StepComplete,
    StepFailed,
    Terminated,
}

/// What the driver knows of an FMU state.
#[derive(Debug, Clone, Copy)]
pub(super) struct Known {
    pub(super) mode: Mode,
    pub(super) stop: Option<f64>,
    /// The structure of the FMU it is a state of.
    pub(super) kind: Structure,
}

pub(super) fn mode_of_code(code: u8) -> Option<Mode> {
    [Mode::Instantiated, Mode::Init, Mode::StepComplete, Mode::StepFailed, Mode::Terminated]
        .get(usize::from(code))
        .copied()
}

/// End of the torque FMU's serialized payload (the core's fields): its 8-byte checksum
/// follows; a drive FMU's state (version 8) has its drive there, then the checksum.
pub(super) const PAYLOAD_END: usize = furuta_fmu::SERIALIZED_SIZE - 8;
/// Offset of the stop-time flag: the run data after the parameters and the state
/// have a fixed size (stop flag 1, stop 8, tolerance flag and value 9 + 16,
/// step hint 8, grid origin, steps and step 3 · 8, last time 8 bytes, then Model
/// Exchange's events: encoder period 8, sampled angles 2 · 8, next-sample flag and value
/// 9, last event 8, last two integrator steps 2 · 8 bytes).
const STOP_FLAG: usize = PAYLOAD_END - (1 + 8 + 9 + 16 + 8 + 3 * 8 + 8) - (8 + 2 * 8 + 9 + 8 + 2 * 8);

/// What the serialized bytes say (valid ones only reach here).
pub(super) fn known_of_bytes(b: &[u8]) -> Known {
    let stop = (b[STOP_FLAG] == 1).then(|| f64::from_le_bytes(b[STOP_FLAG + 1..STOP_FLAG + 9].try_into().unwrap()));
    Known { mode: mode_of_code(b[16]).unwrap(), stop, kind: kind_of_bytes(b) }
}

/// The structure of the FMU that serialized `b` (a state that was read): version 7 is the
/// torque FMU's, version 8 (four states) and 9 (the motor current a state) name the drive
/// after the core's fields.
pub(super) fn kind_of_bytes(b: &[u8]) -> Structure {
    let version = u16::from(b[8]);
    let drive = match (version, b.get(PAYLOAD_END)) {
        (furuta_fmu::FORMAT_VERSION, _) => return Structure::from(DriveKind::Torque),
        (_, Some(1)) => DriveKind::Current,
        (_, Some(2)) => DriveKind::Voltage,
        other => panic!("a state that was read has version and drive bytes {other:?}"),
    };
    Structure { drive, current_state: version == furuta_fmu::CURRENT_STATE_FORMAT_VERSION }
}
