// The GPU platform layer: one headless OpenGL 4.5 core context reached through EGL, what the
// device offers, GL error checking, shader compilation and the full-screen draw.
//
// The GPU is reached through EGL: a device display where a GPU driver
// offers one (EGL_EXT_platform_device; NVIDIA, Mesa on DRM render nodes), else Mesa's
// surfaceless platform (llvmpipe on a CPU-only machine, as in CI), else the default display.
// The same code runs on all of them; no window system is involved.
//
// This header names no GL types, so that callers that do not draw need not see GL headers.
// GL object names are `unsigned` (GLuint). A file that issues GL calls itself includes
//   #define GL_GLEXT_PROTOTYPES
//   #include <GL/glcorearb.h>
// (libOpenGL, which lf_render links, exports every 4.5 core entry point).
#pragma once

#include <memory>
#include <string>

namespace lf::gpu {

// glGetIntegerv of one value (name a GLenum); needs a current context.
int gl_int(unsigned name);

// What the context runs on, read once when the context is made.
struct DeviceInfo {
  // How the display was reached: "EGL device (EGL_EXT_platform_device)", "Mesa surfaceless
  // (EGL_MESA_platform_surfaceless)" or "EGL default display".
  std::string platform;
  // For an EGL device: its DRM render node (or device file) where the driver names one, then
  // its device extensions: "/dev/dri/renderD128; extensions: EGL_EXT_device_drm ..."; else "".
  std::string device;
  std::string vendor, renderer, version, glsl_version;  // glGetString
  int max_array_layers = 0;                             // GL_MAX_ARRAY_TEXTURE_LAYERS
  int max_texture_size = 0;                             // GL_MAX_TEXTURE_SIZE
  int max_3d_texture_size = 0;                          // GL_MAX_3D_TEXTURE_SIZE
  // Total memory the driver reports (GL_NVX_gpu_memory_info); 0 when unknown (Mesa llvmpipe,
  // and GL_ATI_meminfo, which reports free memory only).
  long long memory_bytes = 0;
  // Memory free when the context was made (NVX current available, or GL_ATI_meminfo's free
  // texture memory); 0 when unknown. query_free_bytes() gives the value now.
  long long free_bytes = 0;
  bool software = false;  // a CPU rasterizer: llvmpipe, softpipe, swrast
  // Several lines of text for `lfedit info --gpu` and --explain.
  std::string describe() const;
};

// One headless OpenGL 4.5 core context, current on the thread that creates it. Make it before
// any other gpu:: call and keep it alive while GL objects made under it live (their destructors
// issue GL calls). Not copyable, not movable: GL objects and the debug callback refer to it.
class Context {
 public:
  // Tries, in order:
  //  1. each EGL device (EGL_EXT_device_enumeration + EGL_EXT_platform_device) that is not a
  //     software rasterizer; a device whose eglInitialize or context creation fails is skipped;
  //  2. Mesa's surfaceless platform (EGL_MESA_platform_surfaceless);
  //  3. software EGL devices (Mesa's EGL_MESA_device_software), which give what (2) gives;
  //  4. eglGetDisplay(EGL_DEFAULT_DISPLAY).
  // The environment variable LFEDIT_EGL_PLATFORM=device|surfaceless|default forces one kind
  // (device: any device, hardware first). Throws lf::Error "no OpenGL 4.5 core context: ..."
  // listing what each attempt said (EGL errors by name) when all fail, or when the forced one
  // is unavailable; and for any other value of LFEDIT_EGL_PLATFORM.
  static std::unique_ptr<Context> create();
  // The OpenGL context current on the calling thread, made by someone else (the window of
  // `lfedit view`, through GLFW): checked to be 4.5 core (lf::Error otherwise), its limits read,
  // the debug callback installed. It owns nothing: the window keeps the context current on this
  // thread and destroys it; make_current() only makes this object the current one again.
  // `platform` is DeviceInfo::platform ("window (GLFW, X11)").
  static std::unique_ptr<Context> adopt_current(const std::string& platform);
  ~Context();  // destroys the context; terminates the display when no other Context uses it
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  const DeviceInfo& info() const { return info_; }
  // Makes this context current on the calling thread (it is current on its creating thread
  // already; another thread must call this before issuing GL calls). Creating a second Context
  // makes that one current, and destroying the current one leaves none current: call this to
  // go back to an earlier one.
  void make_current();
  // High-severity driver messages (KHR_debug) collected since the last call, one per line.
  std::string take_debug_log();

  // The context current on this thread (made current by create() or make_current()), or null.
  static Context* current();

  struct State;  // EGL handles, the empty VAO, the debug log: defined in gpu_context.cpp

 private:
  Context();
  friend void draw_fullscreen();
  friend long long query_free_bytes();

  std::unique_ptr<State> state_;
  DeviceInfo info_;
};

// Names of EGL and GL error codes: egl_error_name(0x3009) == "EGL_BAD_MATCH",
// gl_error_name(0x0502) == "GL_INVALID_OPERATION"; an unknown code as "EGL error 0x...".
std::string egl_error_name(int code);
std::string gl_error_name(unsigned code);

// Throws lf::InternalError "GL_INVALID_OPERATION after <what>" (every pending error, by name,
// and the high-severity debug messages collected since the last check) if glGetError() reports
// anything. Called after every group of GL calls: a GL error is a bug in lfedit (or the driver),
// never the user's.
void check_gl(const char* what);

// The current context's take_debug_log(); "" without a current context.
std::string take_debug_log();

// GL_NVX_gpu_memory_info's currently available memory, or GL_ATI_meminfo's free texture
// memory, in bytes; 0 when the driver does not say.
long long query_free_bytes();

// "512.0 MiB", "1.5 GiB": byte counts in messages.
std::string describe_bytes(long long bytes);

// Compiles a vertex and a fragment shader and links them. Returns the program name, or 0 on
// failure with the driver's compile or link log in *log (each part headed by the stage), so the
// caller can report it: a second line of defence after glslang. On success *log holds the
// driver's warnings, usually "". `log` may be null.
unsigned compile_program(const std::string& vertex_src, const std::string& fragment_src,
                         std::string* log);

// A GLSL 450 core vertex shader that draws one triangle covering the viewport from gl_VertexID
// alone (no attributes, no outputs): fragment shaders work from gl_FragCoord.
const char* fullscreen_vertex_shader();
// Binds the current context's empty vertex array (core profile draws need one bound) and draws
// the full-screen triangle: glDrawArrays(GL_TRIANGLES, 0, 3). The program is the caller's.
void draw_fullscreen();

}  // namespace lf::gpu
