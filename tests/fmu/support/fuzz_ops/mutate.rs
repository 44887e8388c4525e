//! Mutations of serialized FMU states decoded from the fuzz input ([`mutate`]): flips,
//! overwrites, truncation, extension, a field set to a chosen real, a resealed checksum.

use super::input::Input;
use super::known::PAYLOAD_END;
use furuta_fmu::{Structure, serialized_size};
use furuta_model::DriveKind;

/// The length of a drive FMU's serialized state (format version 8) [bytes].
fn drive_size() -> usize {
    serialized_size(DriveKind::Current)
}

/// Where the checksum of `b` is, by its version field (8: a drive FMU's state, 9: with the
/// motor current), if `b` is long enough.
fn checksum_at(b: &[u8]) -> Option<usize> {
    let size = match b.get(8).map(|&v| u16::from(v)) {
        Some(furuta_fmu::DRIVE_FORMAT_VERSION) => drive_size(),
        Some(furuta_fmu::CURRENT_STATE_FORMAT_VERSION) => {
            serialized_size(Structure { drive: DriveKind::Current, current_state: true })
        }
        _ => furuta_fmu::SERIALIZED_SIZE,
    };
    (b.len() >= size).then_some(size - 8)
}

/// Mutations of serialized bytes decoded from the input: flips, overwrites,
/// truncation, extension, a field set to a chosen real (a drive's parameter in a
/// drive FMU's state), a resealed checksum.
pub fn mutate(b: &mut Vec<u8>, input: &mut Input<'_>) {
    let n = input.u8() % 4;
    for _ in 0..n {
        match input.u8() % 6 {
            0 if !b.is_empty() => {
                let i = input.u32() as usize % b.len();
                b[i] ^= 1 << (input.u8() % 8);
            }
            1 if !b.is_empty() => {
                let i = input.u32() as usize % b.len();
                b[i] = input.u8();
            }
            2 => b.truncate(input.u32() as usize % (b.len() + 1)),
            3 => {
                let k = usize::from(input.u8() % 16);
                b.extend((0..k).map(|_| input.u8()));
            }
            4 if b.len() >= PAYLOAD_END => {
                // A real field of the payload (offsets 17 + 8k up to the checksum, roughly aligned).
                let at = 17 + 8 * (usize::from(input.u8()) % ((PAYLOAD_END - 17) / 8));
                let v = input.real();
                if at + 8 <= PAYLOAD_END {
                    b[at..at + 8].copy_from_slice(&v.to_le_bytes());
                }
            }
            5 if b.len() >= drive_size() => {
                // One of the eight drive parameters (km, Rm, Lm, wc, i_max, v_max, v_offset,
                // i_offset) after the drive's byte.
                let at = PAYLOAD_END + 1 + 8 * (usize::from(input.u8()) % furuta_model::N_DRIVE_PARAMETERS);
                b[at..at + 8].copy_from_slice(&input.real().to_le_bytes());
            }
            _ => {}
        }
    }
    if let Some(k) = checksum_at(b).filter(|_| input.u8() % 2 == 0) {
        let sum = b[..k]
            .iter()
            .fold(0xcbf2_9ce4_8422_2325u64, |h, &x| (h ^ u64::from(x)).wrapping_mul(0x0000_0100_0000_01b3));
        b[k..k + 8].copy_from_slice(&sum.to_le_bytes());
    }
}
