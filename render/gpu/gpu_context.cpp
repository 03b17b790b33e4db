// The EGL/GL platform layer: finding a display that gives an OpenGL 4.5 core context, reading
// what the device offers, GL error and debug-message checking, shader compilation.
#include "gpu_context.hpp"

#define GL_GLEXT_PROTOTYPES
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/glcorearb.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>
#include <vector>

#include "lf/error.hpp"

namespace lf::gpu {

int gl_int(GLenum name) {
  GLint v = 0;
  glGetIntegerv(name, &v);
  return v;
}

struct Context::State {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  // A 1x1 pbuffer, only where the display lacks EGL_KHR_surfaceless_context: a context must be
  // made current with some surface there. lfedit always draws into its own framebuffers.
  EGLSurface surface = EGL_NO_SURFACE;
  GLuint empty_vao = 0;
  bool adopted = false;     // adopt_current(): the caller's context, not ours to destroy
  bool nvx_memory = false;  // GL_NVX_gpu_memory_info
  bool ati_memory = false;  // GL_ATI_meminfo

  std::mutex debug_mutex;  // the driver may call back from its own threads
  std::string debug_log;
  int debug_kept = 0;
  int debug_dropped = 0;  // messages past the cap, counted rather than kept
};

namespace {

// Extension tokens that glcorearb.h, being core only, does not define.
constexpr GLenum kGpuMemoryTotalAvailableNvx = 0x9048;    // GL_NVX_gpu_memory_info, KiB
constexpr GLenum kGpuMemoryCurrentAvailableNvx = 0x9049;  // GL_NVX_gpu_memory_info, KiB
constexpr GLenum kTextureFreeMemoryAti = 0x87FC;          // GL_ATI_meminfo, 4 values, KiB
constexpr int kDebugLogCap = 32;

constexpr const char* kPlatformDevice = "EGL device (EGL_EXT_platform_device)";
constexpr const char* kPlatformSurfaceless = "Mesa surfaceless (EGL_MESA_platform_surfaceless)";
constexpr const char* kPlatformDefault = "EGL default display";

thread_local Context* tls_current = nullptr;

// EGL displays are per process, not per caller: eglGetPlatformDisplay returns the same handle
// for the same device, and eglTerminate would pull it from under every other Context on it.
// So each Context counts itself on its display, and the last one out terminates it.
std::mutex g_display_mutex;
std::map<EGLDisplay, int> g_display_users;

bool has_word(const char* list, const char* word) {
  if (!list) return false;
  const size_t n = std::strlen(word);
  for (const char* p = list; (p = std::strstr(p, word)) != nullptr; p += n) {
    const bool starts = p == list || p[-1] == ' ';
    const bool ends = p[n] == '\0' || p[n] == ' ';
    if (starts && ends) return true;
  }
  return false;
}

std::string egl_failure(const char* call) {
  return std::string(call) + ": " + egl_error_name(eglGetError());
}

std::string gl_string(GLenum name) {
  const GLubyte* s = glGetString(name);
  return s ? reinterpret_cast<const char*>(s) : "";
}

bool is_software_renderer(const std::string& renderer) {
  std::string lower = renderer;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  for (const char* name : {"llvmpipe", "softpipe", "swrast", "swiftshader"}) {
    if (lower.find(name) != std::string::npos) return true;
  }
  return false;
}

// A display to try: how to get it, and how to name it in DeviceInfo and in errors.
struct Candidate {
  std::string label;         // for the error text: "EGL device 0 (/dev/dri/renderD128)"
  std::string platform;      // DeviceInfo::platform
  std::string device;        // DeviceInfo::device
  EGLenum egl_platform = 0;  // 0: eglGetDisplay(EGL_DEFAULT_DISPLAY)
  void* native = nullptr;    // the EGLDeviceEXT, or EGL_DEFAULT_DISPLAY
};

struct Devices {
  std::vector<Candidate> hardware, software;
  std::string unavailable;  // why there are none to try, when that is so
};

PFNEGLGETPLATFORMDISPLAYEXTPROC get_platform_display() {
  return reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
}

Devices enumerate_devices(const char* client_extensions) {
  Devices out;
  if (!has_word(client_extensions, "EGL_EXT_device_enumeration") &&
      !has_word(client_extensions, "EGL_EXT_device_base")) {
    out.unavailable = "the EGL library does not offer EGL_EXT_device_enumeration";
    return out;
  }
  if (!has_word(client_extensions, "EGL_EXT_platform_device")) {
    out.unavailable = "the EGL library does not offer EGL_EXT_platform_device";
    return out;
  }
  auto query_devices =
      reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
  auto query_string = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
      eglGetProcAddress("eglQueryDeviceStringEXT"));
  if (!query_devices || !query_string || !get_platform_display()) {
    out.unavailable = "the EGL library names the device extensions but lacks their functions";
    return out;
  }
  EGLint count = 0;
  if (!query_devices(0, nullptr, &count)) {
    out.unavailable = egl_failure("eglQueryDevicesEXT");
    return out;
  }
  std::vector<EGLDeviceEXT> devices(size_t(std::max(count, 0)));
  if (count > 0 && !query_devices(count, devices.data(), &count)) {
    out.unavailable = egl_failure("eglQueryDevicesEXT");
    return out;
  }
  devices.resize(size_t(std::max(count, 0)));
  if (devices.empty()) out.unavailable = "eglQueryDevicesEXT lists no devices";
  for (size_t i = 0; i < devices.size(); ++i) {
    const char* extensions = query_string(devices[i], EGL_EXTENSIONS);
    // Querying a string the device does not offer sets an EGL error; ask only for offered ones.
    const char* file = nullptr;
    if (has_word(extensions, "EGL_EXT_device_drm_render_node")) {
      file = query_string(devices[i], EGL_DRM_RENDER_NODE_FILE_EXT);
    }
    if (!file && has_word(extensions, "EGL_EXT_device_drm")) {
      file = query_string(devices[i], EGL_DRM_DEVICE_FILE_EXT);
    }
    // A device may offer the query and have no file (Mesa's software device): that leaves an
    // EGL error behind, which must not be mistaken for a later call's.
    if (!file) eglGetError();
    Candidate c;
    c.label = "EGL device " + std::to_string(i) + (file ? std::string(" (") + file + ")" : "");
    c.platform = kPlatformDevice;
    c.device = file ? file : "";
    if (extensions && *extensions) {
      c.device += (c.device.empty() ? "" : "; ") + std::string("extensions: ") + extensions;
    }
    c.egl_platform = EGL_PLATFORM_DEVICE_EXT;
    c.native = devices[i];
    (has_word(extensions, "EGL_MESA_device_software") ? out.software : out.hardware)
        .push_back(std::move(c));
  }
  return out;
}

// "" when the current context is OpenGL 4.5 core or later, else what it is: "OpenGL 4.1 core",
// "OpenGL 4.6 (not core)".
std::string short_of_45_core() {
  const int gl_major = gl_int(GL_MAJOR_VERSION), gl_minor = gl_int(GL_MINOR_VERSION);
  const bool core = (gl_int(GL_CONTEXT_PROFILE_MASK) & GL_CONTEXT_CORE_PROFILE_BIT) != 0;
  if (gl_major * 10 + gl_minor >= 45 && core) return "";
  return "OpenGL " + std::to_string(gl_major) + "." + std::to_string(gl_minor) +
         (core ? " core" : " (not core)");
}

// Initializes the candidate's display and makes an OpenGL 4.5 core context current on it.
// Returns false with the reason in *why; on failure nothing is left initialized that this
// process did not already use.
bool open_display(const Candidate& c, Context::State* state, std::string* why) {
  EGLDisplay display = EGL_NO_DISPLAY;
  if (c.egl_platform != 0) {
    display = get_platform_display()(c.egl_platform, c.native, nullptr);
    if (display == EGL_NO_DISPLAY) {
      *why = egl_failure("eglGetPlatformDisplayEXT");
      return false;
    }
  } else {
    display = eglGetDisplay(EGL_DEFAULT_DISPLAY);
    if (display == EGL_NO_DISPLAY) {
      *why = "eglGetDisplay(EGL_DEFAULT_DISPLAY) gives no display";
      return false;
    }
  }
  std::lock_guard<std::mutex> lock(g_display_mutex);
  EGLint major = 0, minor = 0;
  if (!eglInitialize(display, &major, &minor)) {
    *why = egl_failure("eglInitialize");
    return false;
  }
  EGLContext context = EGL_NO_CONTEXT;
  EGLSurface surface = EGL_NO_SURFACE;
  auto fail = [&](std::string reason) {
    if (surface != EGL_NO_SURFACE) eglDestroySurface(display, surface);
    if (context != EGL_NO_CONTEXT) eglDestroyContext(display, context);
    if (g_display_users[display] == 0) {
      g_display_users.erase(display);
      eglTerminate(display);
    }
    *why = std::move(reason);
    return false;
  };
  if (!eglBindAPI(EGL_OPENGL_API)) return fail(egl_failure("eglBindAPI(EGL_OPENGL_API)"));

  const char* extensions = eglQueryString(display, EGL_EXTENSIONS);
  const bool configless = has_word(extensions, "EGL_KHR_no_config_context") ||
                          has_word(extensions, "EGL_MESA_configless_context");
  const bool surfaceless = has_word(extensions, "EGL_KHR_surfaceless_context");
  EGLConfig config = EGL_NO_CONFIG_KHR;
  if (!configless || !surfaceless) {
    const EGLint wanted[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE, EGL_PBUFFER_BIT,
                             EGL_NONE};
    EGLint found = 0;
    if (!eglChooseConfig(display, wanted, &config, 1, &found)) {
      return fail(egl_failure("eglChooseConfig"));
    }
    if (found == 0) return fail("eglChooseConfig: no configuration renders OpenGL to a pbuffer");
  }
  const EGLint attributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                               4,
                               EGL_CONTEXT_MINOR_VERSION,
                               5,
                               EGL_CONTEXT_OPENGL_PROFILE_MASK,
                               EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                               EGL_NONE};
  context = eglCreateContext(display, config, EGL_NO_CONTEXT, attributes);
  if (context == EGL_NO_CONTEXT) return fail(egl_failure("eglCreateContext(OpenGL 4.5 core)"));
  if (!surfaceless) {
    const EGLint size[] = {EGL_WIDTH, 1, EGL_HEIGHT, 1, EGL_NONE};
    surface = eglCreatePbufferSurface(display, config, size);
    if (surface == EGL_NO_SURFACE) return fail(egl_failure("eglCreatePbufferSurface"));
  }
  if (!eglMakeCurrent(display, surface, surface, context)) {
    return fail(egl_failure("eglMakeCurrent"));
  }
  // Context creation asked for 4.5 core; a driver that quietly gives less is refused here.
  if (const std::string got = short_of_45_core(); !got.empty()) {
    eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    return fail("the context is " + got);
  }
  ++g_display_users[display];
  state->display = display;
  state->context = context;
  state->surface = surface;
  return true;
}

void APIENTRY on_debug_message(GLenum source, GLenum type, GLuint id, GLenum severity,
                               GLsizei length, const GLchar* message, const void* user) {
  (void)source;
  (void)type;
  if (severity != GL_DEBUG_SEVERITY_HIGH) return;
  auto* state = static_cast<Context::State*>(const_cast<void*>(user));
  std::lock_guard<std::mutex> lock(state->debug_mutex);
  if (state->debug_kept >= kDebugLogCap) {
    ++state->debug_dropped;
    return;
  }
  ++state->debug_kept;
  const size_t n = length >= 0 ? size_t(length) : std::strlen(message);
  std::string text(message, n);
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  // Appended piece by piece: GCC 12 misreports "literal" + std::string as overlapping memcpy.
  state->debug_log.append("[").append(std::to_string(id)).append("] ").append(text).append("\n");
}

// Only high-severity messages are collected, so the driver is told to send nothing else: some
// drivers emit a notification per buffer or texture allocation.
void install_debug_callback(Context::State* state) {
  glEnable(GL_DEBUG_OUTPUT);
  glDebugMessageControl(GL_DONT_CARE, GL_DONT_CARE, GL_DONT_CARE, 0, nullptr, GL_FALSE);
  glDebugMessageControl(GL_DONT_CARE, GL_DONT_CARE, GL_DEBUG_SEVERITY_HIGH, 0, nullptr, GL_TRUE);
  glDebugMessageCallback(on_debug_message, state);
}

bool has_gl_extension(const char* name) {
  const int n = gl_int(GL_NUM_EXTENSIONS);
  for (int i = 0; i < n; ++i) {
    const GLubyte* e = glGetStringi(GL_EXTENSIONS, GLuint(i));
    if (e && !std::strcmp(reinterpret_cast<const char*>(e), name)) return true;
  }
  return false;
}

long long free_bytes_of(const Context::State& state) {
  GLint kib[4] = {0, 0, 0, 0};
  if (state.nvx_memory) {
    glGetIntegerv(kGpuMemoryCurrentAvailableNvx, kib);
  } else if (state.ati_memory) {
    glGetIntegerv(kTextureFreeMemoryAti, kib);
  }
  return (long long)kib[0] * 1024;
}

DeviceInfo read_device_info(const Candidate& c, Context::State* state) {
  DeviceInfo info;
  info.platform = c.platform;
  info.device = c.device;
  info.vendor = gl_string(GL_VENDOR);
  info.renderer = gl_string(GL_RENDERER);
  info.version = gl_string(GL_VERSION);
  info.glsl_version = gl_string(GL_SHADING_LANGUAGE_VERSION);
  info.max_array_layers = gl_int(GL_MAX_ARRAY_TEXTURE_LAYERS);
  info.max_texture_size = gl_int(GL_MAX_TEXTURE_SIZE);
  info.max_3d_texture_size = gl_int(GL_MAX_3D_TEXTURE_SIZE);
  info.software = is_software_renderer(info.renderer);
  state->nvx_memory = has_gl_extension("GL_NVX_gpu_memory_info");
  state->ati_memory = !state->nvx_memory && has_gl_extension("GL_ATI_meminfo");
  if (state->nvx_memory) {
    info.memory_bytes = (long long)gl_int(kGpuMemoryTotalAvailableNvx) * 1024;
  }
  info.free_bytes = free_bytes_of(*state);
  return info;
}

}  // namespace

Context::Context() : state_(std::make_unique<State>()) {}

std::unique_ptr<Context> Context::create() {
  const char* forced_env = std::getenv("LFEDIT_EGL_PLATFORM");
  const std::string forced = forced_env ? forced_env : "";
  if (!forced.empty() && forced != "device" && forced != "surfaceless" && forced != "default") {
    throw Error("LFEDIT_EGL_PLATFORM is '" + forced +
                "'; expected device, surfaceless or default (or unset, to try each in turn)");
  }
  // Client extensions (EGL 1.5, EGL_EXT_client_extensions) say which platforms exist. Without
  // them only the default display can be tried; the query then fails with an EGL error.
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!client) eglGetError();

  std::vector<Candidate> candidates;
  std::vector<std::string> attempts;  // what each failed attempt said
  auto want = [&](const char* kind) { return forced.empty() || forced == kind; };
  Devices devices;
  if (want("device")) {
    devices = enumerate_devices(client);
    if (!devices.unavailable.empty()) attempts.push_back("EGL device: " + devices.unavailable);
    candidates.insert(candidates.end(), devices.hardware.begin(), devices.hardware.end());
  }
  // Mesa's surfaceless platform reaches the same software rasterizer that a software device
  // does, and is what Mesa documents for headless use, so it goes before software devices.
  if (want("surfaceless")) {
    if (has_word(client, "EGL_MESA_platform_surfaceless") && get_platform_display()) {
      Candidate c;
      c.label = c.platform = kPlatformSurfaceless;
      c.egl_platform = EGL_PLATFORM_SURFACELESS_MESA;
      c.native = EGL_DEFAULT_DISPLAY;
      candidates.push_back(std::move(c));
    } else {
      attempts.push_back(std::string(kPlatformSurfaceless) + ": the EGL library does not offer it");
    }
  }
  candidates.insert(candidates.end(), devices.software.begin(), devices.software.end());
  if (want("default")) {
    Candidate c;
    c.label = c.platform = kPlatformDefault;
    candidates.push_back(std::move(c));
  }

  std::unique_ptr<Context> context(new Context());
  for (const Candidate& c : candidates) {
    std::string why;
    if (!open_display(c, context->state_.get(), &why)) {
      attempts.push_back(c.label + ": " + why);
      continue;
    }
    tls_current = context.get();
    context->info_ = read_device_info(c, context->state_.get());
    install_debug_callback(context->state_.get());
    check_gl("creating the OpenGL context");
    return context;
  }
  std::string text = "no OpenGL 4.5 core context";
  if (!forced.empty()) text += " (LFEDIT_EGL_PLATFORM=" + forced + ")";
  text += ": ";
  for (size_t i = 0; i < attempts.size(); ++i) text += (i ? "; " : "") + attempts[i];
  if (attempts.empty()) text += "nothing to try";
  throw Error(text);
}

std::unique_ptr<Context> Context::adopt_current(const std::string& platform) {
  if (!glGetString(GL_VERSION)) throw Error(platform + ": no OpenGL context is current");
  if (const std::string got = short_of_45_core(); !got.empty())
    throw Error(platform + ": lfedit needs OpenGL 4.5 core, the window's context is " + got);
  std::unique_ptr<Context> context(new Context());
  context->state_->adopted = true;
  Candidate c;
  c.label = c.platform = platform;
  tls_current = context.get();
  context->info_ = read_device_info(c, context->state_.get());
  install_debug_callback(context->state_.get());
  check_gl("adopting the window's OpenGL context");
  return context;
}

Context::~Context() {
  State& s = *state_;
  if (s.adopted) {
    // The context stays the window's: only what this object put into it goes.
    glDebugMessageCallback(nullptr, nullptr);
    glDisable(GL_DEBUG_OUTPUT);
    if (s.empty_vao) glDeleteVertexArrays(1, &s.empty_vao);
    if (tls_current == this) tls_current = nullptr;
    return;
  }
  if (s.context == EGL_NO_CONTEXT) return;
  if (eglGetCurrentContext() == s.context) {
    // GL objects of the context go with it; only the callback, which points at this object,
    // must be removed before the driver could call it again.
    glDebugMessageCallback(nullptr, nullptr);
    if (s.empty_vao) glDeleteVertexArrays(1, &s.empty_vao);
    eglMakeCurrent(s.display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  }
  if (tls_current == this) tls_current = nullptr;
  std::lock_guard<std::mutex> lock(g_display_mutex);
  if (s.surface != EGL_NO_SURFACE) eglDestroySurface(s.display, s.surface);
  eglDestroyContext(s.display, s.context);
  if (--g_display_users[s.display] <= 0) {
    g_display_users.erase(s.display);
    eglTerminate(s.display);
  }
}

void Context::make_current() {
  State& s = *state_;
  if (s.adopted) {
    tls_current = this;
    return;
  }
  if (!eglMakeCurrent(s.display, s.surface, s.surface, s.context)) {
    internal_error(__FILE__, __LINE__, egl_failure("eglMakeCurrent"));
  }
  tls_current = this;
}

std::string Context::take_debug_log() {
  std::lock_guard<std::mutex> lock(state_->debug_mutex);
  std::string log = std::move(state_->debug_log);
  if (state_->debug_dropped > 0) {
    log.append("(").append(std::to_string(state_->debug_dropped)).append(" more not kept)\n");
  }
  state_->debug_log.clear();
  state_->debug_kept = 0;
  state_->debug_dropped = 0;
  return log;
}

Context* Context::current() { return tls_current; }

std::string describe_bytes(long long bytes) {
  char buf[32];
  const double b = double(bytes);
  if (bytes >= (1LL << 30)) {
    std::snprintf(buf, sizeof buf, "%.1f GiB", b / double(1LL << 30));
  } else if (bytes >= (1LL << 20)) {
    std::snprintf(buf, sizeof buf, "%.1f MiB", b / double(1LL << 20));
  } else if (bytes >= 1024) {
    std::snprintf(buf, sizeof buf, "%.1f KiB", b / 1024.0);
  } else {
    std::snprintf(buf, sizeof buf, "%lld B", bytes);
  }
  return buf;
}

std::string DeviceInfo::describe() const {
  std::ostringstream s;
  s << "GPU: " << renderer << (software ? " (a software rasterizer on the CPU)" : "") << "\n";
  s << "  vendor:       " << vendor << "\n";
  s << "  OpenGL:       " << version << "\n";
  s << "  GLSL:         " << glsl_version << "\n";
  s << "  reached via:  " << platform << "\n";
  if (!device.empty()) s << "  device:       " << device << "\n";
  s << "  limits:       " << max_array_layers << " array layers, 2D textures up to "
    << max_texture_size << "x" << max_texture_size << ", 3D up to " << max_3d_texture_size
    << "^3\n";
  s << "  memory:       ";
  if (memory_bytes > 0) {
    s << describe_bytes(memory_bytes);
    if (free_bytes > 0) s << ", " << describe_bytes(free_bytes) << " free";
  } else if (free_bytes > 0) {
    s << describe_bytes(free_bytes) << " free (the total is not reported)";
  } else {
    s << "not reported by the driver";
  }
  s << "\n";
  return s.str();
}

std::string egl_error_name(int code) {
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
  char buf[32];
  std::snprintf(buf, sizeof buf, "EGL error 0x%04X", unsigned(code));
  return buf;
}

std::string gl_error_name(unsigned code) {
  switch (code) {
    case GL_NO_ERROR:
      return "GL_NO_ERROR";
    case GL_INVALID_ENUM:
      return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE:
      return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION:
      return "GL_INVALID_OPERATION";
    case GL_STACK_OVERFLOW:
      return "GL_STACK_OVERFLOW";
    case GL_STACK_UNDERFLOW:
      return "GL_STACK_UNDERFLOW";
    case GL_OUT_OF_MEMORY:
      return "GL_OUT_OF_MEMORY";
    case GL_INVALID_FRAMEBUFFER_OPERATION:
      return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_CONTEXT_LOST:
      return "GL_CONTEXT_LOST";
    default:
      break;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "GL error 0x%04X", code);
  return buf;
}

void check_gl(const char* what) {
  std::string errors;
  // glGetError returns one flag per call; a lost context may keep returning one, hence the cap.
  for (int i = 0; i < 16; ++i) {
    const GLenum e = glGetError();
    if (e == GL_NO_ERROR) break;
    errors += (errors.empty() ? "" : ", ") + gl_error_name(e);
  }
  if (errors.empty()) return;
  std::string text = errors + " after " + what;
  if (std::string log = take_debug_log(); !log.empty()) {
    while (!log.empty() && log.back() == '\n') log.pop_back();
    text += "; the driver says: " + log;
  }
  throw InternalError(text + " (a bug in lfedit or in the OpenGL driver)");
}

std::string take_debug_log() {
  Context* c = Context::current();
  return c ? c->take_debug_log() : "";
}

long long query_free_bytes() {
  Context* c = Context::current();
  return c ? free_bytes_of(*c->state_) : 0;
}

namespace {

// Compiles one stage; returns 0 and appends the log on failure, appends warnings otherwise.
GLuint compile_stage(GLenum stage, const char* stage_name, const std::string& source,
                     std::string* log) {
  const GLuint shader = glCreateShader(stage);
  const GLchar* text = source.c_str();
  const GLint length = GLint(source.size());
  glShaderSource(shader, 1, &text, &length);
  glCompileShader(shader);
  GLint ok = GL_FALSE, log_length = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &log_length);
  if (log_length > 1 && log) {
    std::string driver(size_t(log_length), '\0');
    glGetShaderInfoLog(shader, log_length, nullptr, driver.data());
    driver.resize(std::strlen(driver.c_str()));
    *log += std::string(stage_name) + " shader" + (ok ? " (warnings)" : "") + ":\n" + driver;
    if (!log->empty() && log->back() != '\n') *log += "\n";
  } else if (!ok && log) {
    *log += std::string(stage_name) + " shader: compilation failed, the driver says nothing\n";
  }
  if (!ok) {
    glDeleteShader(shader);
    return 0;
  }
  return shader;
}

}  // namespace

unsigned compile_program(const std::string& vertex_src, const std::string& fragment_src,
                         std::string* log) {
  if (log) log->clear();
  const GLuint vertex = compile_stage(GL_VERTEX_SHADER, "vertex", vertex_src, log);
  const GLuint fragment = compile_stage(GL_FRAGMENT_SHADER, "fragment", fragment_src, log);
  GLuint program = 0;
  if (vertex && fragment) {
    program = glCreateProgram();
    glAttachShader(program, vertex);
    glAttachShader(program, fragment);
    glLinkProgram(program);
    GLint ok = GL_FALSE, log_length = 0;
    glGetProgramiv(program, GL_LINK_STATUS, &ok);
    glGetProgramiv(program, GL_INFO_LOG_LENGTH, &log_length);
    if (log_length > 1 && log) {
      std::string driver(size_t(log_length), '\0');
      glGetProgramInfoLog(program, log_length, nullptr, driver.data());
      driver.resize(std::strlen(driver.c_str()));
      *log += std::string("link") + (ok ? " (warnings)" : "") + ":\n" + driver;
      if (log->back() != '\n') *log += "\n";
    } else if (!ok && log) {
      *log += "link: failed, the driver says nothing\n";
    }
    glDetachShader(program, vertex);
    glDetachShader(program, fragment);
    if (!ok) {
      glDeleteProgram(program);
      program = 0;
    }
  }
  // Deleting 0 is a no-op; a linked program keeps what it needs of its shaders.
  glDeleteShader(vertex);
  glDeleteShader(fragment);
  check_gl("compiling a shader program");
  return program;
}

const char* fullscreen_vertex_shader() {
  // Corners (-1,-1), (3,-1), (-1,3): one triangle whose clipped part is exactly the viewport,
  // so no diagonal seam runs through the image as with two triangles.
  return R"(#version 450 core
void main() {
  vec2 corner = vec2(float((gl_VertexID & 1) << 2), float((gl_VertexID & 2) << 1)) - 1.0;
  gl_Position = vec4(corner, 0.0, 1.0);
}
)";
}

void draw_fullscreen() {
  Context* c = Context::current();
  LF_CHECK(c != nullptr, "draw_fullscreen without a current lfedit GPU context");
  if (!c->state_->empty_vao) glCreateVertexArrays(1, &c->state_->empty_vao);
  glBindVertexArray(c->state_->empty_vao);
  glDrawArrays(GL_TRIANGLES, 0, 3);
}

}  // namespace lf::gpu

namespace lf {

std::string gpu_description() {
  // A context made here would replace the caller's as the current one (and leave none when it
  // goes), so the one already current is described when there is one.
  if (const gpu::Context* current = gpu::Context::current()) return current->info().describe();
  try {
    return gpu::Context::create()->info().describe();
  } catch (const Error& e) {
    return std::string("GPU: none (") + e.what() + ")\n";
  }
}

}  // namespace lf
