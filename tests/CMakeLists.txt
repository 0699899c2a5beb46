find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB SHELLMORPH_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(shellmorph_tests ${SHELLMORPH_TEST_SOURCES})
target_link_libraries(shellmorph_tests PRIVATE shellmorph_lib GTest::gtest GTest::gtest_main
                      TinyGLTF::TinyGLTF ${CMAKE_DL_LIBS})
target_include_directories(shellmorph_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(shellmorph_tests PRIVATE
  SHELLMORPH_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/samples"
  SHELLMORPH_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  SHELLMORPH_BINARY="$<TARGET_FILE:shellmorph>")
add_dependencies(shellmorph_tests shellmorph)
gtest_discover_tests(shellmorph_tests DISCOVERY_TIMEOUT 60)

# End-to-end checks of the command-line tool (shell scripts under tests/cli).
file(GLOB SHELLMORPH_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(script ${SHELLMORPH_CLI_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME cli.${name}
           COMMAND bash ${script} $<TARGET_FILE:shellmorph> ${PROJECT_SOURCE_DIR})
endforeach()

add_test(NAME samples.current COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_samples.sh ${PROJECT_SOURCE_DIR})
