#pragma once
// Headless OpenGL contexts. The renderer only needs "a current GL 3.3 context"; where it comes
// from is hidden behind GlContext so an EGL (surfaceless) backend can replace OSMesa, which
// Mesa removed in 25.1.
#include <memory>
#include <string>

namespace sph::render {

class GlContext {
public:
    virtual ~GlContext() = default;
    /// Makes the context current on the calling thread. Throws sph::Error on failure.
    virtual void makeCurrent() = 0;
    /// True for a core profile context (false: compatibility fallback).
    virtual bool isCoreProfile() const = 0;
    /// "OSMesa core 4.5 (Mesa 22.3.6) on llvmpipe (LLVM 15.0.6, 256 bits)" or similar.
    virtual std::string description() const = 0;
};

/// OSMesa (Mesa's off-screen, software llvmpipe) context. Requests a core profile 3.3 context
/// with OSMesaCreateContextAttribs and falls back to a compatibility context only if that fails.
/// The context's own buffer is a small dummy: renderers draw into framebuffer objects.
///
/// llvmpipe reads LP_NUM_THREADS when the first context of the process is created.
class OsmesaContext : public GlContext {
public:
    OsmesaContext();
    ~OsmesaContext() override;
    OsmesaContext(const OsmesaContext&) = delete;
    OsmesaContext& operator=(const OsmesaContext&) = delete;

    void makeCurrent() override;
    bool isCoreProfile() const override { return core_; }
    std::string description() const override { return description_; }

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    bool core_ = false;
    std::string description_;
};

/// The default headless context for this build (currently OsmesaContext).
std::unique_ptr<GlContext> createHeadlessContext();

} // namespace sph::render
