# The ingest side of lfedit: one library per folder, each listing its sources by name. A
# folder's own headers are private to it; a folder whose private headers another library (or
# a test) needs exports them through an INTERFACE target lf_<name>_private.
#
#   base        lf_base        image I/O, geometry, the parallel loop and progress, arguments
#   texture     lf_texture     KTX2 container, S3TC decoding (below lightfield: a packed light
#                              field is decoded by the loader)
#   lightfield  lf_lightfield  the light field model, manifest, directory format, synthetic captures
#   readers     lf_readers     capture readers: HCI, grid manifest, Stanford, rig rectification
#   pack        lf_pack        tiling and S3TC encoders, `pack`, the pack benchmark
#   commands    lf_ingest_commands  `ingest`, `pack`, `bench pack`, `info` of a light field
find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d)

add_subdirectory(base)
add_subdirectory(texture)
add_subdirectory(lightfield)
add_subdirectory(readers)
add_subdirectory(pack)
add_subdirectory(commands)
