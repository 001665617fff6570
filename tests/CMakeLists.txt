# One executable per area (tests/test_<area>.c), each registered with CTest.
# Tests link the static library so they can also check internal kernels.
find_package(Threads REQUIRED) # test_scene_threads uses POSIX threads
file(GLOB PH_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.c)
foreach(src ${PH_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
  target_compile_options(${name} PRIVATE -Wall -Wextra -ffp-contract=off)
  target_compile_definitions(${name} PRIVATE PH_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
                                             PH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE polyhit_static Threads::Threads)
  add_test(NAME ${name} COMMAND ${name})
endforeach()

# Tests that drive the command-line tool are shell scripts: tests/cli_<name>.sh.
if(PH_BUILD_TOOLS)
  file(GLOB PH_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli_*.sh)
  foreach(script ${PH_CLI_TESTS})
    get_filename_component(name ${script} NAME_WE)
    add_test(NAME ${name} COMMAND bash ${script} $<TARGET_FILE:polyhit_cli> ${CMAKE_CURRENT_SOURCE_DIR})
  endforeach()
endif()

# The installed package: cmake --install into a temporary prefix, then examples/
# built against it with find_package(polyhit) and with pkg-config.
if(NOT PH_SANITIZE)
  set(PH_INSTALL_TEST_FLAGS "")
else()
  set(PH_INSTALL_TEST_FLAGS "-fsanitize=address,undefined")
endif()
add_test(NAME install_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
          ${CMAKE_C_COMPILER} "${PH_INSTALL_TEST_FLAGS}")
# It installs the whole build: run it after everything else is built and alone.
set_tests_properties(install_test PROPERTIES RUN_SERIAL TRUE)

# The scene tests again on the scalar reference kernels (PH_FORCE_SCALAR=1), so
# that every traversal path passes the same suite.
foreach(name test_scene_api test_scene_bvh test_scene_watertight test_accel_simd)
  add_test(NAME ${name}_scalar COMMAND ${name})
  set_tests_properties(${name}_scalar PROPERTIES ENVIRONMENT "PH_FORCE_SCALAR=1")
endforeach()
