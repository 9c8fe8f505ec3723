# Benchmarks print figures; they are never part of ctest pass/fail.
add_executable(core_bench core_bench.cpp)
target_link_libraries(core_bench PRIVATE hexcycle_core)
hexcycle_strict(core_bench)

add_executable(smooth_bench smooth_bench.cpp)
target_link_libraries(smooth_bench PRIVATE hexcycle_hex)
hexcycle_strict(smooth_bench)

add_executable(bmatch_bench bmatch_bench.cpp)
target_link_libraries(bmatch_bench PRIVATE hexcycle_matching)
hexcycle_strict(bmatch_bench)
find_package(lemon QUIET)
if(lemon_FOUND OR LEMON_FOUND)
  target_compile_definitions(bmatch_bench PRIVATE HEXCYCLE_HAVE_LEMON)
  # LEMON 1.3 uses std::allocator::construct, removed in C++20.
  set_target_properties(bmatch_bench PROPERTIES CXX_STANDARD 17)
  target_include_directories(bmatch_bench SYSTEM PRIVATE ${LEMON_INCLUDE_DIRS})
  target_link_libraries(bmatch_bench PRIVATE ${LEMON_LIBRARIES})
endif()

add_executable(hex_bench hex_bench.cpp)
target_link_libraries(hex_bench PRIVATE hexcycle_pipeline)
hexcycle_strict(hex_bench)

add_executable(surface_bench surface_bench.cpp)
target_link_libraries(surface_bench PRIVATE hexcycle_io hexcycle_surface hexcycle_core)
target_compile_definitions(surface_bench PRIVATE HEXCYCLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
hexcycle_strict(surface_bench)

add_executable(assembly_bench assembly_bench.cpp)
target_link_libraries(assembly_bench PRIVATE hexcycle_pipeline spdlog::spdlog)
hexcycle_strict(assembly_bench)

add_executable(flow_bench flow_bench.cpp)
target_link_libraries(flow_bench PRIVATE hexcycle_flow)
hexcycle_strict(flow_bench)
if(lemon_FOUND OR LEMON_FOUND)
  target_compile_definitions(flow_bench PRIVATE HEXCYCLE_HAVE_LEMON)
  set_target_properties(flow_bench PROPERTIES CXX_STANDARD 17)
  # GCC 12 flags SmartDigraph::addNode's value-initialised NodeT as maybe uninitialised.
  target_compile_options(flow_bench PRIVATE -Wno-maybe-uninitialized)
  target_include_directories(flow_bench SYSTEM PRIVATE ${LEMON_INCLUDE_DIRS})
  target_link_libraries(flow_bench PRIVATE ${LEMON_LIBRARIES})
endif()

add_executable(planar_cut_bench planar_cut_bench.cpp)
target_link_libraries(planar_cut_bench PRIVATE hexcycle_flow hexcycle_core)
hexcycle_strict(planar_cut_bench)
