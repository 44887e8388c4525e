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

use crate::walk::{self, Spelling, min_attribute, start_attribute};
use furuta_fmu::{Defaults, Variable};
use quick_xml::Writer;
use quick_xml::events::{BytesEnd, BytesStart, Event};
use std::borrow::Cow;
use std::io;

/// How FMI 2.0 spells the description: `guid`, the capabilities after each interface's own
/// (the schema's order), ScalarVariable elements, and ModelStructure's Outputs, Derivatives and
/// InitialUnknowns of `Unknown` elements naming variables by their 1-based index.
const FMI2: Spelling = Spelling {
    fmi_version: "2.0",
    token_attribute: "guid",
    root_tail: &[("numberOfEventIndicators", "0")],
    shared: &[
        ("canBeInstantiatedOnlyOncePerProcess", "false"),
        ("canNotUseMemoryManagementFunctions", "true"),
        ("canGetAndSetFMUstate", "true"),
        ("canSerializeFMUstate", "true"),
        ("providesDirectionalDerivative", "true"),
    ],
    shared_first: false,
    model_exchange: &[("completedIntegratorStepNotNeeded", "true")],
    co_simulation: &[
        ("canHandleVariableCommunicationStepSize", "true"),
        ("canInterpolateInputs", "false"),
        ("maxOutputDerivativeOrder", "0"),
        ("canRunAsynchronuously", "false"),
    ],
    category_description: |c| Cow::Borrowed(c.description()),
    write_variable,
    lists: [(Some("Outputs"), "Unknown"), (Some("Derivatives"), "Unknown"), (Some("InitialUnknowns"), "Unknown")],
    reference: ("index", Variable::index),
};

/// modelDescription.xml for an FMU whose parameters and encoder resolutions start at
/// `defaults` (a [`Defaults`], or `&Parameters` with the default encoders).
pub fn model_description(defaults: impl Into<Defaults>) -> String {
    let bytes = walk::write(&FMI2, &defaults.into()).unwrap_or_default();
    // Everything written is UTF-8 text from Rust strings.
    String::from_utf8(bytes).unwrap_or_default()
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
    if let Some(min) = min_attribute(v) {
        ty.push_attribute(("min", min.as_str()));
    }
    if let Some(start) = start_attribute(v, params) {
        ty.push_attribute(("start", start.as_str()));
    }
    w.write_event(Event::Empty(ty))?;
    w.write_event(Event::End(BytesEnd::new("ScalarVariable")))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::walk::xml_double;
    use furuta_fmu::{guid_for, variables};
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
        assert_eq!(g(&a), furuta_fmu::guid(), "the Table I FMU has the GUID of the interface revision");
        assert!(g(&a) != g(&b) && g(&b) != g(&c) && g(&a) != g(&c));
        for x in [&a, &b, &c] {
            assert!(furuta_fmu::structure_matches(&g(x)), "{}", g(x));
        }
        assert!(c.contains("name=\"cpr0\"") && c.contains("start=\"1000\"") && c.contains("start=\"2048\""));
    }
}
