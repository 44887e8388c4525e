//! FMU state snapshots and their serialized form.
//!
//! fmi2GetFMUstate hands the importer an opaque pointer to a [`Snapshot`];
//! fmi2SerializeFMUstate turns one into bytes that a later process (or another
//! build of the same FMU) can read back. The byte format holds no pointers:
//!
//! | offset | size | content |
//! |---|---|---|
//! | 0 | 8 | magic `FURUTA\0S` |
//! | 8 | 2 | format version, little-endian ([`FORMAT_VERSION`], [`DRIVE_FORMAT_VERSION`] for a drive FMU, [`CURRENT_STATE_FORMAT_VERSION`] for a drive FMU with the motor current as a state) |
//! | 10 | 2 | reserved, 0 |
//! | 12 | 4 | payload length n, little-endian |
//! | 16 | n | payload: the [`Core`] fields up to the Model Exchange events' (encoder period, sampled angles, next sample, last event, last two integrator steps), little-endian, in declaration order, the parameters all 17 of the model's table (optional terms included); a drive FMU's ([`DRIVE_FORMAT_VERSION`]): then the drive, one byte 1 current or 2 voltage, and its eight parameters km, Rm, Lm, wc, i_max, v_max, v_offset, i_offset; with the motor current as a state ([`CURRENT_STATE_FORMAT_VERSION`]): then the motor current i \[A\] |
//! | 16+n | 8 | FNV-1a 64 checksum of bytes 0..16+n, little-endian |
//!
//! Reading checks every one of these, then the invariants of the core
//! (valid parameters, finite values, a legal mode): bytes it did not write are
//! an error, never undefined behaviour.

use super::core_state::Core;
use crate::error::StateError;
use crate::mode::Mode;
#[cfg(doc)]
use crate::variables::DRIVE_FORMAT_VERSION;
use crate::variables::{CURRENT_STATE_FORMAT_VERSION, FORMAT_VERSION, Structure};
use furuta_model::state::N_JOINTS;
use furuta_model::{
    DormandPrince, Drive, DriveKind, DriveParameters, N_DRIVE_PARAMETERS, N_PARAMETERS, N_STATES, Parameters,
    Tolerances,
};

/// Magic number at the start of a serialized state.
pub const MAGIC: [u8; 8] = *b"FURUTA\0S";
/// The drive's bytes of a drive FMU's payload: its kind and its parameters.
const DRIVE_PAYLOAD: usize = 1 + N_DRIVE_PARAMETERS * 8;
/// The motor current's bytes of the payload of a drive FMU with the motor current as a state.
const CURRENT_PAYLOAD: usize = 8;
const HEADER: usize = 16;
/// The [`Core`] fields in bytes: the mode, the parameters, one encoder resolution per
/// joint, the state, τ, time and start time, stop time and tolerance (a flag byte and
/// a value each), the integrator's tolerances and step size, the step grid with
/// the last successful time, and Model Exchange's events: the encoders' period, their
/// sampled angles, the next sample (a flag byte and a value), the last event's time and
/// the last two completed integrator steps' times.
const PAYLOAD: usize =
    1 + N_PARAMETERS * 8 + N_JOINTS * 4 + N_STATES * 8 + 3 * 8 + 2 * 9 + 3 * 8 + 4 * 8 + 8 + N_JOINTS * 8 + 9 + 3 * 8;
/// Size of a serialized state of the torque FMU in bytes.
pub const SERIALIZED_SIZE: usize = HEADER + PAYLOAD + 8;

/// The format version and payload length of a state of an FMU of `structure`.
fn layout(structure: Structure) -> (u16, usize) {
    let payload = match (structure.drive, structure.current_state) {
        (DriveKind::Torque, _) => PAYLOAD,
        (_, false) => PAYLOAD + DRIVE_PAYLOAD,
        (_, true) => PAYLOAD + DRIVE_PAYLOAD + CURRENT_PAYLOAD,
    };
    (structure.state_format_version(), payload)
}

/// The payload length of format version `version`, if this library reads it.
fn payload_of(version: u16) -> Option<usize> {
    Structure::ALL.into_iter().map(layout).find(|&(v, _)| v == version).map(|(_, n)| n)
}

/// Size in bytes of a serialized state of an FMU of `structure` (a [`DriveKind`] for the FMUs
/// without a current state).
pub fn serialized_size(structure: impl Into<Structure>) -> usize {
    HEADER + layout(structure.into()).1 + 8
}

fn drive_code(kind: DriveKind) -> u8 {
    match kind {
        DriveKind::Torque => 0,
        DriveKind::Current => 1,
        DriveKind::Voltage => 2,
    }
}

/// Tag of a live [`Snapshot`], to catch a stale or foreign fmi2FMUstate pointer.
const SNAPSHOT_TAG: u64 = 0x4655_5255_5441_5354;

/// What fmi2GetFMUstate hands out: a copy of an instance's dynamic state.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    tag: u64,
    /// The captured state.
    pub core: Core,
}

impl Snapshot {
    /// A snapshot of `core`.
    pub fn new(core: Core) -> Self {
        Self { tag: SNAPSHOT_TAG, core }
    }

    /// Whether this looks like a live snapshot (best effort: a freed one has its tag cleared).
    pub fn is_live(&self) -> bool {
        self.tag == SNAPSHOT_TAG
    }
}

impl Drop for Snapshot {
    fn drop(&mut self) {
        self.tag = 0;
    }
}

/// 64-bit FNV-1a (Fowler, Noll, Vo).
fn fnv1a_64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3))
}

fn mode_code(m: Mode) -> u8 {
    match m {
        Mode::Instantiated => 0,
        Mode::InitializationMode => 1,
        Mode::StepComplete => 2,
        Mode::StepFailed => 3,
        Mode::Terminated => 4,
        Mode::Fatal => 5,
        Mode::EventMode => 6,
        Mode::ContinuousTimeMode => 7,
    }
}

fn mode_from(code: u8) -> Result<Mode, StateError> {
    Ok(match code {
        0 => Mode::Instantiated,
        1 => Mode::InitializationMode,
        2 => Mode::StepComplete,
        3 => Mode::StepFailed,
        4 => Mode::Terminated,
        6 => Mode::EventMode,
        7 => Mode::ContinuousTimeMode,
        _ => return Err(StateError::Invalid("unknown mode")),
    })
}

struct Writer<'a> {
    buf: &'a mut [u8],
    at: usize,
}

impl Writer<'_> {
    fn bytes(&mut self, b: &[u8]) {
        self.buf[self.at..self.at + b.len()].copy_from_slice(b);
        self.at += b.len();
    }
    fn f64(&mut self, v: f64) {
        self.bytes(&v.to_le_bytes());
    }
    fn opt(&mut self, v: Option<f64>) {
        self.bytes(&[u8::from(v.is_some())]);
        self.f64(v.unwrap_or(0.0));
    }
}

struct Reader<'a> {
    buf: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> [u8; N] {
        let mut a = [0; N];
        a.copy_from_slice(&self.buf[self.at..self.at + N]);
        self.at += N;
        a
    }
    fn f64(&mut self) -> f64 {
        f64::from_le_bytes(self.take())
    }
    fn opt(&mut self) -> Result<Option<f64>, StateError> {
        let [flag] = self.take();
        let v = self.f64();
        match flag {
            0 => Ok(None),
            1 => Ok(Some(v)),
            _ => Err(StateError::Invalid("bad option flag")),
        }
    }
}

/// Writes `core` into `out` (at least [`SERIALIZED_SIZE`] bytes; only that many are written).
///
/// # Errors
/// [`StateError::BufferTooSmall`].
pub fn serialize(core: &Core, out: &mut [u8]) -> Result<(), StateError> {
    let (version, payload) = layout(core.structure());
    let size = HEADER + payload + 8;
    if out.len() < size {
        return Err(StateError::BufferTooSmall { len: out.len(), size });
    }
    let mut w = Writer { buf: &mut out[..size], at: 0 };
    w.bytes(&MAGIC);
    w.bytes(&version.to_le_bytes());
    w.bytes(&[0, 0]);
    w.bytes(&(payload as u32).to_le_bytes());
    w.bytes(&[mode_code(core.mode)]);
    for v in core.params.to_array() {
        w.f64(v);
    }
    for c in core.cpr {
        w.bytes(&c.to_le_bytes());
    }
    for v in core.x {
        w.f64(v);
    }
    w.f64(core.tau);
    w.f64(core.time);
    w.f64(core.start_time);
    w.opt(core.stop_time);
    w.opt(core.tolerance);
    let tol = core.integrator.tolerances();
    w.f64(tol.rtol);
    w.f64(tol.atol);
    w.f64(core.integrator.step_hint());
    w.f64(core.grid_origin);
    w.bytes(&core.grid_steps.to_le_bytes());
    w.f64(core.grid_step);
    w.f64(core.last_successful_time);
    w.f64(core.encoder_period);
    for v in core.sampled {
        w.f64(v);
    }
    w.opt(core.next_sample);
    w.f64(core.event_time);
    for v in core.step_times {
        w.f64(v);
    }
    if core.drive.kind != DriveKind::Torque {
        w.bytes(&[drive_code(core.drive.kind)]);
        for v in core.drive.parameters.to_array() {
            w.f64(v);
        }
    }
    if version == CURRENT_STATE_FORMAT_VERSION {
        w.f64(core.current);
    }
    debug_assert_eq!(w.at, HEADER + payload);
    let sum = fnv1a_64(&w.buf[..HEADER + payload]);
    w.bytes(&sum.to_le_bytes());
    Ok(())
}

/// Reads a state written by [`serialize`]. Bytes after the checksum are ignored.
///
/// # Errors
/// A [`StateError`] naming the first check that failed.
pub fn deserialize(bytes: &[u8]) -> Result<Core, StateError> {
    if bytes.len() < HEADER {
        return Err(StateError::Truncated { len: bytes.len(), needed: SERIALIZED_SIZE });
    }
    if bytes[..8] != MAGIC {
        return Err(StateError::BadMagic);
    }
    let version = u16::from_le_bytes([bytes[8], bytes[9]]);
    let Some(payload) = payload_of(version) else {
        return Err(StateError::Version { found: version });
    };
    let size = HEADER + payload + 8;
    let len = u32::from_le_bytes([bytes[12], bytes[13], bytes[14], bytes[15]]);
    if len as usize != payload || bytes[10..12] != [0, 0] {
        return Err(StateError::Length { version, found: len, expected: payload });
    }
    if bytes.len() < size {
        return Err(StateError::Truncated { len: bytes.len(), needed: size });
    }
    let body = &bytes[..HEADER + payload];
    let sum = u64::from_le_bytes(bytes[HEADER + payload..size].try_into().map_err(|_| StateError::Checksum)?);
    if fnv1a_64(body) != sum {
        return Err(StateError::Checksum);
    }
    let mut r = Reader { buf: body, at: HEADER };
    let [mode] = r.take();
    let mode = mode_from(mode)?;
    let params = Parameters::from_array(core::array::from_fn(|_| r.f64()));
    let cpr = core::array::from_fn(|_| i32::from_le_bytes(r.take()));
    let x = core::array::from_fn(|_| r.f64());
    let (tau, time, start_time) = (r.f64(), r.f64(), r.f64());
    let stop_time = r.opt()?;
    let tolerance = r.opt()?;
    let (rtol, atol, hint) = (r.f64(), r.f64(), r.f64());
    if !(rtol.is_finite() && rtol > 0.0 && atol.is_finite() && atol > 0.0) {
        return Err(StateError::Invalid("integrator tolerances"));
    }
    if !(hint.is_finite() && hint >= 0.0) {
        return Err(StateError::Invalid("integrator step size"));
    }
    let mut integrator = DormandPrince::new(Tolerances { rtol, atol });
    integrator.set_step_hint(hint);
    let grid_origin = r.f64();
    let grid_steps = u64::from_le_bytes(r.take());
    let grid_step = r.f64();
    let last_successful_time = r.f64();
    let encoder_period = r.f64();
    let sampled = core::array::from_fn(|_| r.f64());
    let next_sample = r.opt()?;
    let event_time = r.f64();
    let step_times = core::array::from_fn(|_| r.f64());
    let drive = if version != FORMAT_VERSION {
        let [code] = r.take();
        let kind = match code {
            1 => DriveKind::Current,
            2 => DriveKind::Voltage,
            _ => return Err(StateError::Invalid("drive")),
        };
        Drive { kind, parameters: DriveParameters::from_array(core::array::from_fn(|_| r.f64())) }
    } else {
        Drive::TORQUE
    };
    let current = if version == CURRENT_STATE_FORMAT_VERSION { r.f64() } else { furuta_model::LOOP_INITIAL_CURRENT };
    let core = Core {
        drive,
        current,
        mode,
        params,
        cpr,
        x,
        tau,
        time,
        start_time,
        stop_time,
        tolerance,
        integrator,
        grid_origin,
        grid_steps,
        grid_step,
        last_successful_time,
        encoder_period,
        sampled,
        next_sample,
        event_time,
        step_times,
    };
    core.validate().map_err(|_| StateError::Invalid("parameters or values out of range"))?;
    if layout(core.structure()).0 != version {
        // A drive whose current is a state (wc > 0, Lm > 0) under the drive format, or one
        // without under the current-state format.
        return Err(StateError::Invalid("the drive's parameters do not match the format version"));
    }
    Ok(core)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::instance::lifecycle::tests::{Collect, initialized};

    fn stepped_core() -> Core {
        let log = Collect::default();
        let mut inst = initialized(&log);
        for k in 0..10 {
            inst.do_step(k as f64 * 1e-2, 1e-2).unwrap();
        }
        *inst.core()
    }

    fn bytes_of(core: &Core) -> Vec<u8> {
        let mut b = vec![0; SERIALIZED_SIZE];
        serialize(core, &mut b).unwrap();
        b
    }

    #[test]
    fn round_trip_is_exact() {
        let core = stepped_core();
        let b = bytes_of(&core);
        let back = deserialize(&b).unwrap();
        assert_eq!(back.x, core.x);
        assert_eq!(back.integrator.step_hint(), core.integrator.step_hint());
        assert_eq!(bytes_of(&back), b);
    }

    #[test]
    fn refuses_what_it_did_not_write() {
        let b = bytes_of(&stepped_core());
        assert!(matches!(deserialize(&b[..b.len() - 1]), Err(StateError::Truncated { .. })));
        assert!(matches!(deserialize(&b[..3]), Err(StateError::Truncated { .. })));
        assert!(matches!(deserialize(&[0x55; SERIALIZED_SIZE]), Err(StateError::BadMagic)));
        let mut v = b.clone();
        // Versions 1 to 3 were the formats before the encoders were sampled in Model Exchange,
        // 4 to 6 those before the optional terms' parameters and the drive offsets.
        for old in 1..=6 {
            v[8] = old;
            assert_eq!(deserialize(&v), Err(StateError::Version { found: u16::from(old) }));
        }
        v[8] = 10;
        assert_eq!(deserialize(&v), Err(StateError::Version { found: 10 }));
        // Versions 8 and 9 are the drive FMUs' formats: a version-7 payload under their number is too short.
        for version in [8, 9] {
            v[8] = version;
            assert!(
                matches!(deserialize(&v), Err(StateError::Length { version: w, found, .. })
                    if w == u16::from(version) && found as usize == PAYLOAD),
                "version {version}"
            );
        }
        let mut v = b.clone();
        v[12] = 1;
        assert!(matches!(deserialize(&v), Err(StateError::Length { .. })));
        for i in [16, 40, 100, SERIALIZED_SIZE - 9, SERIALIZED_SIZE - 1] {
            let mut v = b.clone();
            v[i] ^= 0x10;
            assert_eq!(deserialize(&v), Err(StateError::Checksum), "flip at {i}");
        }
    }

    #[test]
    fn refuses_consistent_bytes_with_invalid_content() {
        let mut core = stepped_core();
        core.params.m1 = -1.0;
        let b = bytes_of(&core);
        assert!(matches!(deserialize(&b), Err(StateError::Invalid(_))));
        let mut core = stepped_core();
        core.mode = Mode::Fatal;
        assert!(matches!(deserialize(&bytes_of(&core)), Err(StateError::Invalid("unknown mode"))));
    }

    #[test]
    fn regression_consistent_bytes_with_impossible_times_are_refused() {
        // A valid checksum over a time past the stop time, or a step grid that does not end at
        // the time (a counter at u64::MAX overflowed in the next fmi2DoStep), was accepted.
        let good = stepped_core();
        for edit in [
            (|c: &mut Core| c.stop_time = Some(c.time / 2.0)) as fn(&mut Core),
            |c| c.grid_steps = u64::MAX,
            |c| (c.stop_time, c.start_time) = (Some(1.0), 2.0),
        ] {
            let mut core = good;
            edit(&mut core);
            assert!(matches!(deserialize(&bytes_of(&core)), Err(StateError::Invalid(_))), "{core:?}");
        }
    }

    #[test]
    fn buffer_too_small_is_an_error() {
        let mut b = vec![0; SERIALIZED_SIZE - 1];
        assert!(serialize(&stepped_core(), &mut b).is_err());
    }

    proptest::proptest! {
        #[test]
        fn garbage_never_panics(bytes in proptest::collection::vec(proptest::num::u8::ANY, 0..300)) {
            let _ = deserialize(&bytes);
        }

        #[test]
        fn any_single_corruption_is_caught(pos in 0..SERIALIZED_SIZE, flip in 1..=255u8) {
            let mut b = bytes_of(&stepped_core());
            b[pos] ^= flip;
            proptest::prop_assert!(deserialize(&b).is_err());
        }
    }
}
