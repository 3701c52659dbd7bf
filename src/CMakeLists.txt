# One library target per folder; dependencies point one way:
# core <- imaging <- shapes <- narrowphase; core <- state <- contact/broadphase/boundaries/bonds/integrate <- sim
# <- scenarios <- protocols <- app <- apps; core <- io (formats) <- analysis, app
add_library(grainlab_core STATIC core/binary_io.cpp core/spatial_order.cpp core/fractal.cpp)
target_include_directories(grainlab_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(grainlab_core PUBLIC OpenMP::OpenMP_CXX)

add_library(grainlab_state INTERFACE)
target_link_libraries(grainlab_state INTERFACE grainlab_core)

find_package(TIFF REQUIRED)
add_library(grainlab_imaging STATIC imaging/label_volume.cpp)
target_link_libraries(grainlab_imaging PUBLIC grainlab_core PRIVATE TIFF::TIFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CGAL REQUIRED)
add_library(grainlab_shapes STATIC shapes/level_set.cpp shapes/level_set_io.cpp shapes/sources.cpp shapes/mesh_source.cpp shapes/clump.cpp shapes/triangle_mesh.cpp
            shapes/polygon.cpp)
target_link_libraries(grainlab_shapes PUBLIC grainlab_core grainlab_imaging Eigen3::Eigen PRIVATE CGAL::CGAL fmt::fmt)

add_library(grainlab_narrowphase STATIC narrowphase/levelset_levelset.cpp narrowphase/levelset_mesh.cpp narrowphase/sphere_mesh.cpp)
target_link_libraries(grainlab_narrowphase PUBLIC grainlab_shapes)
# The full and the listed pass of a grain pair inline the same node evaluation into two loops:
# without contraction both run the same IEEE operations (the near-node list's same bits).
set_source_files_properties(narrowphase/levelset_levelset.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)

add_library(grainlab_contact STATIC contact/registry.cpp contact/restitution.cpp contact/mixing.cpp contact/evaluate.cpp)
# No fused multiply-adds in the contact kernels: the batched (SIMD) and one-at-a-time paths then
# run the same IEEE operations and give the same bits (ADR 0004).
set_source_files_properties(contact/evaluate.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_link_libraries(grainlab_contact PUBLIC grainlab_state grainlab_narrowphase)

add_library(grainlab_broadphase STATIC broadphase/neighbor_list.cpp)
target_link_libraries(grainlab_broadphase PUBLIC grainlab_state grainlab_narrowphase)

add_library(grainlab_bonds STATIC bonds/bonds.cpp)
target_link_libraries(grainlab_bonds PUBLIC grainlab_state)

add_library(grainlab_integrate STATIC integrate/verlet.cpp integrate/clumps.cpp)
target_link_libraries(grainlab_integrate PUBLIC grainlab_state)

add_library(grainlab_sim STATIC sim/step.cpp sim/checkpoint.cpp sim/timestep.cpp sim/topology.cpp
            sim/breakage.cpp)
target_link_libraries(grainlab_sim PUBLIC grainlab_contact grainlab_broadphase grainlab_integrate grainlab_bonds PRIVATE fmt::fmt)

add_library(grainlab_scenarios STATIC scenarios/generate.cpp scenarios/lattice.cpp scenarios/spatial_order.cpp scenarios/membrane.cpp
            scenarios/membrane_layer.cpp scenarios/planar.cpp scenarios/rough_wall.cpp)
target_link_libraries(grainlab_scenarios PUBLIC grainlab_sim PRIVATE CGAL::CGAL fmt::fmt)

# Lab tests as controllers of a run (protocol.hpp), and the boundary servos they share.
add_library(grainlab_protocols STATIC protocols/servo.cpp protocols/friction.cpp protocols/triaxial.cpp protocols/settle.cpp
            protocols/biaxial.cpp protocols/shear_cell.cpp protocols/plane_shear.cpp)
target_link_libraries(grainlab_protocols PUBLIC grainlab_scenarios PRIVATE fmt::fmt)
target_compile_definitions(grainlab_protocols PRIVATE GRAINLAB_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts")

# File formats (VTU/PVD written and read, TOML read with located errors): no engine, no
# scenarios, so that analysis and imaging depend on formats only.
add_library(grainlab_io STATIC io/toml_reader.cpp io/vtu.cpp)
target_include_directories(grainlab_io PUBLIC ${TOMLPP_INCLUDE})
target_link_libraries(grainlab_io PUBLIC grainlab_core PRIVATE fmt::fmt)

# The application: scenario files into a World, the run loop with its outputs, frames.
add_library(grainlab_app STATIC app/templates.cpp app/triaxial_table.cpp app/clump_table.cpp app/scenario.cpp
            app/frames.cpp app/runner.cpp app/preflight.cpp app/keys.cpp)
target_link_libraries(grainlab_app PUBLIC grainlab_io grainlab_protocols grainlab_scenarios grainlab_shapes
                      grainlab_narrowphase nlohmann_json::nlohmann_json fmt::fmt)
target_compile_definitions(grainlab_app PUBLIC GRAINLAB_VERSION="${PROJECT_VERSION}")
target_compile_definitions(grainlab_app PRIVATE GRAINLAB_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs")

# Analysis of frames and grain tables (simulated or measured): depends on core and on io's
# frame reader and writer, never on the time-step loop.
add_library(grainlab_analysis STATIC analysis/grains.cpp analysis/delaunay.cpp analysis/strain.cpp analysis/band.cpp
            analysis/stress.cpp analysis/tessellation.cpp analysis/response.cpp analysis/analyze.cpp analysis/biaxial.cpp
            analysis/coarse_grain.cpp analysis/shear_cell.cpp)
target_link_libraries(grainlab_analysis PUBLIC grainlab_core grainlab_io Eigen3::Eigen PRIVATE CGAL::CGAL fmt::fmt
                      nlohmann_json::nlohmann_json)
target_compile_definitions(grainlab_analysis PRIVATE GRAINLAB_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts")
