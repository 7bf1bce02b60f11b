//! Kubernetes: an Indexed Job (one pod per shard: `--shard $(GRASPX_SHARD_INDEX)/<count>`,
//! the index from the pod's completion-index annotation, the count written into the Job) and
//! a merge Job to apply once the first completes (`kubectl wait --for=condition=complete`).
//! Both mount one volume that holds the repository and the output directory.

use std::fmt::Write as _;

use super::{ClusterJob, Word, job_name};

/// The pod's shard index, from the annotation Kubernetes sets on every pod of an Indexed Job
/// (declared as a variable of the container, so the command can expand it as `$(…)`).
const SHARD_INDEX_VAR: &str = "GRASPX_SHARD_INDEX";
const COMPLETION_INDEX_FIELD: &str =
    "metadata.annotations['batch.kubernetes.io/job-completion-index']";

/// Cluster settings of the generated manifests.
#[derive(Debug, Clone, PartialEq)]
pub struct KubernetesOptions {
    /// Container image with graspx installed (see the README for a Dockerfile).
    pub image: String,
    /// PersistentVolumeClaim (ReadWriteMany) holding the working directory.
    pub claim: String,
    /// Where the claim is mounted in the pods; the job's workdir must lie inside it.
    pub mount: String,
    /// Pods running at once (default: all shards).
    pub parallelism: Option<u64>,
}

/// The Indexed Job running every shard of the simulate stage.
pub fn shards_job(job: &ClusterJob, options: &KubernetesOptions) -> String {
    let mut yaml = preamble(job, options, "simulate");
    let _ = writeln!(yaml, "  completionMode: Indexed");
    let _ = writeln!(yaml, "  completions: {}", job.shards);
    let _ = writeln!(
        yaml,
        "  parallelism: {}",
        options.parallelism.unwrap_or(job.shards).max(1)
    );
    let _ = writeln!(yaml, "  backoffLimit: {}", job.shards * 2);
    pod(
        &mut yaml,
        job,
        options,
        &job.shard_command(SHARD_INDEX_VAR),
        true,
    );
    yaml
}

/// The Job that merges the shards and runs the later stages.
pub fn merge_job(job: &ClusterJob, options: &KubernetesOptions) -> String {
    let mut yaml = preamble(job, options, "merge");
    let _ = writeln!(yaml, "  completions: 1");
    let _ = writeln!(yaml, "  backoffLimit: 2");
    pod(&mut yaml, job, options, &job.merge_command(), false);
    yaml
}

fn preamble(job: &ClusterJob, _options: &KubernetesOptions, part: &str) -> String {
    let mut yaml = String::new();
    let _ = writeln!(
        yaml,
        "# Written by `graspx submit k8s` for experiment '{}' ({} shards).",
        job.experiment, job.shards
    );
    let _ = writeln!(yaml, "apiVersion: batch/v1");
    let _ = writeln!(yaml, "kind: Job");
    let _ = writeln!(yaml, "metadata:");
    let _ = writeln!(yaml, "  name: {}", job_name(&job.experiment, part));
    let _ = writeln!(yaml, "  labels:");
    let _ = writeln!(yaml, "    app.kubernetes.io/name: graspx");
    let _ = writeln!(yaml, "spec:");
    yaml
}

fn pod(
    yaml: &mut String,
    job: &ClusterJob,
    options: &KubernetesOptions,
    command: &[Word],
    sharded: bool,
) {
    let _ = writeln!(yaml, "  template:");
    let _ = writeln!(yaml, "    spec:");
    let _ = writeln!(yaml, "      restartPolicy: Never");
    let _ = writeln!(yaml, "      containers:");
    let _ = writeln!(yaml, "        - name: graspx");
    let _ = writeln!(yaml, "          image: {}", yaml_string(&options.image));
    let _ = writeln!(
        yaml,
        "          workingDir: {}",
        yaml_string(&job.workdir.display().to_string())
    );
    let _ = writeln!(yaml, "          command:");
    for word in command {
        let text = match word {
            Word::Text(text) => text.clone(),
            // Kubernetes expands `$(VAR)` in a command from the container's variables.
            Word::Shard {
                index_variable,
                count,
            } => format!("$({index_variable})/{count}"),
        };
        let _ = writeln!(yaml, "            - {}", yaml_string(&text));
    }
    if sharded {
        let _ = writeln!(yaml, "          env:");
        let _ = writeln!(yaml, "            - name: {SHARD_INDEX_VAR}");
        let _ = writeln!(yaml, "              valueFrom:");
        let _ = writeln!(yaml, "                fieldRef:");
        let _ = writeln!(
            yaml,
            "                  fieldPath: {}",
            yaml_string(COMPLETION_INDEX_FIELD)
        );
    }
    let _ = writeln!(yaml, "          resources:");
    let _ = writeln!(yaml, "            requests:");
    let _ = writeln!(yaml, "              cpu: \"{}\"", job.cpus_per_task);
    let _ = writeln!(yaml, "          volumeMounts:");
    let _ = writeln!(yaml, "            - name: work");
    let _ = writeln!(
        yaml,
        "              mountPath: {}",
        yaml_string(&options.mount)
    );
    let _ = writeln!(yaml, "      volumes:");
    let _ = writeln!(yaml, "        - name: work");
    let _ = writeln!(yaml, "          persistentVolumeClaim:");
    let _ = writeln!(
        yaml,
        "            claimName: {}",
        yaml_string(&options.claim)
    );
}

/// A YAML double-quoted scalar (always valid, whatever the text).
fn yaml_string(text: &str) -> String {
    serde_json::to_string(text).unwrap_or_else(|_| format!("{text:?}"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn job() -> ClusterJob {
        ClusterJob {
            experiment: "paper".into(),
            manifest: PathBuf::from("experiments/paper.toml"),
            workdir: PathBuf::from("/work/graspx"),
            program: PathBuf::from("graspx"),
            shards: 16,
            cpus_per_task: 4,
            merge_until: None,
        }
    }

    fn options() -> KubernetesOptions {
        KubernetesOptions {
            image: "ghcr.io/lab/graspx:0.1".into(),
            claim: "graspx-work".into(),
            mount: "/work".into(),
            parallelism: Some(8),
        }
    }

    #[test]
    fn indexed_job_declares_its_shards() {
        let yaml = shards_job(&job(), &options());
        for line in [
            "kind: Job",
            "  name: graspx-paper-simulate",
            "  completionMode: Indexed",
            "  completions: 16",
            "  parallelism: 8",
            "            - name: GRASPX_SHARD_INDEX",
            "                  fieldPath: \"metadata.annotations['batch.kubernetes.io/job-completion-index']\"",
            "            - \"--shard\"",
            "            - \"$(GRASPX_SHARD_INDEX)/16\"",
            "            claimName: \"graspx-work\"",
        ] {
            assert!(
                yaml.lines().any(|l| l == line),
                "missing {line:?} in\n{yaml}"
            );
        }
    }

    #[test]
    fn merge_job_is_a_single_pod_without_a_shard() {
        let yaml = merge_job(&job(), &options());
        assert!(yaml.lines().any(|l| l == "            - \"merge\""));
        assert!(!yaml.contains("Indexed") && !yaml.contains(SHARD_INDEX_VAR));
    }
}
