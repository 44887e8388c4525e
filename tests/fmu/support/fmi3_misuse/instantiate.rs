//! fmi3Instantiate* misused: each argument wrong in both interfaces
//! ([`instantiate_arguments`]), and instances created and freed many times
//! ([`instantiate_free_cycles`]).

use super::super::fmi3::{Instance3, Kind, Options3};
use super::super::fmu::{ERROR, OK};
use super::super::misuse::Rig;
use super::machine::{instance, on_all, options};

/// fmi3InstantiateCoSimulation / ModelExchange with each argument wrong (NULL, empty, another
/// token, the token of another FMU of this library, eventModeUsed, a resource path with a bad
/// parameter file): NULL and a logged reason; [`instantiate_arguments_on`] on every FMU of
/// [`Rig::all`].
pub fn instantiate_arguments() -> usize {
    on_all(instantiate_arguments_on)
}

/// [`instantiate_arguments`] on the FMU `rig`: its token and resources with one argument wrong;
/// the token of every other FMU of this library with these resources; without resources the
/// torque FMU is Table I's and every other FMU's token is refused.
pub fn instantiate_arguments_on(rig: &Rig) -> usize {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join(furuta_fmu::PARAMETER_FILE), format!("{}m1 = -1\n", rig.toml)).unwrap();
    let bad_dir = format!("{}/", dir.path().display());
    let mut cases = 0;
    for kind in [Kind::CoSimulation, Kind::ModelExchange] {
        let base = || options(rig, kind);
        let mut wrong: Vec<Options3> = vec![
            Options3 { name: None, ..base() },
            Options3 { name: Some(String::new()), ..base() },
            Options3 { token: None, ..base() },
            Options3 { token: Some(String::new()), ..base() },
            Options3 { token: Some(rig.guid.to_uppercase()), ..base() },
            Options3 { resource_path: Some(bad_dir.clone()), ..base() },
            Options3 { event_mode_used: kind == Kind::CoSimulation, token: None, ..base() },
        ];
        for other in Rig::all().iter().filter(|o| o.structure != rig.structure) {
            wrong.push(Options3 { token: Some(other.guid.clone()), ..base() });
        }
        for o in wrong {
            let log = Instance3::with(o).err().expect("refused");
            let m = log.last();
            assert_eq!(m.status, ERROR);
            assert!(m.text.starts_with("fmi3Instantiate"), "{m:?}");
            cases += 1;
        }
        // Without a logger the refusal is silent, and nothing crashes.
        assert!(Instance3::with(Options3 { with_logger: false, token: None, ..base() }).is_err());
        // A missing or empty resource path and an unreadable URI-like one: Table I for the
        // torque FMU; the token of an FMU packed with a drive names parameters not found there.
        for path in [None, Some(String::new()), Some("file:///nonexistent/".to_string())] {
            let made = Instance3::with(Options3 { resource_path: path.clone(), ..base() });
            if rig.toml.is_empty() {
                let inst = made.map_err(|l| l.messages()).unwrap();
                assert_eq!(inst.enter_init(None, 0.0, None), OK);
                assert_eq!(inst.f64s(&["m1"]), [furuta_model::table1().m1]);
            } else {
                let log =
                    made.err().unwrap_or_else(|| panic!("the {} FMU without its resources {path:?}", rig.structure));
                assert!(log.last().text.starts_with("fmi3Instantiate"), "{:?}", log.last());
            }
            cases += 1;
        }
        cases += 1;
    }
    cases
}

/// Instances created and freed `cycles` times in both interfaces, each stepped or evaluated
/// once, taking the FMUs of [`Rig::all`] in turn.
pub fn instantiate_free_cycles(cycles: usize) {
    let rigs = Rig::all();
    for k in 0..cycles {
        let kind = if k % 2 == 0 { Kind::CoSimulation } else { Kind::ModelExchange };
        let inst = instance(&rigs[(k / 2) % rigs.len()], kind);
        assert_eq!(inst.enter_init(None, 0.0, None), OK);
        assert_eq!(inst.exit_init(), OK);
        if kind == Kind::CoSimulation {
            assert_eq!(inst.do_step(0.0, 1e-3).status, OK);
        } else {
            assert_eq!(inst.derivatives_n().0, OK);
        }
    }
}
