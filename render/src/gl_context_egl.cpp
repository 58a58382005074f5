// EGL context without a window system: desktop OpenGL, core profile 3.3, no surface.
//
// Displays are tried in this order:
//  1. EGL_EXT_platform_device: each device of eglQueryDevicesEXT, hardware devices (a GPU of
//     NVIDIA's or Mesa's drivers) before software ones (EGL_MESA_device_software: llvmpipe);
//  2. EGL_MESA_platform_surfaceless on the default display (Mesa picks a render node or, without
//     one, llvmpipe).
// The device platform comes first because it is the one NVIDIA's headless driver offers and
// because it names the device; with Mesa alone both end on the same llvmpipe (measured on
// Debian 12: one device, EGL_MESA_device_software, drawing the same bytes as surfaceless).
//
// Extension functions (eglQueryDevicesEXT, ...) and every GL function come from
// eglGetProcAddress; with glvnd the GL ones dispatch to whichever vendor owns the context.
#include "sph/render/gl_context.hpp"

#include "gl.hpp"
#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <vector>

#include "sph/error.hpp"

namespace sph::render {

namespace {

std::string eglErrorName(EGLint e) {
    static constexpr struct {
        EGLint code;
        const char* name;
    } kNames[] = {
        {EGL_SUCCESS, "EGL_SUCCESS"},
        {EGL_NOT_INITIALIZED, "EGL_NOT_INITIALIZED"},
        {EGL_BAD_ACCESS, "EGL_BAD_ACCESS"},
        {EGL_BAD_ALLOC, "EGL_BAD_ALLOC"},
        {EGL_BAD_ATTRIBUTE, "EGL_BAD_ATTRIBUTE"},
        {EGL_BAD_CONFIG, "EGL_BAD_CONFIG"},
        {EGL_BAD_CONTEXT, "EGL_BAD_CONTEXT"},
        {EGL_BAD_CURRENT_SURFACE, "EGL_BAD_CURRENT_SURFACE"},
        {EGL_BAD_DISPLAY, "EGL_BAD_DISPLAY"},
        {EGL_BAD_MATCH, "EGL_BAD_MATCH"},
        {EGL_BAD_NATIVE_PIXMAP, "EGL_BAD_NATIVE_PIXMAP"},
        {EGL_BAD_NATIVE_WINDOW, "EGL_BAD_NATIVE_WINDOW"},
        {EGL_BAD_PARAMETER, "EGL_BAD_PARAMETER"},
        {EGL_BAD_SURFACE, "EGL_BAD_SURFACE"},
        {EGL_CONTEXT_LOST, "EGL_CONTEXT_LOST"},
    };
    for (const auto& n : kNames) {
        if (n.code == e) {
            return n.name;
        }
    }
    char buf[32];
    std::snprintf(buf, sizeof buf, "EGL error 0x%04x", static_cast<unsigned>(e));
    return buf;
}

std::string lastError() {
    return eglErrorName(eglGetError());
}

bool hasExtension(const char* list, const char* name) {
    if (!list) {
        return false;
    }
    const std::size_t n = std::strlen(name);
    for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n) {
        const bool starts = p == list || p[-1] == ' ';
        const bool ends = p[n] == '\0' || p[n] == ' ';
        if (starts && ends) {
            return true;
        }
    }
    return false;
}

template <class F> F proc(const char* name) {
    return reinterpret_cast<F>(eglGetProcAddress(name));
}

struct Candidate {
    EGLDisplay display = EGL_NO_DISPLAY;
    std::string name; ///< "device /dev/dri/renderD128", "device (software)", "surfaceless"
};

} // namespace

struct EglContext::Impl {
    EGLDisplay dpy = EGL_NO_DISPLAY;
    EGLContext ctx = EGL_NO_CONTEXT;
    EGLSurface surface = EGL_NO_SURFACE; // a 16x16 pbuffer only without surfaceless contexts
    bool core = false;
    std::string name;

    ~Impl() { close(); }

    void close() {
        if (dpy == EGL_NO_DISPLAY) {
            return;
        }
        if (ctx != EGL_NO_CONTEXT) {
            if (eglGetCurrentContext() == ctx) {
                eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
            }
            eglDestroyContext(dpy, ctx);
        }
        if (surface != EGL_NO_SURFACE) {
            eglDestroySurface(dpy, surface);
        }
        // The display stays initialised for the life of the process (never eglTerminate): EGL
        // displays are per process, so terminating one would end every other EglContext on it,
        // and Mesa 22.3 leaks 112 bytes in its driver at eglTerminate (LeakSanitizer, after a
        // frame was drawn). A later EglContext on the same device reuses it.
        dpy = EGL_NO_DISPLAY;
        ctx = EGL_NO_CONTEXT;
        surface = EGL_NO_SURFACE;
    }

    /// Initialises `c` and makes a context on it; on failure returns why (and holds nothing).
    std::string open(const Candidate& c) {
        EGLint major = 0, minor = 0;
        if (!eglInitialize(c.display, &major, &minor)) {
            return "eglInitialize failed (" + lastError() + ")";
        }
        dpy = c.display;
        name = c.name;
        const std::string why = makeContext(major * 10 + minor);
        if (!why.empty()) {
            close();
        }
        return why;
    }

    std::string makeContext(int version) {
        const char* ext = eglQueryString(dpy, EGL_EXTENSIONS);
        const char* apis = eglQueryString(dpy, EGL_CLIENT_APIS);
        if (!hasExtension(apis, "OpenGL")) {
            return std::string("the display offers no desktop OpenGL (client APIs: ") +
                   (apis ? apis : "none") + ")";
        }
        if (!eglBindAPI(EGL_OPENGL_API)) {
            return "eglBindAPI(EGL_OPENGL_API) failed (" + lastError() + ")";
        }
        const bool surfaceless = hasExtension(ext, "EGL_KHR_surfaceless_context");
        const bool no_config = hasExtension(ext, "EGL_KHR_no_config_context") ||
                               hasExtension(ext, "EGL_MESA_configless_context");
        EGLConfig config = EGL_NO_CONFIG_KHR;
        if (!surfaceless || !no_config) {
            const EGLint want[] = {EGL_SURFACE_TYPE,
                                   EGL_PBUFFER_BIT,
                                   EGL_RENDERABLE_TYPE,
                                   EGL_OPENGL_BIT,
                                   EGL_RED_SIZE,
                                   8,
                                   EGL_GREEN_SIZE,
                                   8,
                                   EGL_BLUE_SIZE,
                                   8,
                                   EGL_NONE};
            EGLint n = 0;
            if (!eglChooseConfig(dpy, want, &config, 1, &n) || n < 1) {
                return "no EGL config renders desktop OpenGL into a pbuffer";
            }
        }
        // Core 3.3 through EGL 1.5 or EGL_KHR_create_context (same attribute values), else
        // whatever context the display gives (checked for 3.3 afterwards).
        const bool attribs = version >= 15 || hasExtension(ext, "EGL_KHR_create_context");
        if (attribs) {
            const EGLint core_attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                           3,
                                           EGL_CONTEXT_MINOR_VERSION,
                                           3,
                                           EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                           EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                           EGL_NONE};
            ctx = eglCreateContext(dpy, config, EGL_NO_CONTEXT, core_attribs);
            core = ctx != EGL_NO_CONTEXT;
        }
        if (ctx == EGL_NO_CONTEXT) {
            ctx = eglCreateContext(dpy, config, EGL_NO_CONTEXT, nullptr);
        }
        if (ctx == EGL_NO_CONTEXT) {
            return "eglCreateContext refused OpenGL (core 3.3 and default) (" + lastError() + ")";
        }
        if (!surfaceless) {
            const EGLint size[] = {EGL_WIDTH, 16, EGL_HEIGHT, 16, EGL_NONE};
            surface = eglCreatePbufferSurface(dpy, config, size);
            if (surface == EGL_NO_SURFACE) {
                return "no EGL_KHR_surfaceless_context and eglCreatePbufferSurface failed (" +
                       lastError() + ")";
            }
        }
        if (!eglMakeCurrent(dpy, surface, surface, ctx)) {
            return "eglMakeCurrent failed (" + lastError() + ")";
        }
        return {};
    }
};

namespace {

void note(std::string& list, const std::string& what) {
    list += (list.empty() ? "" : "; ") + what;
}

/// The displays to try, in order, and what was wrong with the platforms left out.
std::vector<Candidate> candidates(EglPlatform platform, std::string& skipped) {
    std::vector<Candidate> out;
    const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!client || !*client) {
        // glvnd's libEGL without a vendor library answers with an empty list.
        skipped = "libEGL found no EGL driver (no client extensions)";
        return out;
    }
    auto getPlatformDisplay = proc<PFNEGLGETPLATFORMDISPLAYEXTPROC>("eglGetPlatformDisplayEXT");
    if (!hasExtension(client, "EGL_EXT_platform_base") || !getPlatformDisplay) {
        skipped = "libEGL has no EGL_EXT_platform_base";
        return out;
    }
    auto queryDevices = proc<PFNEGLQUERYDEVICESEXTPROC>("eglQueryDevicesEXT");
    auto queryDeviceString = proc<PFNEGLQUERYDEVICESTRINGEXTPROC>("eglQueryDeviceStringEXT");
    if (platform == EglPlatform::Surfaceless) {
        note(skipped, "device platform not asked for");
    } else if (hasExtension(client, "EGL_EXT_platform_device") && queryDevices &&
               queryDeviceString) {
        EGLint n = 0;
        std::vector<EGLDeviceEXT> devices;
        if (queryDevices(0, nullptr, &n) && n > 0) {
            devices.resize(static_cast<std::size_t>(n));
            if (!queryDevices(n, devices.data(), &n)) {
                n = 0;
            }
            devices.resize(static_cast<std::size_t>(std::max(n, 0)));
        }
        std::vector<Candidate> hardware, software;
        for (EGLDeviceEXT d : devices) {
            const char* dext = queryDeviceString(d, EGL_EXTENSIONS);
            const bool soft = hasExtension(dext, "EGL_MESA_device_software");
            const char* node = nullptr;
            if (hasExtension(dext, "EGL_EXT_device_drm_render_node")) {
                node = queryDeviceString(d, EGL_DRM_RENDER_NODE_FILE_EXT);
            }
            if (!node && hasExtension(dext, "EGL_EXT_device_drm")) {
                node = queryDeviceString(d, EGL_DRM_DEVICE_FILE_EXT);
            }
            Candidate c;
            c.display = getPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, d, nullptr);
            c.name = soft ? "device (software)" : node ? "device " + std::string(node) : "device";
            if (c.display != EGL_NO_DISPLAY) {
                (soft ? software : hardware).push_back(c);
            }
        }
        if (hardware.empty() && software.empty()) {
            note(skipped, "device platform: no EGL device");
        }
        out.insert(out.end(), hardware.begin(), hardware.end());
        out.insert(out.end(), software.begin(), software.end());
    } else {
        note(skipped, "no EGL_EXT_platform_device");
    }
    if (platform == EglPlatform::Device) {
        note(skipped, "surfaceless platform not asked for");
    } else if (hasExtension(client, "EGL_MESA_platform_surfaceless")) {
        Candidate c;
        c.display = getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
        c.name = "surfaceless";
        if (c.display != EGL_NO_DISPLAY) {
            out.push_back(c);
        } else {
            note(skipped, "surfaceless platform: no display (" + lastError() + ")");
        }
    } else {
        note(skipped, "no EGL_MESA_platform_surfaceless");
    }
    return out;
}

} // namespace

EglContext::EglContext(EglPlatform platform) : GlContext("egl"), impl_(std::make_unique<Impl>()) {
    releaseCurrent(); // each candidate is made current once to see that it works
    std::string skipped;
    std::string failures;
    for (const Candidate& c : candidates(platform, skipped)) {
        const std::string why = impl_->open(c);
        if (why.empty()) {
            break;
        }
        note(failures, c.name + ": " + why);
    }
    if (impl_->ctx == EGL_NO_CONTEXT) {
        std::string what = failures;
        if (!skipped.empty()) {
            note(what, skipped);
        }
        throw Error("EGL could not make a headless OpenGL 3.3 context (" + what +
                    "); install Mesa's EGL and drivers (Debian: libegl1 libegl-mesa0 "
                    "libgl1-mesa-dri) or the GPU vendor's EGL driver, and check that "
                    "__EGL_VENDOR_LIBRARY_FILENAMES, if set, names their vendor file");
    }
    initialise(&eglGetProcAddress, "EGL " + impl_->name, impl_->core);
}

EglContext::~EglContext() {
    releaseIfCurrent();
}

void EglContext::bind() {
    if (!eglBindAPI(EGL_OPENGL_API) ||
        !eglMakeCurrent(impl_->dpy, impl_->surface, impl_->surface, impl_->ctx)) {
        throw Error("eglMakeCurrent failed (" + lastError() +
                    "): cannot bind the headless OpenGL context");
    }
}

void EglContext::unbind() noexcept {
    eglMakeCurrent(impl_->dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
}

} // namespace sph::render
