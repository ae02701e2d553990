#include "reyes/compare/slurm.h"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace reyes {

std::string shell_quote(const std::string& w) {
  if (!w.empty() && w.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                        "0123456789_-./=:,+%@") == std::string::npos)
    return w;
  std::string o = "'";
  for (char c : w) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

std::string current_executable() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find the running executable (/proc/self/exe)");
  return p.string();
}

bool slurm_available(std::string* reason) {
  if (std::system("command -v sbatch > /dev/null 2>&1") != 0) {
    if (reason) *reason = "sbatch is not on PATH (Debian: apt-get install slurm-client)";
    return false;
  }
  if (const char* conf = std::getenv("SLURM_CONF"); conf && *conf) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(conf, ec)) {
      if (reason) *reason = std::string("SLURM_CONF names ") + conf + ", which is not a file";
      return false;
    }
  }
  return true;
}

std::string submit_slurm_job(const SlurmJob& job) {
  std::string cmd = "sbatch --parsable";
  if (!job.name.empty()) cmd += " --job-name=" + shell_quote(job.name);
  if (!job.array.empty()) cmd += " --array=" + shell_quote(job.array);
  if (!job.after.empty()) {
    std::string dep = job.after_any ? "afterany" : "afterok";
    for (const std::string& id : job.after) dep += ":" + id;
    cmd += " --dependency=" + dep + " --kill-on-invalid-dep=yes";
  }
  if (!job.output.empty()) cmd += " --output=" + shell_quote(job.output);
  if (!job.workdir.empty()) cmd += " --chdir=" + shell_quote(job.workdir);
  for (const std::string& e : job.extra) cmd += " " + shell_quote(e);
  if (job.wait) cmd += " --wait";
  cmd += " --wrap=" + shell_quote(job.command) + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) throw SlurmError("cannot run sbatch");
  std::string out;
  std::array<char, 512> buf{};
  while (fgets(buf.data(), int(buf.size()), pipe)) out += buf.data();
  const int status = pclose(pipe);
  const int rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  // --parsable prints "jobid[;cluster]" on its first line; anything else is sbatch's complaint.
  const std::string first = out.substr(0, out.find('\n'));
  const std::string id = first.substr(0, first.find(';'));
  const bool numeric = !id.empty() && id.find_first_not_of("0123456789") == std::string::npos;
  if (!numeric) throw SlurmError("sbatch refused the job: " + (out.empty() ? "no output" : out));
  if (rc != 0)
    throw SlurmJobExited(
        "job " + id + " (" + job.name + ") exited with status " + std::to_string(rc), id, rc);
  return id;
}

}  // namespace reyes
