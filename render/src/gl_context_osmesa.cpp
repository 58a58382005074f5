// OSMesa context creation: core 3.3 via OSMesaCreateContextAttribs, compat as a fallback. GL
// entry points come from OSMesaGetProcAddress (see gl.hpp). libOSMesa is opened when the first
// context is made, not linked: it links libLLVM (43 MB), which a process that never draws with
// OSMesa (a run without media, the EGL backend) then does not load and relocate at start.
#include "sph/render/gl_context.hpp"

#include "gl.hpp"
#include <GL/osmesa.h>

#include <dlfcn.h>
#include <string>
#include <type_traits>
#include <vector>

#include "sph/error.hpp"

namespace sph::render {
namespace {

/// The OSMesa calls this backend makes, from libOSMesa opened at run time (once; never closed:
/// the GL entry points it hands out must stay valid).
struct OsmesaApi {
    decltype(&::OSMesaCreateContextAttribs) createContextAttribs = nullptr;
    decltype(&::OSMesaCreateContextExt) createContextExt = nullptr;
    decltype(&::OSMesaMakeCurrent) makeCurrent = nullptr;
    decltype(&::OSMesaGetCurrentContext) getCurrentContext = nullptr;
    decltype(&::OSMesaDestroyContext) destroyContext = nullptr;
    decltype(&::OSMesaGetProcAddress) getProcAddress = nullptr;
};

const OsmesaApi& osmesa() {
    static const OsmesaApi api = [] {
        void* lib = nullptr;
        for (const char* name : {"libOSMesa.so.8", "libOSMesa.so"})
            if ((lib = dlopen(name, RTLD_NOW | RTLD_LOCAL)))
                break;
        if (!lib)
            throw Error(std::string("cannot load libOSMesa (") + dlerror() +
                        "); install libosmesa6, or set render.backend = \"egl\"");
        OsmesaApi a;
        auto load = [&](auto& fn, const char* name) {
            fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(dlsym(lib, name));
            if (!fn)
                throw Error(std::string("libOSMesa has no ") + name +
                            "; install a Mesa libosmesa6 (version 12 or later)");
        };
        load(a.createContextAttribs, "OSMesaCreateContextAttribs");
        load(a.createContextExt, "OSMesaCreateContextExt");
        load(a.makeCurrent, "OSMesaMakeCurrent");
        load(a.getCurrentContext, "OSMesaGetCurrentContext");
        load(a.destroyContext, "OSMesaDestroyContext");
        load(a.getProcAddress, "OSMesaGetProcAddress");
        return a;
    }();
    return api;
}

} // namespace

struct OsmesaContext::Impl {
    OSMesaContext ctx = nullptr;
    std::vector<unsigned char> buffer; // 16x16 RGBA dummy: drawing goes to FBOs
    static constexpr int kSize = 16;

    ~Impl() {
        if (ctx) {
            if (osmesa().getCurrentContext() == ctx) {
                osmesa().makeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
            }
            osmesa().destroyContext(ctx);
        }
    }
};

namespace {

OSMesaContext createWithProfile(int profile, int major, int minor) {
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,
                           0,
                           OSMESA_STENCIL_BITS,
                           0,
                           OSMESA_ACCUM_BITS,
                           0,
                           OSMESA_PROFILE,
                           profile,
                           OSMESA_CONTEXT_MAJOR_VERSION,
                           major,
                           OSMESA_CONTEXT_MINOR_VERSION,
                           minor,
                           0};
    return osmesa().createContextAttribs(attribs, nullptr);
}

} // namespace

OsmesaContext::OsmesaContext() : GlContext("osmesa"), impl_(std::make_unique<Impl>()) {
    impl_->ctx = createWithProfile(OSMESA_CORE_PROFILE, 3, 3);
    const bool core = impl_->ctx != nullptr;
    if (!impl_->ctx) {
        impl_->ctx = createWithProfile(OSMESA_COMPAT_PROFILE, 3, 0);
    }
    if (!impl_->ctx) {
        impl_->ctx = osmesa().createContextExt(OSMESA_RGBA, 0, 0, 0, nullptr);
    }
    if (!impl_->ctx) {
        throw Error("OSMesa refused to create an OpenGL context (core 3.3 and compatibility "
                    "both failed); check that libosmesa6 (Mesa with the llvmpipe driver) is "
                    "installed and that GALLIUM_DRIVER, if set, names llvmpipe or softpipe");
    }
    impl_->buffer.assign(Impl::kSize * Impl::kSize * 4, 0);
    initialise(reinterpret_cast<ProcLoader>(osmesa().getProcAddress), "OSMesa", core);
}

OsmesaContext::~OsmesaContext() {
    releaseIfCurrent();
}

void OsmesaContext::bind() {
    if (!osmesa().makeCurrent(impl_->ctx, impl_->buffer.data(), GL_UNSIGNED_BYTE, Impl::kSize,
                              Impl::kSize)) {
        throw Error("OSMesaMakeCurrent failed: cannot bind the off-screen OpenGL context");
    }
}

void OsmesaContext::unbind() noexcept {
    osmesa().makeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
}

} // namespace sph::render
