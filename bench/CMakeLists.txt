# Benchmarks print figures; they are never part of the test suite.
add_executable(bench_tube_accuracy tube_accuracy.cpp)
target_link_libraries(bench_tube_accuracy PRIVATE shellmorph_lib)
add_executable(bench_real_pairs real_pairs.cpp)
target_link_libraries(bench_real_pairs PRIVATE shellmorph_lib)
add_executable(bench_scale scale.cpp)
target_link_libraries(bench_scale PRIVATE shellmorph_lib)
add_executable(bench_trust_region trust_region.cpp)
target_link_libraries(bench_trust_region PRIVATE shellmorph_lib)
