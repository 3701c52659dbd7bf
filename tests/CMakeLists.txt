find_package(GTest REQUIRED)
include(GoogleTest)

# Unit and integration tests: one binary, so that a sanitizer build runs them all at once.
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/integration/*_test.cpp)
add_executable(grainlab_tests ${TEST_SOURCES})
# The lanes test compares the batched and scalar laws bit for bit, as src/ builds them.
set_source_files_properties(unit/contact_lanes_test.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_include_directories(grainlab_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(grainlab_tests PRIVATE grainlab_app grainlab_analysis GTest::gtest GTest::gtest_main)
target_compile_definitions(grainlab_tests PRIVATE GRAINLAB_BINARY="$<TARGET_FILE:grainlab>")  # cli_usage_test
gtest_discover_tests(grainlab_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# End-to-end: the command line, the files it writes, VTK's own reader on them.
find_program(SYSTEM_PYTHON /usr/bin/python3)
add_test(NAME cli.end_to_end
         COMMAND ${SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_cli.py $<TARGET_FILE:grainlab>)
set_tests_properties(cli.end_to_end PROPERTIES TIMEOUT 900)
# The analysis figures' labels, units and data, on a synthetic analysis folder.
add_test(NAME analysis.plots COMMAND ${SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_plots.py)
set_tests_properties(analysis.plots PROPERTIES TIMEOUT 120)
# The plane-shear calibration's saturating fit and its inverse (scripts/plane_shear_calibration.py).
add_test(NAME scripts.calibration COMMAND ${SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_calibration.py)
set_tests_properties(scripts.calibration PROPERTIES TIMEOUT 120)

# Every example scenario and the built-in default validate.
file(GLOB EXAMPLES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/examples/*.toml)
foreach(example ${EXAMPLES})
  get_filename_component(name ${example} NAME_WE)
  add_test(NAME examples.check.${name} COMMAND grainlab check ${example})
endforeach()
add_test(NAME examples.check.builtin_default COMMAND grainlab check)
