//! FMU state: get/set/free, serialize/deserialize through the C ABI; the
//! serialized bytes restore the run exactly, in another instance too, and
//! bytes the FMU did not write are refused with fmi2Error.

#![allow(clippy::unwrap_used)] // a test fails loudly on purpose

use crate::support::fmu;
use fmu::{ERROR, Instance, OK};

fn step(inst: &Instance, from: u32, to: u32) -> [f64; 4] {
    for k in from..to {
        assert_eq!(inst.do_step(f64::from(k) * 1e-3, 1e-3), OK, "{:?}", inst.log.messages().last());
    }
    inst.state()
}

#[test]
fn get_and_set_state_replays_the_run_exactly() {
    let inst = Instance::initialized(None, None);
    inst.set_real(&["tau"], &[0.17]);
    step(&inst, 0, 100);
    let (s, mut saved) = inst.get_fmu_state();
    assert_eq!(s, OK);
    let first = step(&inst, 100, 400);
    assert_eq!(inst.set_fmu_state(saved), OK);
    assert_eq!(inst.real(&["time", "tau"]), [0.1, 0.17]);
    assert_eq!(step(&inst, 100, 400), first, "same numbers after restoring");
    // fmi2GetFMUstate on an existing state overwrites it in place.
    let again = saved;
    assert_eq!(unsafe { (fmu::api().get_fmu_state)(inst.c, &mut saved) }, OK);
    assert_eq!(saved, again, "reused, not reallocated");
    assert_eq!(inst.real(&["time"]), [0.4]);
    assert_eq!(inst.free_fmu_state(&mut saved), OK);
    assert!(saved.is_null(), "fmi2FreeFMUstate sets the pointer to NULL");
}

#[test]
fn serialized_state_restores_in_a_fresh_instance() {
    let a = Instance::initialized(None, None);
    a.set_real(&["tau", "b0"], &[0.17, 1e-4]);
    step(&a, 0, 250);
    let (_, mut sa) = a.get_fmu_state();
    let (s, bytes) = a.serialize(sa);
    assert_eq!(s, OK);
    assert_eq!(bytes.len(), furuta_fmu::SERIALIZED_SIZE);
    assert_eq!(&bytes[..8], b"FURUTA\0S");
    let expected = step(&a, 250, 600);

    let b = Instance::new(); // only instantiated: the state brings the mode along
    let (s, mut sb) = b.deserialize(&bytes);
    assert_eq!(s, OK, "{:?}", b.log.messages());
    assert_eq!(b.set_fmu_state(sb), OK);
    assert_eq!(b.real(&["time", "tau", "b0"]), [0.25, 0.17, 1e-4]);
    assert_eq!(step(&b, 250, 600), expected);
    assert_eq!(b.serialize(sb).1, bytes, "deserialize then serialize gives the same bytes");
    assert_eq!(b.free_fmu_state(&mut sb), OK);
    assert_eq!(a.free_fmu_state(&mut sa), OK);
}

#[test]
fn corrupted_bytes_are_refused() {
    let inst = Instance::initialized(None, None);
    step(&inst, 0, 10);
    let (_, mut s) = inst.get_fmu_state();
    let (_, bytes) = inst.serialize(s);
    let mut cases: Vec<(&str, Vec<u8>)> = vec![
        ("empty", vec![]),
        ("truncated", bytes[..bytes.len() - 1].to_vec()),
        ("header only", bytes[..16].to_vec()),
        ("garbage", (0..bytes.len()).map(|i| (i * 37 % 251) as u8).collect()),
    ];
    let mut version = bytes.clone();
    version[8] = 9;
    cases.push(("other version", version));
    let mut flipped = bytes.clone();
    flipped[60] ^= 0x01;
    cases.push(("one bit flipped", flipped));
    for (what, b) in &cases {
        inst.log.clear();
        let (st, out) = inst.deserialize(b);
        assert_eq!(st, ERROR, "{what}");
        assert!(out.is_null(), "{what}: no state handed out");
        let m = inst.log.last();
        assert!(
            m.text.starts_with("fmi2DeSerializeFMUstate") && m.text.contains("serialized FMU state"),
            "{what}: {}",
            m.text
        );
    }
    // A buffer too small to serialize into.
    let mut small = vec![0u8; 10];
    let st = unsafe { (fmu::api().serialize)(inst.c, s, small.as_mut_ptr().cast(), small.len()) };
    assert_eq!(st, ERROR);
    assert_eq!(inst.do_step(0.01, 1e-3), OK, "the instance is still usable");
    assert_eq!(inst.free_fmu_state(&mut s), OK);
}
