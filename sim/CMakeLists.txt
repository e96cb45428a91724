# irsim_sim: simulation core. No SQLite, no ImGui, no GL, no wall clock.
# FCL and Eigen stay private: they never appear in sim/include.
file(GLOB_RECURSE SIM_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(irsim_sim STATIC ${SIM_SOURCES})
add_library(irsim::sim ALIAS irsim_sim)
target_include_directories(irsim_sim PUBLIC include PRIVATE src)
target_link_libraries(irsim_sim PUBLIC nlohmann_json::nlohmann_json PRIVATE Eigen3::Eigen PkgConfig::FCL)
