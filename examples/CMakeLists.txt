# The examples, built against an INSTALLED polyhit:
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=/where/polyhit/is/installed
#   cmake --build build-examples
# polyhit::polyhit is the shared library (or the static one when only that was
# installed); polyhit::polyhit_static is always the static one.
cmake_minimum_required(VERSION 3.20)
project(polyhit_examples LANGUAGES C)

find_package(polyhit CONFIG REQUIRED)

foreach(name lecture_steps readme_example trace_mesh halfspace_figure)
  add_executable(${name} ${name}.c)
  target_link_libraries(${name} PRIVATE polyhit::polyhit)
endforeach()

target_link_libraries(halfspace_figure PRIVATE m)

add_executable(lecture_steps_static lecture_steps.c)
target_link_libraries(lecture_steps_static PRIVATE polyhit::polyhit_static)
