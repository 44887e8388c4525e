//! Benchmarks of the FMU through its C functions (called directly, as an
//! importer would after dlopen): one 1 ms fmi2DoStep, one 1 ms fmi3DoStep, and the
//! paper's whole 3 s experiment with 1 ms communication steps at the default tolerance;
//! one 1 ms fmi2DoStep of drive FMUs (their parameter file in the resources): the QUBE-Servo 2
//! on its quasi-static voltage drive (four states) and with its winding inductance
//! Lm = 1.16 mH (five states, the current's time constant Lm/Rm = 0.14 ms), and the paper's
//! rig on a current loop of 200 rad/s (five states).

#![allow(missing_docs)] // criterion_group! generates an undocumented function.

use criterion::{Criterion, criterion_group, criterion_main};
use furuta_fmu::fmi2_c::{self, Fmi2CallbackFunctions, Fmi2Component};
use furuta_fmu::fmi3_c::{self, Fmi3Instance};
use std::hint::black_box;

const CALLBACKS: Fmi2CallbackFunctions = Fmi2CallbackFunctions {
    logger: None,
    allocate_memory: None,
    free_memory: None,
    step_finished: None,
    component_environment: std::ptr::null_mut(),
};

fn vr(name: &str) -> u32 {
    furuta_fmu::variables().iter().find(|v| v.name == name).map(|v| v.value_reference).unwrap_or(u32::MAX)
}

/// An initialized instance (default tolerance, start 0, no stop time).
fn initialized(guid: &std::ffi::CString) -> Fmi2Component {
    // SAFETY: the standard call sequence with valid arguments.
    unsafe {
        let c = fmi2_c::fmi2Instantiate(c"bench".as_ptr(), 1, guid.as_ptr(), std::ptr::null(), &CALLBACKS, 0, 0);
        assert!(!c.is_null());
        assert_eq!(fmi2_c::fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), 0);
        assert_eq!(fmi2_c::fmi2EnterInitializationMode(c), 0);
        assert_eq!(fmi2_c::fmi2ExitInitializationMode(c), 0);
        c
    }
}

/// An initialized Co-Simulation instance of the FMU that the parameter file `toml` gives, its
/// resources in `dir`; `None` where the library does not take that file.
fn drive_instance(toml: &str, dir: &std::path::Path) -> Option<Fmi2Component> {
    let file = furuta_model::ParameterFile::with_current_from_toml_str(toml).ok()?;
    let guid = std::ffi::CString::new(furuta_fmu::guid_for(&furuta_fmu::Defaults::from_file(&file))).ok()?;
    std::fs::write(dir.join(furuta_fmu::PARAMETER_FILE), toml).ok()?;
    let uri = std::ffi::CString::new(format!("file://{}", dir.display())).ok()?;
    // SAFETY: the standard call sequence with valid arguments.
    unsafe {
        let c = fmi2_c::fmi2Instantiate(c"bench".as_ptr(), 1, guid.as_ptr(), uri.as_ptr(), &CALLBACKS, 0, 0);
        if c.is_null() {
            return None;
        }
        assert_eq!(fmi2_c::fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), 0);
        assert_eq!(fmi2_c::fmi2EnterInitializationMode(c), 0);
        assert_eq!(fmi2_c::fmi2ExitInitializationMode(c), 0);
        Some(c)
    }
}

/// The QUBE-Servo 2 of resources/rigs/qube-servo-2.toml (km, Rm, v_max published by Quanser)
/// on its voltage drive with winding inductance `lm` \[H\].
fn qube(lm: f64) -> String {
    format!(
        "I0 = 2.3339166666666672e-4\nL0 = 0.085\nm1 = 0.024\nl1 = 0.0645\nJ1 = 3.3282e-5\nb0 = 0\nfc0 = 0\n\
         b1 = 0\nfc1 = 0\ndrive = \"voltage\"\nkm = 0.042\nRm = 8.4\nLm = {lm:e}\nv_max = 10\n"
    )
}

/// Benchmarks one 1 ms fmi2DoStep of the drive FMU of `toml` named `name`, in the swing after
/// 0.2 s of the input `u` (V or A); skipped where the library does not take the file.
fn drive_step(cr: &mut Criterion, name: &str, toml: &str, u: f64) {
    let Ok(dir) = tempfile::tempdir() else { return };
    let Some(c) = drive_instance(toml, dir.path()) else {
        eprintln!("{name}: this FMU library does not take the parameter file, skipped");
        return;
    };
    let input = [1u32];
    let (h, mut k) = (1e-3, 0u64);
    // SAFETY: live instance, valid buffers.
    unsafe {
        assert_eq!(fmi2_c::fmi2SetReal(c, input.as_ptr(), 1, [u].as_ptr()), 0);
        while k < 200 {
            assert_eq!(fmi2_c::fmi2DoStep(c, k as f64 * h, h, 1), 0);
            k += 1;
        }
        assert_eq!(fmi2_c::fmi2SetReal(c, input.as_ptr(), 1, [0.0].as_ptr()), 0);
    }
    cr.bench_function(name, |b| {
        b.iter(|| {
            // SAFETY: live instance; the time follows the instance's.
            let s = unsafe { fmi2_c::fmi2DoStep(c, k as f64 * h, h, 1) };
            k += 1;
            black_box(s)
        })
    });
    // SAFETY: c is live and not used afterwards.
    unsafe { fmi2_c::fmi2FreeInstance(c) };
}

fn benches(cr: &mut Criterion) {
    drive_step(cr, "fmi2DoStep 1 ms, voltage drive (QUBE, Lm = 0)", &qube(0.0), 5.0);
    drive_step(cr, "fmi2DoStep 1 ms, voltage drive with Lm = 1.16 mH (QUBE, 5 states)", &qube(1.16e-3), 5.0);
    let current_loop =
        "b0 = 4e-4\nfc0 = 3e-3\nb1 = 2e-5\nfc1 = 1e-4\ndrive = \"current\"\nkm = 0.05\ni_max = 2\nwc = 200\n";
    drive_step(cr, "fmi2DoStep 1 ms, current loop wc = 200 rad/s (5 states)", current_loop, 1.0);

    let guid = std::ffi::CString::new(furuta_fmu::guid()).unwrap_or_default();
    let tau = [vr("tau")];
    let outputs = furuta_model::state::STATES.map(|s| vr(s.name));

    // One step in the swinging phase (after the pulse), where the integrator works hardest.
    let c = initialized(&guid);
    let h = 1e-3;
    let mut k = 0u64;
    // SAFETY: live instance, valid buffers.
    unsafe {
        assert_eq!(fmi2_c::fmi2SetReal(c, tau.as_ptr(), 1, [0.17].as_ptr()), 0);
        while k < 200 {
            assert_eq!(fmi2_c::fmi2DoStep(c, k as f64 * h, h, 1), 0);
            k += 1;
        }
        assert_eq!(fmi2_c::fmi2SetReal(c, tau.as_ptr(), 1, [0.0].as_ptr()), 0);
    }
    cr.bench_function("fmi2DoStep 1 ms", |b| {
        b.iter(|| {
            // SAFETY: live instance; the time follows the instance's.
            let s = unsafe { fmi2_c::fmi2DoStep(c, k as f64 * h, h, 1) };
            k += 1;
            black_box(s)
        })
    });
    // SAFETY: c is live and not used afterwards.
    unsafe { fmi2_c::fmi2FreeInstance(c) };

    // The same step through FMI 3.0, with its out-arguments.
    let guid3 = guid.clone();
    // SAFETY: the standard FMI 3.0 call sequence with valid arguments.
    let c3: Fmi3Instance = unsafe {
        let c = fmi3_c::fmi3InstantiateCoSimulation(
            c"bench3".as_ptr(),
            guid3.as_ptr(),
            std::ptr::null(),
            false,
            false,
            false,
            false,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            None,
            None,
        );
        assert!(!c.is_null());
        assert_eq!(fmi3_c::fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0), 0);
        assert_eq!(fmi3_c::fmi3ExitInitializationMode(c), 0);
        c
    };
    let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
    let mut k = 0u64;
    // SAFETY: live instance, valid buffers.
    unsafe {
        assert_eq!(fmi3_c::fmi3SetFloat64(c3, tau.as_ptr(), 1, [0.17].as_ptr(), 1), 0);
        while k < 200 {
            let s = fmi3_c::fmi3DoStep(c3, k as f64 * h, h, true, &mut event, &mut terminate, &mut early, &mut last);
            assert_eq!(s, 0);
            k += 1;
        }
        assert_eq!(fmi3_c::fmi3SetFloat64(c3, tau.as_ptr(), 1, [0.0].as_ptr(), 1), 0);
    }
    cr.bench_function("fmi3DoStep 1 ms", |b| {
        b.iter(|| {
            // SAFETY: live instance and out-pointers; the time follows the instance's.
            let s = unsafe {
                fmi3_c::fmi3DoStep(c3, k as f64 * h, h, true, &mut event, &mut terminate, &mut early, &mut last)
            };
            k += 1;
            black_box(s)
        })
    });
    // SAFETY: c3 is live and not used afterwards.
    unsafe { fmi3_c::fmi3FreeInstance(c3) };

    cr.bench_function("paper experiment 3 s, 3000 steps of 1 ms", |b| {
        b.iter(|| {
            let c = initialized(&guid);
            let mut x = [0.0; furuta_model::N_STATES];
            // SAFETY: live instance, valid buffers; freed at the end.
            unsafe {
                for k in 0..3000u32 {
                    if k == 0 || k == 200 {
                        let u = [if k == 0 { 0.17 } else { 0.0 }];
                        fmi2_c::fmi2SetReal(c, tau.as_ptr(), 1, u.as_ptr());
                    }
                    fmi2_c::fmi2DoStep(c, f64::from(k) * h, h, 1);
                    fmi2_c::fmi2GetReal(c, outputs.as_ptr(), outputs.len(), x.as_mut_ptr());
                }
                fmi2_c::fmi2FreeInstance(c);
            }
            black_box(x)
        })
    });
}

criterion_group!(fmu, benches);
criterion_main!(fmu);
