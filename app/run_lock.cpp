#include "run_lock.hpp"

#include "sph/error.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <fcntl.h>
#include <fmt/format.h>
#include <string_view>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <system_error>
#include <thread>
#include <unistd.h>
#include <vector>

namespace sph::app {
namespace {

/// The pid the holder wrote into the lock file ("" when it has not written it yet).
std::string holderOf(int fd) {
    char buf[32] = {};
    const ssize_t n = pread(fd, buf, sizeof buf - 1, 0);
    std::string s(buf, n > 0 ? std::size_t(n) : 0);
    while (!s.empty() && (s.back() == '\n' || s.back() == ' '))
        s.pop_back();
    return s.size() <= 10 && s.find_first_not_of("0123456789") == std::string::npos ? s
                                                                                    : std::string();
}

/// The pids holding an flock on the file open as `fd`, from /proc/locks (a shared holder writes
/// no pid into the file: several may hold it at once). Empty when /proc/locks cannot be read.
std::vector<std::string> flockHolders(int fd) {
    std::vector<std::string> pids;
    struct stat st {};
    std::FILE* f = std::fopen("/proc/locks", "re");
    if (::fstat(fd, &st) != 0 || !f) {
        if (f)
            std::fclose(f);
        return pids;
    }
    const std::string file_id = fmt::format("{:02x}:{:02x}:{}", major(st.st_dev), minor(st.st_dev),
                                            std::uint64_t(st.st_ino));
    char line[256];
    while (std::fgets(line, sizeof line, f)) {
        // "1: FLOCK  ADVISORY  READ 17587 fe:00:10952959 0 EOF"
        char kind[16] = {}, pid[16] = {}, id[64] = {};
        if (std::sscanf(line, "%*s %15s %*s %*s %15s %63s", kind, pid, id) == 3 &&
            std::string_view(kind) == "FLOCK" && file_id == id &&
            std::string_view(pid).find_first_not_of("0123456789") == std::string_view::npos &&
            std::find(pids.begin(), pids.end(), pid) == pids.end())
            pids.emplace_back(pid);
    }
    std::fclose(f);
    return pids;
}

} // namespace

DirectoryLock::DirectoryLock(const std::filesystem::path& dir, const std::string& what, bool shared)
    : file_(dir / kFileName), shared_(shared) {
    // The holder may remove the file as it releases the lock: a lock taken on a file that is no
    // longer the one at the path guards nothing, so it is taken again on the new file.
    for (int attempt = 0; attempt < 100; ++attempt) {
        fd_ = ::open(file_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
        if (fd_ < 0 && shared && (errno == EACCES || errno == EROFS || errno == EPERM))
            return; // a run directory this user may only read: read it without a lock
        if (fd_ < 0)
            throw std::filesystem::filesystem_error(
                "cannot create the lock file", file_,
                std::error_code(errno, std::generic_category()));
        if (::flock(fd_, (shared ? LOCK_SH : LOCK_EX) | LOCK_NB) != 0) {
            const int err = errno;
            std::string pid;
            for (int k = 0; k < 20 && (pid = holderOf(fd_)).empty(); ++k) // it writes it next
                std::this_thread::sleep_for(std::chrono::milliseconds(5));
            if (!pid.empty() && ::kill(pid_t(std::stol(pid)), 0) != 0 && errno == ESRCH)
                pid.clear();   // written by a holder that was killed; a reader holds it now
            if (pid.empty()) { // readers (shared holders): the kernel's record names them
                const std::vector<std::string> readers = flockHolders(fd_);
                for (std::size_t k = 0; k < readers.size(); ++k)
                    pid += (k ? " " : "") + readers[k];
            }
            ::close(fd_);
            fd_ = -1;
            if (err != EWOULDBLOCK)
                throw std::filesystem::filesystem_error(
                    "cannot lock", file_, std::error_code(err, std::generic_category()));
            const bool several = pid.find(' ') != std::string::npos;
            throw InputError(fmt::format(
                "{} is in use by {} ({}): one process at a time may {} there; wait for {} to "
                "end{}, or give another directory",
                dir.string(), several ? "other sphmovie processes" : "another sphmovie process",
                pid.empty() ? "its pid is not known yet" : (several ? "pids " : "pid ") + pid, what,
                several ? "them" : "it",
                pid.empty() ? ""
                            : fmt::format(" (or stop {}: kill {})", several ? "them" : "it", pid)));
        }
        struct stat held {
        }, now{};
        if (::fstat(fd_, &held) == 0 && ::stat(file_.c_str(), &now) == 0 &&
            held.st_ino == now.st_ino && held.st_dev == now.st_dev) {
            if (!shared) {
                const std::string pid = std::to_string(::getpid()) + "\n";
                if (::ftruncate(fd_, 0) != 0 ||
                    ::pwrite(fd_, pid.data(), pid.size(), 0) != ssize_t(pid.size())) {
                    // The lock holds without the pid; a refused process then says it is unknown.
                }
            }
            return;
        }
        ::close(fd_);
        fd_ = -1;
    }
    throw IoError(fmt::format("cannot lock {}: it keeps being replaced", file_.string()));
}

DirectoryLock::~DirectoryLock() {
    if (fd_ < 0)
        return;
    // Removed while still held, so that no process locks the old file after this one (the
    // others take it again on a new one); a shared holder removes it when it is the last.
    if (!shared_ || ::flock(fd_, LOCK_EX | LOCK_NB) == 0) // a reader removes it when alone
        ::unlink(file_.c_str());
    ::close(fd_);
}

} // namespace sph::app
