//! Model descriptions generated from the variable table ([`crate::vars::variables`]).

use std::fmt::Write;

use crate::instance::LOG_CATEGORIES;
use crate::vars::{Causality, Initial, ModelId, Start, UNITS, VarType, Variability, Variable, VariableId, variables};

/// FMI version.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FmiVersion {
    /// FMI 2.0.
    Fmi2,
    /// FMI 3.0.
    Fmi3,
}

impl FmiVersion {
    /// Both.
    pub const ALL: [FmiVersion; 2] = [FmiVersion::Fmi2, FmiVersion::Fmi3];
    /// Folder name in `modelDescription/` and `dist/`.
    pub fn dir(self) -> &'static str {
        match self {
            FmiVersion::Fmi2 => "fmi2",
            FmiVersion::Fmi3 => "fmi3",
        }
    }
    /// Platform folder of the Linux x86_64 binary.
    pub fn platform(self) -> &'static str {
        match self {
            FmiVersion::Fmi2 => "linux64",
            FmiVersion::Fmi3 => "x86_64-linux",
        }
    }
}

/// XML attribute escaping.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A start value as written in the XML (shortest round-trip form of an f64).
pub fn start_text(s: Start) -> Option<String> {
    match s {
        Start::None => None,
        Start::Real(v) => Some(format!("{v:?}")),
        Start::Integer(v) => Some(v.to_string()),
        Start::Boolean(v) => Some(v.to_string()),
    }
}

/// Causality as spelled in XML.
pub fn causality_text(c: Causality) -> &'static str {
    match c {
        Causality::Independent => "independent",
        Causality::Parameter => "parameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
    }
}

/// Variability as spelled in XML.
pub fn variability_text(v: Variability) -> &'static str {
    match v {
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Continuous => "continuous",
    }
}

/// Initial as spelled in XML.
pub fn initial_text(i: Initial) -> &'static str {
    match i {
        Initial::Exact => "exact",
        Initial::Calculated => "calculated",
    }
}

/// The FMI 3 element name of a type.
pub fn fmi3_type(t: VarType) -> &'static str {
    match t {
        VarType::Real => "Float64",
        VarType::Integer => "Int32",
        VarType::Boolean => "Boolean",
    }
}

/// The FMI 2 element name of a type.
pub fn fmi2_type(t: VarType) -> &'static str {
    match t {
        VarType::Real => "Real",
        VarType::Integer => "Integer",
        VarType::Boolean => "Boolean",
    }
}

fn description(model: ModelId) -> &'static str {
    match model {
        ModelId::Spine2D => {
            "ULTRA Spine tensegrity robot, planar: one moving vertebra on four cables; inputs are the cables' rest lengths"
        }
        ModelId::Spine3D => {
            "ULTRA Spine tensegrity robot, spatial: three moving vertebrae on 24 cables; inputs are the cables' rest lengths"
        }
    }
}

fn units_xml(out: &mut String) {
    out.push_str("  <UnitDefinitions>\n");
    for (name, [kg, m, s, rad]) in UNITS {
        let mut attrs = String::new();
        for (n, e) in [("kg", kg), ("m", m), ("s", s), ("rad", rad)] {
            if *e != 0 {
                let _ = write!(attrs, " {n}=\"{e}\"");
            }
        }
        let _ = writeln!(
            out,
            "    <Unit name=\"{}\">\n      <BaseUnit{attrs}/>\n    </Unit>",
            esc(name)
        );
    }
    out.push_str("  </UnitDefinitions>\n");
}

fn log_categories_xml(out: &mut String) {
    out.push_str("  <LogCategories>\n");
    for (n, d) in LOG_CATEGORIES {
        let _ = writeln!(out, "    <Category name=\"{n}\" description=\"{}\"/>", esc(d));
    }
    out.push_str("  </LogCategories>\n");
}

/// `DefaultExperiment/@tolerance`: the relative tolerance an importer's variable-step solver
/// should use in Model Exchange (the co-simulation step is fixed-step and ignores it). 1e-6 keeps
/// an adaptive solver's error well below the 1e-5 m the model's outputs are compared at.
pub const DEFAULT_TOLERANCE: f64 = 1e-6;

/// The FMI 2 ModelVariables: the table without `time`. FMI 2 makes the independent variable
/// optional, and FMI Library 2.x (libcosim) reports an explicit `time` ScalarVariable as an
/// error: it asks for a start value, which FMI 2 forbids on the independent variable (fmpy
/// rejects one), so no description with `time` satisfies both (libcosimpy#12,
/// fmi-library#98). Importers take the time from the API anyway (`GetReal` of value reference
/// 0 still works). FMI 3 requires it, so the FMI 3 description keeps it.
pub fn fmi2_variables(model: ModelId) -> Vec<Variable> {
    variables(model)
        .into_iter()
        .filter(|v| v.kind != VariableId::Time)
        .collect()
}

fn default_experiment_xml(out: &mut String, model: ModelId) {
    let (stop, step) = model.default_experiment();
    let _ = writeln!(
        out,
        "  <DefaultExperiment startTime=\"0.0\" stopTime=\"{stop:?}\" tolerance=\"{DEFAULT_TOLERANCE:?}\" \
         stepSize=\"{step:?}\"/>"
    );
}

fn common_attrs(v: &Variable) -> String {
    let mut a = format!(
        "name=\"{}\" valueReference=\"{}\" causality=\"{}\" variability=\"{}\"",
        esc(&v.name),
        v.vr,
        causality_text(v.causality),
        variability_text(v.variability)
    );
    if let Some(i) = v.initial {
        let _ = write!(a, " initial=\"{}\"", initial_text(i));
    }
    let _ = write!(a, " description=\"{}\"", esc(&v.description));
    a
}

/// The FMI 2.0 modelDescription.xml of `model`.
pub fn fmi2_model_description(model: ModelId) -> String {
    let vars = fmi2_variables(model);
    let index_of = |k: VariableId| vars.iter().position(|v| v.kind == k).map(|p| p + 1).unwrap_or(0);
    let mut out = String::new();
    out.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        out,
        "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"{id}\" guid=\"{}\" description=\"{}\" \
         author=\"UltraSpine\" version=\"{}\" license=\"MIT\" generationTool=\"ultraspine xtask\" \
         variableNamingConvention=\"structured\" numberOfEventIndicators=\"0\">",
        model.token(),
        esc(description(model)),
        env!("CARGO_PKG_VERSION"),
        id = model.identifier()
    );
    let _ = writeln!(
        out,
        "  <ModelExchange modelIdentifier=\"{}\" needsExecutionTool=\"false\" \
         completedIntegratorStepNotNeeded=\"true\" canBeInstantiatedOnlyOncePerProcess=\"false\" \
         canNotUseMemoryManagementFunctions=\"true\" canGetAndSetFMUstate=\"true\" \
         canSerializeFMUstate=\"true\" providesDirectionalDerivative=\"true\"/>",
        model.identifier()
    );
    let _ = writeln!(
        out,
        "  <CoSimulation modelIdentifier=\"{}\" needsExecutionTool=\"false\" \
         canHandleVariableCommunicationStepSize=\"true\" canInterpolateInputs=\"false\" \
         maxOutputDerivativeOrder=\"0\" canRunAsynchronuously=\"false\" \
         canBeInstantiatedOnlyOncePerProcess=\"false\" canNotUseMemoryManagementFunctions=\"true\" \
         canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\" providesDirectionalDerivative=\"true\"/>",
        model.identifier()
    );
    units_xml(&mut out);
    log_categories_xml(&mut out);
    default_experiment_xml(&mut out, model);
    out.push_str("  <ModelVariables>\n");
    for (n, v) in vars.iter().enumerate() {
        let _ = writeln!(out, "    <!-- index {} -->", n + 1);
        let _ = writeln!(out, "    <ScalarVariable {}>", common_attrs(v));
        let mut t = String::new();
        if let Some(u) = v.unit {
            let _ = write!(t, " unit=\"{}\"", esc(u));
        }
        if let Some(s) = start_text(v.start) {
            let _ = write!(t, " start=\"{s}\"");
        }
        if let VariableId::Derivative(i) = v.kind {
            let _ = write!(t, " derivative=\"{}\"", index_of(VariableId::State(i)));
        }
        let _ = writeln!(out, "      <{}{t}/>", fmi2_type(v.ty));
        out.push_str("    </ScalarVariable>\n");
    }
    out.push_str("  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n");
    for (n, v) in vars.iter().enumerate() {
        if v.causality == Causality::Output {
            let _ = writeln!(out, "      <Unknown index=\"{}\"/>", n + 1);
        }
    }
    out.push_str("    </Outputs>\n    <Derivatives>\n");
    for (n, v) in vars.iter().enumerate() {
        if matches!(v.kind, VariableId::Derivative(_)) {
            let _ = writeln!(out, "      <Unknown index=\"{}\"/>", n + 1);
        }
    }
    out.push_str("    </Derivatives>\n    <InitialUnknowns>\n");
    for (n, _) in vars.iter().enumerate().filter(|(_, v)| is_initial_unknown(v)) {
        let _ = writeln!(out, "      <Unknown index=\"{}\"/>", n + 1);
    }
    out.push_str("    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n");
    out
}

/// Whether a variable is an initial unknown (calculated outputs and state derivatives).
pub fn is_initial_unknown(v: &Variable) -> bool {
    v.initial == Some(Initial::Calculated) && matches!(v.causality, Causality::Output | Causality::Local)
}

/// The FMI 3.0 modelDescription.xml of `model`.
pub fn fmi3_model_description(model: ModelId) -> String {
    let vars = variables(model);
    let mut out = String::new();
    out.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        out,
        "<fmiModelDescription fmiVersion=\"3.0\" modelName=\"{id}\" instantiationToken=\"{}\" \
         description=\"{}\" author=\"UltraSpine\" version=\"{}\" license=\"MIT\" \
         generationTool=\"ultraspine xtask\" variableNamingConvention=\"structured\">",
        model.token(),
        esc(description(model)),
        env!("CARGO_PKG_VERSION"),
        id = model.identifier()
    );
    let _ = writeln!(
        out,
        "  <ModelExchange modelIdentifier=\"{}\" needsExecutionTool=\"false\" \
         canBeInstantiatedOnlyOncePerProcess=\"false\" canGetAndSetFMUState=\"true\" \
         canSerializeFMUState=\"true\" providesDirectionalDerivatives=\"true\" \
         providesAdjointDerivatives=\"true\" providesPerElementDependencies=\"false\" \
         needsCompletedIntegratorStep=\"false\" providesEvaluateDiscreteStates=\"false\"/>",
        model.identifier()
    );
    let _ = writeln!(
        out,
        "  <CoSimulation modelIdentifier=\"{}\" needsExecutionTool=\"false\" \
         canBeInstantiatedOnlyOncePerProcess=\"false\" canGetAndSetFMUState=\"true\" \
         canSerializeFMUState=\"true\" providesDirectionalDerivatives=\"true\" \
         providesAdjointDerivatives=\"true\" providesPerElementDependencies=\"false\" \
         canHandleVariableCommunicationStepSize=\"true\" maxOutputDerivativeOrder=\"0\" \
         providesIntermediateUpdate=\"false\" mightReturnEarlyFromDoStep=\"false\" \
         canReturnEarlyAfterIntermediateUpdate=\"false\" hasEventMode=\"false\" \
         providesEvaluateDiscreteStates=\"false\" fixedInternalStepSize=\"{:?}\"/>",
        model.identifier(),
        model.physical_params().internal_step
    );
    units_xml(&mut out);
    log_categories_xml(&mut out);
    default_experiment_xml(&mut out, model);
    out.push_str("  <ModelVariables>\n");
    for v in &vars {
        let mut t = common_attrs(v);
        if let Some(u) = v.unit {
            let _ = write!(t, " unit=\"{}\"", esc(u));
        }
        if let Some(s) = start_text(v.start) {
            let _ = write!(t, " start=\"{s}\"");
        }
        if let VariableId::Derivative(i) = v.kind {
            let _ = write!(t, " derivative=\"{}\"", VariableId::State(i).vr());
        }
        let _ = writeln!(out, "    <{} {t}/>", fmi3_type(v.ty));
    }
    out.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    for v in vars.iter().filter(|v| v.causality == Causality::Output) {
        let _ = writeln!(out, "    <Output valueReference=\"{}\"/>", v.vr);
    }
    for v in vars.iter().filter(|v| matches!(v.kind, VariableId::Derivative(_))) {
        let _ = writeln!(out, "    <ContinuousStateDerivative valueReference=\"{}\"/>", v.vr);
    }
    for v in vars.iter().filter(|v| is_initial_unknown(v)) {
        let _ = writeln!(out, "    <InitialUnknown valueReference=\"{}\"/>", v.vr);
    }
    out.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    out
}

/// The model description of `model` in `version`.
pub fn model_description(model: ModelId, version: FmiVersion) -> String {
    match version {
        FmiVersion::Fmi2 => fmi2_model_description(model),
        FmiVersion::Fmi3 => fmi3_model_description(model),
    }
}
