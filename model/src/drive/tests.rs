//! Tests of the drives: their tables, torques, currents and limits.

use super::*;
use crate::dual::Dual;

#[test]
fn an_offset_is_added_to_the_input_before_the_limit() {
    let mut v = Drive::voltage_drive(0.04, 8.0, 10.0);
    v.parameters.v_offset = 0.3;
    let plain = Drive::voltage_drive(0.04, 8.0, 10.0);
    assert_eq!(v.torque(1.0, 2.0), plain.torque(1.3, 2.0));
    assert_eq!(v.torque(9.9, 0.0), plain.torque(10.0, 0.0), "the offset voltage is clamped too");
    let mut c = Drive::current_drive(0.05, 2.0);
    c.parameters.i_offset = -0.1;
    assert_eq!(c.torque(0.5, 0.0), 0.05 * 0.4);
    assert_eq!(c.loop_current(0.0, 0.5, 1e-3), 0.4);
    assert!(check_range(DriveParameterId::VOffset.info(), -2.0).is_ok(), "offsets take either sign");
    assert!(check_range(DriveParameterId::VOffset.info(), f64::INFINITY).is_err());
}

#[test]
fn names_and_table_agree() {
    for k in DriveKind::ALL {
        assert_eq!(DriveKind::from_name(k.name()), Some(k));
    }
    assert_eq!(DriveKind::from_name("Voltage"), None);
    for (i, id) in DriveParameterId::ALL.into_iter().enumerate() {
        assert_eq!(DRIVE_PARAMETERS[i].id, id);
        assert_eq!(DriveParameterId::from_name(id.name()), Some(id));
        let mut d = DriveParameters::DEFAULT;
        d[id] = 100.0 + i as f64;
        assert_eq!(d.to_array()[i], 100.0 + i as f64);
        assert_eq!(DriveParameters::from_array(d.to_array()), d);
    }
}

#[test]
fn torque_drive_passes_the_input_through() {
    for u in [0.0, 0.17, -3.5e-3, 1e9] {
        assert_eq!(Drive::TORQUE.torque(u, 12.0).to_bits(), u.to_bits());
        assert_eq!(Drive::TORQUE.current(u, 12.0), None);
    }
}

#[test]
fn current_and_voltage_drives_and_their_clamps() {
    let c = Drive::current_drive(0.05, 2.0);
    assert_eq!(c.torque(1.5, 30.0), 0.05 * 1.5);
    assert_eq!(c.torque(3.0, 0.0), 0.05 * 2.0);
    assert_eq!(c.torque(-3.0, 0.0), -0.05 * 2.0);
    let v = Drive::voltage_drive(0.042, 8.4, 10.0);
    let w = 20.0;
    assert!((v.torque(5.0, w) - 0.042 * (5.0 - 0.042 * w) / 8.4).abs() < 1e-15);
    assert_eq!(v.torque(15.0, w), v.torque(10.0, w));
    assert_eq!(v.torque(-15.0, w), v.torque(-10.0, w));
    assert!(v.torque(0.0, w) < 0.0, "the back-EMF brakes the arm");
    assert!((v.torque(5.0, w) - 0.042 * v.current(5.0, w).unwrap()).abs() < 1e-15);
    assert_eq!(c.current(3.0, 0.0), Some(2.0));
    for (d, u) in [(c, 1.5), (v, 5.0), (Drive::TORQUE, 0.3)] {
        assert!((d.command_for_torque(d.torque(u, w), w) - u).abs() < 1e-12, "{:?}", d.kind);
    }
    assert_eq!((c.command_limit(), v.command_limit(), Drive::TORQUE.command_limit()), (2.0, 10.0, f64::INFINITY));
}

#[test]
fn derivatives_with_respect_to_km_and_rm_are_exact() {
    let (km, rm, u, w) = (0.042, 8.4, 4.0, 15.0);
    let d = Drive::voltage_drive(km, rm, f64::INFINITY);
    let lifted = Drive {
        kind: d.kind,
        parameters: DriveParameters {
            km: Dual::<2>::variable(km, 0),
            rm: Dual::<2>::variable(rm, 1),
            ..d.parameters.map(Dual::<2>::constant)
        },
    };
    let tau = lifted.torque(Dual::constant(u), Dual::constant(w));
    // τ = km u/Rm − km² w/Rm: ∂τ/∂km = (u − 2 km w)/Rm, ∂τ/∂Rm = −τ/Rm.
    assert!((tau.re - d.torque(u, w)).abs() < 1e-15);
    assert!((tau.du[0] - (u - 2.0 * km * w) / rm).abs() < 1e-14);
    assert!((tau.du[1] + d.torque(u, w) / rm).abs() < 1e-14);
}

#[test]
fn validation_names_the_parameter() {
    let bad = [
        (Drive::voltage_drive(0.042, 0.0, 10.0), "Rm"),
        (Drive::voltage_drive(0.042, -1.0, 10.0), "Rm"),
        (Drive::current_drive(0.0, 1.0), "km"),
        (Drive::current_drive(0.05, f64::NAN), "i_max"),
        (Drive::voltage_drive(0.042, 8.4, -1.0), "v_max"),
    ];
    for (d, name) in bad {
        let e = d.validate().unwrap_err();
        assert!(matches!(e, ModelError::InvalidParameter { name: n, .. } if n == name), "{e:?}");
    }
    let mut d = Drive::voltage_drive(0.042, 8.4, 10.0);
    d.validate().unwrap();
    d.parameters.lm = 1.16e-3;
    assert!(d.validate().unwrap_err().to_string().contains("Lm"));
    // Parameters another drive uses are not checked.
    Drive {
        kind: DriveKind::Current,
        parameters: DriveParameters { rm: -1.0, ..Drive::current_drive(1.0, 1.0).parameters },
    }
    .validate()
    .unwrap();
    Drive::TORQUE.validate().unwrap();
}
