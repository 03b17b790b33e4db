# lf_lang: the compositing language's front end, from scene text to a checked, folded IR.
# glslang checks every GLSL body when a scene loads (and generated programs for the GPU).
add_library(lf_lang lexer.cpp parser.cpp syntax.cpp diagnostics.cpp checker.cpp ir.cpp scene.cpp
            glsl_check.cpp)
target_link_libraries(lf_lang
  PUBLIC lf_base
  PRIVATE lf_lang_private glslang::glslang glslang::glslang-default-resource-limits lf_warnings)

# ir.hpp, glsl_check.hpp, and the front end's own headers (for its tests).
add_library(lf_lang_private INTERFACE)
target_include_directories(lf_lang_private INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
