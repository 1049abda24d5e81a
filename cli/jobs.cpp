#include "cli/jobs.hpp"

#include <chrono>
#include <fcntl.h>
#include <map>
#include <spawn.h>
#include <stdexcept>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

extern char** environ;

namespace granshock::cli {

std::string self_executable() {
    char buf[4096];
    const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
    if (n <= 0) throw std::runtime_error("cannot find the granshock executable (/proc/self/exe)");
    return std::string(buf, static_cast<std::size_t>(n));
}

void run_jobs(std::vector<Job>& jobs, int parallel, const std::function<void(const Job&)>& on_done) {
    using clock = std::chrono::steady_clock;
    const std::string exe = self_executable();
    std::map<pid_t, std::pair<std::size_t, clock::time_point>> running;
    std::size_t next = 0;
    auto start = [&](std::size_t i) {
        Job& j = jobs[i];
        std::vector<std::string> argv_s{exe};
        argv_s.insert(argv_s.end(), j.args.begin(), j.args.end());
        std::vector<char*> argv;
        for (auto& a : argv_s) argv.push_back(a.data());
        argv.push_back(nullptr);
        posix_spawn_file_actions_t fa;
        posix_spawn_file_actions_init(&fa);
        posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, j.log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
        posix_spawn_file_actions_addopen(&fa, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
        pid_t pid = 0;
        const int rc = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
        posix_spawn_file_actions_destroy(&fa);
        if (rc != 0) throw std::runtime_error(fmt::format("cannot start {}: error {}", j.label, rc));
        running[pid] = {i, clock::now()};
    };
    while (next < jobs.size() || !running.empty()) {
        while (next < jobs.size() && static_cast<int>(running.size()) < std::max(1, parallel)) start(next++);
        int status = 0;
        const pid_t pid = ::waitpid(-1, &status, 0);
        if (pid < 0) throw std::runtime_error("waiting for a child job failed");
        auto it = running.find(pid);
        if (it == running.end()) continue;
        Job& j = jobs[it->second.first];
        j.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
        j.wall_seconds = std::chrono::duration<double>(clock::now() - it->second.second).count();
        running.erase(it);
        if (on_done) on_done(j);
    }
}

} // namespace granshock::cli
