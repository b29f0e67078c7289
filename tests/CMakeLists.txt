# Unit and property tests (GoogleTest) and image regressions (idiff), run by ctest.
#
# Labels: `ctest -L fast` runs every case that took under 12 s while five builds shared this
# 2-core machine (244 cases: `ctest -L fast -j2` took 234 s there at load 10, 468 s of test
# time; on 2 quiet cores it has not been timed since these were added); `ctest -L slow` runs the scale and end-to-end cases (the whole committed scene
# set, skew_bars, random boxes, renders through the CLI, the viewer). Timeouts: 60 s for a
# fast case, about twice its measured time (under that load) for a slow one.
include(GoogleTest)

# One executable per concept; each test case is registered with ctest by name, labelled
# fast, except the cases listed after SLOW as "Suite.Case=timeout_seconds", labelled slow.
# UNMEASURED: an executable whose cases have not been timed into the two labels yet — all
# of them slow, with a generous timeout.
function(penumbra_test name)
  cmake_parse_arguments(PARSE_ARGV 1 T "UNMEASURED" "" "SLOW")
  add_executable(${name} ${name}.cpp ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE penumbra_renderer GTest::gtest GTest::gtest_main TBB::tbb)
  target_compile_definitions(${name} PRIVATE
    PENUMBRA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    PENUMBRA_BINARY_DIR="${PROJECT_BINARY_DIR}")
  set(slow_cases "")
  foreach(entry IN LISTS T_SLOW)
    string(REPLACE "=" ";" pair "${entry}")
    list(GET pair 0 case)
    list(GET pair 1 seconds)
    add_test(NAME ${case} COMMAND ${name} --gtest_filter=${case})
    # A filter that names no case runs nothing and exits 0, so a renamed or lost case would
    # pass silently: passing needs GoogleTest's "[  PASSED  ] N test(s)" with N ≥ 1 and no
    # "[  FAILED  ]" line.
    set_tests_properties(${case} PROPERTIES LABELS slow TIMEOUT ${seconds}
      PASS_REGULAR_EXPRESSION "\\[  PASSED  \\] [1-9][0-9]* tests?\\."
      FAIL_REGULAR_EXPRESSION "\\[  FAILED  \\]")
    list(APPEND slow_cases ${case})
  endforeach()
  if(T_UNMEASURED)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS slow TIMEOUT 1500)
  elseif(slow_cases)
    list(JOIN slow_cases ":" filter)
    gtest_discover_tests(${name} TEST_FILTER "-${filter}" DISCOVERY_TIMEOUT 60 PROPERTIES LABELS fast TIMEOUT 60)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS fast TIMEOUT 60)
  endif()
endfunction()

penumbra_test(test_lambert)
penumbra_test(test_polyhedra)
penumbra_test(test_loader)
penumbra_test(test_gltf_scenes)
target_link_libraries(test_gltf_scenes PRIVATE OpenImageIO::OpenImageIO)  # writes its test PNGs
add_dependencies(test_loader penumbra)  # its CLI tests run build/bin/penumbra
penumbra_test(test_oracle)
penumbra_test(test_structure)
penumbra_test(test_snap_rounding SLOW SnapRounding.EqualsCgalSnapRounding=60)
penumbra_test(test_aspect_graph SLOW AspectGraph.EveryHardSceneBuildsWithoutNaN=700
              AspectGraph.SkewBarsAgreeOutsideTheChordBand=120)
penumbra_test(test_eee)
penumbra_test(test_piece_tree)
target_include_directories(test_piece_tree PRIVATE ${PROJECT_SOURCE_DIR}/aspect/src)  # the casters' private tree
penumbra_test(test_sweep SLOW
  Boxes/SweepRandomBoxes.SameSurfacesAsReference/9=180
  Boxes/SweepRandomBoxes.SameSurfacesAsReference/10=180
  Scenes/SweepCommitted.SameSurfacesAndCurvesAsReference/skew_bars_gltf=180
  Stacks/SweepBoxStack.SameSurfacesAsReference/2=90
  SweepGraph.RegionsAndIrradiance=60
  Boxes/SweepRandomBoxes.SameSurfacesAsReference/6=40
  Boxes/SweepRandomBoxes.SameSurfacesAsReference/7=40
  Boxes/SweepRandomBoxes.SameSurfacesAsReference/8=40)
# CommittedScenesEqualBruteForce: the oracle at every region of every committed scene, 13 CPU
# s (36–60 s wall at load 12) since the crowd-extracted hard scenes (~3000 regions).
penumbra_test(test_traversal SLOW Traversal.SkewBars=600 Traversal.RandomBoxes40=240
              Traversal.CommittedScenesEqualBruteForce=240)
target_include_directories(test_traversal PRIVATE ${PROJECT_SOURCE_DIR}/radiosity/src)  # its internals
penumbra_test(test_discontinuity_mesh SLOW DiscontinuityMesh.CurvesAreCoveredByElementEdges=240
              DiscontinuityMesh.ElementsArePositiveAndCounterClockwise=240
              DiscontinuityMesh.ElementAreasSumToFaceAreaOnEveryScene=240
              DiscontinuityMesh.LocatorFindsContainingElement=180
              DiscontinuityMesh.InterpolationWithinToleranceOnEveryScene=180)
penumbra_test(test_mesh_invariance)
penumbra_test(test_path_tracer)
penumbra_test(test_radiosity SLOW Radiosity.ClosedRoomAbsorbsWhatItEmits=120
              Radiosity.FurnaceGivesEOverOneMinusRho=180)
penumbra_test(test_hierarchical_radiosity SLOW HierarchicalRadiosity.FurnaceGivesEOverOneMinusRho=200
              HierarchicalRadiosity.RowsSumToOneAndTransportIsReciprocal=150
              HierarchicalRadiosity.ClosedRoomAbsorbsWhatItEmits=40 HierarchicalRadiosity.LinksGrowLinearly=150)
penumbra_test(test_bench_gi_error)
penumbra_test(test_indirect_reference SLOW IndirectReference.CornellAllPairsPointByPoint=240
              IndirectReference.CornellAllPairsTopBand=300 IndirectReference.CornellContactCorners=120
              IndirectReference.CornellFeetOfFaces=120
              IndirectReference.CornellHierarchicalOneBounce=120 IndirectReference.CornellHierarchicalPointByPoint=240
              IndirectReference.CornellHierarchicalTightTolerance=300)
penumbra_test(test_global_illumination SLOW
              CommittedScenes/EveryScene.RendersGlobalIlluminationWithoutNaN/skew_bars=180
              GlobalIllumination.BakeWritesAReadablePly=90
              GlobalIllumination.CornellIrradianceMatchesPathTracer=90
              GlobalIllumination.ZeroBouncesIsDirectLight=60
              GlobalIllumination.DiscontinuityMeshResolvesShadowsBetterThanUniform=60)
add_dependencies(test_global_illumination penumbra)  # its bake tests run build/bin/penumbra
penumbra_test(test_adaptive_sampling SLOW AdaptiveSampling.MatchesUniformHighSpp=220)
add_dependencies(test_adaptive_sampling penumbra)  # its CLI test runs build/bin/penumbra
target_link_libraries(test_global_illumination PRIVATE TinyGLTF::TinyGLTF)  # reads the .glb bake back

# Image regressions (idiff). The brute-force render is deterministic (fixed seeds), so the
# committed 64×64 reference is matched to 1e-4 absolute (pixel values 0.001–17): only
# compiler/library rounding may differ. Monte Carlo at 256 samples per light against the
# exact render: measured max error 1.4e-3 on this machine, threshold 5e-3.
find_program(IDIFF idiff REQUIRED)
find_program(OIIOTOOL oiiotool REQUIRED)
set(COMPARE ${CMAKE_CURRENT_SOURCE_DIR}/render_compare.sh)
set(OUT ${PROJECT_BINARY_DIR}/test-images)
add_test(NAME Regression.CornellDirectBruteForce
  COMMAND bash ${COMPARE} $<TARGET_FILE:penumbra> ${OUT}/cornell_direct_64.exr
          ${CMAKE_CURRENT_SOURCE_DIR}/reference/cornell_direct_64.exr 1e-4 64 64 --
          ${PROJECT_SOURCE_DIR}/scenes/cornell.gltf --spp 4 --method bruteforce)
add_test(NAME Regression.CornellMonteCarloMatchesBruteForce
  COMMAND bash ${COMPARE} $<TARGET_FILE:penumbra> ${OUT}/cornell_mc_64.exr
          ${CMAKE_CURRENT_SOURCE_DIR}/reference/cornell_direct_64.exr 5e-3 64 64 --
          ${PROJECT_SOURCE_DIR}/scenes/cornell.gltf --spp 4 --method mc --bounces 0 --light-samples 256)
# The σ-aspect graph's render against the brute force: every pixel within 1e-6 (measured:
# identical to 1e-12 — the Cornell box's graph is complete).
add_test(NAME Regression.CornellAspectMatchesBruteForce
  COMMAND bash ${COMPARE} $<TARGET_FILE:penumbra> ${OUT}/cornell_aspect_64.exr
          ${CMAKE_CURRENT_SOURCE_DIR}/reference/cornell_direct_64.exr 1e-6 64 64 --
          ${PROJECT_SOURCE_DIR}/scenes/cornell.gltf --spp 4 --method aspect)
# Full global illumination, the default method: the σ-aspect graph's exact direct light plus
# the radiosity solution's indirect light. Deterministic (fixed seeds, per-node parallel
# work), so the committed reference is matched to 1e-4 (pixel values 0.001–17): only
# compiler/library rounding may differ. Its agreement with the path tracer is
# test_global_illumination's.
add_test(NAME Regression.CornellExactGlobalIllumination
  COMMAND bash ${COMPARE} $<TARGET_FILE:penumbra> ${OUT}/cornell_exact_64.exr
          ${CMAKE_CURRENT_SOURCE_DIR}/reference/cornell_exact_64.exr 1e-4 64 64 --
          ${PROJECT_SOURCE_DIR}/scenes/cornell.gltf --spp 4 --method exact)
add_test(NAME Cli.IrradianceAspectEqualsBruteForceAndMonteCarlo
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/irradiance_methods.sh $<TARGET_FILE:penumbra>
          ${PROJECT_SOURCE_DIR}/scenes/single_occluder.gltf ${PROJECT_BINARY_DIR}/test-irradiance)
# Renders through the CLI: 13–24 s each under the shared load.
set_tests_properties(Regression.CornellDirectBruteForce Regression.CornellMonteCarloMatchesBruteForce
  Regression.CornellAspectMatchesBruteForce Regression.CornellExactGlobalIllumination
  Cli.IrradianceAspectEqualsBruteForceAndMonteCarlo PROPERTIES LABELS slow TIMEOUT 60)
# Scale and placement invariance (issue 11): every render method on three committed scenes
# scaled by 1e-3 and 1e3 and moved 1e4 away turned about an oblique axis; the tolerances are
# stated and measured in the script. 40–80 s each under the shared load (20–30 s alone).
foreach(file cornell.gltf floor_box_bar.gltf boxes_on_floor.glb)
  get_filename_component(scene ${file} NAME_WE)
  add_test(NAME ScaleInvariance.${scene}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scale_invariance.sh $<TARGET_FILE:penumbra>
            ${PROJECT_SOURCE_DIR}/scenes/${file} ${PROJECT_BINARY_DIR}/test-scale/${scene})
  set_tests_properties(ScaleInvariance.${scene} PROPERTIES LABELS slow TIMEOUT 240)
endforeach()
add_subdirectory(viewer)

# Issue 11's configuration classes (scenes/hard/, scenes/open/), and the randomized
# regression (random crowds, test_crowd_regression.cpp). CI runs crowds of 16 boxes, seeds
# 1-20 (each exact at 1000 points; 31 CPU s). Larger crowds are not all exact yet
# (aspect/README.md, "Configuration classes"); the full set, by hand:
#   PENUMBRA_CROWD_SIZES=40,80,160 PENUMBRA_CROWD_SEEDS=20 build/bin/test_crowd_regression
penumbra_test(test_exact_classes)
add_executable(test_crowd_regression test_crowd_regression.cpp)
target_link_libraries(test_crowd_regression PRIVATE penumbra_renderer GTest::gtest GTest::gtest_main TBB::tbb)
target_compile_definitions(test_crowd_regression PRIVATE PENUMBRA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME RandomCrowd.Crowds16Seeds1To20 COMMAND test_crowd_regression)
set_tests_properties(RandomCrowd.Crowds16Seeds1To20 PROPERTIES LABELS slow TIMEOUT 300
  ENVIRONMENT "PENUMBRA_CROWD_SIZES=16;PENUMBRA_CROWD_SEEDS=20")
# Crowd 80 seed 4: a four-sided face turning edge-on whose silhouette passes from one edge to
# two (Traversal.FourSidedFaceEdgeOnTradesSeveralGenerators checks the rule on the scene
# extracted from it; here the walk itself, which reached the region from that side): 1 of
# 1000 points wrong before (2.5e-2). ~20 s on a quiet core.
add_test(NAME RandomCrowd.Crowd80Seed4 COMMAND test_crowd_regression)
set_tests_properties(RandomCrowd.Crowd80Seed4 PROPERTIES LABELS slow TIMEOUT 600
  ENVIRONMENT "PENUMBRA_CROWD_SIZES=80;PENUMBRA_CROWD_SEEDS=4-4")
