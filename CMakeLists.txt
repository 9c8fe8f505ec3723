cmake_minimum_required(VERSION 3.20)
project(hexcycle VERSION 0.1.0 LANGUAGES CXX)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_BINARY_DIR)
  message(FATAL_ERROR "In-source builds are not supported: use cmake -B build")
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HEXCYCLE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HEXCYCLE_BUILD_TESTS "Build the doctest suites" ON)
option(HEXCYCLE_BUILD_BENCH "Build the benchmarks in bench/" ON)

find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(ZLIB REQUIRED)  # zlib-compressed VTU arrays (Debian zlib1g-dev)

if(HEXCYCLE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Strict warnings for our own targets only.
function(hexcycle_strict target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wimplicit-fallthrough -Werror)
  # GCC 12 reports false -Wrestrict errors inside libstdc++ string concatenation at -O2/-O3
  # (GCC bug 105329); keep it a warning-free build without hiding our own code.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -Wno-restrict)
  endif()
endfunction()

add_subdirectory(src/core)
add_subdirectory(src/matching)
add_subdirectory(src/flow)
add_subdirectory(src/surface)
add_subdirectory(src/hex)
add_subdirectory(src/pipeline)
add_subdirectory(src/io)
add_subdirectory(src/cli)

if(HEXCYCLE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HEXCYCLE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
