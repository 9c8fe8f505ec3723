add_library(hexcycle_core
  edge_pairs.cpp
  poly_mesh.cpp
  surface_mesh.cpp
  topology.cpp
  chords.cpp
  shapes.cpp
  assembly.cpp
  handles.cpp
  progress.cpp
)
# core/version.h: the version of project(), written once there.
configure_file(version.h.in ${PROJECT_BINARY_DIR}/generated/core/version.h @ONLY)
target_include_directories(hexcycle_core PUBLIC ${PROJECT_SOURCE_DIR}/src ${PROJECT_BINARY_DIR}/generated)
hexcycle_strict(hexcycle_core)
