//! Controller configurations from and to TOML and JSON: presets, overrides, round trips, and
//! the errors of bad files (each naming the file, the key and the value).

use std::path::PathBuf;

use ultraspine_controllers::{
    ConfigError, ConfigSource, ControlError, ControllerConfig, PolicySpec, ReferenceFormulation, ReferenceMpcConfig,
    ResolvedConfig, SmoothingFormulation, SmoothingMpcConfig, acc2017, policy_by_name, tcst2018,
};
use ultraspine_core::{Task, TaskName};

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ultraspine-config-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn every_preset_round_trips_exactly_through_toml_and_json_files() {
    // Awkward f64s too: 0.1 + 0.2, a subnormal, 1/3.
    let odd = SmoothingMpcConfig {
        input_regularization: 0.1 + 0.2,
        weight_floor: 4.9e-320,
        taut_min_tension: None,
        nominal_box: Some((1.0 / 3.0, 0.0)),
        ..SmoothingMpcConfig::default()
    };
    for c in [SmoothingMpcConfig::default(), acc2017(), odd] {
        let back = SmoothingMpcConfig::from_toml_str(&c.to_toml_string(), "t").unwrap();
        assert_eq!(back, c);
        let back = SmoothingMpcConfig::from_json_str(&c.to_json_string(), "j").unwrap();
        assert_eq!(back, c);
        for ext in ["toml", "json"] {
            let path = temp(&format!("s.{ext}"));
            c.save(&path).unwrap();
            assert_eq!(SmoothingMpcConfig::load(&path).unwrap(), c);
        }
    }
    let mut weighted = tcst2018();
    weighted.state_weights = Some(vec![1.0, 2.0, 1e-7, 0.0, 0.1, 7.0 / 9.0]);
    for c in [ReferenceMpcConfig::default(), tcst2018(), weighted] {
        assert_eq!(ReferenceMpcConfig::from_toml_str(&c.to_toml_string(), "t").unwrap(), c);
        assert_eq!(ReferenceMpcConfig::from_json_str(&c.to_json_string(), "j").unwrap(), c);
    }
}

#[test]
fn a_file_names_a_preset_and_overrides_only_what_it_changes() {
    let c =
        SmoothingMpcConfig::from_toml_str("preset = \"acc2017\"\nhorizon = 8\n[solver]\nmax_iter = 77\n", "f").unwrap();
    assert_eq!(c.formulation, SmoothingFormulation::Acc2017Lp);
    assert_eq!(c.horizon, 8);
    assert_eq!(c.solver.max_iter, 77);
    assert_eq!(c.solver.tolerance, acc2017().solver.tolerance);
    assert_eq!(c.nominal_box, Some((0.2, 0.0)));
    // No preset: the defaults (`paper`).
    let c = ReferenceMpcConfig::from_json_str(r#"{"r": 10.0}"#, "f").unwrap();
    assert_eq!(
        c,
        ReferenceMpcConfig {
            r: 10.0,
            ..ReferenceMpcConfig::default()
        }
    );
    let c = ReferenceMpcConfig::from_toml_str("preset = \"tcst2018\"", "f").unwrap();
    assert_eq!(c.formulation, ReferenceFormulation::Tcst2018);
    assert!(!c.enforce_u_max);
    // Optional fields: "none" in TOML, null or "none" in JSON.
    let c = SmoothingMpcConfig::from_toml_str("taut_min_tension = \"none\"", "f").unwrap();
    assert_eq!(c.taut_min_tension, None);
    let c = SmoothingMpcConfig::from_json_str(r#"{"taut_min_tension": null}"#, "f").unwrap();
    assert_eq!(c.taut_min_tension, None);
}

#[test]
fn the_example_file_loads_as_the_acc2017_preset() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/acc2017.toml");
    assert_eq!(
        SmoothingMpcConfig::load(&path).unwrap(),
        SmoothingMpcConfig {
            solver: ultraspine_controllers::SolverOptions {
                time_limit_s: 30.0,
                ..acc2017().solver
            },
            ..acc2017()
        }
    );
}

#[test]
fn an_unknown_key_is_refused_with_its_dotted_name() {
    let e = SmoothingMpcConfig::from_toml_str("horizn = 3", "my.toml").unwrap_err();
    assert!(
        matches!(&e, ConfigError::UnknownKey { key, .. } if key == "horizn"),
        "{e:?}"
    );
    assert!(e.to_string().starts_with("my.toml: unknown key `horizn`"), "{e}");
    let e = ReferenceMpcConfig::from_toml_str("[solver]\ntolerence = 1e-9", "my.toml").unwrap_err();
    assert!(
        matches!(&e, ConfigError::UnknownKey { key, .. } if key == "solver.tolerence"),
        "{e:?}"
    );
}

#[test]
fn a_value_of_the_wrong_type_is_refused_with_key_and_value() {
    let e = SmoothingMpcConfig::from_toml_str("horizon = \"ten\"", "my.toml").unwrap_err();
    assert_eq!(
        e,
        ConfigError::WrongType {
            origin: "my.toml".into(),
            key: "smoothing-mpc.horizon".into(),
            value: "\"ten\"".into(),
            message: "invalid type: string \"ten\", expected usize".into(),
        }
    );
    let e = ReferenceMpcConfig::from_json_str(r#"{"solver": {"max_iter": 2.5}}"#, "c.json").unwrap_err();
    assert!(
        e.to_string()
            .starts_with("c.json: reference-mpc.solver.max_iter = 2.5: "),
        "{e}"
    );
    let e = SmoothingMpcConfig::from_toml_str("preset = 3", "my.toml").unwrap_err();
    assert!(
        matches!(&e, ConfigError::WrongType { key, .. } if key == "preset"),
        "{e:?}"
    );
}

#[test]
fn an_out_of_range_value_is_refused_naming_key_and_value() {
    let e = SmoothingMpcConfig::from_toml_str("horizon = 0", "my.toml").unwrap_err();
    assert_eq!(e.to_string(), "my.toml: smoothing-mpc.horizon: must be >= 2, got 0");
    let e = ReferenceMpcConfig::from_toml_str("horizon = 0", "my.toml").unwrap_err();
    assert_eq!(e.to_string(), "my.toml: reference-mpc.horizon: must be >= 1, got 0");
    let e = ReferenceMpcConfig::from_toml_str("r = -1.0", "my.toml").unwrap_err();
    assert_eq!(
        e.to_string(),
        "my.toml: reference-mpc.r: must be finite and > 0, got -1"
    );
    let e = SmoothingMpcConfig::from_toml_str("[solver]\ntolerance = 2.0", "my.toml").unwrap_err();
    assert_eq!(
        e.to_string(),
        "my.toml: smoothing-mpc.solver.tolerance: must be in (0, 1), got 2"
    );
    // validate() on a struct built in code says the same.
    let bad = SmoothingMpcConfig {
        horizon: 0,
        ..SmoothingMpcConfig::default()
    };
    assert_eq!(
        bad.validate().unwrap_err().to_string(),
        "smoothing-mpc.horizon: must be >= 2, got 0"
    );
}

#[test]
fn an_unknown_preset_is_refused_with_the_known_ones() {
    let e = SmoothingMpcConfig::from_toml_str("preset = \"acc2016\"", "my.toml").unwrap_err();
    assert_eq!(
        e.to_string(),
        "my.toml: unknown preset `acc2016` for smoothing-mpc (presets: paper, acc2017)"
    );
    let task = Task::new(TaskName::Bend2dLegacy, 1).unwrap();
    let e = policy_by_name("reference-mpc@acc2017", &task).err().unwrap();
    assert!(
        matches!(e, ControlError::Config(ConfigError::UnknownPreset { .. })),
        "{e:?}"
    );
}

#[test]
fn a_missing_file_is_refused_naming_it() {
    let spec = PolicySpec::parse("smoothing-mpc@no/such/mpc.toml");
    assert_eq!(spec.source, ConfigSource::File("no/such/mpc.toml".into()));
    let e = spec.resolve(None).unwrap_err();
    assert!(
        matches!(&e, ConfigError::Io { origin, .. } if origin == "no/such/mpc.toml"),
        "{e:?}"
    );
    assert!(
        e.to_string()
            .starts_with("no/such/mpc.toml: cannot read the configuration: "),
        "{e}"
    );
}

#[test]
fn policy_specs_resolve_presets_files_and_overrides() {
    let spec = PolicySpec::parse("smoothing-mpc@acc2017");
    assert_eq!(spec.source, ConfigSource::Preset("acc2017".into()));
    assert_eq!(spec.resolve(None).unwrap(), Some(ResolvedConfig::Smoothing(acc2017())));
    let path = temp("r.json");
    std::fs::write(&path, r#"{"preset": "tcst2018", "r": 2.0}"#).unwrap();
    let spec = PolicySpec::parse(&format!("reference-mpc@{}", path.display()));
    let over = serde_json::json!({"q": 3.0});
    let Some(ResolvedConfig::Reference(c)) = spec.resolve(Some(over)).unwrap() else {
        panic!()
    };
    assert_eq!((c.r, c.q, c.formulation), (2.0, 3.0, ReferenceFormulation::Tcst2018));
    let e = PolicySpec::parse("feedforward@paper").resolve(None).unwrap_err();
    assert!(e.to_string().contains("takes no configuration"), "{e}");
    assert_eq!(PolicySpec::parse("zero-change").resolve(None).unwrap(), None);
}
