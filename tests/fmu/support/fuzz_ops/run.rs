//! The fuzz entry points, on this thread's FMUs: [`run_calls`] decodes the input into FMI
//! calls on up to three instances, [`run_state`] feeds a mutated serialized state to
//! fmi2DeSerializeFMUstate and steps what it read.

use super::super::fmu::{self, Callbacks, DISCARD, ERROR, OK, api};
use super::fmus::{Fmus, N_FMUS, is_limit, n_variables};
use super::input::Input;
use super::known::{Mode, kind_of_bytes, known_of_bytes, mode_of_code};
use super::mutate::mutate;
use super::world::{Slot, Stats, TIME, World, check, get_reals};
use furuta_fmu::Structure;

thread_local! {
    /// The FMUs of this thread's runs, their resources folders removed when the thread ends.
    static FMUS: Fmus = Fmus::new();
}

/// Decodes `data` into FMI calls on up to three instances and runs them; returns what ran.
pub fn run_calls(data: &[u8]) -> Stats {
    FMUS.with(|fmus| run_calls_on(fmus, data))
}

/// [`run_calls`] with the FMUs `fmus`.
fn run_calls_on(fmus: &Fmus, data: &[u8]) -> Stats {
    let mut input = Input::new(data);
    let mut world = World::new(fmus);
    let mut guard = 0;
    while !input.done() && guard < 400 {
        guard += 1;
        let op = input.u8();
        match op % 32 {
            30 if world.slots.len() < 3 => world.instantiate(&mut input),
            31 if !world.slots.is_empty() => {
                let i = usize::from(input.u8()) % world.slots.len();
                let slot = world.slots.swap_remove(i);
                // FMU states outlive the instance that made them: free them with another one, or now.
                if world.slots.is_empty() {
                    for (s, _) in world.states.iter_mut() {
                        // SAFETY: live instance and FMU state.
                        check(unsafe { (api().free_fmu_state)(slot.c, s) }, "fmi2FreeFMUstate");
                    }
                    world.states.clear();
                }
                // SAFETY: live instance, freed once.
                unsafe { (api().free_instance)(slot.c) };
            }
            code => {
                if world.slots.is_empty() {
                    world.instantiate(&mut Input::new(&[0]));
                }
                let i = usize::from(op >> 5) % world.slots.len();
                world.call(i, code % 20, &mut input);
            }
        }
    }
    let stats = world.stats;
    world.free_all();
    stats
}

/// Serialized states of an instance of each FMU of `fmus` in each state, for
/// [`run_state`] to mutate, with the index of the FMU.
fn state_seeds(fmus: &Fmus) -> Vec<(usize, Vec<u8>)> {
    let mut seeds = Vec::new();
    let script: [&[u8]; 5] = [&[], &[0, 1], &[0, 1, 2, 3], &[0, 1, 2, 3, 16], &[7, 0, 1, 2, 4]];
    for (k, ops) in (0..N_FMUS).flat_map(|k| script.map(|ops| (k, ops))) {
        let inst = fmus.instance(k);
        let kind = fmus.kind(k);
        for &op in ops {
            match op {
                0 => assert_eq!(inst.setup(None, 0.0, Some(10.0)), OK),
                1 => assert_eq!(inst.enter_init(), OK),
                2 => assert_eq!(inst.exit_init(), OK),
                3 => assert_eq!(inst.do_step(0.0, 0.25), OK),
                4 => assert_eq!(inst.do_step(0.0, 1.0), DISCARD),
                7 => {
                    // An absurd input (through a drive with its limit raised), for a failed step.
                    let limits = (0..u32::from(n_variables(kind))).filter(|&vr| is_limit(kind, vr));
                    for vr in limits.chain([1]) {
                        assert_eq!(inst.set_real_vr(&[vr], &[1e300]), OK);
                    }
                }
                16 => assert_eq!(inst.terminate(), OK),
                _ => {}
            }
        }
        let (_, mut s) = inst.get_fmu_state();
        seeds.push((k, inst.serialize(s).1));
        assert_eq!(inst.free_fmu_state(&mut s), OK);
    }
    seeds
}

/// Mutates a serialized state chosen by `data` and feeds it to fmi2DeSerializeFMUstate of
/// an instance of the FMU that wrote it (one time in four of the next FMU, which must
/// refuse it); a state that is read is then set and stepped. Returns whether it was read.
pub fn run_state(data: &[u8]) -> bool {
    run_state_of(data).1
}

/// [`run_state`], and the structure of the FMU whose instance the state was fed to.
pub fn run_state_of(data: &[u8]) -> (Structure, bool) {
    FMUS.with(|fmus| run_state_on(fmus, data))
}

/// [`run_state_of`] with the FMUs `fmus`.
fn run_state_on(fmus: &Fmus, data: &[u8]) -> (Structure, bool) {
    thread_local! {
        static SEEDS: Vec<(usize, Vec<u8>)> = FMUS.with(state_seeds);
    }
    let mut input = Input::new(data);
    let (own, mut b) = match input.u8() {
        k @ 0..=249 => SEEDS.with(|seeds| seeds[usize::from(k) % seeds.len()].clone()),
        k => (usize::from(k) % N_FMUS, data.to_vec()),
    };
    let k = if input.u8() % 4 == 3 { (own + 1) % N_FMUS } else { own };
    let kind = fmus.kind(k);
    mutate(&mut b, &mut input);
    let inst = fmus.instance(k);
    let (s, mut state) = inst.deserialize(&b);
    check(s, "fmi2DeSerializeFMUstate");
    assert_eq!(s == OK, !state.is_null());
    if s != OK {
        assert_eq!(s, ERROR);
        return (kind, false);
    }
    assert_eq!(kind_of_bytes(&b), kind, "a state of another drive was read");
    if mode_of_code(b[16]).is_none() {
        // A Model Exchange mode (6, 7): a state no Co-Simulation instance accepts.
        assert_eq!(check(inst.set_fmu_state(state), "fmi2SetFMUstate"), ERROR);
        assert_eq!(inst.free_fmu_state(&mut state), OK);
        return (kind, true);
    }
    let known = known_of_bytes(&b);
    assert_eq!(check(inst.set_fmu_state(state), "fmi2SetFMUstate"), OK);
    assert_eq!(inst.free_fmu_state(&mut state), OK);
    let mut world = World::new(fmus);
    world.slots.push(Slot {
        c: inst.c,
        kind,
        known,
        _log: Box::new(fmu::Log::default()),
        _callbacks: Box::new(Callbacks {
            logger: None,
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: std::ptr::null_mut(),
        }),
    });
    if known.mode != Mode::Instantiated {
        let v = get_reals(inst.c, &[TIME]).unwrap();
        if let Some(stop) = known.stop {
            assert!(
                v[0] <= stop || v[0] - stop <= 1e-9 * stop.abs(),
                "a state at {} past its stop time {stop} was read",
                v[0]
            );
        }
    }
    for op in [3u8, 6, 10, 13, 14, 11, 3, 16, 15] {
        world.call(0, op, &mut input);
    }
    // The instance belongs to `inst`; only forget the slot.
    world.slots.clear();
    for (s, _) in world.states.iter_mut() {
        assert_eq!(inst.free_fmu_state(s), OK);
    }
    (kind, true)
}
