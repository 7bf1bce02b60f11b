//! The bound on worker threads (`run`/`merge --jobs`, `train --threads`): at most
//! [`JOBS_PER_CORE`] per core of this machine. More threads than that only add switching (on 2
//! cores `--jobs 2000` turned a 0.03 s step into 5.2 s) and, in the thousands, start so many
//! stacks that the run makes no progress; a cluster task sizes its own `--jobs` from
//! `--cpus-per-task`.

/// Threads allowed per core (oversubscription for stages that wait on I/O).
pub const JOBS_PER_CORE: usize = 4;

/// The cores this process may use.
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Parses a thread count (0: one per core) and refuses more than [`JOBS_PER_CORE`] per core.
pub fn parse_jobs(text: &str) -> Result<usize, String> {
    let jobs: usize = text
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a whole number of threads"))?;
    check_jobs(jobs, cores())
}

fn check_jobs(jobs: usize, cores: usize) -> Result<usize, String> {
    let limit = JOBS_PER_CORE * cores;
    if jobs > limit {
        return Err(format!(
            "{jobs} threads is more than {JOBS_PER_CORE} per core ({limit} on this machine's \
             {cores} cores); give at most {limit}, or 0 for one per core"
        ));
    }
    Ok(jobs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn more_than_the_multiple_of_the_cores_is_refused() {
        assert_eq!(check_jobs(8, 2), Ok(8));
        assert_eq!(check_jobs(0, 2), Ok(0));
        let error = check_jobs(9, 2).unwrap_err();
        assert!(error.contains("give at most 8"), "{error}");
        assert!(parse_jobs("many").is_err());
    }
}
