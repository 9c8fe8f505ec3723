add_library(hexcycle_hex
  quality.cpp
  elimination.cpp
  embed.cpp
  scheme.cpp
  scheme_search.cpp
  complex.cpp
  mesh_component.cpp
  lbfgs.cpp
  smooth.cpp
  split.cpp
  handle_cut.cpp
)
target_link_libraries(hexcycle_hex PUBLIC hexcycle_core hexcycle_flow PRIVATE spdlog::spdlog)
hexcycle_strict(hexcycle_hex)
