//! The modelDescription.xml writer.
//!
//! Walks the FMU's variable table ([`furuta_fmu::variables`]); the only inputs are the
//! parameters and encoder resolutions to write as start values ([`Defaults`]), which the
//! GUID also depends on ([`furuta_fmu::guid_for`]). ModelStructure follows FMI 2.0 §2.2.8
//! and FMPy's validator: every output once under Outputs, every state
//! derivative under Derivatives, and under InitialUnknowns exactly the outputs
//! with `initial="calculated"` and the state derivatives (the states are
//! `initial="exact"`: they are set by the importer, not computed); each with
//! its exact `dependencies` ([`Variable::dependencies`]).

use furuta_fmu::{
    Category, Causality, DEFAULT_TOLERANCE, Defaults, Initial, MODEL_IDENTIFIER, Phase, Slot, StartValue, VarType,
    Variable, guid_for, variables_for,
};
use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};
use std::io;

/// DefaultExperiment: start time \[s\].
pub(crate) const DEFAULT_START_TIME: f64 = 0.0;
/// DefaultExperiment: stop time \[s\] (the paper's 3 s experiment).
pub(crate) const DEFAULT_STOP_TIME: f64 = 3.0;
/// DefaultExperiment: communication step \[s\].
pub(crate) const DEFAULT_STEP_SIZE: f64 = 1e-3;

/// SI base-unit exponents of a unit: (kg, m, s, A, rad).
pub(crate) struct UnitDef {
    /// The unit's name, as the variables' `unit` attributes spell it.
    pub(crate) name: &'static str,
    /// Exponent of kg.
    pub(crate) kg: i32,
    /// Exponent of m.
    pub(crate) m: i32,
    /// Exponent of s.
    pub(crate) s: i32,
    /// Exponent of A.
    pub(crate) a: i32,
    /// Exponent of rad.
    pub(crate) rad: i32,
}

pub(crate) const UNITS: [UnitDef; 17] = [
    UnitDef { name: "s", kg: 0, m: 0, s: 1, a: 0, rad: 0 },
    UnitDef { name: "rad", kg: 0, m: 0, s: 0, a: 0, rad: 1 },
    UnitDef { name: "rad/s", kg: 0, m: 0, s: -1, a: 0, rad: 1 },
    UnitDef { name: "rad/s2", kg: 0, m: 0, s: -2, a: 0, rad: 1 },
    UnitDef { name: "N.m", kg: 1, m: 2, s: -2, a: 0, rad: 0 },
    UnitDef { name: "N.m.s/rad", kg: 1, m: 2, s: -1, a: 0, rad: -1 },
    UnitDef { name: "kg.m2", kg: 1, m: 2, s: 0, a: 0, rad: 0 },
    UnitDef { name: "kg", kg: 1, m: 0, s: 0, a: 0, rad: 0 },
    UnitDef { name: "m", kg: 0, m: 1, s: 0, a: 0, rad: 0 },
    UnitDef { name: "m/s2", kg: 0, m: 1, s: -2, a: 0, rad: 0 },
    UnitDef { name: "J", kg: 1, m: 2, s: -2, a: 0, rad: 0 },
    UnitDef { name: "A", kg: 0, m: 0, s: 0, a: 1, rad: 0 },
    UnitDef { name: "V", kg: 1, m: 2, s: -3, a: -1, rad: 0 },
    UnitDef { name: "Ohm", kg: 1, m: 2, s: -3, a: -2, rad: 0 },
    UnitDef { name: "N.m/A", kg: 1, m: 2, s: -2, a: -1, rad: 0 },
    UnitDef { name: "H", kg: 1, m: 2, s: -2, a: -2, rad: 0 },
    UnitDef { name: "A/s", kg: 0, m: 0, s: -1, a: 1, rad: 0 },
];

/// Shortest decimal that reads back as the same `f64`, in xs:double syntax.
pub(crate) fn xml_double(v: f64) -> String {
    if v.is_infinite() {
        return if v > 0.0 { "INF".into() } else { "-INF".into() };
    }
    let a = v.abs();
    if a == 0.0 || (1e-3..1e7).contains(&a) { format!("{v}") } else { format!("{v:e}") }
}

/// The `description` attribute of fmiModelDescription (FMI 2.0 and 3.0).
pub(crate) const MODEL_DESCRIPTION: &str =
    "Furuta (rotary inverted) pendulum of Antonio-Cruz et al. (2015), eqs. (10)-(11), with joint friction";

/// `<UnitDefinitions>` (the same element in FMI 2.0 and 3.0): each unit of [`UNITS`] a
/// variable of `table` uses, with its exponents of the SI base units kg, m, s, A and rad.
pub(crate) fn write_unit_definitions(w: &mut Writer<Vec<u8>>, table: &[Variable]) -> io::Result<()> {
    w.write_event(Event::Start(BytesStart::new("UnitDefinitions")))?;
    for u in UNITS.iter().filter(|u| table.iter().any(|v| v.unit == Some(u.name))) {
        w.write_event(Event::Start(BytesStart::new("Unit").with_attributes([("name", u.name)])))?;
        let mut base = BytesStart::new("BaseUnit");
        for (name, e) in [("kg", u.kg), ("m", u.m), ("s", u.s), ("A", u.a), ("rad", u.rad)] {
            if e != 0 {
                base.push_attribute((name, e.to_string().as_str()));
            }
        }
        w.write_event(Event::Empty(base))?;
        w.write_event(Event::End(BytesEnd::new("Unit")))?;
    }
    w.write_event(Event::End(BytesEnd::new("UnitDefinitions")))
}

/// `<DefaultExperiment>` (FMI 2.0 and 3.0): start time, stop time \[s\], relative tolerance
/// and communication step size \[s\] of the paper's experiment.
pub(crate) fn write_default_experiment(w: &mut Writer<Vec<u8>>) -> io::Result<()> {
    let (start, stop, step, tol) = (
        xml_double(DEFAULT_START_TIME),
        xml_double(DEFAULT_STOP_TIME),
        xml_double(DEFAULT_STEP_SIZE),
        xml_double(DEFAULT_TOLERANCE),
    );
    w.write_event(Event::Empty(BytesStart::new("DefaultExperiment").with_attributes([
        ("startTime", start.as_str()),
        ("stopTime", stop.as_str()),
        ("tolerance", tol.as_str()),
        ("stepSize", step.as_str()),
    ])))
}

/// modelDescription.xml for an FMU whose parameters and encoder resolutions start at
/// `defaults` (a [`Defaults`], or `&Parameters` with the default encoders).
pub fn model_description(defaults: impl Into<Defaults>) -> String {
    let bytes = write(&defaults.into()).unwrap_or_default();
    // Everything written is UTF-8 text from Rust strings.
    String::from_utf8(bytes).unwrap_or_default()
}

fn write(params: &Defaults) -> io::Result<Vec<u8>> {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    let guid = guid_for(params);
    let version = env!("CARGO_PKG_VERSION");
    let tool = format!("furuta-fmu {version}");
    let root = BytesStart::new("fmiModelDescription").with_attributes([
        ("fmiVersion", "2.0"),
        ("modelName", MODEL_IDENTIFIER),
        ("guid", guid.as_str()),
        ("description", MODEL_DESCRIPTION),
        ("version", version),
        ("generationTool", tool.as_str()),
        ("variableNamingConvention", "flat"),
        ("numberOfEventIndicators", "0"),
    ]);
    w.write_event(Event::Start(root))?;

    // The capabilities both interfaces share, in the order of the FMI 2.0 schema
    // (after each interface's own attributes).
    let shared = [
        ("canBeInstantiatedOnlyOncePerProcess", "false"),
        ("canNotUseMemoryManagementFunctions", "true"),
        ("canGetAndSetFMUstate", "true"),
        ("canSerializeFMUstate", "true"),
        ("providesDirectionalDerivative", "true"),
    ];
    let interface = |name, own: &[(&'static str, &'static str)]| {
        let head = [("modelIdentifier", MODEL_IDENTIFIER), ("needsExecutionTool", "false")];
        BytesStart::new(name).with_attributes(head.into_iter().chain(own.iter().copied()).chain(shared))
    };
    w.write_event(Event::Empty(interface("ModelExchange", &[("completedIntegratorStepNotNeeded", "true")])))?;

    w.write_event(Event::Empty(interface(
        "CoSimulation",
        &[
            ("canHandleVariableCommunicationStepSize", "true"),
            ("canInterpolateInputs", "false"),
            ("maxOutputDerivativeOrder", "0"),
            ("canRunAsynchronuously", "false"),
        ],
    )))?;

    let table = variables_for(params.drive);
    write_unit_definitions(&mut w, table)?;

    w.write_event(Event::Start(BytesStart::new("LogCategories")))?;
    for c in Category::ALL {
        w.write_event(Event::Empty(
            BytesStart::new("Category").with_attributes([("name", c.name()), ("description", c.description())]),
        ))?;
    }
    w.write_event(Event::End(BytesEnd::new("LogCategories")))?;

    write_default_experiment(&mut w)?;

    w.write_event(Event::Start(BytesStart::new("ModelVariables")))?;
    for v in table {
        write_variable(&mut w, v, params)?;
    }
    w.write_event(Event::End(BytesEnd::new("ModelVariables")))?;

    w.write_event(Event::Start(BytesStart::new("ModelStructure")))?;
    let outputs = table.iter().filter(|v| v.causality == Causality::Output);
    let derivatives = table.iter().filter(|v| matches!(v.slot, Slot::Derivative(_)));
    let initial = table.iter().filter(|v| {
        v.initial == Some(Initial::Calculated)
            && (v.causality == Causality::Output || matches!(v.slot, Slot::Derivative(_)))
    });
    for (list, unknowns, phase) in [
        ("Outputs", outputs.collect::<Vec<_>>(), Phase::Continuous),
        ("Derivatives", derivatives.collect(), Phase::Continuous),
        ("InitialUnknowns", initial.collect(), Phase::Initialization),
    ] {
        w.write_event(Event::Start(BytesStart::new(list)))?;
        for v in unknowns {
            write_unknown(&mut w, v, phase)?;
        }
        w.write_event(Event::End(BytesEnd::new(list)))?;
    }
    w.write_event(Event::End(BytesEnd::new("ModelStructure")))?;

    w.write_event(Event::End(BytesEnd::new("fmiModelDescription")))?;
    let mut out = w.into_inner();
    out.push(b'\n');
    Ok(out)
}

fn write_unknown(w: &mut Writer<Vec<u8>>, v: &Variable, phase: Phase) -> io::Result<()> {
    let index = v.index().to_string();
    let dependencies =
        v.dependencies(phase).unwrap_or_default().iter().map(|k| k.index().to_string()).collect::<Vec<_>>().join(" ");
    w.write_event(Event::Empty(
        BytesStart::new("Unknown")
            .with_attributes([("index", index.as_str()), ("dependencies", dependencies.as_str())]),
    ))
}

fn write_variable(w: &mut Writer<Vec<u8>>, v: &Variable, params: &Defaults) -> io::Result<()> {
    let vr = v.value_reference.to_string();
    let mut sv = BytesStart::new("ScalarVariable").with_attributes([
        ("name", v.name),
        ("valueReference", vr.as_str()),
        ("description", v.description),
        ("causality", v.causality.as_str()),
        ("variability", v.variability.as_str()),
    ]);
    if let Some(i) = v.initial {
        sv.push_attribute(("initial", i.as_str()));
    }
    w.write_event(Event::Start(sv))?;
    let mut ty = BytesStart::new(v.ty.as_str());
    if let Some(unit) = v.unit {
        ty.push_attribute(("unit", unit));
    }
    if let Some(state) = v.derivative_of() {
        ty.push_attribute(("derivative", state.index().to_string().as_str()));
    }
    if let Some(min) = v.min {
        let min = match v.ty {
            VarType::Real => xml_double(min),
            _ => format!("{}", min as i64),
        };
        ty.push_attribute(("min", min.as_str()));
    }
    match v.start(params) {
        Some(StartValue::Real(s)) => ty.push_attribute(("start", xml_double(s).as_str())),
        Some(StartValue::Integer(s)) => ty.push_attribute(("start", s.to_string().as_str())),
        None => {}
    }
    w.write_event(Event::Empty(ty))?;
    w.write_event(Event::End(BytesEnd::new("ScalarVariable")))
}

#[cfg(test)]
mod tests {
    use super::*;
    use furuta_fmu::variables;
    use furuta_model::table1;

    #[test]
    fn doubles_read_back_exactly() {
        for v in [0.0, 0.4592e-3, 0.1414, 9.81, 1e-8, core::f64::consts::PI, -2.5e-12, 3.0, 1e300] {
            let s = xml_double(v);
            assert_eq!(s.parse::<f64>().unwrap(), v, "{s}");
        }
        assert_eq!(xml_double(1e-8), "1e-8");
        assert_eq!(xml_double(3.0), "3");
    }

    #[test]
    fn description_lists_every_variable_with_its_start() {
        let mut p = table1();
        p.b1 = 7.5e-5;
        let xml = model_description(p);
        assert!(xml.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>"));
        assert!(xml.contains(&format!("guid=\"{}\"", guid_for(&Defaults::from(p)))));
        for v in variables() {
            assert!(
                xml.contains(&format!("name=\"{}\" valueReference=\"{}\"", v.name, v.value_reference)),
                "{}",
                v.name
            );
        }
        assert!(xml.contains("start=\"7.5e-5\""));
        assert!(xml.contains("start=\"3.141592653589793\""));
        assert!(xml.contains("modelIdentifier=\"Furuta\""));
        assert!(xml.contains("stopTime=\"3\"") && xml.contains("tolerance=\"1e-8\""));
    }

    #[test]
    fn every_unit_used_is_defined() {
        let xml = model_description(table1());
        for v in variables() {
            if let Some(u) = v.unit {
                assert!(xml.contains(&format!("<Unit name=\"{u}\">")), "{u}");
            }
        }
    }

    #[test]
    fn model_structure_indices_point_at_the_outputs() {
        let xml = model_description(table1());
        let structure = &xml[xml.find("<ModelStructure>").unwrap()..];
        let outputs = &structure[..structure.find("</Outputs>").unwrap()];
        let initial = &structure[structure.find("<InitialUnknowns>").unwrap()..];
        let derivatives =
            &structure[structure.find("<Derivatives>").unwrap()..structure.find("</Derivatives>").unwrap()];
        let names = |s: &str| -> Vec<&'static str> {
            s.match_indices("<Unknown index=\"")
                .map(|(i, _)| variables()[s[i + 16..].split('"').next().unwrap().parse::<usize>().unwrap() - 1].name)
                .collect()
        };
        assert_eq!(names(outputs), ["theta0", "omega0", "theta1", "omega1", "energy", "counts0", "counts1"]);
        assert_eq!(names(derivatives), ["der(theta0)", "der(omega0)", "der(theta1)", "der(omega1)"]);
        assert_eq!(
            names(initial),
            ["energy", "counts0", "counts1", "der(theta0)", "der(omega0)", "der(theta1)", "der(omega1)"]
        );
    }

    #[test]
    fn descriptions_that_differ_in_a_start_value_differ_in_their_guid() {
        // Before interface revision 2's GUID became the Table I FMU's only, every FMU carried it.
        let mut p = table1();
        p.m1 = 0.05;
        let mut encoders = Defaults::table1();
        encoders.cpr = [1000, 2048];
        let g = |s: &str| s[s.find("guid=\"").unwrap()..][6..44].to_string();
        let a = model_description(table1());
        let b = model_description(p);
        let c = model_description(encoders);
        assert!(a != b && b != c && a != c);
        assert_eq!(g(&a), furuta_fmu::guid(), "the Table I FMU keeps the GUID of interface revision 2");
        assert!(g(&a) != g(&b) && g(&b) != g(&c) && g(&a) != g(&c));
        for x in [&a, &b, &c] {
            assert!(furuta_fmu::structure_matches(&g(x)), "{}", g(x));
        }
        assert!(c.contains("name=\"cpr0\"") && c.contains("start=\"1000\"") && c.contains("start=\"2048\""));
    }
}
