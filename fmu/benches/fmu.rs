//! Benchmarks of the FMU through its C functions (called directly, as an
//! importer would after dlopen): one 1 ms fmi2DoStep, one 1 ms fmi3DoStep, and the
//! paper's whole 3 s experiment with 1 ms communication steps at the default tolerance.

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

fn benches(cr: &mut Criterion) {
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
