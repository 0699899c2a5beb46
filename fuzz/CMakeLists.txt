# libFuzzer entry points for the parsers (see scripts/fuzz.sh, which builds
# this folder with clang into build-fuzz and runs every fuzzer for a while).
#
#   CXX=clang++-14 cmake -S fuzz -B build-fuzz -G Ninja
#
# The library is built from the main project, instrumented the same way, so
# that a crash inside a reader shows up with its real stack.
cmake_minimum_required(VERSION 3.20)
project(shellmorph_fuzz LANGUAGES CXX)

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "libFuzzer needs clang (got ${CMAKE_CXX_COMPILER_ID}); see scripts/fuzz.sh")
endif()
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

# Every object gets coverage and the sanitizers; only the fuzzers get
# libFuzzer's main(). UBSan findings abort, so the fuzzer sees them.
set(sanitizers -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
add_compile_options(${sanitizers} -fsanitize=fuzzer-no-link)
# As in scripts/sanitize.sh: Eigen must allocate as the prebuilt Ceres does.
add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
add_link_options(${sanitizers})

set(SHELLMORPH_BUILD_TESTS OFF CACHE BOOL "" FORCE)
set(SHELLMORPH_BUILD_BENCH OFF CACHE BOOL "" FORCE)
add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/.. shellmorph EXCLUDE_FROM_ALL)

foreach(name pin_list handle_list mesh_reader)
  add_executable(fuzz_${name} ${name}_fuzzer.cpp)
  target_link_libraries(fuzz_${name} PRIVATE shellmorph_lib)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
