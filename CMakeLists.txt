cmake_minimum_required(VERSION 3.20)
project(polyhit VERSION 0.1.0 LANGUAGES C)

# Options. Zero-surprise defaults: release build, both library kinds, tests on.
option(PH_BUILD_SHARED   "Build the shared library"                  ON)
option(PH_BUILD_TESTS    "Build the tests and register them with CTest" ON)
option(PH_BUILD_TOOLS    "Build the polyhit command-line tool"        ON)
option(PH_WERROR         "Treat warnings in src/ as errors"           OFF)
option(PH_SANITIZE       "Build with address and undefined sanitizers" OFF)
option(PH_FORCE_SCALAR   "Never select SIMD kernels at run time"      OFF)
option(PH_USE_OPENMP     "Use OpenMP for batch queries and builds"    ON)
option(PH_BUILD_BENCH    "Build the benchmark programs in bench/"     ON)
option(PH_BUILD_FUZZERS  "Build the libFuzzer targets in fuzz/ (clang)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

include(GNUInstallDirs)

if(PH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings for the library's own sources (STYLE.md: src/ is held to -Wconversion).
set(PH_SRC_WARNINGS -Wall -Wextra -Wshadow -Wstrict-prototypes -Wmissing-prototypes
    -Wvla -Wconversion -Wno-sign-conversion)
if(PH_WERROR)
  list(APPEND PH_SRC_WARNINGS -Werror)
endif()
# Shared edges must round identically in every face that uses them: no FMA
# contraction anywhere in the library (DESIGN.md, "The robust path").
set(PH_FP_FLAGS -ffp-contract=off -fno-fast-math)

find_package(PNG)
if(PH_USE_OPENMP)
  find_package(OpenMP COMPONENTS C)
endif()

file(GLOB PH_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/src/core/*.c
  ${CMAKE_CURRENT_SOURCE_DIR}/src/geom/*.c
  ${CMAKE_CURRENT_SOURCE_DIR}/src/accel/*.c
  ${CMAKE_CURRENT_SOURCE_DIR}/src/scene/*.c
  ${CMAKE_CURRENT_SOURCE_DIR}/src/io/*.c
  ${CMAKE_CURRENT_SOURCE_DIR}/src/render/*.c)

# SIMD kernels: each ISA file is compiled for its own target and chosen at run
# time. Never -mfma: edge functions and projections must round as the scalar
# kernel does (DESIGN.md, "The robust path").
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64" AND CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  set(PH_HAVE_X86_KERNELS ON)
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/accel/bvh_wide_avx2.c
    PROPERTIES COMPILE_OPTIONS "-mavx2;-mno-fma")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/accel/bvh_wide_avx512.c
    PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx512vl;-mavx512dq;-mavx2;-mno-fma")
endif()

# One object library, compiled once, packaged as static and shared.
add_library(polyhit_obj OBJECT ${PH_SOURCES})
target_include_directories(polyhit_obj
  PUBLIC  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(polyhit_obj PRIVATE PH_BUILDING_LIBRARY)
target_compile_options(polyhit_obj PRIVATE ${PH_SRC_WARNINGS} ${PH_FP_FLAGS})
set_target_properties(polyhit_obj PROPERTIES C_VISIBILITY_PRESET hidden)
if(PH_FORCE_SCALAR)
  target_compile_definitions(polyhit_obj PRIVATE PH_FORCE_SCALAR=1)
endif()
if(PH_HAVE_X86_KERNELS)
  target_compile_definitions(polyhit_obj PRIVATE PH_HAVE_X86_KERNELS=1)
endif()
if(PNG_FOUND)
  target_compile_definitions(polyhit_obj PRIVATE PH_HAVE_PNG=1)
  target_include_directories(polyhit_obj PRIVATE ${PNG_INCLUDE_DIRS})
endif()
if(OpenMP_C_FOUND)
  target_compile_options(polyhit_obj PRIVATE ${OpenMP_C_FLAGS})
  target_compile_definitions(polyhit_obj PRIVATE PH_HAVE_OPENMP=1)
endif()

set(PH_LINK_LIBS m)
if(PNG_FOUND)
  list(APPEND PH_LINK_LIBS ${PNG_LIBRARIES})
endif()
if(OpenMP_C_FOUND)
  list(APPEND PH_LINK_LIBS OpenMP::OpenMP_C)
endif()

add_library(polyhit_static STATIC $<TARGET_OBJECTS:polyhit_obj>)
set_target_properties(polyhit_static PROPERTIES OUTPUT_NAME polyhit EXPORT_NAME polyhit_static)
target_include_directories(polyhit_static PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_definitions(polyhit_static INTERFACE PH_STATIC)
target_link_libraries(polyhit_static PUBLIC ${PH_LINK_LIBS})
set(PH_INSTALL_TARGETS polyhit_static)

if(PH_BUILD_SHARED)
  add_library(polyhit_shared SHARED $<TARGET_OBJECTS:polyhit_obj>)
  set_target_properties(polyhit_shared PROPERTIES OUTPUT_NAME polyhit EXPORT_NAME polyhit
    VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
  target_include_directories(polyhit_shared PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(polyhit_shared PRIVATE ${PH_LINK_LIBS})
  list(APPEND PH_INSTALL_TARGETS polyhit_shared)
endif()

if(PH_BUILD_TOOLS)
  file(GLOB PH_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/polyhit/*.c)
  add_executable(polyhit_cli ${PH_TOOL_SOURCES})
  set_target_properties(polyhit_cli PROPERTIES OUTPUT_NAME polyhit)
  target_include_directories(polyhit_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tools/polyhit)
  target_compile_options(polyhit_cli PRIVATE -Wall -Wextra -Wshadow -Wvla ${PH_FP_FLAGS})
  target_link_libraries(polyhit_cli PRIVATE polyhit_static)
  install(TARGETS polyhit_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  # A figure of docs/gallery.md that is not a shading mode (examples/ builds it too).
  add_executable(halfspace_figure examples/halfspace_figure.c)
  target_compile_options(halfspace_figure PRIVATE -Wall -Wextra ${PH_FP_FLAGS})
  target_link_libraries(halfspace_figure PRIVATE polyhit_static m)
endif()

# Benchmarks are programs, never tests: they print timings and assert nothing.
# Each bench/<name>.c is one program; they may use internal headers under src/.
if(PH_BUILD_BENCH)
  file(GLOB PH_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.c)
  # bench/embree_compare.c needs Embree 3 (Debian: libembree-dev); optional.
  find_package(embree 3 CONFIG QUIET)
  if(NOT embree_FOUND)
    find_package(PkgConfig QUIET)
    if(PkgConfig_FOUND)
      pkg_check_modules(PH_EMBREE QUIET IMPORTED_TARGET embree3)
    endif()
  endif()
  if(NOT embree_FOUND AND NOT PH_EMBREE_FOUND)
    list(REMOVE_ITEM PH_BENCH_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/bench/embree_compare.c)
    message(STATUS "Embree 3 not found: bench/embree_compare is not built")
  endif()
  foreach(src ${PH_BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
    target_compile_options(${name} PRIVATE -Wall -Wextra ${PH_FP_FLAGS})
    target_link_libraries(${name} PRIVATE polyhit_static)
    if(OpenMP_C_FOUND)
      target_compile_options(${name} PRIVATE ${OpenMP_C_FLAGS})
    endif()
    if(name STREQUAL "embree_compare")
      if(embree_FOUND)
        target_link_libraries(${name} PRIVATE embree)
      else()
        target_link_libraries(${name} PRIVATE PkgConfig::PH_EMBREE)
      endif()
    endif()
  endforeach()
endif()

# Installation: headers, libraries, pkg-config file, CMake package.
install(DIRECTORY include/polyhit DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS ${PH_INSTALL_TARGETS} EXPORT polyhitTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT polyhitTargets NAMESPACE polyhit:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/polyhit)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/polyhitConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/polyhitConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/polyhit)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/polyhitConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/polyhitConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/polyhitConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/polyhit)
set(PH_PC_LIBS_PRIVATE "-lm")
if(PNG_FOUND)
  set(PH_PC_REQUIRES_PRIVATE "libpng")
endif()
if(OpenMP_C_FOUND)
  set(PH_PC_LIBS_PRIVATE "${PH_PC_LIBS_PRIVATE} ${OpenMP_C_FLAGS}")
endif()
# The .pc file finds the prefix from its own location, so that an installation
# moved elsewhere, or made with `cmake --install --prefix DIR`, stays usable.
if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}")
  set(PH_PC_PREFIX "${CMAKE_INSTALL_PREFIX}")
else()
  file(RELATIVE_PATH PH_PC_UP "/prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/prefix")
  string(REGEX REPLACE "/$" "" PH_PC_UP "${PH_PC_UP}")
  set(PH_PC_PREFIX "\${pcfiledir}/${PH_PC_UP}")
endif()
foreach(kind LIBDIR INCLUDEDIR)
  if(IS_ABSOLUTE "${CMAKE_INSTALL_${kind}}")
    set(PH_PC_${kind} "${CMAKE_INSTALL_${kind}}")
  else()
    set(PH_PC_${kind} "\${prefix}/${CMAKE_INSTALL_${kind}}")
  endif()
endforeach()
configure_file(cmake/polyhit.pc.in ${CMAKE_CURRENT_BINARY_DIR}/polyhit.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/polyhit.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

if(PH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PH_BUILD_TESTS OR PH_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
