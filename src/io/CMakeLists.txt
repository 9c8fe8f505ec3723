add_library(hexcycle_io
  atomic_file.cpp
  byte_reader.cpp
  input_file.cpp
  json_text.cpp
  line_reader.cpp
  obj.cpp
  off.cpp
  stl.cpp
  ply.cpp
  msh.cpp
  msh_write.cpp
  vtk_legacy.cpp
  text_scanner.cpp
  hex_io.cpp
  hex_vtk.cpp
  vtu.cpp
  hex_vtu.cpp
  hex_msh.cpp
  hex_medit.cpp
  surface_io.cpp
  model.cpp
  chords_json.cpp
  job.cpp
  job_json.cpp
  dimacs.cpp
  bmatch_json.cpp
  png.cpp
  render.cpp
  pictures.cpp
  hex_pictures.cpp
  report_html.cpp
  report_json.cpp
  run_job.cpp
  batch.cpp
  compare.cpp
)
target_link_libraries(hexcycle_io PUBLIC hexcycle_core hexcycle_hex hexcycle_pipeline hexcycle_matching hexcycle_flow nlohmann_json::nlohmann_json PRIVATE spdlog::spdlog ZLIB::ZLIB)
hexcycle_strict(hexcycle_io)
# The readers, writers and the job share nlohmann-json and spdlog: one translation unit
# compiles in about a third of the time the files take one by one.
set_target_properties(hexcycle_io PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
