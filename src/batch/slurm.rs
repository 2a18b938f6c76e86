//! Slurm job-array scripts: the sbatch script over `N` shards and the
//! resubmit script for the shards a merge lists as missing.

use std::path::Path;

/// The sbatch script for a job array over `shards` shards.
#[allow(clippy::too_many_arguments)]
pub fn sbatch_script(
    simrun: &Path,
    manifest: &Path,
    out: &Path,
    name: &str,
    shards: usize,
    partition: Option<&str>,
    time: Option<&str>,
    cpus: usize,
    mem: Option<&str>,
) -> String {
    let mut s = String::from("#!/usr/bin/env bash\n");
    s += &format!("#SBATCH --job-name=grasplab-{name}\n");
    s += &format!("#SBATCH --array=0-{}\n", shards - 1);
    s += &format!("#SBATCH --cpus-per-task={cpus}\n");
    s += &format!("#SBATCH --output={}/slurm/logs/%A_%a.out\n", out.display());
    if let Some(p) = partition {
        s += &format!("#SBATCH --partition={p}\n");
    }
    if let Some(t) = time {
        s += &format!("#SBATCH --time={t}\n");
    }
    if let Some(m) = mem {
        s += &format!("#SBATCH --mem={m}\n");
    }
    s += "# The shard count is passed explicitly: a resubmitted single index sees\n";
    s += "# SLURM_ARRAY_TASK_COUNT=1.\n";
    s += "set -euo pipefail\n";
    s += &format!(
        "exec '{}' batch run --manifest '{}' --out '{}' --shard \"${{SLURM_ARRAY_TASK_ID}}/{shards}\" --threads \"${{SLURM_CPUS_PER_TASK:-{cpus}}}\"\n",
        simrun.display(),
        manifest.display(),
        out.display()
    );
    s
}

/// The resubmit script: merges (which lists the missing shards) and submits
/// those indices of the array again.
pub fn resubmit_script(simrun: &Path, manifest: &Path, out: &Path, shards: usize) -> String {
    format!(
        "#!/usr/bin/env bash\n# Resubmits the shards that `simrun batch merge` lists as missing.\nset -euo pipefail\n'{s}' batch merge --manifest '{m}' --out '{o}' --shards {shards} >/dev/null || true\nlist=$(cat '{o}/missing_shards.txt')\nif [ -z \"$list\" ]; then echo 'grasplab: no shard is missing'; exit 0; fi\nexec sbatch --parsable --array=\"$list\" '{o}/slurm/array.sbatch'\n",
        s = simrun.display(),
        m = manifest.display(),
        o = out.display()
    )
}
