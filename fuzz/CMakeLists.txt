# The fuzz entry points (fuzz_support.h) as a library: always built, because the normal
# test suite replays fuzz/regressions/ through them (tests/test_fuzz_regressions.cpp).
# With SKELSEG_FUZZ=ON, one libFuzzer executable per entry point, each also a CTest test
# (label "fuzz") that fuzzes for SKELSEG_FUZZ_SECONDS (default 20) from its seeds.
file(GLOB SKELSEG_FUZZ_ENTRY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
add_library(skelseg_fuzz_entries STATIC ${SKELSEG_FUZZ_ENTRY_SOURCES})
target_include_directories(skelseg_fuzz_entries PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(skelseg_fuzz_entries PRIVATE ${SKELSEG_WARNINGS})
target_link_libraries(skelseg_fuzz_entries PUBLIC libskelseg)

if(SKELSEG_FUZZ)
  foreach(src ${SKELSEG_FUZZ_ENTRY_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    if(name STREQUAL "fuzz_support" OR name STREQUAL "fuzz_images")
      continue()
    endif()
    add_executable(${name} ${CMAKE_CURRENT_SOURCE_DIR}/libfuzzer_main.cpp)
    target_compile_definitions(${name} PRIVATE SKELSEG_FUZZ_ENTRY=${name})
    target_compile_options(${name} PRIVATE ${SKELSEG_WARNINGS})
    target_link_libraries(${name} PRIVATE skelseg_fuzz_entries)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    add_test(NAME ${name} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_target.sh $<TARGET_FILE:${name}>
      ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/fuzz)
    set_tests_properties(${name} PROPERTIES LABELS fuzz TIMEOUT 900)
  endforeach()
endif()
