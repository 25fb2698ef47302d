#include "dextwin/render/egl_context.h"

#include "gl.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <optional>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

namespace dextwin::render {
namespace {

// Token match in a space-separated extension list (a prefix of a longer name is no match).
bool hasExtension(const char* list, std::string_view name) {
  if (list == nullptr) return false;
  std::string_view rest(list);
  while (!rest.empty()) {
    const std::size_t space = rest.find(' ');
    if (rest.substr(0, space) == name) return true;
    if (space == std::string_view::npos) break;
    rest.remove_prefix(space + 1);
  }
  return false;
}

std::string toLower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

bool containsNoCase(std::string_view haystack, std::string_view needle) {
  return !needle.empty() && toLower(haystack).find(toLower(needle)) != std::string::npos;
}

std::string orNone(const std::string& s) {
  return s.empty() ? "none" : s;
}

// The last EGL error of this thread, by name (reading it clears it).
std::string lastEglError() {
  return eglErrorName(eglGetError());
}

// EGL keeps one display per (platform, native display) for the whole process and eglTerminate
// ends every context on it, so an EglContext may terminate its display only when no other
// EglContext uses it. EGL_KHR_display_reference would count for us, but Mesa 22 lacks it; this
// count mirrors EGL's own per-process display list, which is why it is process-wide.
class DisplayUsers {
 public:
  // eglInitialize (a no-op on an initialized display) and one more user.
  bool acquire(EGLDisplay display, EGLint& major, EGLint& minor) {
    const std::lock_guard lock(mutex_);
    if (eglInitialize(display, &major, &minor) != EGL_TRUE) return false;
    ++users_[display];
    return true;
  }
  // One user fewer; the last terminates the display.
  void release(EGLDisplay display) {
    const std::lock_guard lock(mutex_);
    const auto it = users_.find(display);
    if (it == users_.end()) return;
    if (--it->second == 0) {
      users_.erase(it);
      eglTerminate(display);
    }
  }

 private:
  std::mutex mutex_;
  std::unordered_map<EGLDisplay, int> users_;
};

DisplayUsers& displayUsers() {
  static DisplayUsers users;
  return users;
}

// Saves the bound EGL client API, binds OpenGL, and restores the saved one on exit: which context
// eglGetCurrentContext and eglMakeCurrent(EGL_NO_CONTEXT) mean depends on the bound API.
class OpenGlApiScope {
 public:
  OpenGlApiScope() : saved_(eglQueryAPI()) { bound_ = eglBindAPI(EGL_OPENGL_API) == EGL_TRUE; }
  ~OpenGlApiScope() {
    if (saved_ != EGL_OPENGL_API && saved_ != EGL_NONE) eglBindAPI(saved_);
  }
  OpenGlApiScope(const OpenGlApiScope&) = delete;
  OpenGlApiScope& operator=(const OpenGlApiScope&) = delete;
  bool bound() const { return bound_; }

 private:
  EGLenum saved_;
  bool bound_ = false;
};

struct GlVersion {
  int major;
  int minor;
};

// The versions tried, best first: the one asked for, then those of 4.6, 4.5, 4.3 below it.
std::vector<GlVersion> versionsToTry(int major, int minor) {
  std::vector<GlVersion> out{{major, minor}};
  for (const GlVersion v : {GlVersion{4, 6}, GlVersion{4, 5}, GlVersion{4, 3}}) {
    if (v.major * 10 + v.minor < major * 10 + minor) out.push_back(v);
  }
  return out;
}

std::string glString(GLenum name) {
  const GLubyte* s = glGetString(name);
  return s != nullptr ? std::string(reinterpret_cast<const char*>(s)) : std::string();
}

GlInfo readGlInfo() {
  GlInfo info;
  glGetIntegerv(GL_MAJOR_VERSION, &info.major);
  glGetIntegerv(GL_MINOR_VERSION, &info.minor);
  GLint mask = 0;
  glGetIntegerv(GL_CONTEXT_PROFILE_MASK, &mask);
  info.core_profile = (mask & GL_CONTEXT_CORE_PROFILE_BIT) != 0;
  info.renderer = glString(GL_RENDERER);
  info.vendor = glString(GL_VENDOR);
  info.version = glString(GL_VERSION);
  info.glsl_version = glString(GL_SHADING_LANGUAGE_VERSION);
  return info;
}

// One platform + device to try, and whether it is what ContextOptions::device asked for.
struct Candidate {
  enum class Match { Yes, No, CheckGl };  // CheckGl: decided by GL_RENDERER/GL_VENDOR
  DeviceInfo info;
  EGLDeviceEXT device = EGL_NO_DEVICE_EXT;
  Match match = Match::Yes;
};

std::string candidateName(const DeviceInfo& info) {
  if (info.platform == EglPlatform::Surfaceless) return "surfaceless platform";
  return "EGL device " + std::to_string(info.index);
}

// What ContextOptions::device names.
struct DeviceOption {
  enum class Kind { Auto, Index, Path, Surfaceless, Name } kind = Kind::Auto;
  int index = -1;
  std::string text;
};

DeviceOption parseDeviceOption(const std::string& text) {
  DeviceOption option;
  option.text = text;
  if (text.empty()) return option;
  int index = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), index);
  if (ec == std::errc() && end == text.data() + text.size() && index >= 0) {
    option.kind = DeviceOption::Kind::Index;
    option.index = index;
  } else if (text.front() == '/') {
    option.kind = DeviceOption::Kind::Path;
  } else if (toLower(text) == "surfaceless") {
    option.kind = DeviceOption::Kind::Surfaceless;
  } else {
    option.kind = DeviceOption::Kind::Name;
  }
  return option;
}

// The sysfs directory of the hardware behind a character device ("" if none): a GPU's card and
// render node are two device numbers of one such directory.
std::string sysfsDeviceOf(const struct stat& st) {
  const std::string link = "/sys/dev/char/" + std::to_string(major(st.st_rdev)) + ":" +
                           std::to_string(minor(st.st_rdev)) + "/device";
  char* resolved = realpath(link.c_str(), nullptr);
  if (resolved == nullptr) return {};
  std::string out(resolved);
  std::free(resolved);
  return out;
}

// The same file; or both character devices with the same device number (symlinks such as
// /dev/dri/by-path/...), or of the same hardware (a card and its render node: NVIDIA drivers
// without EGL_EXT_device_drm_render_node report only /dev/dri/cardN).
bool sameDrmDevice(const std::string& a, const std::string& b) {
  if (a.empty() || b.empty()) return false;
  if (a == b) return true;
  struct stat sa {};
  struct stat sb {};
  if (stat(a.c_str(), &sa) != 0 || stat(b.c_str(), &sb) != 0) return false;
  if (!S_ISCHR(sa.st_mode) || !S_ISCHR(sb.st_mode)) return false;
  if (sa.st_rdev == sb.st_rdev) return true;
  const std::string device = sysfsDeviceOf(sa);
  return !device.empty() && device == sysfsDeviceOf(sb);
}

bool matchesBeforeContext(const DeviceOption& option, const DeviceInfo& info) {
  switch (option.kind) {
    case DeviceOption::Kind::Auto:
      return true;
    case DeviceOption::Kind::Index:
      return info.platform == EglPlatform::Device && info.index == option.index;
    case DeviceOption::Kind::Path:
      return sameDrmDevice(option.text, info.drm_path) ||
             sameDrmDevice(option.text, info.render_node);
    case DeviceOption::Kind::Surfaceless:
      return info.platform == EglPlatform::Surfaceless;
    case DeviceOption::Kind::Name:
      return containsNoCase(info.name, option.text) || containsNoCase(info.vendor, option.text) ||
             containsNoCase(info.extensions, option.text);
  }
  return false;
}

// The EGL devices, each logged with its index, extensions, DRM files and name where reported.
std::vector<Candidate> enumerateDevices(spdlog::logger& log, std::vector<std::string>& attempts) {
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (client == nullptr) {
    attempts.push_back("eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS) failed: " + lastEglError());
    log.warn("EGL: no client extensions ({}); is an EGL vendor library installed?",
             attempts.back());
    return {};
  }
  const char* client_version = eglQueryString(EGL_NO_DISPLAY, EGL_VERSION);
  log.info("EGL client: version {}, extensions: {}", client_version ? client_version : "?", client);
  const bool enumeration = hasExtension(client, "EGL_EXT_device_base") ||
                           hasExtension(client, "EGL_EXT_device_enumeration");
  const bool query =
      hasExtension(client, "EGL_EXT_device_base") || hasExtension(client, "EGL_EXT_device_query");
  if (!enumeration || !query || !hasExtension(client, "EGL_EXT_platform_device")) {
    attempts.push_back(
        "device platform: EGL lacks EGL_EXT_device_base (or EGL_EXT_device_enumeration + "
        "EGL_EXT_device_query) or EGL_EXT_platform_device");
    log.warn("EGL: {}", attempts.back());
    return {};
  }
  const auto queryDevices =
      reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
  const auto queryDeviceString = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
      eglGetProcAddress("eglQueryDeviceStringEXT"));
  if (queryDevices == nullptr || queryDeviceString == nullptr) {
    attempts.push_back(
        "device platform: eglGetProcAddress found no eglQueryDevicesEXT / eglQueryDeviceStringEXT");
    log.warn("EGL: {}", attempts.back());
    return {};
  }
  EGLint count = 0;
  if (queryDevices(0, nullptr, &count) != EGL_TRUE) {
    attempts.push_back("eglQueryDevicesEXT failed: " + lastEglError());
    log.warn("EGL: {}", attempts.back());
    return {};
  }
  std::vector<EGLDeviceEXT> devices(static_cast<std::size_t>(std::max(count, 0)));
  if (count > 0 && queryDevices(count, devices.data(), &count) != EGL_TRUE) {
    attempts.push_back("eglQueryDevicesEXT failed: " + lastEglError());
    log.warn("EGL: {}", attempts.back());
    return {};
  }
  devices.resize(static_cast<std::size_t>(std::max(count, 0)));
  log.info("EGL: {} device(s)", devices.size());

  std::vector<Candidate> out;
  for (std::size_t i = 0; i < devices.size(); ++i) {
    Candidate c;
    c.device = devices[i];
    c.info.platform = EglPlatform::Device;
    c.info.index = static_cast<int>(i);
    const auto deviceString = [&](EGLint name) {
      const char* s = queryDeviceString(c.device, name);
      if (s == nullptr) eglGetError();  // a missing string is no failure; clear the error
      return s != nullptr ? std::string(s) : std::string();
    };
    c.info.extensions = deviceString(EGL_EXTENSIONS);
    const char* ext = c.info.extensions.c_str();
    if (hasExtension(ext, "EGL_EXT_device_drm"))
      c.info.drm_path = deviceString(EGL_DRM_DEVICE_FILE_EXT);
    if (hasExtension(ext, "EGL_EXT_device_drm_render_node")) {
      c.info.render_node = deviceString(EGL_DRM_RENDER_NODE_FILE_EXT);
    }
    if (hasExtension(ext, "EGL_EXT_device_query_name")) {
      c.info.name = deviceString(EGL_RENDERER_EXT);
      c.info.vendor = deviceString(EGL_VENDOR);
    }
    log.info(
        "EGL device {}: extensions: {}; DRM device file: {}; render node: {}; name: {}; vendor: {}",
        i, c.info.extensions.empty() ? "none" : c.info.extensions, orNone(c.info.drm_path),
        orNone(c.info.render_node), c.info.name.empty() ? "not reported" : c.info.name,
        c.info.vendor.empty() ? "not reported" : c.info.vendor);
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace

const char* eglPlatformName(EglPlatform platform) {
  return platform == EglPlatform::Device ? "device" : "surfaceless";
}

bool hasGlExtension(std::string_view name) {
  GLint count = 0;
  glGetIntegerv(GL_NUM_EXTENSIONS, &count);
  for (GLint i = 0; i < count; ++i) {
    const GLubyte* e = glGetStringi(GL_EXTENSIONS, static_cast<GLuint>(i));
    if (e != nullptr && name == reinterpret_cast<const char*>(e)) return true;
  }
  return false;
}

std::string eglErrorName(int code) {
  switch (code) {
    case EGL_SUCCESS:
      return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
      return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_CURRENT_SURFACE:
      return "EGL_BAD_CURRENT_SURFACE";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_NATIVE_PIXMAP:
      return "EGL_BAD_NATIVE_PIXMAP";
    case EGL_BAD_NATIVE_WINDOW:
      return "EGL_BAD_NATIVE_WINDOW";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    case EGL_BAD_SURFACE:
      return "EGL_BAD_SURFACE";
    case EGL_CONTEXT_LOST:
      return "EGL_CONTEXT_LOST";
    case EGL_BAD_DEVICE_EXT:
      return "EGL_BAD_DEVICE_EXT";
    default:
      break;
  }
  std::array<char, 32> buf{};
  std::snprintf(buf.data(), buf.size(), "EGL error 0x%04x", static_cast<unsigned>(code));
  return buf.data();
}

// Tries one candidate: display, initialize, API, context (best version first), current, checks.
// Every step that fails says which call and which EGL error; the context is left current. On
// failure the half-made EglContext's destructor gives back what was made.
struct EglContextBuilder {
  static Result<EglContext> build(const Candidate& c, const ContextOptions& options,
                                  spdlog::logger& log);
};

Result<EglContext> EglContextBuilder::build(const Candidate& c, const ContextOptions& options,
                                            spdlog::logger& log) {
  const std::string who = candidateName(c.info);
  const auto fail = [&](const std::string& what) { return Error{who + ": " + what}; };

  EGLDisplay display = EGL_NO_DISPLAY;
  if (c.info.platform == EglPlatform::Device) {
    display = eglGetPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, c.device, nullptr);
    if (display == EGL_NO_DISPLAY) {
      return fail("eglGetPlatformDisplay(EGL_PLATFORM_DEVICE_EXT) failed: " + lastEglError());
    }
  } else {
    if (!hasExtension(eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS),
                      "EGL_MESA_platform_surfaceless")) {
      return fail("EGL lacks EGL_MESA_platform_surfaceless (Mesa's EGL is not installed)");
    }
    display = eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (display == EGL_NO_DISPLAY) {
      return fail("eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA) failed: " + lastEglError());
    }
  }
  EGLint egl_major = 0;
  EGLint egl_minor = 0;
  if (!displayUsers().acquire(display, egl_major, egl_minor)) {
    return fail("eglInitialize failed: " + lastEglError());
  }
  EglContext context;  // from here on its destructor releases the display (and the context)
  context.display_ = display;
  context.device_ = c.info;

  const char* vendor = eglQueryString(display, EGL_VENDOR);
  const char* version = eglQueryString(display, EGL_VERSION);
  const char* apis = eglQueryString(display, EGL_CLIENT_APIS);
  const char* extensions = eglQueryString(display, EGL_EXTENSIONS);
  log.info("{}: EGL display initialized: EGL {} by {}, client APIs: {}", who,
           version ? version : "?", vendor ? vendor : "?", apis ? apis : "?");
  log.debug("{}: display extensions: {}", who, extensions ? extensions : "none");

  if (!hasExtension(extensions, "EGL_KHR_surfaceless_context")) {
    return fail("the display lacks EGL_KHR_surfaceless_context (current without a surface)");
  }
  if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) {
    return fail("eglBindAPI(EGL_OPENGL_API) failed: " + lastEglError());
  }
  // No config is needed to draw into framebuffer objects; a display without
  // EGL_KHR_no_config_context gets any config that supports OpenGL (never used for a surface).
  EGLConfig config = EGL_NO_CONFIG_KHR;
  if (!hasExtension(extensions, "EGL_KHR_no_config_context") &&
      !hasExtension(extensions, "EGL_MESA_configless_context")) {
    const std::array<EGLint, 3> wanted{EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLint count = 0;
    if (eglChooseConfig(display, wanted.data(), &config, 1, &count) != EGL_TRUE || count < 1) {
      const std::string error = count < 1 ? "no config" : lastEglError();
      return fail("the display lacks EGL_KHR_no_config_context and eglChooseConfig(OpenGL) found " +
                  error);
    }
    log.info("{}: the display lacks EGL_KHR_no_config_context; using an OpenGL config instead",
             who);
  }

  EGLContext egl_context = EGL_NO_CONTEXT;
  std::string tried;
  for (const GlVersion v : versionsToTry(options.gl_major, options.gl_minor)) {
    const std::array<EGLint, 7> attribs{EGL_CONTEXT_MAJOR_VERSION,
                                        v.major,
                                        EGL_CONTEXT_MINOR_VERSION,
                                        v.minor,
                                        EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                        EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                        EGL_NONE};
    egl_context = eglCreateContext(display, config, EGL_NO_CONTEXT, attribs.data());
    if (egl_context != EGL_NO_CONTEXT) break;
    const std::string why = "eglCreateContext(OpenGL " + std::to_string(v.major) + "." +
                            std::to_string(v.minor) + " core) failed: " + lastEglError();
    log.info("{}: {}", who, why);
    tried += (tried.empty() ? "" : "; ") + why;
  }
  if (egl_context == EGL_NO_CONTEXT) return fail(tried);
  context.context_ = egl_context;
  if (eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, egl_context) != EGL_TRUE) {
    return fail("eglMakeCurrent(EGL_NO_SURFACE) failed: " + lastEglError());
  }
  context.gl_ = readGlInfo();
  const GlInfo& gl = context.gl_;
  if (context.device_.name.empty()) context.device_.name = gl.renderer;
  if (context.device_.vendor.empty()) context.device_.vendor = gl.vendor;
  log.info("{}: OpenGL {}.{} {}; GL_RENDERER: {}; GL_VENDOR: {}; GL_VERSION: {}; GLSL: {}", who,
           gl.major, gl.minor, gl.core_profile ? "core" : "not core", gl.renderer, gl.vendor,
           gl.version, gl.glsl_version);
  if (gl.major * 10 + gl.minor < 43) {
    return fail("the context is OpenGL " + std::to_string(gl.major) + "." +
                std::to_string(gl.minor) + "; 4.3 is the minimum");
  }
  if (!gl.core_profile) return fail("the context is not a core profile");
  if (gl.major * 10 + gl.minor < 45 && !hasGlExtension("GL_ARB_direct_state_access")) {
    return fail("OpenGL " + std::to_string(gl.major) + "." + std::to_string(gl.minor) +
                " without GL_ARB_direct_state_access (direct state access is required)");
  }
  return context;
}

Result<EglContext> EglContext::create(const ContextOptions& options,
                                      std::shared_ptr<spdlog::logger> log_ptr) {
  spdlog::logger& log = log_ptr ? *log_ptr : *spdlog::default_logger();
  if (options.gl_major * 10 + options.gl_minor < 43 || options.gl_minor < 0 ||
      options.gl_minor > 9) {
    return Error{"ContextOptions asks for OpenGL " + std::to_string(options.gl_major) + "." +
                 std::to_string(options.gl_minor) + "; the minimum is 4.3"};
  }
  std::vector<std::string> attempts;
  std::vector<Candidate> all = enumerateDevices(log, attempts);
  // Hardware before software (EGL_MESA_device_software is llvmpipe), each in index order, so a
  // GPU machine never picks llvmpipe unless asked; the surfaceless platform comes last.
  std::stable_partition(all.begin(), all.end(), [](const Candidate& c) {
    return !hasExtension(c.info.extensions.c_str(), "EGL_MESA_device_software");
  });
  {
    Candidate surfaceless;
    surfaceless.info.platform = EglPlatform::Surfaceless;
    all.push_back(std::move(surfaceless));
  }

  const DeviceOption option = parseDeviceOption(options.device);
  std::vector<Candidate> order;  // what the option asks for first, the rest after
  for (const Candidate& c : all) {
    if (matchesBeforeContext(option, c.info)) order.push_back(c);
  }
  const bool matched_any = !order.empty();
  if (!matched_any) {
    std::string known;
    for (const Candidate& c : all) {
      known += (known.empty() ? "" : ", ") + candidateName(c.info) +
               (c.info.name.empty() ? "" : " '" + c.info.name + "'") +
               (c.info.drm_path.empty() ? "" : " " + c.info.drm_path);
    }
    if (option.kind == DeviceOption::Kind::Name) {
      // No EGL string names it: let the GL strings of a context on each decide.
      log.info(
          "EGL: device option '{}' matches no EGL device name, vendor or extension; trying each "
          "for a matching GL_RENDERER or GL_VENDOR",
          option.text);
      for (Candidate c : all) {
        c.match = Candidate::Match::CheckGl;
        order.push_back(std::move(c));
      }
    } else if (options.require_device) {
      return Error{"EGL: device option '" + option.text + "' matches none of: " + known};
    } else {
      log.warn("EGL: device option '{}' matches none of: {}; falling back to the others in order",
               option.text, known);
    }
  }
  if (!options.require_device && option.kind != DeviceOption::Kind::Auto) {
    for (const Candidate& c : all) {
      const bool listed = std::any_of(order.begin(), order.end(), [&](const Candidate& o) {
        return o.info.platform == c.info.platform && o.info.index == c.info.index;
      });
      if (!listed) {
        Candidate fallback = c;
        fallback.match = Candidate::Match::No;
        order.push_back(std::move(fallback));
      }
    }
  }

  std::optional<EglContext> unmatched;  // the first that worked but failed a CheckGl
  for (const Candidate& c : order) {
    Result<EglContext> made = EglContextBuilder::build(c, options, log);
    if (!made) {
      log.warn("EGL: {}", made.error().message);
      attempts.push_back(made.error().message);
      continue;
    }
    EglContext& context = made.value();
    if (c.match == Candidate::Match::CheckGl &&
        !containsNoCase(context.gl().renderer, option.text) &&
        !containsNoCase(context.gl().vendor, option.text)) {
      log.info("EGL: {}: GL_RENDERER '{}' / GL_VENDOR '{}' do not contain '{}'",
               candidateName(c.info), context.gl().renderer, context.gl().vendor, option.text);
      attempts.push_back(candidateName(c.info) + ": works, but '" + context.gl().renderer +
                         "' does not match '" + option.text + "'");
      if (!unmatched && !options.require_device) unmatched = std::move(context);
      continue;
    }
    if (c.match == Candidate::Match::No) {
      context.device_.matched_option = false;
      log.warn("EGL: device option '{}' could not be honoured; using {} instead", option.text,
               candidateName(c.info));
    }
    log.info("EGL: using {}", context.describe());
    return std::move(made).value();
  }
  if (unmatched) {
    unmatched->device_.matched_option = false;
    if (Status s = unmatched->makeCurrent(); !s) return s.error();
    log.warn("EGL: device option '{}' matches no device; using {} instead", option.text,
             candidateName(unmatched->device_));
    log.info("EGL: using {}", unmatched->describe());
    return std::move(*unmatched);
  }
  std::string message = options.require_device && option.kind != DeviceOption::Kind::Auto
                            ? "EGL: no device matching '" + option.text +
                                  "' (require_device) makes an OpenGL 4.3+ core context"
                            : std::string("EGL: no OpenGL 4.3+ core context could be made");
  for (const std::string& a : attempts) message += "\n  " + a;
  log.error("{}", message);
  return Error{message};
}

EglContext::EglContext(EglContext&& other) noexcept
    : display_(std::exchange(other.display_, nullptr)),
      context_(std::exchange(other.context_, nullptr)),
      device_(std::move(other.device_)),
      gl_(std::move(other.gl_)) {}

EglContext& EglContext::operator=(EglContext&& other) noexcept {
  if (this != &other) {
    destroy();
    display_ = std::exchange(other.display_, nullptr);
    context_ = std::exchange(other.context_, nullptr);
    device_ = std::move(other.device_);
    gl_ = std::move(other.gl_);
  }
  return *this;
}

EglContext::~EglContext() {
  destroy();
}

void EglContext::destroy() noexcept {
  if (context_ != nullptr) {
    {
      const OpenGlApiScope api;
      if (eglGetCurrentContext() == context_) {
        eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      }
    }
    eglDestroyContext(display_, context_);
    context_ = nullptr;
  }
  if (display_ != nullptr) {
    displayUsers().release(display_);
    display_ = nullptr;
  }
}

Status EglContext::makeCurrent() const {
  assert(context_ != nullptr);
  if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) {
    return Error{"eglBindAPI(EGL_OPENGL_API) failed: " + lastEglError()};
  }
  if (eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_) != EGL_TRUE) {
    const std::string error = lastEglError();
    return Error{"eglMakeCurrent failed: " + error +
                 (error == "EGL_BAD_ACCESS" ? " (the context is current on another thread)" : "")};
  }
  return {};
}

Status EglContext::releaseCurrent() const {
  const OpenGlApiScope api;
  if (eglGetCurrentContext() != context_) return {};  // not ours to release
  if (eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT) != EGL_TRUE) {
    return Error{"eglMakeCurrent(EGL_NO_CONTEXT) failed: " + lastEglError()};
  }
  return {};
}

bool EglContext::isCurrent() const {
  if (context_ == nullptr) return false;
  const OpenGlApiScope api;
  return eglGetCurrentContext() == context_;
}

std::string EglContext::describe() const {
  std::string out = candidateName(device_);
  if (!device_.name.empty()) out += " '" + device_.name + "'";
  if (!device_.drm_path.empty()) out += " " + device_.drm_path;
  out += ", OpenGL " + std::to_string(gl_.major) + "." + std::to_string(gl_.minor) +
         (gl_.core_profile ? " core" : "") + ", GL_RENDERER '" + gl_.renderer + "', GL_VERSION '" +
         gl_.version + "'";
  if (!device_.matched_option) out += " (fallback: not the device asked for)";
  return out;
}

}  // namespace dextwin::render
