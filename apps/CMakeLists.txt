add_executable(grainlab grainlab.cpp)
target_include_directories(grainlab PRIVATE ${CLI11_INCLUDE})
target_link_libraries(grainlab PRIVATE grainlab_app grainlab_analysis)
