cmake_minimum_required(VERSION 3.20)
project(shellmorph VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SHELLMORPH_BUILD_TESTS "Build the GoogleTest suite" ON)

# Every dependency is a Debian bookworm package (scripts/install-deps.sh).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)           # also brings SuiteSparse::CHOLMOD
find_package(TinyGLTF REQUIRED)
find_package(OpenMesh REQUIRED)
find_package(CGAL REQUIRED)
find_package(LAPACK REQUIRED)           # and BLAS: OpenBLAS, the numeric factorization's
find_package(PNG REQUIRED)              # preview contact sheets
find_package(nlohmann_json 3 REQUIRED)  # batch manifests

# The library: one header + one .cpp per concern.
file(GLOB SHELLMORPH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(shellmorph_lib STATIC ${SHELLMORPH_SOURCES})
target_include_directories(shellmorph_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(shellmorph_lib PUBLIC _USE_MATH_DEFINES
                           SHELLMORPH_VERSION="${PROJECT_VERSION}")
target_compile_options(shellmorph_lib PRIVATE -Wall -Wextra)
# Its two kernels must round alike on every build (rounded_factor.cpp): no
# fused multiply-adds, even where the target has them.
set_source_files_properties(src/rounded_factor.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_link_libraries(shellmorph_lib
  PUBLIC Eigen3::Eigen Ceres::ceres
  PRIVATE SuiteSparse::CHOLMOD LAPACK::LAPACK TinyGLTF::TinyGLTF OpenMeshCore CGAL::CGAL PNG::PNG
          ${CMAKE_DL_LIBS})  # dlsym: the OpenMP runtime CHOLMOD uses (sparse_cholesky.cpp)

# The front end.
file(GLOB SHELLMORPH_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(shellmorph ${SHELLMORPH_CLI_SOURCES})
target_link_libraries(shellmorph PRIVATE shellmorph_lib nlohmann_json::nlohmann_json)
target_compile_options(shellmorph PRIVATE -Wall -Wextra)

include(GNUInstallDirs)
install(TARGETS shellmorph RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES man/shellmorph.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)

if(SHELLMORPH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

option(SHELLMORPH_BUILD_BENCH "Build the benchmark programs under bench/" ON)
if(SHELLMORPH_BUILD_BENCH)
  add_subdirectory(bench)
endif()
