# radiosity: the light — exact point-to-polygon irradiance and the direct-light oracle.
add_library(penumbra_radiosity
  src/lambert.cpp
  src/direct_irradiance.cpp
  src/aspect_irradiance.cpp
  src/backprojection_traversal.cpp
  src/structure_store.cpp
  src/face_mesher.cpp
  src/curve_conditioning.cpp
  src/discontinuity_mesh.cpp
  src/node_splitting.cpp
  src/concave_edges.cpp
  src/uniform_mesh.cpp
  src/mesh_locator.cpp
  src/radiosity_solver.cpp
  src/contact_curves.cpp
  src/hierarchy.cpp
  src/link_refinement.cpp
  src/hierarchical_solver.cpp
)
target_include_directories(penumbra_radiosity PUBLIC include)
target_link_libraries(penumbra_radiosity PUBLIC penumbra_aspect)
