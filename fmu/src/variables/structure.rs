//! The structure of an FMU: its drive and whether the motor current is a state. Each
//! structure has its own variable table, GUID and state format, whose version is read here
//! ([`Structure::state_format_version`]).

use furuta_model::{Drive, DriveKind, N_STATES, N_WITH_CURRENT};

/// Version of the byte format of a serialized torque-FMU state (7: with the optional terms'
/// parameters; versions 1 to 3 were the formats before Model Exchange's encoder samples and
/// event times, 4 to 6 those before the optional terms and the drive offsets).
pub const FORMAT_VERSION: u16 = 7;
/// Version of the byte format of a drive FMU's state (a current or voltage drive): version
/// 7's payload followed by the drive and its parameters, the offsets included.
pub const DRIVE_FORMAT_VERSION: u16 = 8;
/// Version of the byte format of the state of a drive FMU whose motor current is a state (a
/// current loop with wc > 0, a motor with Lm > 0): version 8's payload followed by the motor
/// current i \[A\].
pub const CURRENT_STATE_FORMAT_VERSION: u16 = 9;

/// The structure of an FMU: its drive (what its input is), and whether the motor current i
/// is a fifth continuous state (a current loop of bandwidth wc > 0, a motor with inductance
/// Lm > 0). Each structure has its own variable table, GUID and state format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Structure {
    /// The drive between the input and the arm.
    pub drive: DriveKind,
    /// Whether the motor current i \[A\] is a continuous state (`current`, `der(current)`).
    pub current_state: bool,
}

impl Structure {
    /// Every structure: the torque FMU, the current and voltage FMUs without and with the
    /// motor current as a state.
    pub const ALL: [Structure; 5] = [
        Structure { drive: DriveKind::Torque, current_state: false },
        Structure { drive: DriveKind::Current, current_state: false },
        Structure { drive: DriveKind::Voltage, current_state: false },
        Structure { drive: DriveKind::Current, current_state: true },
        Structure { drive: DriveKind::Voltage, current_state: true },
    ];

    /// Number of continuous states: 4 (θ0, θ̇0, θ1, θ̇1), 5 with the motor current i.
    pub const fn n_states(self) -> usize {
        if self.current_state { N_WITH_CURRENT } else { N_STATES }
    }

    /// The version of the byte format of a serialized state of this FMU ([`FORMAT_VERSION`],
    /// [`DRIVE_FORMAT_VERSION`] or [`CURRENT_STATE_FORMAT_VERSION`]).
    pub const fn state_format_version(self) -> u16 {
        match (self.drive, self.current_state) {
            (DriveKind::Torque, _) => FORMAT_VERSION,
            (_, false) => DRIVE_FORMAT_VERSION,
            (_, true) => CURRENT_STATE_FORMAT_VERSION,
        }
    }
}

impl From<DriveKind> for Structure {
    /// The FMU of drive `kind` without a current state (wc = 0, Lm = 0).
    fn from(drive: DriveKind) -> Self {
        Structure { drive, current_state: false }
    }
}

impl From<&Drive> for Structure {
    /// The FMU of `drive`: with the motor current as a state where the drive has one.
    fn from(drive: &Drive) -> Self {
        Structure { drive: drive.kind, current_state: drive.has_current_state() }
    }
}

impl From<Drive> for Structure {
    fn from(drive: Drive) -> Self {
        Structure::from(&drive)
    }
}

impl core::fmt::Display for Structure {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match (self.drive, self.current_state) {
            (DriveKind::Current, true) => f.write_str("current drive with a current loop (wc > 0)"),
            (DriveKind::Voltage, true) => f.write_str("voltage drive with a motor inductance (Lm > 0)"),
            (DriveKind::Torque, _) => f.write_str("torque drive"),
            (d, false) => write!(f, "{d} drive"),
        }
    }
}
