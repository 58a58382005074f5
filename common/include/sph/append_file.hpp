#pragma once
// A file that grows by appended records while a run goes on (metrics rows, the snapshot index,
// the ParaView series). Each append costs only its own bytes and goes to the file at once, and
// what is already written is never rewritten, so an interrupted run keeps every complete record.
// A record is written whole or not at all: when the disk fills mid-record the file is cut back
// to where the record began. An optional trailer (closing XML tags) is kept at the end: each
// append overwrites only it.
#include "sph/error.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <string>
#include <string_view>
#include <sys/stat.h>
#include <unistd.h>

namespace sph {

/// A failed write's errno in the words a user acts on: a full disk or quota as "disk full"
/// (with the system's own words), anything else as the system says it.
inline std::string writeFailure(int err) {
    if (err == ENOSPC || err == EDQUOT)
        return std::string("disk full (") + std::strerror(err) + ")";
    return std::strerror(err);
}

class AppendFile {
public:
    /// Creates (or replaces) `path` holding `header` then `trailer`.
    AppendFile(std::filesystem::path path, std::string_view header, std::string trailer = {})
        : path_(std::move(path)), trailer_(std::move(trailer)) {
        fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
        if (fd_ < 0)
            throw IoError("cannot write " + path_.string() + ": " + std::strerror(errno) +
                          " (check that the output directory exists and is writable)");
        end_ = 0;
        append(header);
    }
    AppendFile(const AppendFile&) = delete;
    AppendFile& operator=(const AppendFile&) = delete;
    ~AppendFile() {
        if (fd_ >= 0)
            ::close(fd_);
    }

    /// Appends `record` before the trailer. Throws IoError (the file then ends where it did
    /// before the call) when it cannot be written.
    void append(std::string_view record) {
        std::string bytes(record);
        bytes += trailer_;
        const off_t before = end_;
        std::size_t done = 0;
        while (done < bytes.size()) {
            const ssize_t n =
                ::pwrite(fd_, bytes.data() + done, bytes.size() - done, before + off_t(done));
            if (n < 0 && errno == EINTR)
                continue;
            if (n <= 0) {
                const int err = errno;
                // Back to the last whole record (and its trailer).
                if (::ftruncate(fd_, before + off_t(trailer_.size())) == 0 && !trailer_.empty())
                    (void)::pwrite(fd_, trailer_.data(), trailer_.size(), before);
                throw IoError("cannot write " + path_.string() + ": " +
                              (n < 0 ? writeFailure(err) : std::string("disk full")) +
                              " (the file keeps its records up to this one)");
            }
            done += std::size_t(n);
        }
        end_ = before + off_t(record.size());
    }

private:
    std::filesystem::path path_;
    std::string trailer_;
    int fd_ = -1;
    off_t end_ = 0; ///< where the next record goes (the trailer starts there)
};

} // namespace sph
