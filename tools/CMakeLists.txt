add_executable(penumbra penumbra.cpp)
target_link_libraries(penumbra PRIVATE penumbra_renderer penumbra_viewer TBB::tbb)

add_executable(bench_direct bench_direct.cpp)
target_link_libraries(bench_direct PRIVATE penumbra_renderer TBB::tbb)

add_executable(bench_aspect bench_aspect.cpp)
target_link_libraries(bench_aspect PRIVATE penumbra_renderer TBB::tbb)

add_executable(bench_gi bench_gi.cpp)
target_link_libraries(bench_gi PRIVATE penumbra_renderer TBB::tbb)

add_executable(bench_chords bench_chords.cpp)
target_link_libraries(bench_chords PRIVATE penumbra_renderer TBB::tbb)

add_executable(bench_adaptive bench_adaptive.cpp)
target_link_libraries(bench_adaptive PRIVATE penumbra_renderer TBB::tbb)
