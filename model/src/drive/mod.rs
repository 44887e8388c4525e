//! The motor and its drive: what turns the model's input u into the torque τ on the arm.
//!
//! Three drives, chosen in the parameter file by `drive = "torque" | "current" | "voltage"`:
//!
//! - **torque** (the default): u is the torque τ [N·m] itself. This is the model without a
//!   drive, unchanged bit for bit: [`Drive::torque`] returns u.
//! - **current**: a servo drive with an internal current loop. u is the current command [A];
//!   with the ideal loop (bandwidth wc = 0, meaning infinitely fast) the motor current is
//!   i = clamp(u, ±i_max) [A] and τ = km·i; a loop of finite bandwidth is below.
//!   (Throughout, u includes the drive's offset: u + i_offset [A] or u + v_offset [V], 0 by default.)
//! - **voltage**: a DC motor on an amplifier. u is the applied voltage v [V], clamped at
//!   ±v_max; Lm di/dt = v − Rm·i − km·θ̇0, with Lm = 0 (the quasi-static motor, the usual
//!   model at millisecond sampling since Lm/Rm is a fraction of a millisecond; Lm > 0 below)
//!   i = (clamp(v, ±v_max) − km·θ̇0)/Rm and τ = km·i. The back-EMF acts as a viscous
//!   damping km²/Rm on the arm, beside b0.
//!
//! The rotor's inertia is not a drive parameter: it stays inside the arm inertia I0 (the
//! parameter table's I0 is "arm and rotor"), and the motor's own friction inside b0, fc0.
//!
//! The drive parameters ([`DriveParameters`], [`DRIVE_PARAMETERS`]) are generic over the
//! scalar like the model's [`Parameters`](crate::Parameters), so that the identification
//! can carry derivatives with respect to km and Rm through [`Drive::torque`]. They are a
//! table of their own, not rows of the model's parameter table: the torque drive's
//! parameters, its FMU variables and its identification unknowns stay what they were.
//!
//! # The current loop of finite bandwidth (wc > 0)
//!
//! The loop di/dt = wc·(clamp(u, ±i_max) − i) does not depend on the mechanics: its current
//! is a linear filter of the command alone. Under the zero-order hold (u = u_k on
//! [t_k, t_k+1)) it is exact in closed form,
//! i(t) = u_c + (i_k − u_c)·e^{−wc·(t − t_k)} with u_c = clamp(u_k, ±i_max),
//! so the loop needs no fifth state in the mechanical ODE: the torque inside each
//! integration stage is km·i(t) from that closed form ([`Drive::loop_current`],
//! [`loop_rk4_step`](crate::loop_rk4_step), [`advance_with_current`](crate::advance_with_current)), and the
//! current is carried from one sample to the next. A log starts with the loop at rest,
//! i = 0 at its first sample ([`LOOP_INITIAL_CURRENT`]): a drive enabled with a zero command
//! before the log starts. Over one sample the current obeys the linear recursion
//! i_{k+1} = a·i_k + (1 − a)·u_c,k with a = e^{−wc·h}. The derivatives with respect to wc and
//! km come from the dual numbers like every other parameter's.
//!
//! The FMU carries the loop's current as a fifth state instead (an FMU whose drive has
//! wc > 0 has the states θ0, θ̇0, θ1, θ̇1, i; its Co-Simulation steps with the same closed
//! form). [`Drive::validate_with_loop`] is the check of the paths that carry the current
//! from one sample to the next, [`Drive::validate_with_current`] that of the five-state paths
//! (the FMU's among them), and [`Drive::validate`] that of a path whose state has no motor
//! current at all (it refuses wc > 0 and Lm > 0).
//!
//! # The motor with inductance (Lm > 0)
//!
//! A motor with inductance (Lm > 0: Lm di/dt = clamp(v, ±v_max) − Rm·i − km·θ̇0) couples the
//! current to θ̇0: it is a real fifth state. The model has it on a state of its own,
//! [`StateWithCurrent`](crate::StateWithCurrent) = (θ0, θ̇0, θ1, θ̇1, i), in
//! [`derivative_with_current`](crate::derivative_with_current) and
//! [`simulate_with_current`](crate::simulate_with_current) (which also take the current loop
//! as an integrated state, an independent check of the closed form). The FMU uses it too: a
//! parameter file with Lm > 0 or wc > 0 read by
//! [`ParameterFile::with_current_from_toml_str`](crate::ParameterFile::with_current_from_toml_str) exports an
//! FMU with the motor current `current` \[A\] as its fifth continuous state and `der(current)`
//! \[A/s\] as its derivative (FMI 2.0 and 3.0, Co-Simulation and Model Exchange), in which wc
//! or Lm must stay > 0. The mechanical model itself keeps its four states
//! ([`N_STATES`](crate::N_STATES) = 4): the fifth is appended at [`CURRENT`](crate::CURRENT) = 4 by the
//! paths that need it.

use crate::error::ModelError;
use crate::scalar::Real;

/// The current i [A] of a current loop at a log's first sample: the loop at rest.
pub const LOOP_INITIAL_CURRENT: f64 = 0.0;

/// Which drive turns the model's input into the torque on the arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum DriveKind {
    /// The input is the torque τ [N·m] (no drive modelled).
    #[default]
    Torque,
    /// The input is a current command [A] to a servo drive with a current loop.
    Current,
    /// The input is the voltage [V] applied to a DC motor.
    Voltage,
}

impl DriveKind {
    /// Every drive, in the order of their names in [`DriveKind::NAMES`].
    pub const ALL: [DriveKind; 3] = [DriveKind::Torque, DriveKind::Current, DriveKind::Voltage];

    /// The values of the parameter file's `drive` key.
    pub const NAMES: [&'static str; 3] = ["torque", "current", "voltage"];

    /// The drive's name as the parameter file's `drive` key spells it.
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }

    /// The drive called `name` (`"torque"`, `"current"`, `"voltage"`; case-sensitive).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::NAMES.iter().position(|n| *n == name).map(|i| Self::ALL[i])
    }

    /// What the model's input u is for this drive: its name (`tau`, `current_command`, `voltage`).
    pub fn input_name(self) -> &'static str {
        match self {
            DriveKind::Torque => "tau",
            DriveKind::Current => "current_command",
            DriveKind::Voltage => "voltage",
        }
    }

    /// The unit of the model's input u for this drive, in the FMI spelling (`N.m`, `A`, `V`).
    pub fn input_unit(self) -> &'static str {
        match self {
            DriveKind::Torque => "N.m",
            DriveKind::Current => "A",
            DriveKind::Voltage => "V",
        }
    }

    /// The parameter-file key that sets this drive.
    pub const KEY: &'static str = "drive";
}

impl core::fmt::Display for DriveKind {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

/// The parameters of the motor and its drive (SI units).
///
/// Generic over the scalar like [`Parameters`](crate::Parameters); names in parameter files
/// are those of [`DRIVE_PARAMETERS`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveParameters<T = f64> {
    /// Motor torque constant km [N·m/A], equal to its back-EMF constant [V·s/rad].
    pub km: T,
    /// Motor winding resistance Rm [Ω] (voltage drive).
    pub rm: T,
    /// Motor winding inductance Lm [H] (voltage drive); 0 is the quasi-static motor, Lm > 0
    /// needs the current as a state ([`derivative_with_current`](crate::derivative_with_current)).
    pub lm: T,
    /// Bandwidth wc [rad/s] of the current loop (current drive); 0 is the ideal loop, wc > 0
    /// a first-order loop whose current is carried across samples ([`Drive::loop_current`]).
    pub wc: T,
    /// Current limit i_max [A] of the current drive: the command is clamped to ±i_max.
    pub i_max: T,
    /// Voltage limit v_max [V] of the voltage drive: the applied voltage is clamped to ±v_max.
    pub v_max: T,
    /// Voltage offset v_offset [V] of the voltage drive: the amplifier applies
    /// clamp(u + v_offset, ±v_max). Default 0.
    pub v_offset: T,
    /// Current offset i_offset [A] of the current drive: the loop drives
    /// clamp(u + i_offset, ±i_max). Default 0.
    pub i_offset: T,
}

/// How many drive parameters there are: the length of [`DRIVE_PARAMETERS`].
pub const N_DRIVE_PARAMETERS: usize = 8;

/// Names a drive parameter; the order is that of [`DRIVE_PARAMETERS`] and [`DriveParameters::to_array`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum DriveParameterId {
    /// Motor torque constant km [N·m/A].
    Km,
    /// Winding resistance Rm [Ω].
    Rm,
    /// Winding inductance Lm [H].
    Lm,
    /// Current-loop bandwidth wc [rad/s].
    Wc,
    /// Current limit i_max [A].
    IMax,
    /// Voltage limit v_max [V].
    VMax,
    /// Voltage offset v_offset [V].
    VOffset,
    /// Current offset i_offset [A].
    IOffset,
}

/// What is known of one drive parameter: name, symbol, unit, meaning, default, range and
/// the drives it belongs to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveParameterInfo {
    /// Which parameter this row describes.
    pub id: DriveParameterId,
    /// Name in parameter files (`km`, `Rm`, …).
    pub name: &'static str,
    /// Symbol in reports and documents (`kₘ`, `Rₘ`, …).
    pub symbol: &'static str,
    /// Unit, in the FMI spelling (`N.m/A`, `Ohm`, …).
    pub unit: &'static str,
    /// One-line meaning.
    pub description: &'static str,
    /// Value when the file does not give it; `None` where a drive that uses it needs it given.
    pub default: Option<f64>,
    /// Whether 0 is allowed (bandwidth and inductance may be 0; a torque constant may not).
    pub min_inclusive: bool,
    /// Whether the parameter may be negative too (the offsets); then `min_inclusive` is true.
    pub signed: bool,
    /// The drives that use the parameter; a file giving it for another drive is refused.
    pub drives: &'static [DriveKind],
}

/// Every drive parameter, in the order of the fields of [`DriveParameters`].
pub const DRIVE_PARAMETERS: [DriveParameterInfo; N_DRIVE_PARAMETERS] = [
    DriveParameterInfo {
        id: DriveParameterId::Km,
        name: "km",
        symbol: "kₘ",
        unit: "N.m/A",
        description: "Motor torque constant (= back-EMF constant in V.s/rad)",
        default: None,
        min_inclusive: false,
        signed: false,
        drives: &[DriveKind::Current, DriveKind::Voltage],
    },
    DriveParameterInfo {
        id: DriveParameterId::Rm,
        name: "Rm",
        symbol: "Rₘ",
        unit: "Ohm",
        description: "Motor winding resistance",
        default: None,
        min_inclusive: false,
        signed: false,
        drives: &[DriveKind::Voltage],
    },
    DriveParameterInfo {
        id: DriveParameterId::Lm,
        name: "Lm",
        symbol: "Lₘ",
        unit: "H",
        description: "Motor winding inductance (0: quasi-static motor)",
        default: Some(0.0),
        min_inclusive: true,
        signed: false,
        drives: &[DriveKind::Voltage],
    },
    DriveParameterInfo {
        id: DriveParameterId::Wc,
        name: "wc",
        symbol: "ω_c",
        unit: "rad/s",
        description: "Current-loop bandwidth (0: ideal loop)",
        default: Some(0.0),
        min_inclusive: true,
        signed: false,
        drives: &[DriveKind::Current],
    },
    DriveParameterInfo {
        id: DriveParameterId::IMax,
        name: "i_max",
        symbol: "i_max",
        unit: "A",
        description: "Current limit of the drive (command clamped to +-i_max)",
        default: Some(f64::INFINITY),
        min_inclusive: false,
        signed: false,
        drives: &[DriveKind::Current],
    },
    DriveParameterInfo {
        id: DriveParameterId::VMax,
        name: "v_max",
        symbol: "v_max",
        unit: "V",
        description: "Voltage limit of the amplifier (voltage clamped to +-v_max)",
        default: Some(f64::INFINITY),
        min_inclusive: false,
        signed: false,
        drives: &[DriveKind::Voltage],
    },
    DriveParameterInfo {
        id: DriveParameterId::VOffset,
        name: "v_offset",
        symbol: "v_off",
        unit: "V",
        description: "Voltage offset of the amplifier (applies clamp(u + v_offset, +-v_max))",
        default: Some(0.0),
        min_inclusive: true,
        signed: true,
        drives: &[DriveKind::Voltage],
    },
    DriveParameterInfo {
        id: DriveParameterId::IOffset,
        name: "i_offset",
        symbol: "i_off",
        unit: "A",
        description: "Current offset of the drive (drives clamp(u + i_offset, +-i_max))",
        default: Some(0.0),
        min_inclusive: true,
        signed: true,
        drives: &[DriveKind::Current],
    },
];

impl DriveParameterId {
    /// Every drive parameter, in table order.
    pub const ALL: [DriveParameterId; N_DRIVE_PARAMETERS] = [
        DriveParameterId::Km,
        DriveParameterId::Rm,
        DriveParameterId::Lm,
        DriveParameterId::Wc,
        DriveParameterId::IMax,
        DriveParameterId::VMax,
        DriveParameterId::VOffset,
        DriveParameterId::IOffset,
    ];

    /// The parameter's row of [`DRIVE_PARAMETERS`].
    pub fn info(self) -> &'static DriveParameterInfo {
        &DRIVE_PARAMETERS[self as usize]
    }

    /// The parameter's name in parameter files (`"km"`, `"Rm"`, …).
    pub fn name(self) -> &'static str {
        self.info().name
    }

    /// The drive parameter called `name`, if there is one (case-sensitive).
    pub fn from_name(name: &str) -> Option<Self> {
        DRIVE_PARAMETERS.iter().find(|p| p.name == name).map(|p| p.id)
    }
}

impl<T: Copy> DriveParameters<T> {
    /// The parameters as an array, in the order of [`DRIVE_PARAMETERS`].
    pub fn to_array(&self) -> [T; N_DRIVE_PARAMETERS] {
        [self.km, self.rm, self.lm, self.wc, self.i_max, self.v_max, self.v_offset, self.i_offset]
    }

    /// Parameters from an array in the order of [`DRIVE_PARAMETERS`].
    pub fn from_array(a: [T; N_DRIVE_PARAMETERS]) -> Self {
        let [km, rm, lm, wc, i_max, v_max, v_offset, i_offset] = a;
        Self { km, rm, lm, wc, i_max, v_max, v_offset, i_offset }
    }

    /// Applies `f` to every parameter (for example to lift them into dual numbers).
    pub fn map<U: Copy>(&self, f: impl FnMut(T) -> U) -> DriveParameters<U> {
        DriveParameters::from_array(self.to_array().map(f))
    }
}

impl<T> core::ops::Index<DriveParameterId> for DriveParameters<T> {
    type Output = T;
    fn index(&self, id: DriveParameterId) -> &T {
        match id {
            DriveParameterId::Km => &self.km,
            DriveParameterId::Rm => &self.rm,
            DriveParameterId::Lm => &self.lm,
            DriveParameterId::Wc => &self.wc,
            DriveParameterId::IMax => &self.i_max,
            DriveParameterId::VMax => &self.v_max,
            DriveParameterId::VOffset => &self.v_offset,
            DriveParameterId::IOffset => &self.i_offset,
        }
    }
}

impl<T> core::ops::IndexMut<DriveParameterId> for DriveParameters<T> {
    fn index_mut(&mut self, id: DriveParameterId) -> &mut T {
        match id {
            DriveParameterId::Km => &mut self.km,
            DriveParameterId::Rm => &mut self.rm,
            DriveParameterId::Lm => &mut self.lm,
            DriveParameterId::Wc => &mut self.wc,
            DriveParameterId::IMax => &mut self.i_max,
            DriveParameterId::VMax => &mut self.v_max,
            DriveParameterId::VOffset => &mut self.v_offset,
            DriveParameterId::IOffset => &mut self.i_offset,
        }
    }
}

impl DriveParameters {
    /// The defaults of [`DRIVE_PARAMETERS`]; km and Rm, which have none, are 1 (a drive that
    /// uses them must be given them: the parameter file requires it).
    pub const DEFAULT: DriveParameters = DriveParameters {
        km: 1.0,
        rm: 1.0,
        lm: 0.0,
        wc: 0.0,
        i_max: f64::INFINITY,
        v_max: f64::INFINITY,
        v_offset: 0.0,
        i_offset: 0.0,
    };
}

impl Default for DriveParameters {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// The drive of a rig: which one, and its parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drive<T = f64> {
    /// Which drive.
    pub kind: DriveKind,
    /// Its parameters; those the drive does not use are ignored.
    pub parameters: DriveParameters<T>,
}

impl Drive {
    /// The torque drive: the input is the torque, as in the model without a drive.
    pub const TORQUE: Drive = Drive { kind: DriveKind::Torque, parameters: DriveParameters::DEFAULT };

    /// An ideal current drive (wc = 0) with torque constant `km` [N·m/A] and current limit
    /// `i_max` [A] (`f64::INFINITY` for none).
    pub fn current_drive(km: f64, i_max: f64) -> Drive {
        Drive { kind: DriveKind::Current, parameters: DriveParameters { km, i_max, ..DriveParameters::DEFAULT } }
    }

    /// A quasi-static voltage drive (Lm = 0) with torque constant `km` [N·m/A], resistance
    /// `rm` [Ω] and voltage limit `v_max` [V] (`f64::INFINITY` for none).
    pub fn voltage_drive(km: f64, rm: f64, v_max: f64) -> Drive {
        Drive { kind: DriveKind::Voltage, parameters: DriveParameters { km, rm, v_max, ..DriveParameters::DEFAULT } }
    }

    /// Checks the parameters the drive uses against their ranges, and that the drive's current
    /// is a function of the input and the state (wc = 0 and Lm = 0): the check of a path whose
    /// state has no motor current and that carries none from one sample to the next (the
    /// FMU, whose state takes the current, checks [`Drive::validate_with_current`]).
    ///
    /// # Errors
    /// [`ModelError::InvalidParameter`] naming the first parameter that is out of range or
    /// asks for a current those paths do not carry.
    pub fn validate(&self) -> Result<(), ModelError> {
        self.validate_with(Support::Static)
    }

    /// [`Drive::validate`] for the paths that carry the current loop's current across samples
    /// ([`simulate_with_drive`](crate::simulate_with_drive),
    /// [`advance_with_current`](crate::advance_with_current), the identifier): wc > 0 is
    /// allowed there, Lm > 0 is not.
    ///
    /// # Errors
    /// [`ModelError::InvalidParameter`] naming the first parameter that is out of range or Lm.
    pub fn validate_with_loop(&self) -> Result<(), ModelError> {
        self.validate_with(Support::Loop)
    }

    /// [`Drive::validate`] for the model with the motor current as a state
    /// ([`derivative_with_current`](crate::derivative_with_current)): wc > 0 and Lm > 0 are allowed there.
    ///
    /// # Errors
    /// [`ModelError::InvalidParameter`] naming the first parameter that is out of range.
    pub fn validate_with_current(&self) -> Result<(), ModelError> {
        self.validate_with(Support::CurrentState)
    }

    fn validate_with(&self, support: Support) -> Result<(), ModelError> {
        for info in DRIVE_PARAMETERS.iter().filter(|i| i.drives.contains(&self.kind)) {
            check(info, self.parameters[info.id], support)?;
        }
        Ok(())
    }
}

/// Which dynamic drives a path of the model supports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Support {
    /// Neither (wc = 0, Lm = 0).
    Static,
    /// The current loop (wc ≥ 0), not the inductance (Lm = 0).
    Loop,
    /// Both, on the five-state paths (the model's, the FMU's).
    CurrentState,
}

impl Default for Drive {
    fn default() -> Self {
        Self::TORQUE
    }
}

/// Checks one drive parameter's value against its range and against what the path `support`
/// has.
pub(crate) fn check(info: &DriveParameterInfo, v: f64, support: Support) -> Result<(), ModelError> {
    check_range(info, v)?;
    let err = |reason| Err(ModelError::InvalidParameter { name: info.name, value: v, reason });
    match info.id {
        DriveParameterId::Wc if v > 0.0 && support == Support::Static => {
            err("a current loop of finite bandwidth is not supported here: this path's state has no motor current \
             (the FMU and the five-state simulation carry it); use wc = 0 (the ideal loop)")
        }
        DriveParameterId::Lm if v > 0.0 && support != Support::CurrentState => {
            err("a motor inductance needs the motor current as a state, which this path does not carry: \
             use Lm = 0 (the quasi-static motor)")
        }
        _ => Ok(()),
    }
}

/// Checks one drive parameter's value against its range.
fn check_range(info: &DriveParameterInfo, v: f64) -> Result<(), ModelError> {
    let err = |reason| Err(ModelError::InvalidParameter { name: info.name, value: v, reason });
    let is_limit = matches!(info.id, DriveParameterId::IMax | DriveParameterId::VMax);
    if v.is_nan() || (v.is_infinite() && !(is_limit && v > 0.0)) {
        return err("not a finite number");
    }
    if info.signed {
        return Ok(());
    }
    if info.min_inclusive && v < 0.0 {
        return err("must be >= 0");
    }
    if !info.min_inclusive && v <= 0.0 {
        return err("must be > 0");
    }
    Ok(())
}

/// `u` clamped to ±`limit`; outside the limits the result is the limit itself (no
/// derivative with respect to `u`). A NaN `u` stays NaN.
#[inline]
fn clamp<T: Real>(u: T, limit: T) -> T {
    if u.re() > limit.re() {
        limit
    } else if u.re() < -limit.re() {
        -limit
    } else {
        u
    }
}

impl<T: Real> Drive<T> {
    /// The motor current i [A] at input `u` (A or V) and arm rate `omega0` [rad/s]; `None`
    /// for the torque drive, which has no motor current.
    ///
    /// Current drive: i = clamp(u, ±i_max). Voltage drive: i = (clamp(u, ±v_max) − km·θ̇0)/Rm.
    #[inline]
    pub fn current(&self, u: T, omega0: T) -> Option<T> {
        let d = &self.parameters;
        match self.kind {
            DriveKind::Torque => None,
            DriveKind::Current => Some(clamp(u + d.i_offset, d.i_max)),
            DriveKind::Voltage => Some((clamp(u + d.v_offset, d.v_max) - d.km * omega0) / d.rm),
        }
    }

    /// The torque τ [N·m] on the arm at input `u` and arm rate `omega0` [rad/s].
    ///
    /// Torque drive: τ = u (exactly). Current drive: τ = km·clamp(u, ±i_max). Voltage drive:
    /// τ = km·(clamp(u, ±v_max) − km·θ̇0)/Rm.
    #[inline]
    pub fn torque(&self, u: T, omega0: T) -> T {
        let d = &self.parameters;
        match self.kind {
            DriveKind::Torque => u,
            DriveKind::Current => d.km * clamp(u + d.i_offset, d.i_max),
            DriveKind::Voltage => d.km * (clamp(u + d.v_offset, d.v_max) - d.km * omega0) / d.rm,
        }
    }

    /// The command u (N·m, A or V) that makes the torque `tau` [N·m] at arm rate `omega0`
    /// [rad/s] with the drive's current at its quasi-static value, before any clamp: the
    /// inverse of [`Drive::torque`] within the limits. Torque: u = τ; current: u = τ/km;
    /// voltage: u = Rm·τ/km + km·θ̇0 (the back-EMF made up).
    #[inline]
    pub fn command_for_torque(&self, tau: T, omega0: T) -> T {
        let d = &self.parameters;
        match self.kind {
            DriveKind::Torque => tau,
            DriveKind::Current => tau / d.km,
            DriveKind::Voltage => d.rm * tau / d.km + d.km * omega0,
        }
    }

    /// The largest |u| the drive passes on: i_max [A], v_max [V], or infinity for the torque drive.
    #[inline]
    pub fn command_limit(&self) -> f64 {
        match self.kind {
            DriveKind::Torque => f64::INFINITY,
            DriveKind::Current => self.parameters.i_max.re(),
            DriveKind::Voltage => self.parameters.v_max.re(),
        }
    }

    /// The drive with its current at its quasi-static value: Lm = 0 and wc = 0 (the same drive
    /// when it has no current state).
    #[inline]
    pub fn quasi_static(&self) -> Drive<T> {
        let mut d = *self;
        (d.parameters.lm, d.parameters.wc) = (T::cst(0.0), T::cst(0.0));
        d
    }

    /// Whether the motor current is a state of this drive: a current loop of finite
    /// bandwidth (wc > 0) or a motor with inductance (Lm > 0).
    #[inline]
    pub fn has_current_state(&self) -> bool {
        match self.kind {
            DriveKind::Torque => false,
            DriveKind::Current => self.parameters.wc.re() > 0.0,
            DriveKind::Voltage => self.parameters.lm.re() > 0.0,
        }
    }

    /// Whether this is a current drive whose loop has a finite bandwidth (wc > 0): its current
    /// must be carried across samples ([`Drive::loop_current`]).
    #[inline]
    pub fn has_current_loop(&self) -> bool {
        self.kind == DriveKind::Current && self.parameters.wc.re() > 0.0
    }

    /// e^{−wc·τ} for the elapsed time `tau` [s] ≥ 0: the loop's decay over τ, 0 for the ideal
    /// loop (wc = 0). In dual numbers its derivative is exact, −τ·e^{−wc·τ} per unit of wc.
    #[inline]
    pub fn loop_decay(&self, tau: f64) -> T {
        let wc = self.parameters.wc;
        if wc.re() <= 0.0 {
            return T::cst(0.0);
        }
        let e = (-wc.re() * tau).exp();
        // First order in wc − wc.re (0 in value): the value e, the derivative −τ·e·dwc.
        T::cst(e) * (T::cst(1.0) - (wc - T::cst(wc.re())).scale(tau))
    }

    /// The current loop's current [A] a time `tau` [s] after it was `i` [A], the command `u`
    /// [A] held: u_c + (i − u_c)·e^{−wc·τ} with u_c = clamp(u, ±i_max) (u_c itself for the
    /// ideal loop, wc = 0). The exact solution of di/dt = wc·(u_c − i).
    #[inline]
    pub fn loop_current(&self, i: T, u: T, tau: f64) -> T {
        let uc = clamp(u + self.parameters.i_offset, self.parameters.i_max);
        if self.parameters.wc.re() <= 0.0 {
            return uc;
        }
        uc + (i - uc) * self.loop_decay(tau)
    }

    /// The rate di/dt [A/s] of the motor current `i` [A] at input `u` and arm rate `omega0`
    /// [rad/s]: wc·(clamp(u, ±i_max) − i) for a current loop of bandwidth wc > 0,
    /// (clamp(u, ±v_max) − Rm·i − km·θ̇0)/Lm for a motor with inductance Lm > 0, and 0 for a
    /// drive without a current state.
    #[inline]
    pub fn current_rate(&self, u: T, omega0: T, i: T) -> T {
        let d = &self.parameters;
        if !self.has_current_state() {
            return T::cst(0.0);
        }
        match self.kind {
            DriveKind::Torque => T::cst(0.0),
            DriveKind::Current => d.wc * (clamp(u + d.i_offset, d.i_max) - i),
            DriveKind::Voltage => (clamp(u + d.v_offset, d.v_max) - d.rm * i - d.km * omega0) / d.lm,
        }
    }
}

#[cfg(test)]
mod tests;
