# aspect: computational geometry on plain data (no files, images or materials).
add_library(penumbra_aspect
  src/polyhedra.cpp
  src/planar_patches.cpp
  src/light_polygon.cpp
  src/front_pieces.cpp
  src/backprojection.cpp
  src/structure.cpp
  src/ev_caster.cpp
  src/ev_fan_cast.cpp
  src/ev_degenerate_families.cpp
  src/eee_caster.cpp
  src/face_crossings.cpp
  src/snap_rounding.cpp
  src/aspect_graph.cpp
  src/sweep_enumerator.cpp
  src/sweep_backprojection.cpp
  src/sweep_edge_walk.cpp
  src/sweep_crossings.cpp
  src/sweep_cast.cpp
  src/sweep_degenerate_planes.cpp
)
target_include_directories(penumbra_aspect PUBLIC include)
target_link_libraries(penumbra_aspect PUBLIC CGAL::CGAL TBB::tbb)
