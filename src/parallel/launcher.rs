//! What an MPI launcher tells the process it started: how many ranks the
//! job has, from the environment that MPICH's Hydra (`PMI_SIZE`), PMIx
//! (`PMIX_SIZE`) and Open MPI (`OMPI_COMM_WORLD_SIZE`) set.

const SIZE_VARIABLES: [&str; 3] = ["PMI_SIZE", "OMPI_COMM_WORLD_SIZE", "PMIX_SIZE"];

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

/// `Err` with the reason when this process is one of several ranks: the
/// engine runs on one process (threads inside it), and P ranks would be P
/// independent copies writing the same files.
pub fn refuse_several_ranks(get: impl Fn(&str) -> Option<String>) -> Result<(), String> {
    match launched_ranks(get) {
        (n, Some(var)) if n > 1 => Err(format!(
            "this process is one of {n} MPI ranks ({var}={n}), but this ejecta runs a simulation on one \
             process{}: {n} ranks would be {n} independent copies writing the same files. \
             Run without mpirun (threads: --threads N), or with `mpirun -n 1`",
            if cfg!(feature = "mpi") {
                " (distributed runs are not available yet)"
            } else {
                " (built without the `mpi` feature)"
            }
        )),
        _ => Ok(()),
    }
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
        let e = refuse_several_ranks(env(&[("PMI_SIZE", "2")])).unwrap_err();
        assert!(e.contains("2 MPI ranks") && e.contains("PMI_SIZE=2"), "{e}");
    }
}
