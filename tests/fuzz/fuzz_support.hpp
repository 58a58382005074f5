#pragma once
// What the libFuzzer targets of tests/fuzz share: a scratch directory of the process for the
// readers that take a path, and the check that a reader fails only with the exceptions it
// documents (anything else, like a crash or a sanitizer report, is a finding: the target aborts).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cxxabi.h>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <system_error>
#include <typeinfo>

namespace sph::fuzz {

/// Prints `what` and aborts: libFuzzer keeps the input as a crash.
[[noreturn]] inline void finding(const std::string& what) {
    std::fprintf(stderr, "fuzz finding: %s\n", what.c_str());
    std::fflush(stderr);
    std::abort();
}

/// A directory of this process's own under the temporary directory, removed at exit.
inline const std::filesystem::path& scratchDir() {
    static const std::filesystem::path dir = [] {
        std::string tmpl = (std::filesystem::temp_directory_path() / "sph_fuzz_XXXXXX").string();
        if (!mkdtemp(tmpl.data()))
            finding("cannot create a scratch directory under " + tmpl);
        return std::filesystem::path(tmpl);
    }();
    static const struct Remove {
        ~Remove() {
            std::error_code ec;
            std::filesystem::remove_all(dir, ec);
        }
    } remove;
    return dir;
}

/// Writes the bytes to `path` (replacing it).
inline void writeBytes(const std::filesystem::path& path, const std::uint8_t* data,
                       std::size_t size) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    if (!out.flush())
        finding("cannot write " + path.string());
}

/// The readable name of the dynamic type of `e`.
inline std::string typeName(const std::exception& e) {
    int status = 0;
    char* name = abi::__cxa_demangle(typeid(e).name(), nullptr, nullptr, &status);
    std::string out = status == 0 && name ? name : typeid(e).name();
    std::free(name);
    return out;
}

/// Runs `read()`. Returns true when it returns, false when it throws one of `Allowed` with a
/// message; any other exception (or one without a message) is a finding.
template <class... Allowed, class F> bool expectOnly(std::string_view what, F&& read) {
    try {
        read();
        return true;
    } catch (const std::exception& e) {
        if (!(dynamic_cast<const Allowed*>(&e) || ...))
            finding(std::string(what) + " threw " + typeName(e) + ": " + e.what());
        if (std::string_view(e.what()).empty())
            finding(std::string(what) + " threw an error without a message");
        return false;
    } catch (...) {
        finding(std::string(what) + " threw something that is not a std::exception");
    }
}

} // namespace sph::fuzz
