add_library(hexcycle_surface
  quadrangulate.cpp
  cancel.cpp assembly_cancel.cpp collapse.cpp regions.cpp
  density.cpp
  refine_model.cpp
  decompose.cpp
  layout.cpp
  refine.cpp
  sparsify.cpp remesh.cpp pair.cpp merge.cpp
  tri_surface.cpp
  assembly_refine.cpp assembly_bmatch.cpp
  handle_parity.cpp
  project.cpp quad_soup.cpp coarsen.cpp
)
target_link_libraries(hexcycle_surface PUBLIC hexcycle_core hexcycle_matching PRIVATE spdlog::spdlog)
hexcycle_strict(hexcycle_surface)
