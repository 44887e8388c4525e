//! The FMU's GUID, derived from the structural part of its description.
//!
//! The GUID ties a modelDescription.xml to the binary it came with. It is a hash
//! of everything that fixes how an importer talks to the library — model
//! identifier, FMI version, capabilities, and per variable its name, value
//! reference, type, causality, variability, initial and unit — and of nothing
//! else. Start values are left out on purpose: an FMU with baked-in parameters
//! runs the same binary and keeps the same GUID.

use crate::MODEL_IDENTIFIER;
use crate::variables::{VARIABLES, Variable};

/// Bumped whenever the library's interpretation of the same table changes.
/// Revision 2: Model Exchange beside Co-Simulation, the state derivatives
/// `der(...)` appended to the variables, exact directional derivatives.
const INTERFACE_REVISION: u32 = 2;

/// The text the GUID is a hash of: one line per structural item.
pub(crate) fn structural_text() -> String {
    let mut s = format!(
        "fmi 2.0\nmodelIdentifier {MODEL_IDENTIFIER}\nrevision {INTERFACE_REVISION}\n\
         coSimulation variableStep getSetState serializeState\n\
         modelExchange eventIndicators 0 directionalDerivative\n"
    );
    for v in &VARIABLES {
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

/// The GUID `{xxxxxxxx-xxxx-8xxx-yxxx-xxxxxxxxxxxx}` of this FMU (an RFC 9562
/// version-8, i.e. application-defined, UUID), as in modelDescription.xml.
pub fn guid() -> String {
    let mut h = fnv1a_128(structural_text().as_bytes());
    // Version 8 in bits 48..52 (from the top), variant 0b10 in bits 64..66.
    h = (h & !(0xf << 76)) | (0x8 << 76);
    h = (h & !(0x3 << 62)) | (0x2 << 62);
    let hex = format!("{h:032x}");
    format!("{{{}-{}-{}-{}-{}}}", &hex[0..8], &hex[8..12], &hex[12..16], &hex[16..20], &hex[20..32])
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
    fn guid_of_interface_revision_2_is_unchanged() {
        // The GUID of every FMU packed with Model Exchange (revision 1, Co-Simulation only, had
        // {dae2f316-63ca-8f38-a83d-280ef83ce0a5}): a change here breaks importers' stored GUIDs,
        // so it must come with a new INTERFACE_REVISION.
        assert_eq!(guid(), "{7127dd63-798b-8f4b-816b-beeac1bcedff}");
        assert!(structural_text().contains("\nb0 8 Real Parameter Tunable Some(Exact) N.m.s/rad\n"));
        assert!(structural_text().contains("\ntime 0 Real Independent Continuous None s\n"));
        assert!(structural_text().contains("\nder(omega1) 25 Real Local Continuous Some(Calculated) rad/s2\n"));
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
