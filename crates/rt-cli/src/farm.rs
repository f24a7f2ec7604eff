//! The task-index contract of render farms: a task is told its index and the number
//! of tasks, and renders its share (a tile of a still, a chunk of an animation's
//! frames), so that one command line serves every task of a job array.
//!
//! `--tile auto/N` and `--chunk auto/N` take the index from the first of these that
//! is set: `RT_TASK_INDEX` (anything that can set a variable), `SLURM_ARRAY_TASK_ID`
//! (Slurm job arrays; submit them as `--array=0-(N-1)`), `JOB_COMPLETION_INDEX`
//! (Kubernetes Indexed Jobs) and `PARALLEL_SEQ` (GNU parallel, which counts from 1,
//! so the index is one less).

use crate::args::{FrameRange, TaskSplit};

/// The variables `auto` reads, in order, with what is subtracted from each.
pub(crate) const INDEX_VARIABLES: [(&str, u32); 4] = [
    ("RT_TASK_INDEX", 0),
    ("SLURM_ARRAY_TASK_ID", 0),
    ("JOB_COMPLETION_INDEX", 0),
    ("PARALLEL_SEQ", 1),
];

/// The task index of `split` and where it came from (`None`: the command line):
/// its own, or for `auto` the first variable of [`INDEX_VARIABLES`] that `env`
/// gives. An index past the task count, a variable that is not a number, or none
/// set, is an error that says so.
pub(crate) fn task_index(
    split: TaskSplit,
    env: impl Fn(&str) -> Option<String>,
) -> Result<(u32, Option<&'static str>), String> {
    if let Some(k) = split.index {
        return Ok((k, None));
    }
    let n = split.count;
    for (name, base) in INDEX_VARIABLES {
        // An empty variable is taken as unset.
        let Some(value) = env(name).filter(|v| !v.trim().is_empty()) else {
            continue;
        };
        let index = value
            .trim()
            .parse::<u32>()
            .ok()
            .and_then(|v| v.checked_sub(base))
            .ok_or_else(|| {
                format!(
                    "{name}={value} is not a task index (a whole number{})",
                    if base > 0 { " from 1" } else { " from 0" }
                )
            })?;
        if index >= n {
            return Err(format!(
                "{name}={value} gives task {index}, but there are {n} tasks (0 to {}): \
                 submit the array with indices 0 to {} (Slurm: --array=0-{})",
                n - 1,
                n - 1,
                n - 1
            ));
        }
        return Ok((index, Some(name)));
    }
    let names: Vec<_> = INDEX_VARIABLES.iter().map(|(name, _)| *name).collect();
    Err(format!(
        "`auto` takes the task index from the environment, but none of {} is set",
        names.join(", ")
    ))
}

/// The frames of chunk `k` of `n` of `range`: a run of its frames, in order.
pub(crate) fn chunk_frames(range: FrameRange, k: u32, n: u32) -> impl Iterator<Item = u32> {
    let count = u64::from((range.final_frame() - range.first) / range.step) + 1;
    let (a, b) = rt_render::share(count, k, n);
    // Frame numbers stay within `range`, so within u32.
    (a..b).map(move |i| range.first + (i * u64::from(range.step)) as u32)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env<'a>(vars: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |name| {
            vars.iter()
                .find(|(n, _)| *n == name)
                .map(|(_, v)| (*v).to_owned())
        }
    }

    const AUTO8: TaskSplit = TaskSplit {
        index: None,
        count: 8,
    };

    #[test]
    fn auto_reads_the_first_variable_set() {
        assert_eq!(
            task_index(AUTO8, env(&[("SLURM_ARRAY_TASK_ID", "3")])),
            Ok((3, Some("SLURM_ARRAY_TASK_ID")))
        );
        assert_eq!(
            task_index(
                AUTO8,
                env(&[("JOB_COMPLETION_INDEX", "7"), ("PARALLEL_SEQ", "1")])
            ),
            Ok((7, Some("JOB_COMPLETION_INDEX")))
        );
        assert_eq!(
            task_index(AUTO8, env(&[("PARALLEL_SEQ", "1")])),
            Ok((0, Some("PARALLEL_SEQ")))
        );
        assert_eq!(
            task_index(
                AUTO8,
                env(&[("RT_TASK_INDEX", "2"), ("SLURM_ARRAY_TASK_ID", "5")])
            ),
            Ok((2, Some("RT_TASK_INDEX")))
        );
        let fixed = TaskSplit {
            index: Some(4),
            count: 8,
        };
        assert_eq!(
            task_index(fixed, env(&[("SLURM_ARRAY_TASK_ID", "3")])),
            Ok((4, None))
        );
    }

    #[test]
    fn bad_or_missing_indices_are_errors() {
        assert!(
            task_index(AUTO8, env(&[]))
                .unwrap_err()
                .contains("none of RT_TASK_INDEX")
        );
        let past = task_index(AUTO8, env(&[("SLURM_ARRAY_TASK_ID", "8")])).unwrap_err();
        assert!(past.contains("--array=0-7"), "{past}");
        assert!(task_index(AUTO8, env(&[("PARALLEL_SEQ", "0")])).is_err());
        assert!(task_index(AUTO8, env(&[("JOB_COMPLETION_INDEX", "x")])).is_err());
    }

    #[test]
    fn shares_cover_the_range_once() {
        for total in [0u64, 1, 7, 48, 1000] {
            for n in [1u32, 2, 7, 16] {
                let mut next = 0;
                for k in 0..n {
                    let (a, b) = rt_render::share(total, k, n);
                    assert_eq!(a, next);
                    assert!(b - a <= total / u64::from(n) + 1);
                    next = b;
                }
                assert_eq!(next, total);
            }
        }
    }

    #[test]
    fn chunks_of_frames() {
        let range = FrameRange {
            first: 10,
            last: 30,
            step: 5,
        };
        let all: Vec<Vec<u32>> = (0..2)
            .map(|k| chunk_frames(range, k, 2).collect())
            .collect();
        assert_eq!(all, [vec![10, 15], vec![20, 25, 30]]);
        assert_eq!(chunk_frames(range, 0, 8).count(), 0);
        let wide = FrameRange {
            first: 0,
            last: u32::MAX,
            step: 1,
        };
        assert_eq!(chunk_frames(wide, 65_535, 65_536).last(), Some(u32::MAX));
    }
}
