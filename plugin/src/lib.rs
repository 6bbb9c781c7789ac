//! # ultraspine-plugin
//!
//! Third-party controllers as shared libraries with the C ABI of
//! `plugin/include/ultraspine_policy.h`, loaded at run time with `libloading` and run as any
//! other [`Policy`]: the closed-loop runner, the benchmark and the Gymnasium side see no
//! difference. Loading checks, before anything of the plugin runs but its two query
//! functions, that the ABI version is [`ABI_VERSION`] and that the plugin's dimensions fit the
//! task, and refuses the plugin with a message otherwise (a library `dlopen` refuses: with the
//! loader's reason).
//!
//! A plugin that fails during an episode (an error code from `act` or from the `reset` before
//! it, or a rest length that is NaN, infinite or not positive) ends the episode with
//! [`ControlError::External`] naming the plugin, the step and the reason: the host never
//! substitutes an input for a policy that gave none, so whatever measures a plugin measures
//! the plugin's own answers, as it does for a Python policy (whose exception or NaN fails its
//! run too). An MPC's unsolved QP is another thing: its fallback input is the controller's
//! documented answer, counted in the diagnostics.
//!
//! A plugin runs in this process: a plugin that corrupts memory or aborts takes the host with
//! it. What the ABI does guarantee is that no Rust panic and no Rust type crosses it.

use std::ffi::{CStr, CString, c_char};
use std::path::{Path, PathBuf};
use std::time::Instant;

use libloading::Library;
use thiserror::Error;
use ultraspine_controllers::{Action, ControlError, Diagnostics, Observation, Policy};
use ultraspine_core::Task;

/// The ABI version this loader speaks (`ULTRASPINE_POLICY_ABI_VERSION` in the header).
pub const ABI_VERSION: u32 = 1;

/// Why a plugin could not be loaded or created.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PluginError {
    /// The file is missing or is not a loadable shared library.
    #[error("cannot load plugin {path}: {message}")]
    Load {
        /// The plugin's path.
        path: PathBuf,
        /// The loader's message.
        message: String,
    },
    /// A function of the ABI is not exported.
    #[error("plugin {path} does not export `{symbol}` (is it an UltraSpine policy plugin?)")]
    MissingSymbol {
        /// The plugin's path.
        path: PathBuf,
        /// The missing function.
        symbol: &'static str,
    },
    /// The plugin was built against another ABI version.
    #[error(
        "plugin {path} speaks ABI version {found}, this UltraSpine speaks version {expected}; rebuild it against include/ultraspine_policy.h"
    )]
    AbiVersion {
        /// The plugin's path.
        path: PathBuf,
        /// What the plugin reports.
        found: u32,
        /// [`ABI_VERSION`].
        expected: u32,
    },
    /// The plugin's dimensions do not fit the task.
    #[error(
        "plugin {path} is built for {plugin_states} states / {plugin_cables} cables, task `{task}` has {task_states} / {task_cables}"
    )]
    Dimensions {
        /// The plugin's path.
        path: PathBuf,
        /// The task's name.
        task: String,
        /// States the plugin supports.
        plugin_states: u32,
        /// Cables the plugin supports.
        plugin_cables: u32,
        /// States of the task.
        task_states: usize,
        /// Cables of the task.
        task_cables: usize,
    },
    /// `ultraspine_policy_create` returned NULL.
    #[error("plugin {path} refused to create a policy for task `{task}`: {message}")]
    Create {
        /// The plugin's path.
        path: PathBuf,
        /// The task's name.
        task: String,
        /// The plugin's message.
        message: String,
    },
}

/// `UltraspineTask` of the header, field for field.
#[repr(C)]
struct TaskC {
    n_states: u32,
    n_cables: u32,
    n_vertebrae: u32,
    n_steps: u32,
    n_samples: u32,
    control_period: f64,
    reference_states: *const f64,
    reference_inputs: *const f64,
    initial_rest_lengths: *const f64,
    task_name: *const c_char,
}

type AbiVersionFn = unsafe extern "C" fn() -> u32;
type DimensionsFn = unsafe extern "C" fn(*mut u32, *mut u32);
type CreateFn = unsafe extern "C" fn(*const TaskC, *mut c_char, usize) -> *mut std::ffi::c_void;
type ResetFn = unsafe extern "C" fn(*mut std::ffi::c_void, u64) -> i32;
type ActFn = unsafe extern "C" fn(*mut std::ffi::c_void, u32, *const f64, u32, *mut f64, u32) -> i32;
type DestroyFn = unsafe extern "C" fn(*mut std::ffi::c_void);

/// A loaded plugin instance for one task.
pub struct PluginPolicy {
    name: String,
    instance: *mut std::ffi::c_void,
    reset_fn: ResetFn,
    act_fn: ActFn,
    destroy_fn: DestroyFn,
    n_states: usize,
    n_cables: usize,
    /// The code the last `ultraspine_policy_reset` returned (reported by the next `act`).
    reset_code: i32,
    output: Vec<f64>,
    /// Keeps the code of the functions above mapped; dropped last (see `Drop`).
    _library: Library,
}

// SAFETY: the header requires that one instance be used from one thread at a time, which
// `&mut self` on every call guarantees; moving the instance between threads is allowed.
unsafe impl Send for PluginPolicy {}

// SAFETY: no `&self` method calls into the plugin (only `name`, which reads a Rust string);
// every call into the plugin takes `&mut self`, so shared references cannot race in it.
unsafe impl Sync for PluginPolicy {}

/// The loader's own words: libloading's error says only "dlopen failed" and carries the
/// reason (`dlerror()`: a missing dependency, a wrong ELF class, an undefined symbol) as its
/// source.
fn loader_reason(e: &libloading::Error) -> String {
    let mut words = vec![e.to_string()];
    let mut source = std::error::Error::source(e);
    while let Some(s) = source {
        words.push(s.to_string());
        source = s.source();
    }
    words.join(": ")
}

fn symbol<T: Copy>(lib: &Library, path: &Path, name: &'static str) -> Result<T, PluginError> {
    let mut bytes = name.as_bytes().to_vec();
    bytes.push(0);
    // SAFETY: `T` is the function-pointer type the header declares for `name`.
    unsafe { lib.get::<T>(bytes.as_slice()) }
        .map(|s| *s)
        .map_err(|_| PluginError::MissingSymbol {
            path: path.to_owned(),
            symbol: name,
        })
}

impl PluginPolicy {
    /// Load the plugin at `path` and create an instance for `task`.
    pub fn load(path: &Path, task: &Task) -> Result<Self, PluginError> {
        if !path.is_file() {
            return Err(PluginError::Load {
                path: path.to_owned(),
                message: "no such file".into(),
            });
        }
        // SAFETY: loading runs the library's initialisers; a plugin is trusted code by
        // definition (the user names it), and nothing of ours runs in them.
        let library = unsafe { Library::new(path) }.map_err(|e| PluginError::Load {
            path: path.to_owned(),
            message: loader_reason(&e),
        })?;
        let abi: AbiVersionFn = symbol(&library, path, "ultraspine_policy_abi_version")?;
        let dims: DimensionsFn = symbol(&library, path, "ultraspine_policy_dimensions")?;
        let create: CreateFn = symbol(&library, path, "ultraspine_policy_create")?;
        let reset_fn: ResetFn = symbol(&library, path, "ultraspine_policy_reset")?;
        let act_fn: ActFn = symbol(&library, path, "ultraspine_policy_act")?;
        let destroy_fn: DestroyFn = symbol(&library, path, "ultraspine_policy_destroy")?;
        // SAFETY: declared in the header as `uint32_t f(void)`.
        let found = unsafe { abi() };
        if found != ABI_VERSION {
            return Err(PluginError::AbiVersion {
                path: path.to_owned(),
                found,
                expected: ABI_VERSION,
            });
        }
        let (n_states, n_cables) = (task.params().n_states(), task.params().n_cables());
        let (mut ps, mut pc) = (0u32, 0u32);
        // SAFETY: two valid out-pointers, as the header declares.
        unsafe { dims(&mut ps, &mut pc) };
        if (ps != 0 && ps as usize != n_states) || (pc != 0 && pc as usize != n_cables) {
            return Err(PluginError::Dimensions {
                path: path.to_owned(),
                task: task.name().as_str().into(),
                plugin_states: ps,
                plugin_cables: pc,
                task_states: n_states,
                task_cables: n_cables,
            });
        }
        let reference_states: Vec<f64> = task.reference().states.iter().flatten().copied().collect();
        let reference_inputs: Vec<f64> = task.reference_inputs().iter().flatten().copied().collect();
        let task_name = CString::new(task.name().as_str()).expect("task names have no NUL");
        let task_c = TaskC {
            n_states: n_states as u32,
            n_cables: n_cables as u32,
            n_vertebrae: task.params().vertebrae as u32,
            n_steps: task.steps() as u32,
            n_samples: task.reference().len() as u32,
            control_period: task.control_period(),
            reference_states: reference_states.as_ptr(),
            reference_inputs: reference_inputs.as_ptr(),
            initial_rest_lengths: task.initial_rest_lengths().as_ptr(),
            task_name: task_name.as_ptr(),
        };
        let mut message = vec![0 as c_char; 512];
        // SAFETY: every pointer in `task_c` and `message` is valid for the call, with the
        // lengths the struct states; the plugin must copy what it keeps (header contract).
        let instance = unsafe { create(&task_c, message.as_mut_ptr(), message.len()) };
        if instance.is_null() {
            let last = message.len() - 1;
            message[last] = 0;
            // SAFETY: NUL-terminated by the line above at the latest.
            let text = unsafe { CStr::from_ptr(message.as_ptr()) }
                .to_string_lossy()
                .into_owned();
            let text = if text.is_empty() {
                "no message".to_string()
            } else {
                text
            };
            return Err(PluginError::Create {
                path: path.to_owned(),
                task: task.name().as_str().into(),
                message: text,
            });
        }
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        Ok(Self {
            name: format!("plugin:{stem}"),
            instance,
            reset_fn,
            act_fn,
            destroy_fn,
            n_states,
            n_cables,
            reset_code: 0,
            output: vec![0.0; n_cables],
            _library: library,
        })
    }

    /// The error that ends the episode when the plugin fails at `step`.
    fn failure(&self, step: usize, message: String) -> ControlError {
        ControlError::External {
            policy: self.name.clone(),
            step,
            message,
        }
    }

    /// Why the rest lengths in `output` cannot be applied: the first that is NaN, infinite
    /// or not positive (a cable's rest length is a length; the plant refuses the others).
    fn unusable_output(&self) -> Option<String> {
        let (j, u) = self
            .output
            .iter()
            .enumerate()
            .find(|(_, u)| !u.is_finite() || **u <= 0.0)?;
        let what = if u.is_finite() { "non-positive" } else { "non-finite" };
        Some(format!("act returned a {what} rest length: cable {j} is {u} m"))
    }
}

impl Policy for PluginPolicy {
    fn name(&self) -> &str {
        &self.name
    }

    fn reset(&mut self, seed: u64) {
        // SAFETY: `instance` came from this plugin's create and is not destroyed yet. A
        // failed reset fails the plugin's next act (`Policy::reset` cannot fail).
        self.reset_code = unsafe { (self.reset_fn)(self.instance, seed) };
    }

    fn act(&mut self, obs: &Observation<'_>) -> Result<Action, ControlError> {
        let t0 = Instant::now();
        obs.validate()?;
        if obs.state.len() != self.n_states || obs.task.params().n_cables() != self.n_cables {
            return Err(ControlError::TaskMismatch(format!(
                "{} was created for {} states / {} cables",
                self.name, self.n_states, self.n_cables
            )));
        }
        if self.reset_code != 0 {
            return Err(self.failure(obs.step, format!("reset returned error code {}", self.reset_code)));
        }
        // SAFETY: valid instance; `state` and `output` have the lengths passed with them.
        let rc = unsafe {
            (self.act_fn)(
                self.instance,
                obs.step as u32,
                obs.state.as_ptr(),
                self.n_states as u32,
                self.output.as_mut_ptr(),
                self.n_cables as u32,
            )
        };
        // A failing plugin (an error code, or a rest length that is not a length) fails the
        // episode, as a Python policy's exception or NaN does: the benchmark reports the run as
        // failed with this reason instead of scoring a controller that did not answer. (An
        // MPC's unsolved QP is another thing: the controller answered, with its documented
        // fallback, and the step counts as a solver failure.)
        if rc != 0 {
            return Err(self.failure(obs.step, format!("act returned error code {rc}")));
        }
        if let Some(message) = self.unusable_output() {
            return Err(self.failure(obs.step, message));
        }
        Ok(Action {
            rest_lengths: self.output.clone(),
            diagnostics: Diagnostics::trivial(t0.elapsed().as_secs_f64()),
        })
    }
}

impl Drop for PluginPolicy {
    fn drop(&mut self) {
        // SAFETY: destroy the instance while the library is still mapped (`_library` is
        // dropped after this body runs).
        unsafe { (self.destroy_fn)(self.instance) };
    }
}
