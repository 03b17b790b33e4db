# lf_gpu: the GPU behind a small platform layer (EGL device display, else Mesa surfaceless; GL
# errors by name), light fields in GL_TEXTURE_2D_ARRAYs, the float render target, and the
# renderer that draws a scene's generated program. GLVND's libOpenGL exports the core entry
# points, so no loader is needed.
add_library(lf_gpu gpu_context.cpp gpu_texture.cpp gpu_direct.cpp gpu_render.cpp)
target_link_libraries(lf_gpu
  PUBLIC lf_analysis
  PRIVATE lf_glsl lf_gpu_private lf_glsl_private lf_texture lf_base_private OpenGL::OpenGL
          OpenGL::EGL lf_warnings)

add_library(lf_gpu_private INTERFACE)
target_include_directories(lf_gpu_private INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
