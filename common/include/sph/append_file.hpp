#pragma once
// A file that grows by appended records while a run goes on (metrics rows, the snapshot index,
// the ParaView series). Each append costs only its own bytes and is flushed at once, and what is
// already written is never rewritten, so an interrupted run keeps every complete record. An
// optional trailer (closing XML tags) is kept at the end: each append overwrites only it.
#include "sph/error.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>

namespace sph {

class AppendFile {
public:
    /// Creates (or replaces) `path` holding `header` then `trailer`.
    AppendFile(std::filesystem::path path, std::string_view header, std::string trailer = {})
        : path_(std::move(path)), trailer_(std::move(trailer)) {
        f_ = std::fopen(path_.c_str(), "wb");
        if (!f_)
            throw IoError("cannot write " + path_.string() + ": " + std::strerror(errno) +
                          " (check that the output directory exists and is writable)");
        write(header);
        write(trailer_);
        flush();
    }
    AppendFile(const AppendFile&) = delete;
    AppendFile& operator=(const AppendFile&) = delete;
    ~AppendFile() {
        if (f_)
            std::fclose(f_);
    }

    /// Appends `record` before the trailer and flushes.
    void append(std::string_view record) {
        if (!trailer_.empty() && std::fseek(f_, -static_cast<long>(trailer_.size()), SEEK_END) != 0)
            throw IoError("cannot append to " + path_.string() + ": seek failed");
        write(record);
        write(trailer_);
        flush();
    }

private:
    void write(std::string_view s) {
        if (!s.empty() && std::fwrite(s.data(), 1, s.size(), f_) != s.size())
            throw IoError("cannot write " + path_.string() + ": disk full or I/O error");
    }
    void flush() {
        if (std::fflush(f_) != 0)
            throw IoError("cannot write " + path_.string() + ": disk full or I/O error");
    }

    std::filesystem::path path_;
    std::string trailer_;
    std::FILE* f_ = nullptr;
};

} // namespace sph
