cmake_minimum_required(VERSION 3.22)
project(skelseg VERSION 0.1.0 LANGUAGES CXX)

# Release by default: the pipeline's budgets are set for optimised code.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SKELSEG_WERROR "Treat warnings as errors (CI turns this on)" OFF)
option(SKELSEG_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SKELSEG_BUILD_BENCH "Build the benchmarks" ON)

# Sanitizer and fuzzing builds (CI: build-asan, build-tsan; see cmake/sanitizers.cmake).
set(SKELSEG_SANITIZE "" CACHE STRING "Sanitizers for every target: address,undefined | thread | empty")
# jemalloc with transparent huge pages for what ships (skelseg, skelsegd) and the benchmarks
# that time it: src/apps/malloc_conf.cpp says why. Never with sanitizers (they own malloc).
option(SKELSEG_JEMALLOC "Link the executables and benchmarks with jemalloc" ON)
option(SKELSEG_FUZZ "Build the libFuzzer targets in fuzz/ (clang only)" OFF)
include(${CMAKE_SOURCE_DIR}/cmake/sanitizers.cmake)

list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# No imgcodecs: it pulls ~120 shared libraries (GDAL, GDCM, OpenEXR, ...) into every process,
# ~0.2 s of start-up; PNG and JPEG go through libpng and libjpeg-turbo (src/skelseg/io/decode_*).
find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d aruco)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
find_package(ZLIB REQUIRED)
find_package(TBB REQUIRED)
find_package(OpenVDB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(meshoptimizer REQUIRED CONFIG)  # mesh/simplify_mesh.cpp (Debian: libmeshoptimizer-dev)
find_package(PkgConfig REQUIRED)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
# OpenNI2 (Debian's libopenni2-dev, no CMake or pkg-config file): live capture.
find_path(OPENNI2_INCLUDE_DIR OpenNI.h PATH_SUFFIXES openni2 REQUIRED)
find_library(OPENNI2_LIBRARY NAMES OpenNI2 REQUIRED)

set(SKELSEG_WARNINGS -Wall -Wextra)
if(SKELSEG_WERROR)
  list(APPEND SKELSEG_WARNINGS -Werror)
endif()

# The library: every .cpp under src/skelseg, one algorithm per file.
file(GLOB_RECURSE SKELSEG_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/skelseg/*.cpp)
# Pipelines are data (pipelines/*.json) compiled into the binary.
file(READ ${CMAKE_SOURCE_DIR}/pipelines/scan_to_rig.json SKELSEG_PIPELINE_SCAN_TO_RIG)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/pipelines/scan_to_rig.json)
configure_file(${CMAKE_SOURCE_DIR}/src/skelseg/job/builtin_pipelines.cpp.in
  ${CMAKE_BINARY_DIR}/generated/builtin_pipelines.cpp @ONLY)
# The annotate page (web/annotate/) is plain files compiled into the binary.
foreach(web_file index.html annotate.js annotate.css)
  string(TOUPPER "${web_file}" web_var)
  string(REPLACE "." "_" web_var "${web_var}")
  file(READ ${CMAKE_SOURCE_DIR}/web/annotate/${web_file} SKELSEG_WEB_${web_var})
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/web/annotate/${web_file})
endforeach()
configure_file(${CMAKE_SOURCE_DIR}/src/skelseg/annotate/annotate_web_files.cpp.in
  ${CMAKE_BINARY_DIR}/generated/annotate_web_files.cpp @ONLY)
# Each stage's code identity, in its cache key (pipeline/stage_code_digest.h): regenerated
# when any library source changes, rewritten only when a digest does.
file(GLOB_RECURSE SKELSEG_LIB_HEADERS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/skelseg/*.h)
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/generated/stage_code_digests.cpp
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}/src
    -DOUTPUT=${CMAKE_BINARY_DIR}/generated/stage_code_digests.cpp
    -P ${CMAKE_SOURCE_DIR}/cmake/stage_code_digests.cmake
  DEPENDS ${SKELSEG_LIB_SOURCES} ${SKELSEG_LIB_HEADERS} ${CMAKE_SOURCE_DIR}/cmake/stage_code_digests.cmake
  COMMENT "Stage code digests" VERBATIM)
add_library(libskelseg STATIC ${SKELSEG_LIB_SOURCES} ${CMAKE_BINARY_DIR}/generated/builtin_pipelines.cpp
  ${CMAKE_BINARY_DIR}/generated/annotate_web_files.cpp
  ${CMAKE_BINARY_DIR}/generated/stage_code_digests.cpp)
set_target_properties(libskelseg PROPERTIES OUTPUT_NAME skelseg)
target_include_directories(libskelseg PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_compile_options(libskelseg PRIVATE ${SKELSEG_WARNINGS})
target_compile_definitions(libskelseg PUBLIC SKELSEG_VERSION="${PROJECT_VERSION}"
  SKELSEG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(libskelseg PUBLIC
  Eigen3::Eigen ${OpenCV_LIBS} TBB::tbb OpenVDB::openvdb nlohmann_json::nlohmann_json
  spdlog::spdlog PkgConfig::XXHASH TinyGLTF::TinyGLTF meshoptimizer::meshoptimizer ${OPENNI2_LIBRARY} PNG::PNG JPEG::JPEG
  ZLIB::ZLIB)
target_include_directories(libskelseg SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS} ${OPENNI2_INCLUDE_DIR})

# An OpenNI2 driver (OniDriverAPI) that serves a synthetic scan folder as a camera, so
# capture is tested end to end without hardware (tools/openni2_synth_driver/).
add_library(skelseg_synth_driver SHARED tools/openni2_synth_driver/synth_driver.cpp
  src/skelseg/io/read_image_file.cpp src/skelseg/io/decode_image.cpp src/skelseg/io/decode_png.cpp
  src/skelseg/io/decode_jpeg.cpp)
set_target_properties(skelseg_synth_driver PROPERTIES OUTPUT_NAME SkelsegSynth PREFIX lib SUFFIX .so.0
  CXX_VISIBILITY_PRESET hidden)
target_compile_options(skelseg_synth_driver PRIVATE ${SKELSEG_WARNINGS})
target_include_directories(skelseg_synth_driver PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_include_directories(skelseg_synth_driver SYSTEM PRIVATE ${OPENNI2_INCLUDE_DIR} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(skelseg_synth_driver PRIVATE opencv_core PNG::PNG JPEG::JPEG nlohmann_json::nlohmann_json)

if(SKELSEG_JEMALLOC AND NOT SKELSEG_SANITIZE)
  pkg_check_modules(JEMALLOC REQUIRED IMPORTED_TARGET jemalloc)
endif()
function(skelseg_use_jemalloc target)
  if(SKELSEG_JEMALLOC AND NOT SKELSEG_SANITIZE)
    target_sources(${target} PRIVATE ${CMAKE_SOURCE_DIR}/src/apps/malloc_conf.cpp)
    target_link_libraries(${target} PRIVATE PkgConfig::JEMALLOC)
  endif()
endfunction()

add_executable(skelseg src/apps/skelseg.cpp)
target_compile_options(skelseg PRIVATE ${SKELSEG_WARNINGS})
target_link_libraries(skelseg PRIVATE libskelseg CLI11::CLI11)
skelseg_use_jemalloc(skelseg)

# The spool daemon (src/skelseg/service/).
add_executable(skelsegd src/apps/skelsegd.cpp)
target_compile_options(skelsegd PRIVATE ${SKELSEG_WARNINGS})
target_link_libraries(skelsegd PRIVATE libskelseg CLI11::CLI11)
skelseg_use_jemalloc(skelsegd)

if(SKELSEG_BUILD_TESTS OR SKELSEG_FUZZ)
  enable_testing()
  add_subdirectory(fuzz)  # entry points (replayed by test_fuzz_regressions), fuzzers when SKELSEG_FUZZ
endif()

if(SKELSEG_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # One test executable per file in tests/, named after it.
  file(GLOB SKELSEG_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/test_*.cpp)
  add_library(skelseg_testing STATIC ${CMAKE_SOURCE_DIR}/tests/support/testing.cpp)
  target_link_libraries(skelseg_testing PUBLIC libskelseg GTest::gtest)
  target_compile_definitions(skelseg_testing PUBLIC
    SKELSEG_BINARY="$<TARGET_FILE:skelseg>" SKELSEG_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared"
    SKELSEG_SYNTH_DRIVER="$<TARGET_FILE:skelseg_synth_driver>" SKELSEG_OPENNI2_LIBRARY="${OPENNI2_LIBRARY}")
  # Our main(): a test "skipped" because its SetUpTestSuite failed is a failure in CTest, not a
  # skip (tests/support/gtest_main.cpp); a real GTEST_SKIP still shows as skipped.
  add_library(skelseg_gtest_main STATIC ${CMAKE_SOURCE_DIR}/tests/support/gtest_main.cpp)
  target_link_libraries(skelseg_gtest_main PUBLIC GTest::gtest)
  add_executable(skelseg_setup_failure_probe ${CMAKE_SOURCE_DIR}/tests/support/setup_failure_probe.cpp)
  target_link_libraries(skelseg_setup_failure_probe PRIVATE skelseg_gtest_main)
  add_executable(skelseg_setup_failure_probe_plain ${CMAKE_SOURCE_DIR}/tests/support/setup_failure_probe.cpp)
  target_link_libraries(skelseg_setup_failure_probe_plain PRIVATE GTest::gtest_main)
  target_compile_definitions(skelseg_testing PUBLIC SKELSEG_BUILD_DIR="${CMAKE_BINARY_DIR}"
    SKELSEG_CTEST="${CMAKE_CTEST_COMMAND}" SKELSEG_CMAKE="${CMAKE_COMMAND}" SKELSEG_SETUP_FAILURE_PROBE="$<TARGET_FILE:skelseg_setup_failure_probe>"
    SKELSEG_SETUP_FAILURE_PROBE_PLAIN="$<TARGET_FILE:skelseg_setup_failure_probe_plain>")
  foreach(src ${SKELSEG_TEST_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_compile_options(${name} PRIVATE ${SKELSEG_WARNINGS})
    target_link_libraries(${name} PRIVATE skelseg_testing skelseg_gtest_main)
    if(name STREQUAL "test_fuzz_regressions")
      target_link_libraries(${name} PRIVATE skelseg_fuzz_entries)
    endif()
    if(name STREQUAL "test_decode_image")  # OpenCV's imgcodecs as the judge of our codec, here only
      target_link_libraries(${name} PRIVATE opencv_imgcodecs)
    endif()
    add_dependencies(${name} skelseg skelsegd skelseg_synth_driver skelseg_setup_failure_probe
      skelseg_setup_failure_probe_plain)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  endforeach()
  # The rig-quality peer (bench/blender_bone_heat.py: Blender's bone heat) tested against
  # its own small cases; exit code 77 (no Blender) counts as skipped.
  add_test(NAME BlenderBoneHeatPeer COMMAND bash ${CMAKE_SOURCE_DIR}/bench/test_blender_bone_heat.sh)
  set_tests_properties(BlenderBoneHeatPeer PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
endif()

if(SKELSEG_BUILD_BENCH)
  file(GLOB SKELSEG_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/bench_*.cpp)
  foreach(src ${SKELSEG_BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_compile_options(${name} PRIVATE ${SKELSEG_WARNINGS})
    target_link_libraries(${name} PRIVATE libskelseg)
    skelseg_use_jemalloc(${name})
  endforeach()
endif()
