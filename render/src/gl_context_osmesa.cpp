// OSMesa context creation: core 3.3 via OSMesaCreateContextAttribs, compat as a fallback. GL
// entry points come from OSMesaGetProcAddress (see gl.hpp).
#include "sph/render/gl_context.hpp"

#include "gl.hpp"
#include <GL/osmesa.h>

#include <vector>

#include "sph/error.hpp"

namespace sph::render {

struct OsmesaContext::Impl {
    OSMesaContext ctx = nullptr;
    std::vector<unsigned char> buffer; // 16x16 RGBA dummy: drawing goes to FBOs
    static constexpr int kSize = 16;

    ~Impl() {
        if (ctx) {
            if (OSMesaGetCurrentContext() == ctx) {
                OSMesaMakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
            }
            OSMesaDestroyContext(ctx);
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
    return OSMesaCreateContextAttribs(attribs, nullptr);
}

} // namespace

OsmesaContext::OsmesaContext() : GlContext("osmesa"), impl_(std::make_unique<Impl>()) {
    impl_->ctx = createWithProfile(OSMESA_CORE_PROFILE, 3, 3);
    const bool core = impl_->ctx != nullptr;
    if (!impl_->ctx) {
        impl_->ctx = createWithProfile(OSMESA_COMPAT_PROFILE, 3, 0);
    }
    if (!impl_->ctx) {
        impl_->ctx = OSMesaCreateContextExt(OSMESA_RGBA, 0, 0, 0, nullptr);
    }
    if (!impl_->ctx) {
        throw Error("OSMesa refused to create an OpenGL context (core 3.3 and compatibility "
                    "both failed); check that libosmesa6 (Mesa with the llvmpipe driver) is "
                    "installed and that GALLIUM_DRIVER, if set, names llvmpipe or softpipe");
    }
    impl_->buffer.assign(Impl::kSize * Impl::kSize * 4, 0);
    initialise(&OSMesaGetProcAddress, "OSMesa", core);
}

OsmesaContext::~OsmesaContext() {
    releaseIfCurrent();
}

void OsmesaContext::bind() {
    if (!OSMesaMakeCurrent(impl_->ctx, impl_->buffer.data(), GL_UNSIGNED_BYTE, Impl::kSize,
                           Impl::kSize)) {
        throw Error("OSMesaMakeCurrent failed: cannot bind the off-screen OpenGL context");
    }
}

void OsmesaContext::unbind() noexcept {
    OSMesaMakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
}

} // namespace sph::render
