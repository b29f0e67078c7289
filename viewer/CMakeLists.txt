# viewer: GLFW window + OpenGL 3.3 core view of the lit mesh, and a headless screenshot
# mode (an invisible window's context rendering into a framebuffer object) for tests.
add_library(penumbra_viewer
  src/view_command.cpp
  src/uniform_mesh.cpp
  src/lit_mesh.cpp
  src/lit_mesh_cache.cpp
  src/overlays.cpp
  src/view_settings.cpp
  src/orbit_camera.cpp
  src/gl_context.cpp
  src/gl_program.cpp
  src/framebuffer_gl.cpp
  src/renderer_gl.cpp
  src/screenshot.cpp
  src/headless.cpp
  src/interactive.cpp
)
target_include_directories(penumbra_viewer PUBLIC include PRIVATE src)
target_link_libraries(penumbra_viewer
  PUBLIC penumbra_renderer
  PRIVATE glfw PkgConfig::EPOXY OpenImageIO::OpenImageIO TBB::tbb)
