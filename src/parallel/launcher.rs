//! What an MPI launcher tells the process it started: how many ranks the
//! job has and which one this is, from the environment that MPICH's Hydra
//! (`PMI_SIZE`), PMIx (`PMIX_SIZE`) and Open MPI (`OMPI_COMM_WORLD_SIZE`)
//! set; and joining the job.

use super::comm::Comm;

const SIZE_VARIABLES: [&str; 3] = ["PMI_SIZE", "OMPI_COMM_WORLD_SIZE", "PMIX_SIZE"];
const RANK_VARIABLES: [&str; 3] = ["PMI_RANK", "OMPI_COMM_WORLD_RANK", "PMIX_RANK"];

/// The job's rank count as the launcher gives it (1 without a launcher),
/// and the variable that said so.
pub fn launched_ranks(get: impl Fn(&str) -> Option<String>) -> (u64, Option<&'static str>) {
    for var in SIZE_VARIABLES {
        if let Some(n) = get(var).and_then(|v| v.trim().parse::<u64>().ok()) {
            return (n, Some(var));
        }
    }
    (1, None)
}

/// This process's rank as the launcher gives it (0 without a launcher).
pub fn launched_rank(get: impl Fn(&str) -> Option<String>) -> u64 {
    RANK_VARIABLES
        .iter()
        .find_map(|var| get(var).and_then(|v| v.trim().parse::<u64>().ok()))
        .unwrap_or(0)
}

/// `Err` with the reason when this process is one of several ranks but
/// was built without the `mpi` feature: it would run alone, and P ranks
/// would be P independent copies writing the same files.
pub fn refuse_several_ranks(get: impl Fn(&str) -> Option<String>) -> Result<(), String> {
    match launched_ranks(get) {
        (n, Some(var)) if n > 1 && !cfg!(feature = "mpi") => Err(format!(
            "this process is one of {n} MPI ranks ({var}={n}), but this ejecta was built without the \
             `mpi` feature and runs a simulation on one process: {n} ranks would be {n} independent \
             copies writing the same files. Run without mpirun (threads: --threads N), with \
             `mpirun -n 1`, or build with `--features mpio`"
        )),
        _ => Ok(()),
    }
}

/// The job this process belongs to. MPI is started only when the launcher
/// says there are several ranks, so one-process runs never depend on it.
pub struct Job {
    pub comm: Comm,
    #[cfg(feature = "mpi")]
    _universe: Option<mpi::environment::Universe>,
}

/// Joins the job the launcher started (one process without a launcher).
pub fn join(get: impl Fn(&str) -> Option<String>) -> Result<Job, String> {
    refuse_several_ranks(&get)?;
    #[cfg(feature = "mpi")]
    if launched_ranks(&get).0 > 1 {
        // The engine calls MPI from the thread that runs the simulation,
        // which is one of the thread pool's, one call at a time.
        let (universe, _) = mpi::initialize_with_threading(mpi::Threading::Serialized)
            .ok_or_else(|| "MPI was already initialised in this process".to_string())?;
        return Ok(Job {
            comm: Comm::world(universe.world()),
            _universe: Some(universe),
        });
    }
    Ok(Job {
        comm: Comm::serial(),
        #[cfg(feature = "mpi")]
        _universe: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env(vars: &'static [(&'static str, &'static str)]) -> impl Fn(&str) -> Option<String> {
        move |k| vars.iter().find(|(n, _)| *n == k).map(|(_, v)| v.to_string())
    }

    #[test]
    fn launchers_are_recognised_and_several_ranks_refused() {
        assert_eq!(launched_ranks(env(&[])), (1, None));
        assert_eq!(launched_ranks(env(&[("PMI_SIZE", "4")])), (4, Some("PMI_SIZE")));
        assert_eq!(
            launched_ranks(env(&[("OMPI_COMM_WORLD_SIZE", "3")])),
            (3, Some("OMPI_COMM_WORLD_SIZE"))
        );
        assert!(refuse_several_ranks(env(&[("PMI_SIZE", "1")])).is_ok());
        assert_eq!(launched_rank(env(&[("PMI_RANK", "3")])), 3);
        assert_eq!(launched_rank(env(&[])), 0);
        let several = refuse_several_ranks(env(&[("PMI_SIZE", "2")]));
        if cfg!(feature = "mpi") {
            assert!(several.is_ok());
        } else {
            let e = several.unwrap_err();
            assert!(e.contains("2 MPI ranks") && e.contains("PMI_SIZE=2"), "{e}");
        }
    }
}
