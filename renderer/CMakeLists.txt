# renderer: the scene model (glTF), Embree rays, Monte Carlo, images.
add_library(penumbra_renderer
  src/gltf_loader.cpp
  src/scene.cpp
  src/texture.cpp
  src/scene_report.cpp
  src/light_split.cpp
  src/ray_tracer.cpp
  src/monte_carlo.cpp
  src/camera.cpp
  src/render.cpp
  src/image_io.cpp
  src/progress.cpp
  src/aspect_export.cpp
  src/path_tracer.cpp
  src/global_illumination.cpp
  src/lit_ply.cpp
  src/lit_gltf.cpp
  src/random_boxes.cpp
  src/pixel_classifier.cpp
  src/adaptive_sampling.cpp
  src/pixel_quadrature.cpp
  src/random_crowd.cpp
  src/surface_points.cpp
  src/irradiance_check.cpp
  src/box_stack.cpp
  src/geodesic_sphere.cpp
  src/point_csv.cpp
)
target_include_directories(penumbra_renderer PUBLIC include)
target_link_libraries(penumbra_renderer
  PUBLIC penumbra_radiosity TBB::tbb
  PRIVATE embree TinyGLTF::TinyGLTF OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json)
