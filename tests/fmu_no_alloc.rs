//! fmi2DoStep and fmi3DoStep (and fmi2SetReal / fmi3SetFloat64 of the input
//! and the getters of the states, which an importer calls every step)
//! allocate nothing on the heap. The FMU's exports are linked in as a
//! Rust library here, so this test's counting global allocator sees every
//! allocation they make; a dlopen'ed copy would use its own allocator.

#![allow(clippy::unwrap_used)] // a test fails loudly on purpose

use furuta_fmu::fmi2_c::{self, Fmi2CallbackFunctions};
use furuta_fmu::fmi3_c;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    // Per thread, so that tests running in parallel do not count each other's allocations.
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    if COUNTING.with(Cell::get) {
        ALLOCATIONS.with(|n| n.set(n.get() + 1));
    }
}

// SAFETY: forwards to the system allocator; the counter has no effect on the memory.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same contract as ours.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as ours.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: same contract as ours.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Heap allocations made by `f` on this thread.
fn allocations_in(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    ALLOCATIONS.with(Cell::get) - before
}

fn vr(name: &str) -> u32 {
    furuta_fmu::variables().iter().find(|v| v.name == name).unwrap().value_reference
}

#[test]
fn the_counter_sees_allocations() {
    assert!(allocations_in(|| drop(std::hint::black_box(vec![1u8; 16]))) >= 1);
}

#[test]
fn do_step_allocates_nothing() {
    let guid = std::ffi::CString::new(furuta_fmu::guid()).unwrap();
    let callbacks = Fmi2CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    };
    let tau = [vr("tau")];
    let states = [vr("theta0"), vr("omega0"), vr("theta1"), vr("omega1"), vr("energy")];
    let mut x = [0.0; 5];
    // SAFETY: the standard call sequence on a live instance with valid buffers.
    unsafe {
        let c = fmi2_c::fmi2Instantiate(c"noalloc".as_ptr(), 1, guid.as_ptr(), std::ptr::null(), &callbacks, 0, 0);
        assert!(!c.is_null());
        assert_eq!(fmi2_c::fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, 3.0), 0);
        assert_eq!(fmi2_c::fmi2EnterInitializationMode(c), 0);
        assert_eq!(fmi2_c::fmi2ExitInitializationMode(c), 0);
        let h = 1e-3;
        let n = allocations_in(|| {
            for k in 0..3000u32 {
                let u = [if k < 200 { 0.17 } else { 0.0 }];
                assert_eq!(fmi2_c::fmi2SetReal(c, tau.as_ptr(), 1, u.as_ptr()), 0);
                assert_eq!(fmi2_c::fmi2DoStep(c, f64::from(k) * h, h, 1), 0);
                assert_eq!(fmi2_c::fmi2GetReal(c, states.as_ptr(), states.len(), x.as_mut_ptr()), 0);
            }
        });
        assert_eq!(n, 0, "heap allocations during 3000 steps");
        assert!((x[0] - 56.438953137).abs() < 1e-6, "and the run is the paper's: θ0(3 s) = {}", x[0]);
        fmi2_c::fmi2FreeInstance(c);
    }
}

#[test]
fn fmi3_do_step_allocates_nothing() {
    let token = std::ffi::CString::new(furuta_fmu::guid()).unwrap();
    let tau = [vr("tau")];
    let states = [vr("theta0"), vr("omega0"), vr("theta1"), vr("omega1"), vr("energy")];
    let mut x = [0.0; 5];
    let (mut event, mut terminate, mut early, mut last) = (true, true, true, f64::NAN);
    // SAFETY: the standard call sequence on a live instance with valid buffers.
    unsafe {
        let c = fmi3_c::fmi3InstantiateCoSimulation(
            c"noalloc3".as_ptr(),
            token.as_ptr(),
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
        assert_eq!(fmi3_c::fmi3EnterInitializationMode(c, false, 0.0, 0.0, true, 3.0), 0);
        assert_eq!(fmi3_c::fmi3ExitInitializationMode(c), 0);
        let h = 1e-3;
        let n = allocations_in(|| {
            for k in 0..3000u32 {
                let u = [if k < 200 { 0.17 } else { 0.0 }];
                assert_eq!(fmi3_c::fmi3SetFloat64(c, tau.as_ptr(), 1, u.as_ptr(), 1), 0);
                let t = f64::from(k) * h;
                let status = fmi3_c::fmi3DoStep(c, t, h, true, &mut event, &mut terminate, &mut early, &mut last);
                assert_eq!(status, 0);
                assert!(!event && !terminate && !early && (last - (t + h)).abs() < 1e-12, "out-arguments of step {k}");
                assert_eq!(fmi3_c::fmi3GetFloat64(c, states.as_ptr(), states.len(), x.as_mut_ptr(), states.len()), 0);
            }
        });
        assert_eq!(n, 0, "heap allocations during 3000 fmi3DoStep calls");
        assert!((x[0] - 56.438953137).abs() < 1e-6, "and the run is the paper's: θ0(3 s) = {}", x[0]);
        assert!((x[2] - 4.296623577).abs() < 1e-6, "and the run is the paper's: θ1(3 s) = {}", x[2]);
        fmi3_c::fmi3FreeInstance(c);
    }
}

/// The parameter files of the FMUs whose motor current is a fifth state: the QUBE-Servo 2 with
/// its winding inductance (resources/rigs/qube-servo-2-inductance.toml), input 8 V; the paper's
/// rig on a current loop of 200 rad/s (km = 0.05 N·m/A, i_max = 2 A), input 3 A.
const FIVE_STATE_RIGS: [(&str, f64); 2] = [
    (include_str!("../resources/rigs/qube-servo-2-inductance.toml"), 8.0),
    ("drive = \"current\"\nkm = 0.05\ni_max = 2\nwc = 200\n", 3.0),
];

#[test]
fn five_state_do_steps_allocate_nothing() {
    let callbacks = Fmi2CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    };
    for (toml, amplitude) in FIVE_STATE_RIGS {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join(furuta_fmu::PARAMETER_FILE), toml).unwrap();
        let file = furuta_model::ParameterFile::with_current_from_toml_str(toml).unwrap();
        let table = furuta_fmu::variables_for(file.drive);
        assert!(table.iter().any(|v| v.name == "der(current)"), "a five-state FMU");
        let id = |name: &str| table.iter().find(|v| v.name == name).unwrap().value_reference;
        let guid = std::ffi::CString::new(furuta_fmu::guid_for(&furuta_fmu::Defaults::from_file(&file))).unwrap();
        let uri = std::ffi::CString::new(format!("file://{}/", dir.path().display())).unwrap();
        let path = std::ffi::CString::new(dir.path().display().to_string()).unwrap();
        let input = [1u32];
        let outputs = [id("theta0"), id("omega0"), id("theta1"), id("omega1"), id("current"), id("tau")];
        let (mut x2, mut x3) = ([0.0; 6], [0.0; 6]);
        let (mut event, mut terminate, mut early, mut last) = (true, true, true, f64::NAN);
        // SAFETY: the standard call sequences on live instances with valid buffers.
        unsafe {
            let c = fmi2_c::fmi2Instantiate(c"noalloc5".as_ptr(), 1, guid.as_ptr(), uri.as_ptr(), &callbacks, 0, 0);
            assert!(!c.is_null());
            assert_eq!(fmi2_c::fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, 3.0), 0);
            assert_eq!(fmi2_c::fmi2EnterInitializationMode(c), 0);
            assert_eq!(fmi2_c::fmi2ExitInitializationMode(c), 0);
            let c3 = fmi3_c::fmi3InstantiateCoSimulation(
                c"noalloc5_3".as_ptr(),
                guid.as_ptr(),
                path.as_ptr(),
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
            assert!(!c3.is_null());
            assert_eq!(fmi3_c::fmi3EnterInitializationMode(c3, false, 0.0, 0.0, true, 3.0), 0);
            assert_eq!(fmi3_c::fmi3ExitInitializationMode(c3), 0);
            let h = 1e-3;
            let n = allocations_in(|| {
                for k in 0..3000u32 {
                    let u = [if k < 200 { amplitude } else { 0.0 }];
                    let t = f64::from(k) * h;
                    assert_eq!(fmi2_c::fmi2SetReal(c, input.as_ptr(), 1, u.as_ptr()), 0);
                    assert_eq!(fmi2_c::fmi2DoStep(c, t, h, 1), 0);
                    assert_eq!(fmi2_c::fmi2GetReal(c, outputs.as_ptr(), outputs.len(), x2.as_mut_ptr()), 0);
                    assert_eq!(fmi3_c::fmi3SetFloat64(c3, input.as_ptr(), 1, u.as_ptr(), 1), 0);
                    let status = fmi3_c::fmi3DoStep(c3, t, h, true, &mut event, &mut terminate, &mut early, &mut last);
                    assert_eq!(status, 0);
                    let s = fmi3_c::fmi3GetFloat64(c3, outputs.as_ptr(), outputs.len(), x3.as_mut_ptr(), outputs.len());
                    assert_eq!(s, 0);
                }
            });
            assert_eq!(n, 0, "heap allocations during 3000 steps of each version");
            assert_eq!(x2, x3, "FMI 2.0 and 3.0 step alike");
            assert!(
                (x2[2] - std::f64::consts::PI).abs() > 1e-3 && x2[4] != 0.0,
                "the pulse moved the pendulum: {x2:?}"
            );
            fmi2_c::fmi2FreeInstance(c);
            fmi3_c::fmi3FreeInstance(c3);
        }
    }
}
