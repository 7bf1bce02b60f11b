//! The output-directory lock: a second run on the same directory fails at once, naming the
//! directory and the pid holding it.

use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::sync::{Arc, Mutex};

use graspx::engine::{
    EngineError, OutputLock, Pipeline, ProgressFactory, RunOptions, Stage, StageContext, StageId,
    StageOutput,
};
use serde_json::{Value, json};

mod support;

#[test]
fn second_lock_on_the_same_directory_fails_with_dir_and_pid() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("results/smoke");
    let held = OutputLock::acquire(&out).unwrap();
    assert_eq!(held.dir(), out.as_path());
    let err = OutputLock::acquire(&out).unwrap_err();
    let pid = std::process::id();
    assert!(
        matches!(&err, EngineError::Locked { dir, pid: Some(p) } if *dir == out && *p == pid),
        "{err:?}"
    );
    let text = err.to_string();
    assert!(text.contains(&out.display().to_string()), "{text}");
    assert!(text.contains(&format!("pid {pid}")), "{text}");
    drop(held);
    OutputLock::acquire(&out).unwrap();
}

/// While running, tries to start a second run on the same output directory and keeps the
/// error it gets.
struct NestedRun {
    dir: PathBuf,
    nested_error: Arc<Mutex<Option<String>>>,
}

impl Stage for NestedRun {
    fn id(&self) -> StageId {
        StageId::Simulate
    }
    fn code_version(&self) -> u32 {
        1
    }
    fn parameters(&self) -> Value {
        json!({})
    }
    fn run(&self, _ctx: &StageContext) -> anyhow::Result<StageOutput> {
        let inner: Vec<Box<dyn Stage>> = vec![Box::new(NestedRun {
            dir: self.dir.clone(),
            nested_error: Arc::new(Mutex::new(None)),
        })];
        let result = Pipeline::new(inner, &self.dir)?
            .with_progress(ProgressFactory::silent())
            .run(&RunOptions::default());
        *self.nested_error.lock().unwrap() = result.err().map(|e| e.to_string());
        Ok(StageOutput::new())
    }
}

#[test]
fn concurrent_run_on_the_same_directory_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let nested_error = Arc::new(Mutex::new(None));
    let stage = NestedRun {
        dir: dir.path().to_path_buf(),
        nested_error: Arc::clone(&nested_error),
    };
    Pipeline::new(vec![Box::new(stage)], dir.path())
        .unwrap()
        .with_progress(ProgressFactory::silent())
        .run(&RunOptions::default())
        .unwrap();
    let nested = nested_error.lock().unwrap().clone();
    let nested = nested.expect("the nested run must fail");
    assert!(
        nested.contains("is in use by another graspx run"),
        "{nested}"
    );
    assert!(
        nested.contains(&dir.path().display().to_string()),
        "{nested}"
    );
}

#[test]
fn lock_held_by_another_process_is_reported_with_its_pid() {
    let dir = tempfile::tempdir().unwrap();
    let script = r#"
import fcntl, os, sys
f = open(os.path.join(sys.argv[1], ".lock"), "w")
fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
f.write(f"{os.getpid()}\n"); f.flush()
print("locked", flush=True)
sys.stdin.read()
"#;
    // Another process holding the lock: Python's flock, as any other program would.
    let Some(python) = support::python_with("fcntl") else {
        return;
    };
    let mut child = Command::new(python)
        .args(["-c", script, dir.path().to_str().unwrap()])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    assert_eq!(line.trim(), "locked");
    let err = OutputLock::acquire(dir.path()).unwrap_err();
    let child_pid = child.id();
    drop(child.stdin.take());
    child.wait().unwrap();
    assert!(
        matches!(err, EngineError::Locked { pid: Some(p), .. } if p == child_pid),
        "{err:?}"
    );
    OutputLock::acquire(dir.path()).unwrap();
}
