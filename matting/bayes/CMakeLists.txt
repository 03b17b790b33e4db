# lf_matting_bayes: known-background Bayesian matting and the automatic trimap from the plate.
add_library(lf_matting_bayes bayes.cpp bayes_array.cpp bayes_morph.cpp bayes_propagate.cpp bayes_trimap.cpp)
target_link_libraries(lf_matting_bayes PUBLIC lf_matting_core lf_lightfield PRIVATE lf_matting_core_private lf_base_private lf_warnings)
