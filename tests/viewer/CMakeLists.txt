# Viewer tests.
#
# Unit tests (no OpenGL): the uniform mesh, the lit mesh, the cache, the camera, the
# overlays — registered case by case like the other GoogleTest programs.
#
# Screenshot tests: run the `penumbra` tool itself (render and view) and compare PNG
# pixels. OpenGL needs a display, so each case runs under a virtual X server,
# `xvfb-run -a -s "-screen 0 1280x1024x24"`, with Mesa's software rasteriser
# (LIBGL_ALWAYS_SOFTWARE=1). Without xvfb-run the cases are still registered and FAIL
# with a message saying so: a missing display server must never pass silently.

include(GoogleTest)

function(viewer_unit_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE penumbra_viewer GTest::gtest GTest::gtest_main TBB::tbb)
  target_compile_definitions(${name} PRIVATE
    PENUMBRA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    PENUMBRA_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS fast TIMEOUT 60)
endfunction()

viewer_unit_test(test_uniform_mesh)
viewer_unit_test(test_lit_mesh)
viewer_unit_test(test_orbit_camera)
viewer_unit_test(test_overlays)

add_executable(test_viewer_screenshots test_viewer_screenshots.cpp)
target_link_libraries(test_viewer_screenshots PRIVATE penumbra_renderer GTest::gtest OpenImageIO::OpenImageIO)
target_compile_definitions(test_viewer_screenshots PRIVATE
  PENUMBRA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PENUMBRA_BINARY_DIR="${PROJECT_BINARY_DIR}"
  PENUMBRA_EXE="$<TARGET_FILE:penumbra>")
add_dependencies(test_viewer_screenshots penumbra)

find_program(XVFB_RUN xvfb-run)
set(screenshot_cases
  ViewerScreenshot.MatchesOfflineRenderWhereTheLightIsSmooth
  ViewerScreenshot.OutlinesLieOnTheProjectedFaceEdges
  ViewerScreenshot.CurvesLieOnTheProjectedDiscontinuityCurves
  ViewerScreenshot.EeeCurvesAreDashed
  ViewerCli.HelpListsEveryKeyAndOption
  ViewerCli.WithoutADisplayExitsOneWithAClearMessage
  ViewerCli.BadInputExitsWithTheToolsCodes
  ViewerWindow.OpensDrawsAndClosesCleanly
  ViewerCache.SecondRunLoadsTheCacheAndIsIdenticalAndAChangedSceneRecomputes)
foreach(case IN LISTS screenshot_cases)
  if(XVFB_RUN)
    add_test(NAME viewer.${case}
      COMMAND ${XVFB_RUN} -a -s "-screen 0 1280x1024x24"
              $<TARGET_FILE:test_viewer_screenshots> --gtest_filter=${case})
    # Each starts the tool under a virtual X server: 12–79 s under the shared load.
    set_tests_properties(viewer.${case} PROPERTIES
      ENVIRONMENT "LIBGL_ALWAYS_SOFTWARE=1"
      TIMEOUT 180)
  else()
    add_test(NAME viewer.${case}
      COMMAND ${CMAKE_COMMAND}
              "-DMESSAGE=xvfb-run not found: the viewer's screenshot tests need a virtual X server (Debian: apt-get install xvfb xauth), then re-run cmake"
              -P ${CMAKE_CURRENT_SOURCE_DIR}/fail.cmake)
  endif()
  set_tests_properties(viewer.${case} PROPERTIES LABELS slow)
endforeach()
