add_executable(hexcycle
  main.cpp
  cmd_chords.cpp
  cmd_shape.cpp
  cmd_quality.cpp
  cmd_maxflow.cpp
  cmd_bmatch.cpp
  cmd_render.cpp
  cmd_run.cpp
  cmd_mesh.cpp
  cmd_defaults.cpp
  cmd_batch.cpp
  cmd_compare.cpp
)
target_link_libraries(hexcycle PRIVATE hexcycle_io hexcycle_pipeline hexcycle_hex hexcycle_core CLI11::CLI11 spdlog::spdlog)
hexcycle_strict(hexcycle)
target_compile_definitions(hexcycle PRIVATE HEXCYCLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(hexcycle PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# Every command includes CLI11 (header-only) and nlohmann-json; as one translation unit the
# target compiles in about a sixth of the time it takes file by file.
set_target_properties(hexcycle PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)

# `cmake --install build --prefix P`: P/bin/hexcycle, the example jobs and bundled models (the
# default job finds them from P/bin), the man page.
install(TARGETS hexcycle RUNTIME DESTINATION bin)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/configs ${PROJECT_SOURCE_DIR}/models DESTINATION share/hexcycle)
install(FILES ${PROJECT_SOURCE_DIR}/docs/hexcycle.1 DESTINATION share/man/man1)
