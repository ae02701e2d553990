// Submitting work to Slurm (Debian's slurm-wlm) with its own tools: sbatch job arrays with
// dependencies, so a sweep's points (or verify's scenes) run one job each on the farm and the
// report is assembled by a job that runs when they have all finished. Nothing here runs jobs
// itself: Slurm does.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace reyes {

// sbatch is missing, refused the job, or printed no job id. what() holds sbatch's message.
struct SlurmError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A job submitted with `wait` ended with a non-zero exit status (the job's own, e.g. a
// verdict), as opposed to Slurm refusing it.
struct SlurmJobExited : SlurmError {
  SlurmJobExited(const std::string& message, std::string id, int status)
      : SlurmError(message), job_id(std::move(id)), exit_status(status) {}
  std::string job_id;
  int exit_status;
};

struct SlurmJob {
  std::string name;                // --job-name
  std::string command;             // run by sh in the job (--wrap); $SLURM_ARRAY_TASK_ID is set
  std::string array;               // --array, e.g. "0-7" or "1,4,5"; empty: a single job
  std::vector<std::string> after;  // job ids this one waits for
  bool after_any = false;          // run after they end whatever their state (else: afterok)
  std::string output;              // --output pattern (%A job, %a array index)
  std::string workdir;             // --chdir
  std::vector<std::string> extra;  // more sbatch arguments (partition, time limit, ...)
  bool wait = false;               // --wait: return when the job has finished
};

// Whether sbatch is on PATH (and SLURM_CONF, when set, names a file); the reason when not.
bool slurm_available(std::string* reason);

// Submits with sbatch --parsable; returns the job id. With `wait`, returns when the job has
// ended and throws SlurmJobExited when the job exited non-zero.
std::string submit_slurm_job(const SlurmJob& job);

// A word quoted for sh (used for the commands jobs run).
std::string shell_quote(const std::string& word);

// The absolute path of the running executable (what a job runs).
std::string current_executable();

}  // namespace reyes
