#include "av_api.hpp"

#include "sph/media/video.hpp"

#include <dlfcn.h>
#include <string>

#include "sph/error.hpp"

namespace sph::media::detail {
namespace {

/// The major versions the headers were compiled against: the libraries' sonames.
std::string soname(const char* lib, int major) {
    return std::string("lib") + lib + ".so." + std::to_string(major);
}

AvApi load() {
    // In dependency order; each stays loaded for the process's life. RTLD_LAZY: a function's
    // address is bound when it is first called, as for a library linked at build time.
    const std::string names[3] = {soname("avutil", LIBAVUTIL_VERSION_MAJOR),
                                  soname("avcodec", LIBAVCODEC_VERSION_MAJOR),
                                  soname("avformat", LIBAVFORMAT_VERSION_MAJOR)};
    void* libs[3] = {};
    for (int k = 0; k < 3; ++k) {
        libs[k] = dlopen(names[k].c_str(), RTLD_LAZY | RTLD_LOCAL);
        if (!libs[k]) {
            const char* why = dlerror();
            throw IoError("cannot load FFmpeg's " + names[k] +
                          " for the movie or GIF: " + (why ? why : "unknown error") +
                          "; install it (Debian: libavcodec-dev libavformat-dev, which the "
                          "setup installs), rebuild sphmovie if FFmpeg was upgraded since it was "
                          "built, or set output.movie = false and output.gif = false");
        }
    }
    AvApi api;
    const auto find = [&](const char* name) -> void* {
        for (void* lib : libs)
            if (void* f = dlsym(lib, name))
                return f;
        throw IoError(std::string("FFmpeg's libraries (") + names[0] + ", " + names[1] + ", " +
                      names[2] + ") have no function " + name +
                      ": they are not the FFmpeg sphmovie was built against; rebuild it");
    };
#define SPH_AV_LOAD(name) api.name = reinterpret_cast<decltype(api.name)>(find(#name));
    SPH_AV_FUNCTIONS(SPH_AV_LOAD)
#undef SPH_AV_LOAD
    return api;
}

} // namespace

const AvApi& av() {
    static const AvApi api = load(); // thread-safe initialisation; a failure is retried
    return api;
}

} // namespace sph::media::detail

namespace sph::media {
void loadCodecs() {
    detail::av();
}
} // namespace sph::media
