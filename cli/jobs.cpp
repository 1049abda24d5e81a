#include "cli/jobs.hpp"

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <map>
#include <sys/prctl.h>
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

std::string log_tail(const std::string& path, std::size_t lines) {
    std::ifstream in(path);
    std::vector<std::string> all;
    for (std::string l; std::getline(in, l);) all.push_back(l);
    std::string out;
    for (std::size_t i = all.size() > lines ? all.size() - lines : 0; i < all.size(); ++i) out += "    " + all[i] + "\n";
    return out;
}

namespace {

// Starts `exe argv...` with stdout and stderr to `log` and stdin from /dev/null. The child asks the kernel
// for SIGTERM when its parent dies, whatever kills the parent (SIGKILL included), so no engine run outlives
// the job that started it; it checks that the parent is still the one that forked it, which closes the race
// with a parent dying between fork and prctl. `mask` is the signal mask the child gets back.
pid_t spawn_child(const std::string& exe, std::vector<std::string> args, const std::string& log, const sigset_t& mask) {
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(exe.c_str()));
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        // Only async-signal-safe calls from here to exec.
        if (::prctl(PR_SET_PDEATHSIG, SIGTERM) != 0 || ::getppid() != parent) ::_exit(127);
        const int out = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
        const int in = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
        if (out < 0 || in < 0) ::_exit(127);
        if (::dup2(out, STDOUT_FILENO) < 0 || ::dup2(out, STDERR_FILENO) < 0 || ::dup2(in, STDIN_FILENO) < 0) ::_exit(127);
        ::sigprocmask(SIG_SETMASK, &mask, nullptr);
        ::execve(exe.c_str(), argv.data(), environ);
        ::_exit(127);
    }
    return pid;
}

} // namespace

void run_jobs(std::vector<Job>& jobs, int parallel, const std::function<void(const Job&)>& on_done) {
    using clock = std::chrono::steady_clock;
    const std::string exe = self_executable();
    std::map<pid_t, std::pair<std::size_t, clock::time_point>> running;
    std::size_t next = 0;

    // The loop waits for a child to end or for a signal to this process, whichever comes first, with the
    // signals blocked and taken by sigwaitinfo: no handler, no race between a check and a wait. A stop
    // signal stops the children, and then this process, by the same signal.
    sigset_t wait_set, old_mask;
    sigemptyset(&wait_set);
    for (int sig : {SIGCHLD, SIGINT, SIGTERM, SIGHUP}) sigaddset(&wait_set, sig);
    ::sigprocmask(SIG_BLOCK, &wait_set, &old_mask);
    auto restore = [&] { ::sigprocmask(SIG_SETMASK, &old_mask, nullptr); };
    auto stop_children = [&] {
        for (const auto& [pid, info] : running) ::kill(pid, SIGTERM);
        for (const auto& [pid, info] : running) {
            int st = 0;
            while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) {}
        }
        running.clear();
    };
    auto fail = [&](const std::string& what) {
        stop_children();
        restore();
        throw std::runtime_error(what);
    };
    while (next < jobs.size() || !running.empty()) {
        while (next < jobs.size() && static_cast<int>(running.size()) < std::max(1, parallel)) {
            Job& j = jobs[next];
            const pid_t pid = spawn_child(exe, j.args, j.log, old_mask);
            if (pid < 0) fail(fmt::format("cannot start {}: {}", j.label, std::strerror(errno)));
            running[pid] = {next++, clock::now()};
        }
        // Reap every child that has ended; wait for a signal only when none has.
        int status = 0;
        const pid_t pid = ::waitpid(-1, &status, WNOHANG);
        if (pid < 0 && errno != EINTR) fail(fmt::format("waiting for a child job failed: {}", std::strerror(errno)));
        if (pid <= 0) {
            siginfo_t info{};
            const int sig = ::sigwaitinfo(&wait_set, &info);
            if (sig == SIGINT || sig == SIGTERM || sig == SIGHUP) {
                stop_children();
                ::signal(sig, SIG_DFL);
                restore(); // the pending signal is delivered here and ends this process, as it asked
                ::raise(sig);
                throw std::runtime_error(fmt::format("stopped by signal {}", sig));
            }
            continue;
        }
        auto it = running.find(pid);
        if (it == running.end()) continue;
        Job& j = jobs[it->second.first];
        j.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
        j.wall_seconds = std::chrono::duration<double>(clock::now() - it->second.second).count();
        running.erase(it);
        try {
            if (on_done) on_done(j);
        } catch (...) {
            stop_children();
            restore();
            throw;
        }
    }
    restore();
}

} // namespace granshock::cli
