find_package(doctest REQUIRED)

# doctest's main, built once and linked into every suite.
add_library(hexcycle_test_main OBJECT test_main.cpp)
target_link_libraries(hexcycle_test_main PRIVATE doctest::doctest)

# One doctest executable per module; ctest runs each as one test.
function(hexcycle_test name)
  add_executable(${name}_test ${name}_test.cpp $<TARGET_OBJECTS:hexcycle_test_main>)
  target_link_libraries(${name}_test PRIVATE ${ARGN} doctest::doctest)
  target_compile_definitions(${name}_test PRIVATE HEXCYCLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" HEXCYCLE_BINARY="$<TARGET_FILE:hexcycle>")
  hexcycle_strict(${name}_test)
  add_test(NAME ${name} COMMAND ${name}_test ${${name}_args})
endfunction()

hexcycle_test(core hexcycle_core)
hexcycle_test(handles hexcycle_core)
# The triangle input takes most of a minute to mesh: label heavy.
set(handle_cut_heavy_cases "*from?triangles*")
set(handle_cut_args --test-case-exclude=${handle_cut_heavy_cases})
hexcycle_test(handle_cut hexcycle_io)
add_dependencies(handle_cut_test hexcycle)
add_test(NAME handle_cut_heavy COMMAND handle_cut_test --test-case=${handle_cut_heavy_cases})
set_tests_properties(handle_cut_heavy PROPERTIES LABELS heavy)
hexcycle_test(quality hexcycle_hex nlohmann_json::nlohmann_json)
add_dependencies(quality_test hexcycle)
hexcycle_test(smooth hexcycle_hex)
hexcycle_test(job hexcycle_io)
hexcycle_test(groups hexcycle_io)
hexcycle_test(job_schema hexcycle_io)
add_dependencies(job_schema_test hexcycle)
add_dependencies(job_test hexcycle)
hexcycle_test(flow hexcycle_io hexcycle_flow)
add_dependencies(flow_test hexcycle)
hexcycle_test(render hexcycle_io)
hexcycle_test(io hexcycle_io)
add_dependencies(io_test hexcycle)
hexcycle_test(surface hexcycle_surface)
hexcycle_test(assembly_cancel hexcycle_io)
hexcycle_test(assembly_refine hexcycle_io)
hexcycle_test(collapse hexcycle_surface)
hexcycle_test(pair hexcycle_surface)
hexcycle_test(merge hexcycle_surface)
hexcycle_test(coarsen hexcycle_surface)
hexcycle_test(remesh hexcycle_surface)
hexcycle_test(hex hexcycle_pipeline)
hexcycle_test(split hexcycle_hex hexcycle_surface)
add_test(NAME split_timing COMMAND split_test --no-skip --test-case=*timing*)
set_tests_properties(split_timing PROPERTIES LABELS long)
hexcycle_test(hex_parts hexcycle_io)
hexcycle_test(scheme_search hexcycle_io)
hexcycle_test(mesh_component hexcycle_io)
# Two halves of about equal time, so that ctest -j2 runs them side by side (the sanitizer run's
# longest suite otherwise).
set(pipeline_hex_b_cases "radial?sphere?seed*,*triangle?ball*,*auto?pillow?for?quality:?tried*,*valence?retry?for?quality*")
# The two longest cases (about 70 s in Release, four times that under ASan) have label `heavy`:
# in the default suite, left out of .ci/run's sanitizer pass to keep CI within its time.
set(pipeline_hex_heavy_cases "random?radial?spheres*,Gmsh?quad?boss:?curved*")
set(pipeline_hex_args --test-case-exclude=${pipeline_hex_b_cases},${pipeline_hex_heavy_cases})
hexcycle_test(pipeline_hex hexcycle_io)
add_test(NAME pipeline_hex_b COMMAND pipeline_hex_test --test-case=${pipeline_hex_b_cases})
add_test(NAME pipeline_hex_heavy COMMAND pipeline_hex_test --test-case=${pipeline_hex_heavy_cases})
set_tests_properties(pipeline_hex_heavy PROPERTIES LABELS heavy)
add_test(NAME pipeline_hex_long COMMAND pipeline_hex_test --no-skip --test-case=*parts*,*sweep*,*seed?1?kept*,*off?keeps?the?plain*)
set_tests_properties(pipeline_hex_long PROPERTIES LABELS long)
add_dependencies(hex_test hexcycle)
hexcycle_test(pipeline hexcycle_pipeline)
hexcycle_test(assembly hexcycle_io)
hexcycle_test(matching hexcycle_matching)
hexcycle_test(bmatch_json hexcycle_io)
add_dependencies(bmatch_json_test hexcycle)
# Files we write must load in Gmsh and meshio (Debian's python3-gmsh, python3-meshio under /usr/bin/python3).
find_program(HEXCYCLE_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(HEXCYCLE_SYSTEM_PYTHON)
  add_test(NAME external_tools COMMAND ${HEXCYCLE_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/external_tools_test.py $<TARGET_FILE:hexcycle> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/external_tools)
  set_tests_properties(external_tools PROPERTIES LABELS external SKIP_RETURN_CODE 77)
  # report.html in headless Chromium (Debian's chromium): loads cleanly, shows table, charts, cut view.
  add_test(NAME report_page COMMAND ${HEXCYCLE_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/report_page_test.py $<TARGET_FILE:hexcycle> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/report_page)
  set_tests_properties(report_page PROPERTIES LABELS external SKIP_RETURN_CODE 77)
endif()
# The outputs of a small set of cases against golden files (tools/same_outputs.py; numbers within
# 1e-9 relative): a change that alters a mesh, a surface or a report fails here. After a change
# that is meant to alter them: python3 tools/same_outputs.py record --bin build/hexcycle --golden tests/data/golden
if(HEXCYCLE_SYSTEM_PYTHON)
  add_test(NAME same_outputs COMMAND ${HEXCYCLE_SYSTEM_PYTHON} ${PROJECT_SOURCE_DIR}/tools/same_outputs.py check
           --bin $<TARGET_FILE:hexcycle> --golden ${CMAKE_CURRENT_SOURCE_DIR}/data/golden)
endif()
# The fuzz harness (tests/fuzz/fuzz.cpp): mutated inputs of every reader, jobs, bmatch and DIMACS;
# its short run is part of the suite (and of the sanitizer run), a long one is run by hand:
# build-asan/tests/hexcycle_fuzz --cases 100000 --corpus tests/fuzz/corpus
add_executable(hexcycle_fuzz fuzz/fuzz.cpp)
target_link_libraries(hexcycle_fuzz PRIVATE hexcycle_io spdlog::spdlog)
target_compile_definitions(hexcycle_fuzz PRIVATE HEXCYCLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
hexcycle_strict(hexcycle_fuzz)
add_test(NAME fuzz_short COMMAND hexcycle_fuzz --cases 300 --seed 1 --corpus ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus)
# `cmake --install` into a fresh prefix: the installed executable prints its version and runs the
# default job from the installed configs (share/hexcycle), found from its own path.
add_test(NAME install COMMAND sh -c "rm -rf install_test && ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix install_test > /dev/null && \
install_test/bin/hexcycle --version | grep -qx 'hexcycle ${PROJECT_VERSION}' && test -f install_test/share/man/man1/hexcycle.1 && \
test -f install_test/share/hexcycle/configs/job.schema.json && mkdir -p install_test/run && cd install_test/run && \
../bin/hexcycle run -o out > log 2>&1 && grep -q 'job .*/install_test/share/hexcycle/configs/default.json' log && test -f out/report.json"
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
# hexcycle batch and compare through the executable (tests/batch_test.py, one case per test): shards
# merged, -j 2 and SIGKILL-and-resume against an uninterrupted run, bad inputs, failures and time
# limits, the SLURM script, compare's findings; `batch_golden` compares a small batch with
# tests/golden by `hexcycle compare`. After a change meant to alter those outputs:
# python3 tests/batch_test.py build/hexcycle . /tmp/golden record-golden
hexcycle_test(batch hexcycle_io)
if(HEXCYCLE_SYSTEM_PYTHON)
  foreach(case shards kill errors failures slurm compare golden)
    add_test(NAME batch_${case} COMMAND ${HEXCYCLE_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/batch_test.py $<TARGET_FILE:hexcycle>
             ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/batch ${case})
  endforeach()
endif()
# The longest suites first, so that ctest -j packs the others beside them even on a fresh build
# tree (with no timings of an earlier run): relative costs, as measured under the sanitizers.
set_tests_properties(pipeline_hex pipeline_hex_b PROPERTIES COST 400)
set_tests_properties(mesh_component PROPERTIES COST 300)
set_tests_properties(scheme_search PROPERTIES COST 200)
set_tests_properties(pipeline_hex_heavy job collapse hex_parts assembly_cancel PROPERTIES COST 100)
