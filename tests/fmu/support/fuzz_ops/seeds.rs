//! The inputs the fuzzers start from ([`seeds`]): byte strings that replay the misuse
//! catalogue's call sequences, and Model Exchange runs.

/// Inputs that replay the misuse catalogue's sequences, to start the fuzzers from.
pub fn seeds() -> Vec<Vec<u8>> {
    // Op bytes: low 5 bits the call (see `World::call`, 30 instantiate, 31 free), high 3 bits the instance.
    const SETUP: u8 = 0;
    const ENTER: u8 = 1;
    const EXIT: u8 = 2;
    const STEP: u8 = 3;
    const SET: u8 = 7;
    const GET_STATE: u8 = 10;
    const SET_STATE: u8 = 11;
    const SERIALIZE: u8 = 13;
    const DESERIALIZE: u8 = 14;
    const TERMINATE: u8 = 16;
    const RESET: u8 = 15;
    // fmi2Instantiate's flags for the FMUs of the drives.
    const CURRENT: u8 = 64;
    const VOLTAGE: u8 = 128;
    const FIVE: u8 = 192;
    vec![
        // The standard sequence: setup (stop 3 s), enter, exit, steps of 1 ms at the instance's time, terminate.
        vec![30, 0, SETUP, 0, 0, 9, 2, ENTER, EXIT, STEP, 1, 3, STEP, 1, 3, STEP, 1, 3, TERMINATE, 31, 0],
        // Every call in the wrong state.
        vec![
            30, 0, STEP, 1, 3, 1, EXIT, TERMINATE, 6, 1, 0, 17, 0, SETUP, 0, 0, 0, 0, ENTER, SETUP, 0, 0, 0, 0, ENTER,
            STEP, 1, 3, 1,
        ],
        // The pulse: τ = 0.17 N·m, steps of 0.2/3 s onto the edge with the stop time on it.
        vec![30, 0, SET, 1, 1, 6, SETUP, 0, 0, 7, 2, ENTER, EXIT, STEP, 1, 22, STEP, 1, 22, STEP, 1, 22, STEP, 1, 22],
        // Non-finite and huge values.
        vec![
            30, 0, SET, 3, 1, 17, 2, 18, 3, 13, SET, 1, 1, 14, SETUP, 0, 0, 0, 0, ENTER, EXIT, STEP, 1, 9, STEP, 1, 12,
        ],
        // 1e-12 s steps against a stop time.
        vec![30, 0, SETUP, 0, 0, 2, 2, ENTER, EXIT, STEP, 1, 2, STEP, 1, 2, STEP, 1, 2],
        // Save, step, serialize, deserialize (corrupted and resealed), restore, reset.
        vec![
            30,
            0,
            SETUP,
            0,
            0,
            0,
            0,
            ENTER,
            EXIT,
            STEP,
            1,
            5,
            GET_STATE,
            0,
            STEP,
            1,
            5,
            SERIALIZE,
            0,
            0,
            DESERIALIZE,
            0,
            1,
            0,
            0,
            0,
            0,
            0,
            1,
            SET_STATE,
            1,
            DESERIALIZE,
            0,
            0,
            1,
            SET_STATE,
            0,
            RESET,
        ],
        // Two instances, one failed step, states across instances, a free in between.
        vec![
            30,
            0,
            30,
            0,
            SET,
            1,
            1,
            13,
            SETUP,
            0,
            0,
            0,
            0,
            ENTER,
            EXIT,
            STEP,
            1,
            10,
            GET_STATE | 32,
            0,
            GET_STATE,
            0,
            SET_STATE | 32,
            1,
            31,
            0,
            TERMINATE,
            RESET,
        ],
        // Refused instantiations.
        vec![30, 1, 30, 2, 0, 30, 4, 30, 8, 30, 16, 30, 32],
        // The standard sequence on the current-drive FMU (flags 64) and on the voltage-drive FMU (128).
        vec![30, CURRENT, SETUP, 0, 0, 9, 2, ENTER, EXIT, STEP, 1, 3, STEP, 1, 3, STEP, 1, 3, TERMINATE, 31, 0],
        vec![30, VOLTAGE, SETUP, 0, 0, 9, 2, ENTER, EXIT, STEP, 1, 3, STEP, 1, 3, STEP, 1, 3, TERMINATE, 31, 0],
        // The same on the FMUs with the motor current as a state (flags 192, then 0 the loop, 1 the inductance).
        vec![30, FIVE, 0, SETUP, 0, 0, 9, 2, ENTER, EXIT, STEP, 1, 3, STEP, 1, 3, STEP, 1, 3, TERMINATE, 31, 0],
        vec![30, FIVE, 1, SETUP, 0, 0, 9, 2, ENTER, EXIT, STEP, 1, 3, STEP, 1, 3, STEP, 1, 3, TERMINATE, 31, 0],
        // A state of the inductance FMU set into the quasi-static voltage FMU's instance (refused).
        vec![30, FIVE, 1, 30, VOLTAGE, SETUP, 0, 0, 0, 0, ENTER, EXIT, STEP, 1, 5, GET_STATE, 0, SET_STATE | 32, 0],
        // A drive FMU's command (0.17, then 1e300), its limit set to +inf (legal) and NaN (refused).
        vec![
            30, VOLTAGE, SET, 1, 1, 6, SETUP, 0, 0, 0, 0, ENTER, EXIT, STEP, 1, 5, SET, 1, 28, 18, SET, 1, 28, 17, SET,
            1, 1, 13, STEP, 1, 9,
        ],
        vec![30, CURRENT, SET, 1, 27, 18, SET, 1, 1, 13, SETUP, 0, 0, 0, 0, ENTER, EXIT, STEP, 1, 9, STEP, 1, 12],
        // The GUID of another drive's FMU (refused); states across the FMUs of two drives (refused).
        vec![30, CURRENT | 1, 30, VOLTAGE | 1],
        vec![
            30,
            0,
            30,
            CURRENT,
            SETUP | 32,
            0,
            0,
            0,
            0,
            ENTER | 32,
            EXIT | 32,
            STEP | 32,
            1,
            5,
            GET_STATE | 32,
            0,
            SET_STATE,
            0,
            SERIALIZE | 32,
            0,
            0,
            DESERIALIZE,
            0,
            0,
            1,
            SET_STATE | 32,
            1,
        ],
        // A Model Exchange instance of each FMU (flags bit 1: the type from the next byte, 1 - 1 =
        // fmi2ModelExchange): start 0, 30 calls: event iteration, continuous time, times forward
        // with completed steps, one before the start and one before the second-last step
        // (refused), states, an event at 1.25 ms, counts and time read back.
        vec![
            30, 2, 1, 0, 30, 3, 4, 0, 1, 2, 1, 6, 0, 1, 1, 1, 0, 1, 4, 0, 1, 3, 5, 5, 5, 5, 5, 6, 2, 3, 6, 7, 4, 1, 0,
            0, 10, 7,
        ],
        vec![30, CURRENT | 2, 1, 0, 20, 3, 4, 0, 1, 2, 1, 0, 1, 2, 1, 0, 1, 4, 2, 3, 6, 7],
        vec![30, FIVE | 2, 0, 1, 0, 20, 3, 4, 0, 1, 2, 1, 5, 7, 7, 7, 7, 7, 6, 2, 3, 6, 7],
    ]
}
