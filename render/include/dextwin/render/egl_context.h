// EglContext: a headless OpenGL core-profile context through EGL, with no window, no display
// server and no surface: draw into framebuffer objects (offscreen_target.h).
//
// create() enumerates the EGL devices (EGL_EXT_device_base, or the older
// EGL_EXT_device_enumeration + EGL_EXT_device_query that NVIDIA exposes), logs each one, and tries
// them on the device platform (EGL_EXT_platform_device): the one ContextOptions::device selects
// first, then the others in order (hardware first), then Mesa's surfaceless platform
// (EGL_MESA_platform_surfaceless). On each it binds the OpenGL API and asks for a core profile of
// the highest version that works among the one requested and 4.6, 4.5, 4.3 below it, without a
// config (EGL_KHR_no_config_context; any OpenGL config on a display without it) and current
// without a surface (EGL_KHR_surfaceless_context, required).
// Every failure (the call, the EGL error by name) is logged; the Error of a create() that found
// nothing lists every attempt.
//
// Device selection (ContextOptions::device):
// - ""                 the first device that works: hardware devices in index order, then
//                      software ones (EGL_MESA_device_software: llvmpipe), then surfaceless;
// - "0", "1", ...      that index in eglQueryDevicesEXT's list;
// - "/dev/dri/..."     the device whose DRM device file or render node is that file, by path, by
//                      device number (symlinks such as /dev/dri/by-path/...), or by the hardware
//                      behind it (a render node selects the device that reports only its card);
// - "surfaceless"      Mesa's surfaceless platform;
// - any other text     a case-insensitive substring of the device's EGL name or vendor
//                      (EGL_EXT_device_query_name), its EGL extensions (e.g. "software" for
//                      EGL_MESA_device_software), or, when none of those match, of the GL_RENDERER
//                      or GL_VENDOR of a context made on each device in turn.
// An option that matches nothing, or whose device fails, falls back to the others in order with a
// warning naming the option (the context reports matched_option = false); with
// require_device = true it is an Error instead.
//
// Requirements checked on each candidate: OpenGL 4.3 or later, core profile, and direct state
// access (4.5, or GL_ARB_direct_state_access on 4.3/4.4), which gl_object.h's create() uses.
//
// Threading: one thread owns the context. It is current on the thread that called create() when
// create() returns. To hand it to another thread, call releaseCurrent() on the owner, then
// makeCurrent() on the new one; an EGL context is current on at most one thread. Destroy it on its
// owning thread after every GL object made with it (gl_object.h) is gone.
//
// Displays: EGL returns one display per device (and one surfaceless display) for the whole process,
// so several EglContexts can share one; the display is terminated when the last EglContext on it
// is destroyed (a count kept beside EGL's own per-process display list).
#pragma once

#include "dextwin/render/error.h"

#include <memory>
#include <string>
#include <string_view>

namespace spdlog {
class logger;
}

namespace dextwin::render {

struct ContextOptions {
  std::string device;  // "" = auto; an index "0", a DRM path "/dev/dri/renderD128", "surfaceless",
                       // or a substring of the device's name/vendor (see above)
  int gl_major = 4;    // the version asked for first (a driver may give a higher compatible
                       // one); then those of 4.6, 4.5, 4.3 below it; 4.3 is the minimum
  int gl_minor = 5;
  bool require_device = false;  // true: an unmatched or failing `device` is an Error, no fallback
};

enum class EglPlatform { Device, Surfaceless };

// "device" or "surfaceless".
const char* eglPlatformName(EglPlatform platform);

// The name of an EGL error code ("EGL_BAD_MATCH"), or "EGL error 0x...." for an unknown one.
std::string eglErrorName(int code);

// Whether the context current on this thread lists the OpenGL extension `name`
// ("GL_ARB_pipeline_statistics_query"), by glGetStringi over GL_NUM_EXTENSIONS.
bool hasGlExtension(std::string_view name);

// What the context runs on.
struct DeviceInfo {
  EglPlatform platform = EglPlatform::Device;
  int index = -1;              // in eglQueryDevicesEXT's list; -1 on the surfaceless platform
  std::string name;            // EGL's device name if it reports one, else GL_RENDERER
  std::string vendor;          // EGL's device vendor if it reports one, else GL_VENDOR
  std::string drm_path;        // EGL_DRM_DEVICE_FILE_EXT ("" for software devices)
  std::string render_node;     // EGL_DRM_RENDER_NODE_FILE_EXT ("" when not reported)
  std::string extensions;      // the device's EGL extensions (space-separated)
  bool matched_option = true;  // false: ContextOptions::device asked for another one (fallback)
};

// What GL reports once the context is current.
struct GlInfo {
  int major = 0;  // GL_MAJOR_VERSION, GL_MINOR_VERSION
  int minor = 0;
  bool core_profile = false;  // GL_CONTEXT_PROFILE_MASK has the core bit
  std::string renderer;       // GL_RENDERER, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"
  std::string vendor;         // GL_VENDOR
  std::string version;        // GL_VERSION, e.g. "4.5 (Core Profile) Mesa 22.3.6"
  std::string glsl_version;   // GL_SHADING_LANGUAGE_VERSION
};

class EglContext {
 public:
  // Makes a context and leaves it current on the calling thread. `log` receives the devices and
  // every attempt (null: spdlog's default logger).
  static Result<EglContext> create(const ContextOptions& options = {},
                                   std::shared_ptr<spdlog::logger> log = nullptr);

  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;
  EglContext(EglContext&& other) noexcept;
  EglContext& operator=(EglContext&& other) noexcept;
  // Releases the context if it is current on this thread, destroys it and, if it was the last
  // EglContext on its display, terminates the display.
  ~EglContext();

  // Makes the context current on the calling thread (which then owns it).
  Status makeCurrent() const;
  // Makes no context current on the calling thread (the owner lets go of it).
  Status releaseCurrent() const;
  // Whether this context is current on the calling thread.
  bool isCurrent() const;

  const DeviceInfo& device() const { return device_; }
  const GlInfo& gl() const { return gl_; }
  // One line for logs and reports: platform, index, name, DRM path, GL version and renderer.
  std::string describe() const;

  // The EGLDisplay and EGLContext, for code that needs EGL itself (fences, images).
  void* eglDisplay() const { return display_; }
  void* eglContext() const { return context_; }

 private:
  friend struct EglContextBuilder;  // egl_context.cpp: fills a context from one candidate device
  EglContext() = default;
  void destroy() noexcept;

  void* display_ = nullptr;  // EGLDisplay
  void* context_ = nullptr;  // EGLContext
  DeviceInfo device_;
  GlInfo gl_;
};

}  // namespace dextwin::render
