// OSMesa context creation: core 3.3 via OSMesaCreateContextAttribs, compat as a fallback.
#include "sph/render/gl_context.hpp"

#include "gl.hpp"
#include <GL/osmesa.h>

#include <cstdio>
#include <vector>

#include "sph/error.hpp"

namespace sph::render {

struct OsmesaContext::Impl {
    OSMesaContext ctx = nullptr;
    std::vector<unsigned char> buffer; // 16x16 RGBA dummy: drawing goes to FBOs
    static constexpr int kSize = 16;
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

std::string glString(GLenum e) {
    const auto* s = reinterpret_cast<const char*>(glGetString(e));
    return s ? s : "?";
}

} // namespace

OsmesaContext::OsmesaContext() : impl_(std::make_unique<Impl>()) {
    impl_->ctx = createWithProfile(OSMESA_CORE_PROFILE, 3, 3);
    core_ = impl_->ctx != nullptr;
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
    makeCurrent();
    GLint major = 0, minor = 0;
    glGetIntegerv(GL_MAJOR_VERSION, &major);
    glGetIntegerv(GL_MINOR_VERSION, &minor);
    if (major * 10 + minor < 33) {
        const std::string version = glString(GL_VERSION);
        OSMesaDestroyContext(impl_->ctx);
        impl_->ctx = nullptr;
        throw Error("OSMesa gave an OpenGL " + version +
                    " context but the renderer needs OpenGL 3.3 (GLSL 330); use Mesa's "
                    "llvmpipe driver (unset GALLIUM_DRIVER / LIBGL_ALWAYS_SOFTWARE overrides)");
    }
    description_ = std::string("OSMesa ") + (core_ ? "core " : "compat ") + glString(GL_VERSION) +
                   " on " + glString(GL_RENDERER);
}

OsmesaContext::~OsmesaContext() {
    if (impl_ && impl_->ctx) {
        if (OSMesaGetCurrentContext() == impl_->ctx) {
            OSMesaMakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
        }
        OSMesaDestroyContext(impl_->ctx);
    }
}

void OsmesaContext::makeCurrent() {
    if (OSMesaGetCurrentContext() == impl_->ctx) {
        return;
    }
    if (!OSMesaMakeCurrent(impl_->ctx, impl_->buffer.data(), GL_UNSIGNED_BYTE, Impl::kSize,
                           Impl::kSize)) {
        throw Error("OSMesaMakeCurrent failed: cannot bind the off-screen OpenGL context");
    }
}

std::unique_ptr<GlContext> createHeadlessContext() {
    return std::make_unique<OsmesaContext>();
}

} // namespace sph::render
