// Preloaded (LD_PRELOAD) into the sanitized test processes and fuzzers, never into lfedit itself
// or the servers the tests start (issue 22). A dlclose that keeps the library mapped: Mesa's EGL
// unloads its driver (swrast_dri.so) at eglTerminate, after which LeakSanitizer, reporting at
// exit, can no longer name the module a driver allocation came from, and a suppression by library
// name (tests/fuzz/lsan.supp) cannot match it. With every library kept until exit each leak is
// attributed to the library that made it, so the suppressions name libraries and nothing broader.
//
// Built without sanitizers (tests/CMakeLists.txt): it is loaded before the sanitizer runtime has
// started. Returning 0 is what dlclose returns on success; the handle stays valid, which no
// caller can tell from a library that was merely still in use by another handle.
extern "C" __attribute__((visibility("default"))) int dlclose(void* handle) {
  (void)handle;
  return 0;
}
