# Fuzz targets: fuzz/fuzz_<name>.c, each with its seed corpus in fuzz/corpus/<name>/
# and its dictionary in fuzz/dict/<name>.dict.
#  - Always (with the tests): fuzz_<name>_replay links the target with
#    replay_driver.c and CTest feeds it every file of the corpus, with the
#    normal compiler (and the sanitizers when PH_SANITIZE is on).
#  - PH_BUILD_FUZZERS (clang only; fuzz/run.sh sets it up): fuzz_<name> is the
#    libFuzzer binary. The library itself is then compiled with
#    -fsanitize=fuzzer-no-link,address,undefined through CMAKE_C_FLAGS.
file(GLOB PH_FUZZ_TARGETS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.c)
foreach(src ${PH_FUZZ_TARGETS})
  get_filename_component(name ${src} NAME_WE)
  string(REGEX REPLACE "^fuzz_" "" short ${name})
  if(PH_BUILD_TESTS)
    add_executable(${name}_replay ${src} ${CMAKE_CURRENT_SOURCE_DIR}/replay_driver.c)
    target_compile_options(${name}_replay PRIVATE -Wall -Wextra -ffp-contract=off)
    target_link_libraries(${name}_replay PRIVATE polyhit_static)
    add_test(NAME ${name}_corpus
             COMMAND ${name}_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${short})
  endif()
  if(PH_BUILD_FUZZERS)
    add_executable(${name} ${src})
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(${name} PRIVATE polyhit_static)
  endif()
endforeach()
