//! The native vector environment's batch step on several cores.
//!
//! Every sub-environment owns its spine, its noise generator and its episode counters, and its
//! step reads nothing of the others'. So a batch is cut into contiguous runs of environments
//! that rayon's workers step; each environment does the same operations in the same order
//! whichever thread runs it, so the result does not depend on the number of threads (tested
//! bit for bit in `env/tests/test_vector.py`).
//!
//! Within a run, environments go in groups of [`LANES`]: each maps its action
//! ([`BendTask::begin_step`]), the group's spines take their control step together
//! ([`Spine::advance_all`]: the model's kernel in SIMD lanes, four environments per pass, the
//! same bits as one at a time), and each computes its reward, termination and observation
//! ([`BendTask::finish_step`]).
//!
//! Handing work to another thread costs microseconds (about 15 µs per call measured on a
//! busy 2-core machine), as much as a dozen 2D control steps. A batch is therefore split only
//! into runs of at least [`MIN_RUN_WORK`] units of work, about 100 µs of stepping, and a batch
//! too small for two such runs stays on the calling thread.

use rayon::prelude::*;
use ultraspine_core::{LANES, Spine};

use crate::bend::{BendTask, PendingStep, StepReport};

/// The least work in one run of environments, in units of one internal step of one state
/// entry (≈ 0.06 µs). Measured per environment and control step (`BendTaskBatch.step`, one
/// thread): Bend2D (1 internal step × 6 states) 1.3 µs, Bend3D n = 3 (10 × 36) 22 µs, i.e.
/// about 0.06 µs per unit plus [`FIXED_WORK_PER_ENV`] units of action mapping, reward,
/// observation and collision test. 1600 units: runs of 73 environments in 2D, 5 in 3D n = 3.
/// Runs are whole groups of [`LANES`] environments (2D 19 groups, 3D 2), and these figures
/// were measured before the spines were stepped in SIMD lanes, which make the 3D step about
/// 2.5× cheaper: a 3D run of 8 environments is about 70 µs, still well above the hand-off.
pub const MIN_RUN_WORK: usize = 1600;

/// The part of one environment's control step that does not scale with the model, in the
/// units of [`MIN_RUN_WORK`].
pub const FIXED_WORK_PER_ENV: usize = 16;

/// Which threads step a batch.
#[derive(Debug)]
enum Threads {
    /// Only the calling thread.
    Caller,
    /// Rayon's global pool: one thread per core, or `RAYON_NUM_THREADS`.
    Global,
    /// A pool of the batch's own.
    Own(rayon::ThreadPool),
}

/// How a batch is stepped: on which threads, and in runs of at least how many environments.
#[derive(Debug)]
pub struct Workers {
    threads: Threads,
    /// What the batch was asked for (`None`: the global pool), kept for snapshots.
    requested: Option<usize>,
    /// Fewest environments per run.
    min_run: usize,
}

/// One environment's step outcome: its report and whether it was truncated, or None if it
/// was skipped.
pub type Outcome = Option<(StepReport, bool)>;

/// One group of up to [`LANES`] environments' share of a batch step, as the zipped chunk
/// iterators yield it: the environments and their observation rows, their action rows and
/// whether each is skipped.
type Group<'a> = ((&'a mut [BendTask], &'a mut [f32]), (&'a [f32], &'a [bool]));

impl Workers {
    /// `num_threads`: None for rayon's global pool, 1 for the calling thread only, n for a
    /// pool of n threads owned by the batch. `work_per_env` is one environment's internal
    /// steps per control step times its state length.
    /// Signed so that a negative count from Python is this error, not an overflow.
    pub fn new(num_threads: Option<isize>, work_per_env: usize) -> Result<Self, String> {
        let num_threads = match num_threads.map(usize::try_from) {
            None => None,
            Some(Ok(n)) if n >= 1 => Some(n),
            Some(_) => {
                return Err(format!(
                    "num_threads must be at least 1 (or None for one per core), got {}",
                    num_threads.unwrap_or_default()
                ));
            }
        };
        let threads = match num_threads {
            None => Threads::Global,
            Some(1) => Threads::Caller,
            Some(n) => Threads::Own(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .thread_name(|i| format!("ultraspine-batch-{i}"))
                    .build()
                    .map_err(|e| format!("cannot start {n} threads: {e}"))?,
            ),
        };
        Ok(Self {
            threads,
            requested: num_threads,
            min_run: MIN_RUN_WORK.div_ceil(work_per_env + FIXED_WORK_PER_ENV),
        })
    }

    /// The thread count the batch was built with (None: the global pool).
    pub fn requested(&self) -> Option<usize> {
        self.requested
    }

    /// Step every environment not in `skip` with its row of `actions` (`m` per environment),
    /// mark it done when it terminated or reached `limit` steps, and write every
    /// environment's observation into its row of `obs` (`d` per environment).
    pub fn step(
        &self,
        envs: &mut [BendTask],
        actions: &[f32],
        m: usize,
        skip: &[bool],
        limit: Option<u64>,
        obs: &mut [f32],
        d: usize,
    ) -> Vec<Outcome> {
        let group = |g: Group<'_>| step_group(g, m, d, limit);
        let pool = match &self.threads {
            Threads::Own(pool) => Some(pool),
            Threads::Global => None,
            Threads::Caller => {
                return sequential(envs, actions, m, skip, obs, d, group);
            }
        };
        let threads = pool.map_or_else(rayon::current_num_threads, |p| p.current_num_threads());
        if threads < 2 || envs.len() < 2 * self.min_run {
            return sequential(envs, actions, m, skip, obs, d, group);
        }
        let min_groups = self.min_run.div_ceil(LANES);
        let mut run = move || {
            envs.par_chunks_mut(LANES)
                .zip(obs.par_chunks_mut(LANES * d))
                .zip(actions.par_chunks(LANES * m).zip(skip.par_chunks(LANES)))
                .with_min_len(min_groups)
                .flat_map_iter(group)
                .collect()
        };
        match pool {
            Some(p) => p.install(run),
            None => run(),
        }
    }
}

/// Step the environments of one group not skipped, their spines together; mark each done
/// when it terminated or reached `limit` steps; write every environment's observation.
fn step_group(((envs, obs), (actions, skip)): Group<'_>, m: usize, d: usize, limit: Option<u64>) -> Vec<Outcome> {
    let pending: Vec<Option<PendingStep>> = envs
        .iter_mut()
        .zip(actions.chunks(m))
        .zip(skip)
        .map(|((e, a), &skip)| (!skip).then(|| e.begin_step(a)))
        .collect();
    let n_steps = u64::from(envs[0].spine().params().control_substeps);
    let (spines, inputs): (Vec<&mut Spine>, Vec<&[f64]>) = envs
        .iter_mut()
        .zip(&pending)
        .filter_map(|(e, p)| Some((e.spine_mut(), p.as_ref()?.rest_lengths())))
        .unzip();
    let mut spines = spines;
    let mut results = Spine::advance_all(&mut spines, &inputs, n_steps).into_iter();
    envs.iter_mut()
        .zip(obs.chunks_mut(d))
        .zip(&pending)
        .map(|((e, obs), p)| {
            let outcome = p.as_ref().map(|p| {
                let r = e.finish_step(p, results.next().expect("one result per stepped environment"));
                let truncated = limit.is_some_and(|l| e.elapsed() >= l);
                e.set_done(r.terminated || truncated);
                (r, truncated)
            });
            e.observe(obs);
            outcome
        })
        .collect()
}

/// The batch on the calling thread, in order.
fn sequential<F>(
    envs: &mut [BendTask],
    actions: &[f32],
    m: usize,
    skip: &[bool],
    obs: &mut [f32],
    d: usize,
    group: F,
) -> Vec<Outcome>
where
    F: Fn(Group<'_>) -> Vec<Outcome>,
{
    envs.chunks_mut(LANES)
        .zip(obs.chunks_mut(LANES * d))
        .zip(actions.chunks(LANES * m).zip(skip.chunks(LANES)))
        .flat_map(group)
        .collect()
}
