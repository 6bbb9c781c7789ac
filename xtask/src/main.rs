//! Workspace build tasks.
//!
//! * `cargo run -p xtask -- xml`: regenerate `modelDescription/{fmi2,fmi3}/*.xml` from the
//!   variable table of `ultraspine-fmu`.
//! * `cargo run -p xtask -- bench-native [seconds]`: native steps/s (core, FMU instance) as
//!   JSON for `fmu/bench/bench_fmu.py`.
//! * `cargo run -p xtask -- fmu [--glibc 2.17]`: build the FMU library in release and package
//!   `dist/fmi2/UltraSpine{2D,3D}.fmu` and `dist/fmi3/UltraSpine{2D,3D}.fmu` (the committed
//!   model descriptions must equal the generated ones). With `--glibc` (or
//!   `ULTRASPINE_FMU_GLIBC`) the library is linked against that glibc by `cargo zigbuild`.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use ultraspine_fmu::vars::{ModelId, Start, VariableId, variables};
use ultraspine_fmu::xml::{FmiVersion, causality_text, esc, model_description, start_text, variability_text};
use ultraspine_fmu::{FmuError, Instance};
use zip::write::SimpleFileOptions;

type Result<T> = std::result::Result<T, String>;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the workspace")
        .to_path_buf()
}

fn md_path(model: ModelId, v: FmiVersion) -> PathBuf {
    root()
        .join("modelDescription")
        .join(v.dir())
        .join(format!("{}.xml", model.identifier()))
}

fn write_xml() -> Result<()> {
    for v in FmiVersion::ALL {
        for m in ModelId::ALL {
            let p = md_path(m, v);
            std::fs::create_dir_all(p.parent().expect("has a parent")).map_err(|e| e.to_string())?;
            std::fs::write(&p, model_description(m, v)).map_err(|e| format!("{}: {e}", p.display()))?;
            println!("wrote {}", p.display());
        }
    }
    Ok(())
}

fn check_xml() -> Result<()> {
    for v in FmiVersion::ALL {
        for m in ModelId::ALL {
            let p = md_path(m, v);
            let on_disk = std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))?;
            if on_disk != model_description(m, v) {
                return Err(format!(
                    "{} is out of date with the variable table: run `cargo run -p xtask -- xml`",
                    p.display()
                ));
            }
        }
    }
    Ok(())
}

/// The glibc the FMU binary is built against, if not the build machine's: `--glibc X.Y` after
/// `fmu`, or `ULTRASPINE_FMU_GLIBC=X.Y`. A binary linked against the build machine's glibc
/// (Debian 12: 2.36) needs symbol versions up to GLIBC_2.35 and does not load on older
/// distributions; `cargo zigbuild` links against zig's stubs of the requested glibc instead.
fn glibc_floor(args: &[String]) -> Result<Option<String>> {
    let v = match args.iter().position(|a| a == "--glibc") {
        Some(i) => Some(
            args.get(i + 1)
                .cloned()
                .ok_or("--glibc needs a version, e.g. --glibc 2.17")?,
        ),
        None => std::env::var("ULTRASPINE_FMU_GLIBC").ok().filter(|v| !v.is_empty()),
    };
    if let Some(v) = &v
        && !(v.split('.').count() == 2
            && v.split('.')
                .all(|p| !p.is_empty() && p.bytes().all(|b| b.is_ascii_digit())))
    {
        return Err(format!("glibc version {v:?}: expected MAJOR.MINOR, e.g. 2.17"));
    }
    Ok(v)
}

fn build_library(glibc: Option<&str>) -> Result<PathBuf> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let target_dir = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("target"));
    let (status, lib) = match glibc {
        None => (
            Command::new(&cargo)
                .current_dir(root())
                .args(["build", "--release", "-p", "ultraspine-fmu", "--lib"])
                .status(),
            target_dir.join("release").join("libultraspine_fmu.so"),
        ),
        Some(v) => {
            // cargo-zigbuild (PyPI, `make fmu-toolchain`) finds zig on PATH or as `python3 -m ziglang`
            // (PyPI `ziglang`); the `.2.17` suffix selects the glibc version to link against.
            let triple = "x86_64-unknown-linux-gnu";
            let target = format!("{triple}.{v}");
            (
                Command::new(&cargo)
                    .current_dir(root())
                    .args([
                        "zigbuild",
                        "--release",
                        "-p",
                        "ultraspine-fmu",
                        "--lib",
                        "--target",
                        &target,
                    ])
                    .status(),
                target_dir.join(triple).join("release").join("libultraspine_fmu.so"),
            )
        }
    };
    let what = if glibc.is_some() {
        "cargo zigbuild (install: pip install cargo-zigbuild ziglang, or make fmu-toolchain)"
    } else {
        "cargo"
    };
    let status = status.map_err(|e| format!("cannot run {what}: {e}"))?;
    if !status.success() {
        return Err(format!("{what}: the build of ultraspine-fmu failed"));
    }
    if !lib.exists() {
        return Err(format!("{} not found", lib.display()));
    }
    Ok(lib)
}

/// Run the default experiment in process (the same code as the binary) with the start inputs.
fn reference_csv(model: ModelId) -> Result<String> {
    let mut inst = Instance::new(model.token(), "reference", None, false).ok_or("instantiate failed")?;
    let (stop, step) = model.default_experiment();
    let fail = |e: FmuError| format!("reference run of {} failed: {e}", model.identifier());
    inst.setup_experiment("setup", 0.0, Some(stop)).map_err(fail)?;
    inst.enter_initialization("reference").map_err(fail)?;
    inst.exit_initialization("reference").map_err(fail)?;
    let outs: Vec<_> = variables(model)
        .into_iter()
        .filter(|v| {
            matches!(
                v.kind,
                VariableId::State(_) | VariableId::Tension(_) | VariableId::CableLength(_)
            )
        })
        .collect();
    let vrs: Vec<u32> = outs.iter().map(|v| v.vr).collect();
    let mut csv = String::from("\"time\"");
    for v in &outs {
        let _ = write!(csv, ",\"{}\"", v.name);
    }
    csv.push('\n');
    let mut vals = vec![0.0; vrs.len()];
    let n = (stop / step).round() as usize;
    for k in 0..=n {
        inst.get_real("reference", &vrs, &mut vals).map_err(fail)?;
        let _ = write!(csv, "{:?}", inst.time());
        for v in &vals {
            let _ = write!(csv, ",{v:?}");
        }
        csv.push('\n');
        if k < n {
            inst.do_step("reference", k as f64 * step, step).map_err(fail)?;
        }
    }
    Ok(csv)
}

fn documentation(model: ModelId, v: FmiVersion) -> String {
    let (stop, step) = model.default_experiment();
    let mut rows = String::new();
    for var in variables(model) {
        let start = match var.start {
            Start::None => String::new(),
            s => start_text(s).unwrap_or_default(),
        };
        let _ = writeln!(
            rows,
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            esc(&var.name),
            var.vr,
            causality_text(var.causality),
            variability_text(var.variability),
            var.unit.unwrap_or(""),
            esc(&start),
            esc(&var.description)
        );
    }
    let id = model.identifier();
    let (version, platform) = (
        match v {
            FmiVersion::Fmi2 => "2.0",
            FmiVersion::Fmi3 => "3.0",
        },
        v.platform(),
    );
    format!(
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{id}</title>
<style>body{{font-family:sans-serif;max-width:70em;margin:auto}} td,th{{border:1px solid #ccc;padding:2px 6px}} table{{border-collapse:collapse}}</style>
</head><body>
<h1>{id}: FMI {version} FMU of the ULTRA Spine (co-simulation and model exchange)</h1>
<p>{desc}</p>
<h2>Model</h2>
<p>Rigid vertebrae made of point masses (node mass <code>node_mass</code>) held apart by elastic cables.
The state is, per moving vertebra (bottom first), {state_desc}. Each cable j from node i (lower body) to node j (upper
body) with <code>d = r_j - r_i</code>, <code>L = |d|</code>, <code>dL/dt = d.(v_j - v_i)/L</code> pulls with tension
<code>T = max(0, k (L - L0) + c dL/dt)</code> if <code>L &gt; L0</code>, else 0 (physical variant; <code>k</code> =
<code>stiffness</code>, <code>c</code> = <code>damping</code>, <code>L0</code> = <code>rest_length[j]</code>, absolute, m).
Gravity <code>gravity</code> acts along -z. With <code>variant = 1</code> the FMU uses the legacy cable law of the original
code ({legacy}), which, with the matching integrator and internal step, reproduces the published runs (inputs
there are retractions u; the rest length is r0 - u with r0 = 0.1 m vertical and the saddle nominal length).</p>
<p>Integration: fixed internal step <code>internal_step</code> (h) with <code>integrator</code> 0 = forward Euler,
1 = RK4 (default), 2 = legacy staging. A communication step advances whole internal steps, up to the grid point
<code>t0 + n h</code> nearest the end of the step (a step that is not a whole number of internal steps is rounded to
the grid; time never accumulates rounding error). Inputs are held over a step. With <code>noise = true</code>
a seeded Gaussian disturbance is added every {substeps} internal step(s) (physical; the core's control period)
or every step (legacy).</p>
<p>Capabilities: variable communication step size, get/set and serialize FMU state (versioned, checksummed byte
format), directional derivatives{adjoint} (exact, by forward-mode automatic differentiation of the core's
dynamics; knowns <code>rest_length[j]</code> and <code>state[i]</code>, unknowns <code>state[i]</code>,
<code>tension[j]</code>, <code>cable_length[j]</code>, <code>der(state[i])</code>), reset to exactly the
post-instantiation state, many instances per process. Model Exchange: the continuous states are
<code>state[i]</code> with derivatives <code>der(state[i])</code>; no event indicators; the importer's solver
replaces <code>integrator</code>/<code>internal_step</code>, and the disturbance applies in co-simulation only.</p>
<h2>Variables</h2>
<table><tr><th>name</th><th>value reference</th><th>causality</th><th>variability</th><th>unit</th><th>start</th><th>description</th></tr>
{rows}</table>
<h2>Default experiment and reference result</h2>
<p>0 to {stop} s, communication step {step} s, inputs at their start values (the inverse-statics rest lengths of the
rest pose: the spine stays at rest). The result is <code>extra/org.ultraspine.reference/{id}_ref.csv</code>.</p>
<h2>Example</h2>
<pre>
from fmpy import simulate_fmu
result = simulate_fmu('{id}.fmu', stop_time={stop}, output_interval={step},
                      start_values={{'stiffness': 2000.0}}, input=None)
# or with an input file (CSV: "time","rest_length[1]",...):
#   fmpy simulate {id}.fmu --input-file inputs.csv --output-interval {step}
</pre>
<p>Binary: <code>binaries/{platform}/{id}.so</code> (Linux x86_64 only).</p>
</body></html>
"#,
        desc = esc(match model {
            ModelId::Spine2D => "Planar spine: one moving vertebra above a fixed one, four cables.",
            ModelId::Spine3D => "Spatial spine: three moving vertebrae above a fixed one, 24 cables (8 per vertebra).",
        }),
        state_desc = match model {
            ModelId::Spine2D => "<code>[x, z, theta, dx/dt, dz/dt, dtheta/dt]</code> (m, rad, m/s, rad/s)",
            ModelId::Spine3D =>
                "<code>[x y z T G P</code> and their rates<code>]</code> (m, rad, m/s, rad/s; Euler angles, singular at G = +-pi/2, which is reported as an error)",
        },
        legacy = match model {
            ModelId::Spine2D => "tcst2018: forward Euler, h = 1e-5 s",
            ModelId::Spine3D => "acc2017: legacy staging, h = 1e-3 s",
        },
        substeps = model.physical_params().control_substeps,
        adjoint = match v {
            FmiVersion::Fmi2 => "",
            FmiVersion::Fmi3 => " and adjoint derivatives",
        },
    )
}

const LICENSE: &str = "MIT License\n\nCopyright (c) 2026 the UltraSpine authors\n\n\
Permission is hereby granted, free of charge, to any person obtaining a copy of this software and associated \
documentation files (the \"Software\"), to deal in the Software without restriction, including without limitation \
the rights to use, copy, modify, merge, publish, distribute, sublicense, and/or sell copies of the Software, and to \
permit persons to whom the Software is furnished to do so, subject to the following conditions:\n\n\
The above copyright notice and this permission notice shall be included in all copies or substantial portions of \
the Software.\n\n\
THE SOFTWARE IS PROVIDED \"AS IS\", WITHOUT WARRANTY OF ANY KIND, EXPRESS OR IMPLIED, INCLUDING BUT NOT LIMITED TO \
THE WARRANTIES OF MERCHANTABILITY, FITNESS FOR A PARTICULAR PURPOSE AND NONINFRINGEMENT. IN NO EVENT SHALL THE \
AUTHORS OR COPYRIGHT HOLDERS BE LIABLE FOR ANY CLAIM, DAMAGES OR OTHER LIABILITY, WHETHER IN AN ACTION OF CONTRACT, \
TORT OR OTHERWISE, ARISING FROM, OUT OF OR IN CONNECTION WITH THE SOFTWARE OR THE USE OR OTHER DEALINGS IN THE \
SOFTWARE.\n";

fn package(lib: &Path) -> Result<()> {
    let binary = std::fs::read(lib).map_err(|e| format!("{}: {e}", lib.display()))?;
    let when = zip::DateTime::from_date_and_time(2026, 1, 1, 0, 0, 0).map_err(|e| e.to_string())?;
    let deflate = SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .last_modified_time(when)
        .unix_permissions(0o644);
    let exe = deflate.unix_permissions(0o755);
    for m in ModelId::ALL {
        let csv = reference_csv(m)?;
        for v in FmiVersion::ALL {
            let dir = root().join("dist").join(v.dir());
            std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
            let path = dir.join(format!("{}.fmu", m.identifier()));
            let file = std::fs::File::create(&path).map_err(|e| format!("{}: {e}", path.display()))?;
            let mut z = zip::ZipWriter::new(file);
            let doc = documentation(m, v);
            let mut entries: Vec<(String, Vec<u8>, SimpleFileOptions)> = vec![
                (
                    "modelDescription.xml".into(),
                    model_description(m, v).into_bytes(),
                    deflate,
                ),
                (
                    format!("binaries/{}/{}.so", v.platform(), m.identifier()),
                    binary.clone(),
                    exe,
                ),
                ("documentation/index.html".into(), doc.clone().into_bytes(), deflate),
                (
                    "documentation/licenses/license.txt".into(),
                    LICENSE.as_bytes().to_vec(),
                    deflate,
                ),
                (
                    format!("extra/org.ultraspine.reference/{}_ref.csv", m.identifier()),
                    csv.clone().into_bytes(),
                    deflate,
                ),
            ];
            if v == FmiVersion::Fmi2 {
                // FMI 2's documentation entry point.
                entries.push(("documentation/_main.html".into(), doc.into_bytes(), deflate));
            }
            for (name, data, opts) in entries {
                z.start_file(name.as_str(), opts).map_err(|e| e.to_string())?;
                z.write_all(&data).map_err(|e| e.to_string())?;
            }
            z.finish().map_err(|e| e.to_string())?;
            println!("wrote {}", path.display());
        }
    }
    Ok(())
}

/// Steps per second of the FMU's per-step loop done natively: the core directly (advance one
/// internal step, then tensions and cable lengths) and the FMU instance in process (set inputs,
/// doStep, get outputs), printed as JSON for `fmu/bench/bench_fmu.py`.
fn bench_native(seconds: f64) -> Result<()> {
    let time_loop = |f: &mut dyn FnMut()| {
        let start = std::time::Instant::now();
        let mut n = 0u64;
        while n < 200 || start.elapsed().as_secs_f64() < seconds {
            for _ in 0..100 {
                f();
            }
            n += 100;
        }
        n as f64 / start.elapsed().as_secs_f64()
    };
    let mut json = String::from("{");
    for (k, m) in ModelId::ALL.into_iter().enumerate() {
        let u = m.start_rest_lengths();
        let mut spine = ultraspine_core::Spine::new(m.physical_params()).map_err(|e| e.to_string())?;
        let core = time_loop(&mut || {
            spine.advance(&u, 1).expect("step");
            std::hint::black_box(spine.tensions(&u).expect("tensions"));
            std::hint::black_box(spine.cable_lengths());
        });
        let mut inst = Instance::new(m.token(), "bench", None, false).ok_or("instantiate failed")?;
        let fail = |e: FmuError| e.to_string();
        inst.setup_experiment("setup", 0.0, None).map_err(fail)?;
        inst.enter_initialization("bench").map_err(fail)?;
        inst.exit_initialization("bench").map_err(fail)?;
        let vars = variables(m);
        let in_vrs: Vec<u32> = vars
            .iter()
            .filter(|v| matches!(v.kind, VariableId::RestLength(_)))
            .map(|v| v.vr)
            .collect();
        let out_vrs: Vec<u32> = vars
            .iter()
            .filter(|v| {
                matches!(
                    v.kind,
                    VariableId::State(_) | VariableId::Tension(_) | VariableId::CableLength(_)
                )
            })
            .map(|v| v.vr)
            .collect();
        let mut out = vec![0.0; out_vrs.len()];
        let h = m.physical_params().internal_step;
        let mut t = 0.0;
        let instance = time_loop(&mut || {
            inst.set_real("bench", &in_vrs, &u).expect("set");
            inst.do_step("bench", t, h).expect("step");
            t += h;
            inst.get_real("bench", &out_vrs, &mut out).expect("get");
        });
        let sep = if k == 0 { "" } else { "," };
        let _ = write!(
            json,
            "{sep}\"{}\": {{\"core_steps_per_s\": {core}, \"instance_steps_per_s\": {instance}}}",
            m.identifier()
        );
    }
    json.push('}');
    println!("{json}");
    Ok(())
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("xml") => write_xml(),
        Some("check-xml") => check_xml(),
        Some("fmu") => glibc_floor(&args).and_then(|glibc| {
            check_xml()?;
            package(&build_library(glibc.as_deref())?)
        }),
        Some("bench-native") => bench_native(args.get(1).and_then(|s| s.parse().ok()).unwrap_or(1.0)),
        _ => Err("usage: cargo run -p xtask -- <xml|check-xml|fmu [--glibc X.Y]|bench-native [seconds]>".into()),
    };
    if let Err(e) = result {
        eprintln!("xtask: {e}");
        std::process::exit(1);
    }
}
