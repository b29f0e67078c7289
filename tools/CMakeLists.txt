# The `penumbra` command line: one file per subcommand (penumbra/command.hpp).
add_executable(penumbra
  penumbra/main.cpp
  penumbra/command.cpp
  penumbra/render.cpp
  penumbra/irradiance.cpp
  penumbra/info.cpp
  penumbra/mesh.cpp
  penumbra/bake.cpp
  penumbra/view.cpp)
target_link_libraries(penumbra PRIVATE penumbra_renderer penumbra_viewer CLI11::CLI11 TBB::tbb)

add_executable(bench_direct bench_direct.cpp)
target_link_libraries(bench_direct PRIVATE penumbra_renderer CLI11::CLI11 TBB::tbb)

add_executable(bench_aspect bench_aspect.cpp)
target_link_libraries(bench_aspect PRIVATE penumbra_renderer CLI11::CLI11 TBB::tbb)

add_executable(bench_gi bench_gi.cpp)
target_link_libraries(bench_gi PRIVATE penumbra_renderer CLI11::CLI11 TBB::tbb)

add_executable(bench_chords bench_chords.cpp)
target_link_libraries(bench_chords PRIVATE penumbra_renderer CLI11::CLI11 TBB::tbb)

add_executable(bench_adaptive bench_adaptive.cpp)
target_link_libraries(bench_adaptive PRIVATE penumbra_renderer CLI11::CLI11 TBB::tbb)
add_executable(bench_sweep bench_sweep.cpp)
target_link_libraries(bench_sweep PRIVATE penumbra_renderer CLI11::CLI11 TBB::tbb)
add_executable(sweep_diff sweep_diff.cpp)
target_link_libraries(sweep_diff PRIVATE penumbra_renderer CLI11::CLI11 TBB::tbb)
