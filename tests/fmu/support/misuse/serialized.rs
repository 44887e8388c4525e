//! Serialized FMU states misused: the layout of the bytes ([`offset`], [`fnv1a_64`],
//! [`reseal`]); states truncated, flipped, of other versions or FMUs, or with impossible
//! content ([`corrupted_states`]); a step counter at its maximum ([`grid_counter_overflow`]);
//! a state serialized by another process ([`from_another_process`]).

use super::super::fmu::{ERROR, Instance, OK};
use super::machine::{probe, reach, valid_bytes};
use super::rig::{Rig, on_all};
use furuta_model::{DriveKind, ParameterId};

use super::machine::State::StepComplete as Sc;

/// 64-bit FNV-1a, the checksum of the serialized state (see `fmu/src/state.rs`).
pub fn fnv1a_64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3))
}

/// Recomputes the checksum (the last 8 bytes) of serialized bytes, so that a test can alter the content.
pub fn reseal(bytes: &mut [u8]) {
    let n = bytes.len() - 8;
    let sum = fnv1a_64(&bytes[..n]);
    bytes[n..n + 8].copy_from_slice(&sum.to_le_bytes());
}

/// Byte offsets of fields in the serialized state: a 17-byte header and mode, then
/// the parameters (8 bytes each), the encoder resolutions (4 bytes per joint), the
/// state (8 bytes per component), the fixed-size run data and Model Exchange's events;
/// version 8 (a drive FMU's) then has the drive's kind (1 current, 2 voltage) and its eight
/// parameters, and version 9 (a drive FMU whose motor current is a state) then the current.
pub mod offset {
    use furuta_model::{N_DRIVE_PARAMETERS, N_PARAMETERS, N_STATES, ParameterId, state::N_JOINTS};
    pub const VERSION: usize = 8;
    pub const LENGTH: usize = 12;
    pub const MODE: usize = 16;
    pub const PARAMS: usize = 17;
    /// The parameter `id` (8 bytes).
    pub const fn param(id: ParameterId) -> usize {
        PARAMS + 8 * id as usize
    }
    pub const CPR: usize = PARAMS + 8 * N_PARAMETERS;
    pub const X: usize = CPR + 4 * N_JOINTS;
    pub const TAU: usize = X + 8 * N_STATES;
    pub const TIME: usize = TAU + 8;
    pub const START: usize = TIME + 8;
    pub const STOP_FLAG: usize = START + 8;
    pub const STOP: usize = STOP_FLAG + 1;
    pub const TOL_FLAG: usize = STOP + 8;
    pub const RTOL: usize = TOL_FLAG + 9;
    pub const HINT: usize = RTOL + 16;
    pub const GRID_ORIGIN: usize = HINT + 8;
    pub const GRID_STEPS: usize = GRID_ORIGIN + 8;
    pub const GRID_STEP: usize = GRID_STEPS + 8;
    pub const LAST_TIME: usize = GRID_STEP + 8;
    /// The encoders' sampling period T_enc [s].
    pub const ENCODER_PERIOD: usize = LAST_TIME + 8;
    /// The sampled angles (theta0, theta1) [rad], 8 bytes each.
    pub const SAMPLED: usize = ENCODER_PERIOD + 8;
    /// The next sample: a flag byte and the time [s].
    pub const NEXT_FLAG: usize = SAMPLED + 8 * N_JOINTS;
    pub const NEXT: usize = NEXT_FLAG + 1;
    /// The last event mode's time [s].
    pub const EVENT_TIME: usize = NEXT + 8;
    /// The second-last and last completed integrator steps' times [s].
    pub const STEP_TIMES: usize = EVENT_TIME + 8;
    /// Version 8: the drive's kind, one byte.
    pub const DRIVE: usize = STEP_TIMES + 16;
    /// Version 8: km, Rm, Lm, wc, i_max, v_max, v_offset, i_offset, 8 bytes each.
    pub const DRIVE_PARAMS: usize = DRIVE + 1;
    /// Version 9: the motor current i [A], 8 bytes.
    pub const CURRENT: usize = DRIVE_PARAMS + N_DRIVE_PARAMETERS * 8;
}

/// Serialized states fed back truncated (every length), with every single bit
/// flipped, from other format versions, from the FMUs of the other drives, with a
/// valid checksum but impossible content, with trailing bytes: refused with fmi2Error
/// and no state handed out (or, for trailing bytes, read), the instance usable throughout.
pub fn corrupted_states() -> usize {
    on_all(corrupted_states_on)
}

/// [`corrupted_states`] on `rig`.
pub fn corrupted_states_on(rig: &Rig) -> usize {
    let mut cases = 0;
    let bytes = valid_bytes(rig);
    let n = bytes.len();
    assert_eq!(n, rig.size());
    let own_version = match (rig.kind, rig.structure.current_state) {
        (DriveKind::Torque, _) => furuta_fmu::FORMAT_VERSION,
        (_, false) => furuta_fmu::DRIVE_FORMAT_VERSION,
        (_, true) => furuta_fmu::CURRENT_STATE_FORMAT_VERSION,
    };
    assert_eq!(u16::from_le_bytes([bytes[offset::VERSION], bytes[offset::VERSION + 1]]), own_version);
    let (inst, _) = reach(rig, Sc);
    let refused = |b: &[u8], context: &str| {
        let (s, state) = inst.deserialize(b);
        assert_eq!(s, ERROR, "{context}");
        assert!(state.is_null(), "{context}");
    };
    for len in 0..n {
        refused(&bytes[..len], &format!("truncated to {len} bytes"));
        cases += 1;
    }
    for bit in 0..n * 8 {
        let mut b = bytes.clone();
        b[bit / 8] ^= 1 << (bit % 8);
        refused(&b, &format!("bit {bit} flipped"));
        cases += 1;
    }
    // Other versions of the format, with a checksum that matches: the version check refuses
    // them (1 to 3 before Model Exchange's encoder samples, 4 to 6 before the optional terms).
    for version in (0u16..=10).chain([0x0100, u16::MAX]).filter(|&v| v != own_version) {
        let mut b = bytes.clone();
        b[offset::VERSION..offset::VERSION + 2].copy_from_slice(&version.to_le_bytes());
        reseal(&mut b);
        inst.log.clear();
        refused(&b, &format!("version {version}"));
        assert!(inst.log.last().text.contains(&format!("format version {version}")), "{}", inst.log.last().text);
        cases += 1;
    }
    // A later version with a longer payload.
    let mut longer = bytes[..n - 8].to_vec();
    longer[offset::VERSION] = own_version as u8 + 1;
    longer[offset::LENGTH..offset::LENGTH + 4].copy_from_slice(&((n - 24 + 16) as u32).to_le_bytes());
    longer.extend([0u8; 16]);
    let sum = fnv1a_64(&longer);
    longer.extend(sum.to_le_bytes());
    refused(&longer, "a longer state of the next version");
    cases += 1;
    // The states of the FMUs of the other drives or structures, each valid in its own FMU.
    for other in Rig::all().iter().filter(|o| o.structure != rig.structure) {
        inst.log.clear();
        refused(&valid_bytes(other), &format!("a state of the {} FMU", other.structure));
        assert!(inst.log.last().text.starts_with("fmi2DeSerializeFMUstate"), "{}", inst.log.last().text);
        cases += 1;
    }
    // Consistent bytes whose content no instance can have.
    fn f64_at(at: usize, v: f64) -> impl Fn(&mut Vec<u8>) {
        move |b: &mut Vec<u8>| b[at..at + 8].copy_from_slice(&v.to_le_bytes())
    }
    type Edit = Box<dyn Fn(&mut Vec<u8>)>;
    let edits: Vec<(&str, Edit)> = vec![
        ("mode fatal", Box::new(|b: &mut Vec<u8>| b[offset::MODE] = 5)),
        ("mode 255", Box::new(|b: &mut Vec<u8>| b[offset::MODE] = 255)),
        ("negative inertia", Box::new(f64_at(offset::PARAMS, -1.0))),
        ("NaN parameter", Box::new(f64_at(offset::PARAMS + 8, f64::NAN))),
        // The optional terms: the model's checks of the whole set hold for a restored state too.
        ("zero Stribeck speed", Box::new(f64_at(offset::param(ParameterId::Vs0), 0.0))),
        ("negative Stribeck torque", Box::new(f64_at(offset::param(ParameterId::Fs0), -1e-3))),
        ("NaN arm spring", Box::new(f64_at(offset::param(ParameterId::K0), f64::NAN))),
        ("infinite bias torque", Box::new(f64_at(offset::param(ParameterId::TauBias), f64::INFINITY))),
        (
            "a Stribeck torque below the Coulomb torque (fs1 < fc1)",
            Box::new(|b: &mut Vec<u8>| {
                f64_at(offset::param(ParameterId::Fc1), 2e-3)(b);
                f64_at(offset::param(ParameterId::Fs1), 1e-3)(b);
            }),
        ),
        ("cpr 0", Box::new(|b: &mut Vec<u8>| b[offset::CPR..offset::CPR + 4].copy_from_slice(&0i32.to_le_bytes()))),
        ("NaN state", Box::new(f64_at(offset::X + 8, f64::NAN))),
        ("infinite torque", Box::new(f64_at(offset::TAU, f64::INFINITY))),
        ("NaN time", Box::new(f64_at(offset::TIME, f64::NAN))),
        ("option flag 2", Box::new(|b: &mut Vec<u8>| b[offset::STOP_FLAG] = 2)),
        (
            "infinite stop time",
            Box::new(|b: &mut Vec<u8>| {
                b[offset::STOP_FLAG] = 1;
                f64_at(offset::STOP, f64::INFINITY)(b);
            }),
        ),
        ("tolerance flag 7", Box::new(|b: &mut Vec<u8>| b[offset::TOL_FLAG] = 7)),
        ("zero rtol", Box::new(f64_at(offset::RTOL, 0.0))),
        ("negative step hint", Box::new(f64_at(offset::HINT, -1.0))),
        ("NaN grid step", Box::new(f64_at(offset::GRID_STEP, f64::NAN))),
        ("zero encoder period", Box::new(f64_at(offset::ENCODER_PERIOD, 0.0))),
        ("negative encoder period", Box::new(f64_at(offset::ENCODER_PERIOD, -1e-3))),
        ("infinite encoder period", Box::new(f64_at(offset::ENCODER_PERIOD, f64::INFINITY))),
        ("NaN sampled angle", Box::new(f64_at(offset::SAMPLED + 8, f64::NAN))),
        ("next-sample flag 2", Box::new(|b: &mut Vec<u8>| b[offset::NEXT_FLAG] = 2)),
        (
            "infinite next sample",
            Box::new(|b: &mut Vec<u8>| {
                b[offset::NEXT_FLAG] = 1;
                f64_at(offset::NEXT, f64::INFINITY)(b);
            }),
        ),
        ("NaN event time", Box::new(f64_at(offset::EVENT_TIME, f64::NAN))),
        ("infinite integrator step time", Box::new(f64_at(offset::STEP_TIMES + 8, f64::INFINITY))),
        (
            "time past the stop time",
            Box::new(|b: &mut Vec<u8>| {
                b[offset::STOP_FLAG] = 1;
                f64_at(offset::STOP, 1e-4)(b);
            }),
        ),
        (
            "start after the stop time",
            Box::new(|b: &mut Vec<u8>| {
                b[offset::STOP_FLAG] = 1;
                f64_at(offset::STOP, 1.0)(b);
                f64_at(offset::START, 2.0)(b);
            }),
        ),
    ];
    // The drive's byte and the parameters its drive uses (km and i_max for a current
    // drive, km, Rm and v_max for a voltage drive; wc and Lm must be 0).
    let p = |k: usize| offset::DRIVE_PARAMS + 8 * k;
    let (km, rm, lm, wc, i_max, v_max, v_offset, i_offset) = (p(0), p(1), p(2), p(3), p(4), p(5), p(6), p(7));
    let drive_edits: Vec<(&str, Edit)> = match (rig.kind, rig.structure.current_state) {
        (DriveKind::Torque, _) => vec![],
        // With the motor current a state (version 9): wc or Lm must stay > 0, the current finite.
        (DriveKind::Current, true) => vec![
            ("negative km", Box::new(f64_at(km, -0.05))),
            ("wc = 0 (no current state) in a version-9 state", Box::new(f64_at(wc, 0.0))),
            ("NaN i_offset", Box::new(f64_at(i_offset, f64::NAN))),
            ("negative wc", Box::new(f64_at(wc, -200.0))),
            ("NaN wc", Box::new(f64_at(wc, f64::NAN))),
            ("NaN current", Box::new(f64_at(offset::CURRENT, f64::NAN))),
            ("infinite current", Box::new(f64_at(offset::CURRENT, f64::INFINITY))),
        ],
        (DriveKind::Voltage, true) => vec![
            ("zero Rm", Box::new(f64_at(rm, 0.0))),
            ("Lm = 0 (no current state) in a version-9 state", Box::new(f64_at(lm, 0.0))),
            ("infinite v_offset", Box::new(f64_at(v_offset, f64::INFINITY))),
            ("negative Lm", Box::new(f64_at(lm, -1e-3))),
            ("infinite Lm", Box::new(f64_at(lm, f64::INFINITY))),
            ("NaN current", Box::new(f64_at(offset::CURRENT, f64::NAN))),
        ],
        (DriveKind::Current, false) => vec![
            ("negative km", Box::new(f64_at(km, -0.05))),
            ("NaN km", Box::new(f64_at(km, f64::NAN))),
            ("wc > 0 (a current state this FMU does not have)", Box::new(f64_at(wc, 100.0))),
            ("negative i_max", Box::new(f64_at(i_max, -1.0))),
            ("NaN i_max", Box::new(f64_at(i_max, f64::NAN))),
            ("infinite i_offset", Box::new(f64_at(i_offset, f64::NEG_INFINITY))),
        ],
        (DriveKind::Voltage, false) => vec![
            ("zero km", Box::new(f64_at(km, 0.0))),
            ("zero Rm", Box::new(f64_at(rm, 0.0))),
            ("NaN Rm", Box::new(f64_at(rm, f64::NAN))),
            ("Lm > 0 (a current state this FMU does not have)", Box::new(f64_at(lm, 1e-3))),
            ("negative v_max", Box::new(f64_at(v_max, -1.0))),
            ("NaN v_max", Box::new(f64_at(v_max, f64::NAN))),
            ("NaN v_offset", Box::new(f64_at(v_offset, f64::NAN))),
        ],
    };
    let kind_edits: Vec<(&str, Edit)> = match rig.kind {
        DriveKind::Torque => vec![],
        kind => vec![
            ("drive kind 0 (torque) in a version-8 state", Box::new(|b: &mut Vec<u8>| b[offset::DRIVE] = 0)),
            ("drive kind 3", Box::new(|b: &mut Vec<u8>| b[offset::DRIVE] = 3)),
            ("drive kind 255", Box::new(|b: &mut Vec<u8>| b[offset::DRIVE] = 255)),
            (
                "the other drive's kind",
                Box::new(move |b: &mut Vec<u8>| b[offset::DRIVE] = if kind == DriveKind::Current { 2 } else { 1 }),
            ),
        ],
    };
    for (what, edit) in edits.iter().chain(&kind_edits).chain(&drive_edits) {
        let mut b = bytes.clone();
        edit(&mut b);
        reseal(&mut b);
        refused(&b, what);
        cases += 1;
    }
    // Trailing bytes after the checksum are ignored (the importer may pass a larger buffer).
    let mut padded = bytes.clone();
    padded.extend([0xee; 64]);
    let (s, mut state) = inst.deserialize(&padded);
    assert_eq!(s, OK);
    assert_eq!(inst.set_fmu_state(state), OK);
    assert_eq!(inst.free_fmu_state(&mut state), OK);
    cases += 1;
    probe(&inst, Sc, "after the corrupted states");
    assert_eq!(inst.do_step(1e-3, 1e-3), OK);
    cases
}

/// Regression: a serialized state with a valid checksum whose communication-step
/// counter is at its maximum made the next fmi2DoStep overflow that counter (a
/// panic, so fmi2Fatal, in a build with overflow checks; a wrapped counter and an
/// end time before the start, so fmi2Discard, without). Now refused when read, and
/// a run of equal steps that long starts a new one instead of overflowing.
pub fn grid_counter_overflow() -> usize {
    on_all(grid_counter_overflow_on)
}

/// [`grid_counter_overflow`] on `rig`.
pub fn grid_counter_overflow_on(rig: &Rig) -> usize {
    let mut b = valid_bytes(rig);
    b[offset::GRID_STEPS..offset::GRID_STEPS + 8].copy_from_slice(&u64::MAX.to_le_bytes());
    reseal(&mut b);
    let (inst, _) = reach(rig, Sc);
    let (s, state) = inst.deserialize(&b);
    assert_eq!(s, ERROR, "an inconsistent step grid is refused: {:?}", inst.log.messages().last());
    assert!(state.is_null());
    assert_eq!(inst.do_step(1e-3, 1e-3), OK);
    probe(&inst, Sc, "after the refused state");
    1
}

/// The file the child of [`from_another_process`] writes `rig`'s state into, beside `file`.
fn state_file(file: &std::path::Path, rig: &Rig) -> std::path::PathBuf {
    let suffix = if rig.structure.current_state { "5" } else { "" };
    file.with_extension(format!("{}{suffix}", rig.kind.name()))
}

/// A state serialized by another process (`child` runs in it) restores here and
/// continues exactly like this process's own run, for each FMU of [`Rig::all`].
pub fn from_another_process(child: impl FnOnce(&std::path::Path) -> std::process::ExitStatus) -> usize {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("state.bin");
    let status = child(&file);
    assert!(status.success(), "the child process failed: {status}");
    on_all(|rig| {
        let bytes = std::fs::read(state_file(&file, rig)).unwrap();
        let ours = rig.instance();
        run_to(rig, &ours, 250);
        let (_, mut mine) = ours.get_fmu_state();
        assert_eq!(ours.serialize(mine).1, bytes, "the other process wrote the same bytes ({} FMU)", rig.kind);
        assert_eq!(ours.free_fmu_state(&mut mine), OK);
        let expected = continue_to(&ours, 250, 600);
        let fresh = rig.instance();
        let (s, mut state) = fresh.deserialize(&bytes);
        assert_eq!(s, OK, "{:?}", fresh.log.messages());
        assert_eq!(fresh.set_fmu_state(state), OK);
        assert_eq!(continue_to(&fresh, 250, 600), expected, "{} FMU", rig.kind);
        assert_eq!(fresh.free_fmu_state(&mut state), OK);
        1
    })
}

/// The child's half of [`from_another_process`]: for each FMU of [`Rig::all`], 250 steps
/// of 1 ms, then the serialized state into a file beside `file` named for the drive.
pub fn serialize_for_another_process(file: &std::path::Path) {
    for rig in Rig::all() {
        let inst = rig.instance();
        run_to(&rig, &inst, 250);
        let (_, mut state) = inst.get_fmu_state();
        let (s, bytes) = inst.serialize(state);
        assert_eq!(s, OK);
        assert_eq!(inst.free_fmu_state(&mut state), OK);
        std::fs::write(state_file(file, &rig), bytes).unwrap();
    }
}

fn run_to(rig: &Rig, inst: &Instance, steps: u32) {
    assert_eq!(rig.set(inst, &[rig.kind.input_name(), "b0"], &[rig.amplitude(), 1e-4]), OK);
    assert_eq!(inst.setup(Some(1e-9), 0.0, Some(1.0)), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    continue_to(inst, 0, steps);
}

fn continue_to(inst: &Instance, from: u32, to: u32) -> [f64; 4] {
    for k in from..to {
        assert_eq!(inst.do_step(f64::from(k) * 1e-3, 1e-3), OK);
    }
    inst.state()
}
