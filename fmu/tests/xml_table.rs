//! The committed model descriptions (`modelDescription/`) agree with the variable table:
//! names, value references, causality, variability, initial, types, units, start values,
//! token, and the ModelStructure.

use std::collections::HashMap;

use quick_xml::Reader;
use quick_xml::XmlVersion;
use quick_xml::events::Event;
use ultraspine_fmu::vars::{Causality, ModelId, Start, VarType, VariableId, variables};
use ultraspine_fmu::xml::{
    DEFAULT_TOLERANCE, FmiVersion, causality_text, fmi2_type, fmi2_variables, fmi3_type, initial_text,
    is_initial_unknown, model_description, variability_text,
};

/// (element name, attributes) of every element, in document order.
fn elements(text: &str) -> Vec<(String, HashMap<String, String>)> {
    let mut r = Reader::from_str(text);
    let mut out = Vec::new();
    loop {
        match r.read_event().expect("well-formed XML") {
            Event::Start(e) | Event::Empty(e) => {
                let name = e.name().0.to_string();
                let attrs = e
                    .attributes()
                    .map(|a| {
                        let a = a.unwrap();
                        (
                            a.key.0.to_string(),
                            a.normalized_value(XmlVersion::Implicit1_0).unwrap().into_owned(),
                        )
                    })
                    .collect();
                out.push((name, attrs));
            }
            Event::Eof => break,
            _ => {}
        }
    }
    out
}

fn read(model: ModelId, v: FmiVersion) -> String {
    let path = format!(
        "{}/../modelDescription/{}/{}.xml",
        env!("CARGO_MANIFEST_DIR"),
        v.dir(),
        model.identifier()
    );
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn check_start(name: &str, ty: VarType, start: Start, text: Option<&String>) {
    match start {
        Start::None => assert!(text.is_none(), "{name} must have no start"),
        Start::Real(v) => {
            assert_eq!(ty, VarType::Real);
            let parsed: f64 = text.unwrap_or_else(|| panic!("{name} start")).parse().unwrap();
            assert_eq!(parsed.to_bits(), v.to_bits(), "{name} start");
        }
        Start::Integer(v) => assert_eq!(text.unwrap().parse::<i32>().unwrap(), v, "{name}"),
        Start::Boolean(v) => assert_eq!(text.unwrap(), &v.to_string(), "{name}"),
    }
}

#[test]
fn committed_files_are_the_generated_ones() {
    for v in FmiVersion::ALL {
        for m in ModelId::ALL {
            assert_eq!(
                read(m, v),
                model_description(m, v),
                "{} {}: run `cargo run -p xtask -- xml`",
                v.dir(),
                m.identifier()
            );
        }
    }
}

#[test]
fn fmi2_descriptions_match_the_table() {
    for m in ModelId::ALL {
        let els = elements(&read(m, FmiVersion::Fmi2));
        let root = &els[0].1;
        assert_eq!(root["fmiVersion"], "2.0");
        assert_eq!(root["guid"], m.token());
        assert_eq!(root["modelName"], m.identifier());
        let cs = &els.iter().find(|e| e.0 == "CoSimulation").unwrap().1;
        assert_eq!(cs["modelIdentifier"], m.identifier());
        for flag in [
            "canHandleVariableCommunicationStepSize",
            "canGetAndSetFMUstate",
            "canSerializeFMUstate",
            "providesDirectionalDerivative",
            "canNotUseMemoryManagementFunctions",
        ] {
            assert_eq!(cs[flag], "true", "{flag}");
        }
        assert_eq!(cs["canBeInstantiatedOnlyOncePerProcess"], "false");
        let me = &els.iter().find(|e| e.0 == "ModelExchange").unwrap().1;
        assert_eq!(me["modelIdentifier"], m.identifier());
        for flag in [
            "canGetAndSetFMUstate",
            "canSerializeFMUstate",
            "providesDirectionalDerivative",
        ] {
            assert_eq!(me[flag], "true", "{flag}");
        }
        // FMI 2 without the optional `time` (FMI Library 2.x refuses it); FMI 3 keeps it.
        let table = fmi2_variables(m);
        assert!(table.iter().all(|v| v.kind != VariableId::Time));
        assert_eq!(table.len() + 1, variables(m).len());
        let de = &els.iter().find(|e| e.0 == "DefaultExperiment").unwrap().1;
        assert_eq!(de["tolerance"].parse::<f64>().unwrap(), DEFAULT_TOLERANCE);
        // ScalarVariable followed by its type element.
        let mut xml_vars = Vec::new();
        for (k, (name, a)) in els.iter().enumerate() {
            if name == "ScalarVariable" {
                xml_vars.push((a.clone(), els[k + 1].clone()));
            }
        }
        assert_eq!(xml_vars.len(), table.len());
        for (row, (a, (ty, ta))) in table.iter().zip(&xml_vars) {
            assert_eq!(a["name"], row.name);
            assert_eq!(a["valueReference"], row.vr.to_string(), "{}", row.name);
            assert_eq!(a["causality"], causality_text(row.causality), "{}", row.name);
            assert_eq!(a["variability"], variability_text(row.variability), "{}", row.name);
            assert_eq!(
                a.get("initial").map(String::as_str),
                row.initial.map(initial_text),
                "{}",
                row.name
            );
            assert_eq!(ty, fmi2_type(row.ty), "{}", row.name);
            assert_eq!(ta.get("unit").map(String::as_str), row.unit, "{}", row.name);
            check_start(&row.name, row.ty, row.start, ta.get("start"));
            if let VariableId::Derivative(i) = row.kind {
                let state_index = table.iter().position(|r| r.kind == VariableId::State(i)).unwrap() + 1;
                assert_eq!(ta["derivative"], state_index.to_string());
            }
        }
        // ModelStructure: Outputs, Derivatives, InitialUnknowns by 1-based index.
        let mut section = "";
        let mut lists: HashMap<&str, Vec<usize>> = HashMap::new();
        for (name, a) in &els {
            match name.as_str() {
                "Outputs" => section = "Outputs",
                "Derivatives" => section = "Derivatives",
                "InitialUnknowns" => section = "InitialUnknowns",
                "Unknown" => lists.entry(section).or_default().push(a["index"].parse().unwrap()),
                _ => {}
            }
        }
        let idx = |f: &dyn Fn(&ultraspine_fmu::Variable) -> bool| -> Vec<usize> {
            table
                .iter()
                .enumerate()
                .filter(|(_, v)| f(v))
                .map(|(k, _)| k + 1)
                .collect()
        };
        assert_eq!(lists["Outputs"], idx(&|v| v.causality == Causality::Output));
        assert_eq!(
            lists["Derivatives"],
            idx(&|v| matches!(v.kind, VariableId::Derivative(_)))
        );
        assert_eq!(lists["InitialUnknowns"], idx(&is_initial_unknown));
    }
}

#[test]
fn fmi3_descriptions_match_the_table() {
    for m in ModelId::ALL {
        let els = elements(&read(m, FmiVersion::Fmi3));
        let root = &els[0].1;
        assert_eq!(root["fmiVersion"], "3.0");
        assert_eq!(root["instantiationToken"], m.token());
        let cs = &els.iter().find(|e| e.0 == "CoSimulation").unwrap().1;
        assert_eq!(cs["modelIdentifier"], m.identifier());
        for flag in [
            "canHandleVariableCommunicationStepSize",
            "canGetAndSetFMUState",
            "canSerializeFMUState",
            "providesDirectionalDerivatives",
            "providesAdjointDerivatives",
        ] {
            assert_eq!(cs[flag], "true", "{flag}");
        }
        let me = &els.iter().find(|e| e.0 == "ModelExchange").unwrap().1;
        assert_eq!(me["modelIdentifier"], m.identifier());
        for flag in [
            "canGetAndSetFMUState",
            "canSerializeFMUState",
            "providesDirectionalDerivatives",
            "providesAdjointDerivatives",
        ] {
            assert_eq!(me[flag], "true", "{flag}");
        }
        let table = variables(m);
        assert_eq!(
            table[0].kind,
            VariableId::Time,
            "FMI 3 requires the independent variable"
        );
        assert_eq!(
            cs["fixedInternalStepSize"].parse::<f64>().unwrap(),
            m.physical_params().internal_step
        );
        let de = &els.iter().find(|e| e.0 == "DefaultExperiment").unwrap().1;
        assert_eq!(de["tolerance"].parse::<f64>().unwrap(), DEFAULT_TOLERANCE);
        assert!(table.iter().any(|v| v.kind == VariableId::MaxSteps
            && v.name == "max_internal_steps_per_communication_step"
            && v.start == Start::Integer(ultraspine_fmu::vars::DEFAULT_MAX_STEPS)));
        let typed: Vec<_> = els
            .iter()
            .filter(|(n, _)| ["Float64", "Int32", "Boolean"].contains(&n.as_str()))
            .collect();
        assert_eq!(typed.len(), table.len());
        for (row, (ty, a)) in table.iter().zip(&typed) {
            assert_eq!(a["name"], row.name);
            assert_eq!(ty, fmi3_type(row.ty), "{}", row.name);
            assert_eq!(a["valueReference"], row.vr.to_string(), "{}", row.name);
            assert_eq!(a["causality"], causality_text(row.causality), "{}", row.name);
            assert_eq!(a["variability"], variability_text(row.variability), "{}", row.name);
            assert_eq!(
                a.get("initial").map(String::as_str),
                row.initial.map(initial_text),
                "{}",
                row.name
            );
            assert_eq!(a.get("unit").map(String::as_str), row.unit, "{}", row.name);
            check_start(&row.name, row.ty, row.start, a.get("start"));
            if let VariableId::Derivative(i) = row.kind {
                assert_eq!(a["derivative"], VariableId::State(i).vr().to_string());
            }
        }
        let vrs = |tag: &str| -> Vec<u32> {
            els.iter()
                .filter(|(n, _)| n == tag)
                .map(|(_, a)| a["valueReference"].parse().unwrap())
                .collect()
        };
        let sel = |f: &dyn Fn(&ultraspine_fmu::Variable) -> bool| -> Vec<u32> {
            table.iter().filter(|v| f(v)).map(|v| v.vr).collect()
        };
        assert_eq!(vrs("Output"), sel(&|v| v.causality == Causality::Output));
        assert_eq!(
            vrs("ContinuousStateDerivative"),
            sel(&|v| matches!(v.kind, VariableId::Derivative(_)))
        );
        assert_eq!(vrs("InitialUnknown"), sel(&is_initial_unknown));
    }
}
