add_executable(penumbra penumbra.cpp)
target_link_libraries(penumbra PRIVATE penumbra_renderer TBB::tbb)
