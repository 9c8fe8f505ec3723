# The stages wired for one component: typed options, the attempt ladders; nothing of files or JSON.
add_library(hexcycle_pipeline
  options.cpp
  limits.cpp
  surface_report.cpp
  coarse_candidates.cpp
  surface_stage.cpp
  hex_stage.cpp
  component.cpp
  assembly.cpp
)
target_link_libraries(hexcycle_pipeline PUBLIC hexcycle_core hexcycle_surface hexcycle_hex PRIVATE spdlog::spdlog)
hexcycle_strict(hexcycle_pipeline)
