# SKELSEG_SANITIZE=address,undefined | thread: every target (library, apps, tests, fuzz
# targets) is compiled and linked with those sanitizers, and any report aborts the process
# (-fno-sanitize-recover=all), so CTest sees a failure. SKELSEG_FUZZ=ON (clang only) adds
# ASan+UBSan everywhere and libFuzzer's coverage instrumentation in the readers of outside
# data (fuzz/coverage_allowlist.txt); fuzz/CMakeLists.txt then
# links each fuzz target with -fsanitize=fuzzer. The two combine: one build dir serves both.
set(skelseg_sanitize_flags "")
if(SKELSEG_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SKELSEG_FUZZ needs clang (e.g. -DCMAKE_CXX_COMPILER=clang++-14)")
  endif()
  if(SKELSEG_SANITIZE MATCHES "thread")
    message(FATAL_ERROR "SKELSEG_FUZZ builds with address,undefined; it cannot be combined with thread")
  endif()
  set(SKELSEG_SANITIZE "address,undefined")
  list(APPEND skelseg_sanitize_flags -fsanitize=fuzzer-no-link)
  # Coverage only where outside data is read (fuzz/coverage_allowlist.txt). The path is
  # relative to the build folder (where the compiler runs), so ccache hits from clones at
  # other paths; ccache does not read the list, so its digest is in the flags too.
  set(allowlist ${CMAKE_SOURCE_DIR}/fuzz/coverage_allowlist.txt)
  file(RELATIVE_PATH allowlist_from_build ${CMAKE_BINARY_DIR} ${allowlist})
  file(MD5 ${allowlist} allowlist_md5)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${allowlist})
  set(skelseg_fuzz_coverage_flags -fsanitize-coverage-allowlist=${allowlist_from_build}
    -DSKELSEG_COVERAGE_ALLOWLIST_MD5=${allowlist_md5})
endif()
if(SKELSEG_SANITIZE)
  if(SKELSEG_SANITIZE MATCHES "thread" AND SKELSEG_SANITIZE MATCHES "address")
    message(FATAL_ERROR "SKELSEG_SANITIZE: thread and address cannot be combined")
  endif()
  list(APPEND skelseg_sanitize_flags -fsanitize=${SKELSEG_SANITIZE} -fno-sanitize-recover=all
    -fno-omit-frame-pointer -g1)
  if(SKELSEG_SANITIZE MATCHES "undefined")
    # Third-party header exemptions (tests/sanitizers/ubsan_ignorelist.txt); relative path and
    # digest for ccache, as for the coverage allowlist.
    set(ignorelist ${CMAKE_SOURCE_DIR}/tests/sanitizers/ubsan_ignorelist.txt)
    file(RELATIVE_PATH ignorelist_from_build ${CMAKE_BINARY_DIR} ${ignorelist})
    file(MD5 ${ignorelist} ignorelist_md5)
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${ignorelist})
    list(APPEND skelseg_sanitize_compile_flags -fsanitize-ignorelist=${ignorelist_from_build}
      -DSKELSEG_UBSAN_IGNORELIST_MD5=${ignorelist_md5})
  endif()
  # -O1 (after the build type's -O3, so it wins): sanitized Eigen-heavy files compile 3-5x
  # faster than at -O3, which keeps CI's sanitizer builds within budget.
  add_compile_options(-O1)
  add_compile_options(${skelseg_sanitize_flags} ${skelseg_fuzz_coverage_flags} ${skelseg_sanitize_compile_flags})
  add_link_options(${skelseg_sanitize_flags})
  # SKELSEG_TSAN_TBB_DIR: a ThreadSanitizer-instrumented libtbb (scripts/build_tsan_tbb.sh)
  # that every executable of this build loads, through DT_RPATH (searched for the
  # executable's libraries and theirs: OpenVDB's libtbb too). Not LD_LIBRARY_PATH: that would
  # also reach the uninstrumented tools the tests run (vdb_print), which cannot load it.
  if(SKELSEG_TSAN_TBB_DIR)
    add_link_options(-Wl,--disable-new-dtags -Wl,-rpath,${SKELSEG_TSAN_TBB_DIR})
  endif()
  # Tests read this to shrink their biggest synthetic cases (sanitizers run 2-15x slower).
  add_compile_definitions(SKELSEG_SANITIZER_BUILD=1)
  message(STATUS "skelseg: sanitizers ${SKELSEG_SANITIZE} (${skelseg_sanitize_flags})")
endif()
