# irsim_sim: simulation core. No SQLite, no ImGui, no GL, no wall clock.
# Eigen and FCL are linked where they are included: Eigen by the tests (the dense reference for
# the banded solver and the finite-difference Hessians), FCL by mesh_fcl_bench (measured against
# the hand-written mesh tree, README) and privately by the jigsaw's piece collisions
# (src/jigsaw/board.cpp). Neither appears in sim/include.
file(GLOB_RECURSE SIM_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(irsim_sim STATIC ${SIM_SOURCES})
add_library(irsim::sim ALIAS irsim_sim)
target_include_directories(irsim_sim PUBLIC include PRIVATE src)
# zlib (Debian zlib1g-dev): VTK XML files compressed by vtkZLibDataCompressor (VMTK's centrelines)
find_package(ZLIB REQUIRED)
target_link_libraries(irsim_sim PUBLIC nlohmann_json::nlohmann_json PRIVATE PkgConfig::FCL ZLIB::ZLIB)
