//! FMU states: the [`Snapshot`] (simulator and phase) an importer holds, the per-instance
//! registry that owns every handed-out state until FreeFMUState or FreeInstance, and
//! get/set/free, serialize (`crate::serial`'s format) and deserialize (every value checked as
//! the setters and a fresh instance check it).

use super::config::{check_experiment, check_rest_length, state_error};
use super::{CallResult, FmuError, Instance, Phase, Sim};
use crate::vars::{MAX_TOTAL_STEPS, ModelId, VariableId};

/// An opaque FMU state (what `GetFMUState` hands out): the simulator and the phase, so that
/// restoring it continues exactly where it was taken (FMI 3.0.2 §2.2.6.4: "without additional
/// FMI C-API calls").
#[derive(Clone, Debug)]
pub struct Snapshot {
    model: ModelId,
    sim: Sim,
    phase: Phase,
}

/// The handle of an FMU state as the importer sees it: the address of the boxed [`Snapshot`]
/// in its instance's registry.
pub type StateHandle = usize;

impl Instance {
    /// The number of FMU states this instance holds (handed out and not freed).
    pub fn n_fmu_states(&self) -> usize {
        self.states.len()
    }

    fn unknown_state(&self, function: &str, handle: StateHandle) -> FmuError {
        FmuError::InvalidArgument(format!(
            "{function}: FMUState {handle:#x} is not a state of this instance (already freed, or from another instance)"
        ))
    }

    /// GetFMUState: a new state (`existing` = 0) or `existing` (one of this instance's)
    /// overwritten in place, reusing its allocations.
    pub fn get_fmu_state(&mut self, function: &str, existing: StateHandle) -> CallResult<StateHandle> {
        if existing == 0 {
            let snap = Box::new(Snapshot {
                model: self.model,
                sim: self.sim.clone(),
                phase: self.phase,
            });
            let handle = &*snap as *const Snapshot as StateHandle;
            self.states.insert(handle, snap);
            return Ok(handle);
        }
        match self.states.get_mut(&existing) {
            Some(s) => {
                s.sim.clone_from(&self.sim);
                s.phase = self.phase;
                Ok(existing)
            }
            None => Err(self.unknown_state(function, existing)),
        }
    }

    /// Whether an instance of this interface can be in `phase` (a Co-Simulation state cannot
    /// be restored into a Model Exchange instance in step mode, and the reverse).
    fn phase_fits_interface(&self, function: &str, phase: Phase) -> Result<(), String> {
        let fits = match phase {
            Phase::Step => !self.model_exchange,
            Phase::Event | Phase::ContinuousTime => self.model_exchange,
            _ => true,
        };
        if fits {
            Ok(())
        } else {
            Err(format!(
                "{function}: the FMU state is in phase {phase:?}, which a {} instance does not have",
                if self.model_exchange {
                    "Model Exchange"
                } else {
                    "Co-Simulation"
                }
            ))
        }
    }

    /// SetFMUState: the simulator and the phase of the state (FMI 3.0.2 §2.2.6.4: the importer
    /// continues "without additional FMI C-API calls", e.g. a fresh instance after
    /// DeserializeFMUState goes straight on with doStep).
    pub fn set_fmu_state(&mut self, function: &str, handle: StateHandle) -> CallResult<()> {
        let Some(s) = self.states.get(&handle) else {
            return Err(self.unknown_state(function, handle));
        };
        if let Err(e) = self.phase_fits_interface(function, s.phase) {
            return Err(FmuError::InvalidArgument(e));
        }
        self.sim.clone_from(&s.sim);
        self.phase = s.phase;
        self.invalidate();
        self.last_step_discarded = false;
        self.log_event(&format!(
            "{function}: restored an FMU state at t = {} ({:?})",
            self.time(),
            self.phase
        ));
        Ok(())
    }

    /// FreeFMUState (a null handle is a no-op, as the standard allows).
    pub fn free_fmu_state(&mut self, function: &str, handle: StateHandle) -> CallResult<()> {
        if handle == 0 || self.states.remove(&handle).is_some() {
            Ok(())
        } else {
            Err(self.unknown_state(function, handle))
        }
    }

    /// The versioned byte form of one of this instance's states.
    pub fn serialize_fmu_state(&self, function: &str, handle: StateHandle) -> CallResult<Vec<u8>> {
        let Some(s) = self.states.get(&handle) else {
            return Err(self.unknown_state(function, handle));
        };
        let (start_time, stop_time, steps, state, stream) = serial_access::parts(&s.sim);
        Ok(crate::serial::encode(&crate::serial::Decoded {
            model: s.model,
            phase: s.phase,
            cfg: s.sim.cfg.clone(),
            u: s.sim.u.clone(),
            start_time,
            stop_time,
            steps,
            state: state.to_vec(),
            stream_position: stream,
        }))
    }

    /// DeserializeFMUState: parse and check (format, then every value as the setters and a
    /// fresh instance check it), then store as a new state (`existing` = 0) or overwrite
    /// `existing` if it is one of this instance's states. On error nothing changes.
    pub fn deserialize_fmu_state(
        &mut self,
        function: &str,
        bytes: &[u8],
        existing: StateHandle,
    ) -> CallResult<StateHandle> {
        let snap = self
            .decode_state(function, bytes)
            .map_err(|e| FmuError::InvalidArgument(format!("{function}: {e}")))?;
        // The standard has DeserializeFMUState construct a new state; reusing one of this
        // instance's that the slot already names avoids an allocation. Anything else in the
        // slot (NULL, or an importer's uninitialised pointer) is never dereferenced.
        if let Some(s) = self.states.get_mut(&existing) {
            *s.as_mut() = snap;
            return Ok(existing);
        }
        let snap = Box::new(snap);
        let handle = &*snap as *const Snapshot as StateHandle;
        self.states.insert(handle, snap);
        Ok(handle)
    }

    fn decode_state(&self, function: &str, bytes: &[u8]) -> Result<Snapshot, String> {
        let d = crate::serial::decode(bytes, self.model)?;
        let rejected = |e: String| format!("serialized state rejected: {e}");
        check_experiment(d.start_time, d.stop_time).map_err(rejected)?;
        for (j, &v) in d.u.iter().enumerate() {
            check_rest_length(VariableId::RestLength(j), v, d.cfg.variant).map_err(rejected)?;
        }
        self.phase_fits_interface(function, d.phase).map_err(rejected)?;
        let h = d.cfg.internal_step;
        let mut sim = Sim::fresh(self.model, d.cfg, d.u, d.start_time).map_err(rejected)?;
        // The clock: as many steps as a run from startTime can take (exact in f64, within
        // h/2 of a defined stop time, i.e. a grid point a doStep could have reached).
        let n = d.steps;
        let t = d.start_time + n as f64 * h;
        if n > MAX_TOTAL_STEPS || !t.is_finite() {
            return Err(rejected(format!(
                "internal steps taken = {n}: time t0 + n h = {t} is out of range (at most {MAX_TOTAL_STEPS} steps)"
            )));
        }
        if let Some(stop) = d.stop_time
            && t - stop > 0.5 * h * (1.0 + 1e-9) + 1e-12 * stop.abs().max(1.0)
        {
            return Err(rejected(format!(
                "internal steps taken = {n}: time t0 + n h = {t} is past stopTime = {stop}"
            )));
        }
        sim.stop_time = d.stop_time;
        sim.spine
            .set_state(&d.state)
            .map_err(|e| rejected(state_error(e, "state", &d.state)))?;
        sim.spine.set_clock(d.start_time, n);
        match (sim.spine.disturbance_mut(), d.stream_position) {
            (Some(dist), Some(pos)) => dist.set_stream_position(pos),
            (None, None) => {}
            _ => return Err(rejected("noise stream position does not match noise".into())),
        }
        Ok(Snapshot {
            model: self.model,
            sim,
            phase: d.phase,
        })
    }
}

pub(crate) mod serial_access {
    use super::*;
    pub fn parts(sim: &Sim) -> (f64, Option<f64>, u64, &[f64], Option<u128>) {
        (
            sim.start_time,
            sim.stop_time,
            sim.spine.steps(),
            sim.spine.state(),
            sim.spine.disturbance().map(|d| d.stream_position()),
        )
    }
}
