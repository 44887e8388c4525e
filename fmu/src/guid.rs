//! The FMU's identity: its model identifier and its GUID, with the GUID's structural part and its
//! start values.
//!
//! The GUID ties a modelDescription.xml to the binary it came with. Its first 64
//! bits (`{xxxxxxxx-xxxx-8xxx`, the structural part) are a hash of everything that
//! fixes how an importer talks to the library — model identifier, FMI version,
//! capabilities, and per variable its name, value reference, type, causality,
//! variability, initial and unit. Its last 64 bits also depend on the start
//! values the FMU is packed with ([`Defaults`]), so two descriptions that differ
//! in a start value carry different GUIDs. The library is the same binary in
//! every FMU: fmi2Instantiate accepts any GUID whose structural part is its own
//! ([`structure_matches`]) and refuses one of another interface.
//!
//! An FMU packed with the Table I defaults has the GUID of its interface revision
//! ([`guid`]): the start-value part is the difference between the hashes of the
//! FMU's start values and of Table I's, zero for Table I.

#[cfg(test)]
use crate::variables::VARIABLES;
use crate::variables::{Defaults, StartValue, Structure, Variable, variables_for};
use furuta_model::DriveKind;

/// The FMI model identifier: the name of the binary inside the FMU (`Furuta.so`).
pub const MODEL_IDENTIFIER: &str = "Furuta";

/// Bumped whenever the library's interpretation of the same table changes.
/// Revision 2: Model Exchange beside Co-Simulation, the state derivatives
/// `der(...)` appended to the variables, exact directional derivatives. Revision 3: the
/// encoders sampled at the time events k·`encoder_period` in Model Exchange, that period
/// appended to the variables, time that only moves forward. Revision 4: the optional terms'
/// parameters (arm spring k0, bias torque tau_bias, Stribeck friction fs0, fs1, vs0, vs1) and
/// the drive's offset (v_offset, i_offset) appended to the variables, the state formats that
/// carry them.
const INTERFACE_REVISION: u32 = 4;

/// The text the torque FMU's GUID is a hash of: one line per structural item.
#[cfg(test)]
pub(crate) fn structural_text() -> String {
    structural_text_for(DriveKind::Torque)
}

/// The text the GUID of the FMU of `structure` is a hash of: one line per structural item
/// (for a drive FMU also a line `drive <name>` and its state format's version, and for one
/// with the motor current as a state `currentState`).
pub(crate) fn structural_text_for(structure: impl Into<Structure>) -> String {
    let structure = structure.into();
    let kind = structure.drive;
    let mut s = format!(
        "fmi 2.0\nmodelIdentifier {MODEL_IDENTIFIER}\nrevision {INTERFACE_REVISION}\n\
         coSimulation variableStep getSetState serializeState\n\
         modelExchange eventIndicators 0 directionalDerivative\n"
    );
    let format = structure.state_format_version();
    if structure.current_state {
        s.push_str(&format!("drive {} currentState stateFormat {format}\n", kind.name()));
    } else if kind != DriveKind::Torque {
        s.push_str(&format!("drive {} stateFormat {format}\n", kind.name()));
    }
    for v in variables_for(structure) {
        let Variable { name, value_reference, ty, causality, variability, initial, unit, .. } = v;
        let initial = match initial {
            Some(i) => format!("Some({})", capitalized(i.as_str())),
            None => "None".to_string(),
        };
        s.push_str(&format!(
            "{name} {value_reference} {} {} {} {initial} {}\n",
            capitalized(ty.as_str()),
            capitalized(causality.as_str()),
            capitalized(variability.as_str()),
            unit.unwrap_or("-")
        ));
    }
    s
}

/// `name` with its first letter in upper case: the text of interface revision 1
/// spells the attribute values so (`Parameter Tunable Some(Exact)`), and the
/// GUID of an unchanged interface must not change.
fn capitalized(name: &str) -> String {
    let mut chars = name.chars();
    chars.next().map(|c| c.to_uppercase().chain(chars).collect()).unwrap_or_default()
}

/// 128-bit FNV-1a (Fowler, Noll, Vo; IETF draft-eastlake-fnv) of `bytes`.
fn fnv1a_128(bytes: &[u8]) -> u128 {
    const OFFSET: u128 = 0x6c62272e07bb014262b821756295c58d;
    const PRIME: u128 = 0x0000000001000000000000000000013b;
    bytes.iter().fold(OFFSET, |h, &b| (h ^ u128::from(b)).wrapping_mul(PRIME))
}

/// The text the start-value part is a hash of: one line per variable with a start value,
/// its name and the value's bits.
fn start_text(defaults: &Defaults) -> String {
    let mut s = String::new();
    for v in variables_for(defaults.drive) {
        match v.start(defaults) {
            Some(StartValue::Real(x)) => s.push_str(&format!("{} {:016x}\n", v.name, x.to_bits())),
            Some(StartValue::Integer(n)) => s.push_str(&format!("{} {n}\n", v.name)),
            None => {}
        }
    }
    s
}

/// The structural hash with version 8 in bits 48..52 (from the top) and variant 0b10 in bits 64..66.
fn structural_hash(structure: Structure) -> u128 {
    with_version_and_variant(fnv1a_128(structural_text_for(structure).as_bytes()))
}

fn with_version_and_variant(mut h: u128) -> u128 {
    h = (h & !(0xf << 76)) | (0x8 << 76);
    (h & !(0x3 << 62)) | (0x2 << 62)
}

fn format_guid(h: u128) -> String {
    let hex = format!("{h:032x}");
    format!("{{{}-{}-{}-{}-{}}}", &hex[0..8], &hex[8..12], &hex[12..16], &hex[16..20], &hex[20..32])
}

/// The GUID `{xxxxxxxx-xxxx-8xxx-yxxx-xxxxxxxxxxxx}` of an FMU packed with the Table I
/// defaults (an RFC 9562 version-8, i.e. application-defined, UUID): the structural hash
/// alone, the GUID of the interface revision.
pub fn guid() -> String {
    guid_of(DriveKind::Torque)
}

/// The GUID of the FMU of `structure` (a [`DriveKind`], or a [`Structure`] with the motor
/// current as a state) packed with the defaults of Table I and that drive's parameters at
/// Table I's start values: its structural hash alone. Its structural part (up to the third
/// dash) differs between structures.
pub fn guid_of(structure: impl Into<Structure>) -> String {
    format_guid(structural_hash(structure.into()))
}

/// The GUID of an FMU packed with `defaults`, as in its modelDescription.xml: the
/// structural part of [`guid`], and in the last 64 bits the structural hash's combined
/// (exclusive or) with the hashes of the start values of `defaults` and of Table I.
pub fn guid_for(defaults: &Defaults) -> String {
    const LOW: u128 = u64::MAX as u128;
    let starts = |d: &Defaults| fnv1a_128(start_text(d).as_bytes()) & LOW;
    let reference = Defaults { drive: defaults.drive, ..Defaults::table1() };
    let h = structural_hash(Structure::from(&defaults.drive)) ^ starts(defaults) ^ starts(&reference);
    format_guid(with_version_and_variant(h))
}

/// Whether `guid` is a well-formed GUID of this library's interface: 38 characters
/// `{xxxxxxxx-xxxx-8xxx-yxxx-xxxxxxxxxxxx}` in lower-case hex, as modelDescription.xml
/// spells it, whose structural part (up to the third dash) is that of [`guid`], whatever
/// the start values it was packed with.
pub fn structure_matches(guid: &str) -> bool {
    structure_matches_for(DriveKind::Torque, guid)
}

/// The structure (drive, current state) whose FMU interface `guid` is a GUID of
/// ([`structure_matches_for`]), if any.
pub fn drive_of_guid(guid: &str) -> Option<Structure> {
    Structure::ALL.into_iter().find(|&k| structure_matches_for(k, guid))
}

/// [`structure_matches`] for the FMU of `structure`.
pub fn structure_matches_for(structure: impl Into<Structure>, guid: &str) -> bool {
    let own = guid_of(structure);
    let well_formed = guid.len() == own.len()
        && guid.char_indices().all(|(i, c)| match i {
            0 => c == '{',
            37 => c == '}',
            9 | 14 | 19 | 24 => c == '-',
            _ => c.is_ascii_digit() || ('a'..='f').contains(&c),
        });
    well_formed && guid[..19] == own[..19] && "89ab".contains(&guid[20..21])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn guid_is_well_formed_and_stable() {
        let g = guid();
        assert_eq!(g.len(), 38);
        assert!(g.starts_with('{') && g.ends_with('}'));
        let parts: Vec<_> = g[1..37].split('-').map(str::len).collect();
        assert_eq!(parts, [8, 4, 4, 4, 12]);
        assert_eq!(&g[15..16], "8", "version nibble");
        assert!("89ab".contains(&g[20..21]), "variant");
        assert_eq!(g, guid());
    }

    #[test]
    fn guid_of_interface_revision_4_is_unchanged() {
        // The GUID of every FMU with the optional terms' parameters (revision 1, Co-Simulation
        // only, had {dae2f316-63ca-8f38-a83d-280ef83ce0a5}, revision 2, Model Exchange with the
        // counts read from the state, {7127dd63-798b-8f4b-816b-beeac1bcedff}, revision 3, the
        // encoders sampled in Model Exchange, {7bfb079e-7013-85cc-9524-ab18af052860}): a change
        // here breaks importers' stored GUIDs, so it must come with a new INTERFACE_REVISION.
        assert_eq!(guid(), "{d9ce757a-eeb2-86a0-b350-287d13530914}");
        let text = structural_text();
        assert!(text.contains("\nrevision 4\n"));
        assert!(text.contains("\nb0 8 Real Parameter Tunable Some(Exact) N.m.s/rad\n"));
        assert!(text.contains("\ntime 0 Real Independent Continuous None s\n"));
        assert!(text.contains("\nder(omega1) 25 Real Local Continuous Some(Calculated) rad/s2\n"));
        assert!(text.contains("\nencoder_period 26 Real Parameter Fixed Some(Exact) s\n"));
        assert!(text.contains("\nk0 27 Real Parameter Tunable Some(Exact) N.m/rad\n"));
        assert!(text.ends_with("\nvs1 32 Real Parameter Tunable Some(Exact) rad/s\n"));
        for s in Structure::ALL {
            assert_ne!(guid_of(s), "{7bfb079e-7013-85cc-9524-ab18af052860}", "{s}");
        }
    }

    #[test]
    fn start_values_change_the_guid_but_not_its_structural_part() {
        assert_eq!(guid_for(&Defaults::table1()), guid(), "Table I keeps the GUID of the revision");
        let mut friction = Defaults::table1();
        friction.parameters.b0 = 1e-4;
        let mut encoder = Defaults::table1();
        encoder.cpr[0] = 1000;
        let guids = [guid(), guid_for(&friction), guid_for(&encoder)];
        for (i, g) in guids.iter().enumerate() {
            assert!(structure_matches(g), "{g}");
            assert_eq!(&g[..19], &guid()[..19]);
            assert!("89ab".contains(&g[20..21]), "variant of {g}");
            for h in &guids[i + 1..] {
                assert_ne!(g, h);
            }
        }
        assert_eq!(guid_for(&friction), guid_for(&friction.clone()));
    }

    #[test]
    fn a_guid_of_another_structure_or_malformed_is_refused() {
        let g = guid();
        assert!(structure_matches(&g));
        for bad in [
            g.to_uppercase(),
            "{00000000-0000-8000-8000-000000000000}".to_string(),
            "{dae2f316-63ca-8f38-a83d-280ef83ce0a5}".to_string(),
            format!("{}0{}", &g[..1], &g[2..]),
            g[..37].to_string(),
            format!("{}x{}", &g[..30], &g[31..]),
            format!("{}-{}", &g[..24].replace('-', "_"), &g[25..]),
            format!("{}c{}", &g[..20], &g[21..]),
            String::new(),
        ] {
            assert!(!structure_matches(&bad), "{bad}");
        }
    }

    #[test]
    fn fnv_matches_its_published_test_vector() {
        // FNV-1a 128 of the empty string is the offset basis; of "a" (draft test vector):
        assert_eq!(fnv1a_128(b""), 0x6c62272e07bb014262b821756295c58d);
        assert_eq!(fnv1a_128(b"a"), 0xd228cb696f1a8caf78912b704e4a8964);
    }

    #[test]
    fn structure_names_every_variable() {
        let text = structural_text();
        for v in &VARIABLES {
            assert!(text.contains(&format!("\n{} {} ", v.name, v.value_reference)), "{}", v.name);
        }
        assert!(!text.contains("3.14159"), "start values are not structural");
    }
}
