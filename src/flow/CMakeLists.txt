# Generic solver: std only, knows nothing of meshes.
add_library(hexcycle_flow
  maxflow.cpp
  planar_cut.cpp
  push_relabel.cpp
)
target_include_directories(hexcycle_flow PUBLIC ${PROJECT_SOURCE_DIR}/src)
hexcycle_strict(hexcycle_flow)
