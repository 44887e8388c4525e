//! The parameter file: the TOML a rig is described in (the model's parameters, the
//! encoder resolutions and the drive with its parameters), read with the line and column of
//! each error and written back.

use crate::drive::{self, DRIVE_PARAMETERS, Drive, DriveKind, DriveParameterId, N_DRIVE_PARAMETERS, Support};
use crate::error::ModelError;
use crate::params::{N_PARAMETERS, NAMES, PARAMETERS, ParameterId, Parameters, table1};
use crate::state::N_JOINTS;
use serde::Deserialize;
use serde::de::{self, Deserializer, MapAccess, Visitor};

impl Parameters {
    /// Reads a parameter file: TOML with top-level keys named as in
    /// [`PARAMETERS`]; keys not given keep their Table I default. The encoder keys
    /// `cpr0`, `cpr1` ([`ENCODER_KEYS`]) are accepted and checked; the model has no
    /// encoders, so they are read by [`ParameterFile::from_toml_str`] only.
    ///
    /// ```
    /// let p = furuta_model::Parameters::from_toml_str("I0 = 5e-4\nb0 = 1e-4\n").unwrap();
    /// assert_eq!(p.i0, 5e-4);
    /// assert_eq!(p.l1, 0.1475);
    /// ```
    ///
    /// A file that chooses a drive other than the torque drive (`drive = "voltage"`, see
    /// [`ParameterFile`]) is refused at its `drive` key: the parameters alone would not say
    /// what the model's input is. [`ParameterFile::from_toml_str`] reads such files.
    ///
    /// # Errors
    /// [`ModelError::ParameterFile`] with line and column for a syntax error, an
    /// unknown key, a value that is not a number, a value outside its range, or a
    /// drive other than the torque drive.
    pub fn from_toml_str(text: &str) -> Result<Self, ModelError> {
        ParameterFile::torque_from_toml_str(text).map(|f| f.parameters)
    }

    /// Writes the parameters as a parameter file that [`Parameters::from_toml_str`] reads back.
    pub fn to_toml_string(&self) -> String {
        ParameterFile::from(*self).to_toml_string()
    }
}

/// The parameter-file keys of the encoder resolutions, one per joint (0 the arm, 1 the
/// pendulum): the names of the FMU's variables for them.
pub const ENCODER_KEYS: [&str; N_JOINTS] = ["cpr0", "cpr1"];

/// The parameter-file keys of a drive rig's logger delays [samples]: the command channel's
/// ([`SampleDelays::input`]) and the logged motor current's ([`SampleDelays::current`]).
pub const DELAY_KEYS: [&str; 2] = ["input_delay", "current_delay"];

/// Largest logger delay a parameter file gives [samples].
pub const MAX_SAMPLE_DELAY: u32 = 3;

/// The sample delays of a drive rig's logger, as `furuta identify` estimates them and
/// `furuta validate` and `simulate --input` remove them: properties of how the rig's logs are
/// recorded, not of the model (an FMU of the rig has no delay).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SampleDelays {
    /// Input delay d_u [samples], key `input_delay`: the command (voltage [V] or current
    /// command [A]) logged at row k acted over [t_(k+d_u), t_(k+d_u+1)).
    pub input: Option<u32>,
    /// Current delay d_i [samples], key `current_delay`: row k logs the motor current [A] of
    /// t_(k−d_i).
    pub current: Option<u32>,
}

impl SampleDelays {
    /// Whether the file gives either delay.
    pub fn is_given(&self) -> bool {
        self.input.is_some() || self.current.is_some()
    }
}

/// Everything a parameter file gives: the model's parameters and, where the file names
/// them, the encoder resolutions.
///
/// `cpr0`, `cpr1` are the resolutions of the arm's and the pendulum's encoder in lines
/// (counts per revolution before ×4 quadrature decoding): an FMU packed from the file
/// starts its `cpr0`/`cpr1` there, so its outputs `counts0`/`counts1` count
/// ⌊θ·4·cpr/(2π)⌋. The model's dynamics do not depend on them.
///
/// The key `drive` chooses the drive ([`DriveKind`]: `"torque"`, the default, `"current"`
/// or `"voltage"`) and the keys of [`DRIVE_PARAMETERS`] (`km`, `Rm`, `Lm`, `wc`, `i_max`,
/// `v_max`) its parameters: a current drive needs `km`, a voltage drive `km` and `Rm`; a
/// drive parameter the chosen drive does not use is refused, as a reminder of a missing or
/// wrong `drive` key.
///
/// ```
/// let f = furuta_model::ParameterFile::from_toml_str("m1 = 0.04\ncpr1 = 2048\n").unwrap();
/// assert_eq!((f.parameters.m1, f.cpr), (0.04, [None, Some(2048)]));
/// let f = furuta_model::ParameterFile::from_toml_str("drive = \"voltage\"\nkm = 0.042\nRm = 8.4\nv_max = 10\n").unwrap();
/// assert_eq!((f.drive.kind, f.drive.parameters.rm), (furuta_model::DriveKind::Voltage, 8.4));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParameterFile {
    /// The model's parameters (Table I where the file does not give one).
    pub parameters: Parameters,
    /// Encoder resolution of joint j [lines per revolution], `cpr0`/`cpr1`, if the file gives it.
    pub cpr: [Option<i32>; N_JOINTS],
    /// The drive and its parameters (`drive`, `km`, `Rm`, …); [`Drive::TORQUE`] where the
    /// file has no `drive` key.
    pub drive: Drive,
    /// A drive rig's logger delays (`input_delay`, `current_delay`) [samples], where the file
    /// gives them.
    pub delays: SampleDelays,
}

impl From<Parameters> for ParameterFile {
    /// `parameters` with the torque drive and no encoder resolutions.
    fn from(parameters: Parameters) -> Self {
        ParameterFile { parameters, cpr: [None; N_JOINTS], drive: Drive::TORQUE, delays: SampleDelays::default() }
    }
}

impl ParameterFile {
    /// Reads a parameter file (see [`Parameters::from_toml_str`]) with its encoder resolutions.
    ///
    /// # Errors
    /// [`ModelError::ParameterFile`] with line and column for a syntax error, an unknown
    /// key, a value that is not a number, a parameter outside its range, or an encoder
    /// resolution that is not a whole number from 1 to 2147483647; for an unknown drive, a
    /// drive parameter out of range or one the drive does not use (at the parameter), and a
    /// drive parameter the drive needs but the file lacks (at the `drive` key).
    pub fn from_toml_str(text: &str) -> Result<Self, ModelError> {
        Self::parse_with(text, Support::Loop).map(|(file, _)| file)
    }

    /// Reads a parameter file for the paths with the motor current as a fifth state
    /// ([`simulate_with_current`](crate::simulate_with_current), the FMU): a current loop of finite
    /// bandwidth (wc > 0) and a motor inductance (Lm > 0) are both read
    /// ([`Drive::validate_with_current`]).
    ///
    /// # Errors
    /// Those of [`ParameterFile::from_toml_str`], with wc > 0 and Lm > 0 allowed.
    pub fn with_current_from_toml_str(text: &str) -> Result<Self, ModelError> {
        Self::parse_with(text, Support::CurrentState).map(|(file, _)| file)
    }

    /// Reads a parameter file whose drive must be the torque drive: for the readers that do
    /// not take other drives yet (the FMU, the identifier).
    ///
    /// # Errors
    /// Those of [`ParameterFile::from_toml_str`], and [`ModelError::ParameterFile`] at the
    /// `drive` key for a drive other than the torque drive.
    pub fn torque_from_toml_str(text: &str) -> Result<Self, ModelError> {
        let (file, drive_at) = ParameterFile::parse(text)?;
        match file.require_torque_drive() {
            Ok(_) => Ok(file),
            Err(e) => {
                let (line, column) = drive_at.unwrap_or((1, 1));
                Err(ModelError::ParameterFile { line, column, message: e.to_string() })
            }
        }
    }

    /// The file's parameters, if its drive is the torque drive: for the commands that do not
    /// take other drives yet.
    ///
    /// # Errors
    /// [`ModelError::UnsupportedDrive`] naming the file's drive otherwise.
    pub fn require_torque_drive(&self) -> Result<Parameters, ModelError> {
        match self.drive.kind {
            DriveKind::Torque => Ok(self.parameters),
            kind => Err(ModelError::UnsupportedDrive { drive: kind.name() }),
        }
    }

    /// The file, and the line and column of its `drive` key if it has one.
    fn parse(text: &str) -> Result<(Self, Option<(usize, usize)>), ModelError> {
        Self::parse_with(text, Support::Loop)
    }

    /// [`ParameterFile::parse`] with the dynamic drives the reader supports.
    fn parse_with(text: &str, support: Support) -> Result<(Self, Option<(usize, usize)>), ModelError> {
        let file: FileEntries = toml::from_str(text).map_err(|e| {
            let (line, column) = e.span().map_or((1, 1), |s| line_column(text, s.start));
            ModelError::ParameterFile { line, column, message: e.message().trim().to_string() }
        })?;
        let mut p = table1();
        for (id, entry) in ParameterId::ALL.into_iter().zip(file.parameters) {
            let Some(spanned) = entry else { continue };
            if let Err(e) = p.set_id(id, *spanned.get_ref()) {
                let (line, column) = line_column(text, spanned.span().start);
                return Err(ModelError::ParameterFile { line, column, message: e.to_string() });
            }
        }
        let mut cpr = [None; N_JOINTS];
        for (j, entry) in file.cpr.into_iter().enumerate() {
            let Some(spanned) = entry else { continue };
            let v = *spanned.get_ref();
            match v {
                v if v.fract() == 0.0 && (1.0..=f64::from(i32::MAX)).contains(&v) => cpr[j] = Some(v as i32),
                _ => {
                    let (line, column) = line_column(text, spanned.span().start);
                    let message = format!(
                        "invalid {} = {v}: the encoder resolution in lines per revolution must be a whole number \
                         from 1 to {}",
                        ENCODER_KEYS[j],
                        i32::MAX
                    );
                    return Err(ModelError::ParameterFile { line, column, message });
                }
            }
        }
        let at = |span: core::ops::Range<usize>| line_column(text, span.start);
        let fail = |span: core::ops::Range<usize>, message: String| {
            let (line, column) = at(span);
            Err(ModelError::ParameterFile { line, column, message })
        };
        let (kind, drive_span) = match &file.drive {
            None => (DriveKind::Torque, None),
            Some(spanned) => match DriveKind::from_name(spanned.get_ref()) {
                Some(kind) => (kind, Some(spanned.span())),
                None => {
                    let names: Vec<String> = DriveKind::NAMES.iter().map(|n| format!("\"{n}\"")).collect();
                    return fail(
                        spanned.span(),
                        format!(
                            "unknown drive `{}`: `{}` is one of {}",
                            spanned.get_ref(),
                            DriveKind::KEY,
                            names.join(", ")
                        ),
                    );
                }
            },
        };
        let mut drive = Drive { kind, ..Drive::TORQUE };
        for (id, entry) in DriveParameterId::ALL.into_iter().zip(&file.drive_parameters) {
            let info = id.info();
            let Some(spanned) = entry else {
                if info.default.is_none() && info.drives.contains(&kind) {
                    let (span, which) = match &drive_span {
                        Some(s) => (s.clone(), format!("drive = \"{kind}\"")),
                        None => (0..0, format!("the {kind} drive")),
                    };
                    let needed: Vec<String> = DRIVE_PARAMETERS
                        .iter()
                        .filter(|i| i.default.is_none() && i.drives.contains(&kind))
                        .map(|i| format!("`{}` [{}] ({})", i.name, i.unit, i.description))
                        .collect();
                    return fail(span, format!("{which} needs {}: `{}` is missing", needed.join(" and "), info.name));
                }
                continue;
            };
            let v = *spanned.get_ref();
            if !info.drives.contains(&kind) {
                let users: Vec<String> = info.drives.iter().map(|k| format!("\"{k}\"")).collect();
                let here = match drive_span {
                    Some(_) => format!("this file's drive is \"{kind}\""),
                    None => "this file has no `drive` key (the torque drive)".to_string(),
                };
                return fail(
                    spanned.span(),
                    format!(
                        "`{}` is a parameter of drive = {} only, and {here}: set `drive` or remove `{}`",
                        info.name,
                        users.join(" or "),
                        info.name
                    ),
                );
            }
            if let Err(e) = drive::check(info, v, support) {
                return fail(spanned.span(), e.to_string());
            }
            drive.parameters[id] = v;
        }
        let mut delays = SampleDelays::default();
        for (j, entry) in file.delays.into_iter().enumerate() {
            let Some(spanned) = entry else { continue };
            let v = *spanned.get_ref();
            if kind == DriveKind::Torque {
                return fail(
                    spanned.span(),
                    format!(
                        "`{}` is a delay of a drive rig's logs (drive = \"current\" or \"voltage\"), and this file \
                         has no drive: set `drive` or remove `{}`",
                        DELAY_KEYS[j], DELAY_KEYS[j]
                    ),
                );
            }
            if !(v.fract() == 0.0 && (0.0..=f64::from(MAX_SAMPLE_DELAY)).contains(&v)) {
                return fail(
                    spanned.span(),
                    format!(
                        "invalid {} = {v}: a logger delay is a whole number of samples from 0 to {MAX_SAMPLE_DELAY}",
                        DELAY_KEYS[j]
                    ),
                );
            }
            let slot = if j == 0 { &mut delays.input } else { &mut delays.current };
            *slot = Some(v as u32);
        }
        let drive_at = drive_span.map(at);
        Ok((ParameterFile { parameters: p, cpr, drive, delays }, drive_at))
    }

    /// Writes the file that [`ParameterFile::from_toml_str`] reads back: every parameter,
    /// then the encoder resolutions given.
    pub fn to_toml_string(&self) -> String {
        let mut s = String::from("# Furuta pendulum parameters (SI units).\n");
        for (info, v) in PARAMETERS.iter().zip(self.parameters.to_array()) {
            s.push_str(&format!("{} = {:e}  # [{}] {}\n", info.name, v, info.unit, info.description));
        }
        for (key, cpr) in ENCODER_KEYS.iter().zip(self.cpr) {
            if let Some(lines) = cpr {
                s.push_str(&format!("{key} = {lines}  # encoder lines per revolution (before x4 decoding)\n"));
            }
        }
        let kind = self.drive.kind;
        if kind != DriveKind::Torque {
            s.push_str(&format!(
                "{} = \"{kind}\"  # the model's input is the {} [{}]\n",
                DriveKind::KEY,
                kind.input_name().replace('_', " "),
                kind.input_unit()
            ));
            for (info, v) in DRIVE_PARAMETERS.iter().zip(self.drive.parameters.to_array()) {
                if info.drives.contains(&kind) && v.is_finite() && info.default != Some(v) {
                    s.push_str(&format!("{} = {:e}  # [{}] {}\n", info.name, v, info.unit, info.description));
                }
            }
            s.push_str(&self.delays.to_toml_lines());
        }
        s
    }
}

impl SampleDelays {
    /// The keys of the delays given, one line each with its meaning; empty when none is given.
    pub fn to_toml_lines(&self) -> String {
        let mut s = String::new();
        if let Some(d) = self.input {
            s.push_str(&format!(
                "{} = {d}  # [samples] the logged command acted from d rows later (the logger's delay)\n",
                DELAY_KEYS[0]
            ));
        }
        if let Some(d) = self.current {
            s.push_str(&format!(
                "{} = {d}  # [samples] the logged current is that of d rows earlier (the logger's delay)\n",
                DELAY_KEYS[1]
            ));
        }
        s
    }
}

/// 1-based line and column of byte offset `at` in `text`.
pub(crate) fn line_column(text: &str, at: usize) -> (usize, usize) {
    let before = &text[..at.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// A parameter file as read: each parameter's and encoder resolution's value and where it stands, if given.
struct FileEntries {
    parameters: [Option<toml::Spanned<f64>>; N_PARAMETERS],
    cpr: [Option<toml::Spanned<f64>>; N_JOINTS],
    drive: Option<toml::Spanned<String>>,
    drive_parameters: [Option<toml::Spanned<f64>>; N_DRIVE_PARAMETERS],
    delays: [Option<toml::Spanned<f64>>; 2],
}

/// How many keys a parameter file may have.
const N_KEYS: usize = N_PARAMETERS + N_JOINTS + 1 + N_DRIVE_PARAMETERS + DELAY_KEYS.len();

/// Every key a parameter file may have: the parameters, the encoder resolutions, the drive,
/// the drive's parameters and its logger's delays.
const KEYS: [&str; N_KEYS] = {
    let mut keys = [""; N_KEYS];
    let mut i = 0;
    while i < N_KEYS {
        keys[i] = if i < N_PARAMETERS {
            NAMES[i]
        } else if i < N_PARAMETERS + N_JOINTS {
            ENCODER_KEYS[i - N_PARAMETERS]
        } else if i == N_PARAMETERS + N_JOINTS {
            DriveKind::KEY
        } else if i < N_PARAMETERS + N_JOINTS + 1 + N_DRIVE_PARAMETERS {
            DRIVE_PARAMETERS[i - N_PARAMETERS - N_JOINTS - 1].name
        } else {
            DELAY_KEYS[i - N_PARAMETERS - N_JOINTS - 1 - N_DRIVE_PARAMETERS]
        };
        i += 1;
    }
    keys
};

/// A key of a parameter file: a parameter name or an encoder key, or an error naming the known ones.
enum Key {
    Parameter(ParameterId),
    Encoder(usize),
    Drive,
    DriveParameter(DriveParameterId),
    Delay(usize),
}

impl<'de> Deserialize<'de> for Key {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct KeyVisitor;
        impl Visitor<'_> for KeyVisitor {
            type Value = Key;
            fn expecting(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
                f.write_str("a parameter name")
            }
            fn visit_str<E: de::Error>(self, name: &str) -> Result<Key, E> {
                if let Some(id) = ParameterId::from_name(name) {
                    return Ok(Key::Parameter(id));
                }
                if name == DriveKind::KEY {
                    return Ok(Key::Drive);
                }
                if let Some(id) = DriveParameterId::from_name(name) {
                    return Ok(Key::DriveParameter(id));
                }
                if let Some(j) = DELAY_KEYS.iter().position(|k| *k == name) {
                    return Ok(Key::Delay(j));
                }
                ENCODER_KEYS
                    .iter()
                    .position(|k| *k == name)
                    .map(Key::Encoder)
                    .ok_or_else(|| E::unknown_field(name, &KEYS))
            }
        }
        d.deserialize_identifier(KeyVisitor)
    }
}

impl<'de> Deserialize<'de> for FileEntries {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct FileVisitor;
        impl<'de> Visitor<'de> for FileVisitor {
            type Value = FileEntries;
            fn expecting(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
                f.write_str("a table of parameters")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<FileEntries, A::Error> {
                let mut file = FileEntries {
                    parameters: core::array::from_fn(|_| None),
                    cpr: core::array::from_fn(|_| None),
                    drive: None,
                    drive_parameters: core::array::from_fn(|_| None),
                    delays: [None, None],
                };
                while let Some(key) = map.next_key()? {
                    match key {
                        Key::Parameter(id) => {
                            if file.parameters[id.index()].is_some() {
                                return Err(de::Error::duplicate_field(id.name()));
                            }
                            file.parameters[id.index()] = Some(map.next_value()?);
                        }
                        Key::Encoder(j) => {
                            if file.cpr[j].is_some() {
                                return Err(de::Error::duplicate_field(ENCODER_KEYS[j]));
                            }
                            file.cpr[j] = Some(map.next_value()?);
                        }
                        Key::Drive => {
                            if file.drive.is_some() {
                                return Err(de::Error::duplicate_field(DriveKind::KEY));
                            }
                            file.drive = Some(map.next_value()?);
                        }
                        Key::DriveParameter(id) => {
                            let slot = &mut file.drive_parameters[id as usize];
                            if slot.is_some() {
                                return Err(de::Error::duplicate_field(id.name()));
                            }
                            *slot = Some(map.next_value()?);
                        }
                        Key::Delay(j) => {
                            if file.delays[j].is_some() {
                                return Err(de::Error::duplicate_field(DELAY_KEYS[j]));
                            }
                            file.delays[j] = Some(map.next_value()?);
                        }
                    }
                }
                Ok(file)
            }
        }
        d.deserialize_map(FileVisitor)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn toml_round_trip() {
        let mut p = table1();
        p.b0 = 1.5e-4;
        p.fc1 = 3.25e-5;
        let back = Parameters::from_toml_str(&p.to_toml_string()).unwrap();
        assert_eq!(back, p);
    }

    #[test]
    fn toml_unknown_key_names_it_with_its_line() {
        let e = Parameters::from_toml_str("I0 = 1e-3\n\nJ2 = 4\n").unwrap_err();
        let ModelError::ParameterFile { line, message, .. } = e else { panic!("{e:?}") };
        assert_eq!(line, 3);
        assert!(message.contains("J2"), "{message}");
    }

    #[test]
    fn toml_bad_value_names_parameter_and_position() {
        let e = Parameters::from_toml_str("m1 = 0.04\nl1 = -0.1\n").unwrap_err();
        let ModelError::ParameterFile { line, column, message } = e else { panic!("{e:?}") };
        assert_eq!((line, column), (2, 6));
        assert!(message.contains("l1"), "{message}");
        let e = Parameters::from_toml_str("g = \"fast\"\n").unwrap_err();
        assert!(matches!(e, ModelError::ParameterFile { line: 1, .. }), "{e:?}");
    }

    #[test]
    fn resources_table1_toml_is_table1() {
        let text = include_str!("../../resources/rigs/table1.toml");
        assert_eq!(Parameters::from_toml_str(text).unwrap(), table1());
    }

    #[test]
    fn toml_unknown_key_lists_every_name_and_a_repeated_key_is_refused() {
        let e = Parameters::from_toml_str(
            "b0 = 1e-4
X = 1
",
        )
        .unwrap_err();
        let ModelError::ParameterFile { line: 2, column: 1, message } = e else { panic!("{e:?}") };
        for info in &PARAMETERS {
            assert!(message.contains(&format!("`{}`", info.name)), "{message}");
        }
        let e = Parameters::from_toml_str(
            "b0 = 1e-4
b0 = 2e-4
",
        )
        .unwrap_err();
        assert!(matches!(e, ModelError::ParameterFile { line: 2, .. }), "{e:?}");
        let e = Parameters::from_toml_str(
            "[b0]
x = 1
",
        )
        .unwrap_err();
        assert!(matches!(e, ModelError::ParameterFile { .. }), "{e:?}");
    }

    #[test]
    fn encoder_resolutions_are_read_checked_and_written_back() {
        let f = ParameterFile::from_toml_str("cpr0 = 250\nb0 = 1e-4\ncpr1 = 4096\n").unwrap();
        assert_eq!(f.cpr, [Some(250), Some(4096)]);
        assert_eq!(f.parameters.b0, 1e-4);
        assert_eq!(ParameterFile::from_toml_str(&f.to_toml_string()).unwrap(), f);
        assert_eq!(Parameters::from_toml_str("cpr0 = 250\n").unwrap(), table1());
        assert_eq!(ParameterFile::from_toml_str("m1 = 0.04\n").unwrap().cpr, [None, None]);
        for (text, line) in [("b0 = 0\ncpr1 = 0\n", 2), ("cpr0 = 500.5\n", 1), ("cpr0 = 3000000000\n", 1)] {
            let e = ParameterFile::from_toml_str(text).unwrap_err();
            assert!(matches!(e, ModelError::ParameterFile { line: l, .. } if l == line), "{text}: {e:?}");
        }
        let e = ParameterFile::from_toml_str("cpr0 = 1\ncpr0 = 2\n").unwrap_err();
        assert!(matches!(e, ModelError::ParameterFile { line: 2, .. }), "{e:?}");
        let e = Parameters::from_toml_str("cpr2 = 1\n").unwrap_err();
        assert!(e.to_string().contains("`cpr0`") && e.to_string().contains("`cpr1`"), "{e}");
    }

    #[test]
    fn logger_delays_are_read_checked_and_written_back() {
        let rig = "drive = \"voltage\"\nkm = 0.042\nRm = 8.4\n";
        let f = ParameterFile::from_toml_str(&format!("{rig}input_delay = 0\ncurrent_delay = 1\n")).unwrap();
        assert_eq!(f.delays, SampleDelays { input: Some(0), current: Some(1) });
        assert_eq!(ParameterFile::from_toml_str(&f.to_toml_string()).unwrap(), f);
        assert!(!ParameterFile::from_toml_str(rig).unwrap().delays.is_given());
        for (text, line) in [
            (format!("{rig}input_delay = 4\n"), 4),
            (format!("{rig}current_delay = 0.5\n"), 4),
            (format!("{rig}current_delay = -1\n"), 4),
            ("b0 = 0\ninput_delay = 1\n".to_string(), 2),
            (format!("{rig}input_delay = 1\ninput_delay = 2\n"), 5),
        ] {
            let e = ParameterFile::from_toml_str(&text).unwrap_err();
            assert!(matches!(e, ModelError::ParameterFile { line: l, .. } if l == line), "{text}: {e:?}");
            assert!(e.to_string().contains("delay") || e.to_string().contains("duplicate"), "{e}");
        }
    }

    #[test]
    fn toml_accepts_integers() {
        assert_eq!(Parameters::from_toml_str("g = 10").unwrap().g, 10.0);
    }
}
