# irsim: the executable. ImGui screens, renderers, platform, CLI subcommands.
file(GLOB APP_SOURCES CONFIGURE_DEPENDS *.cpp cli/*.cpp render/*.cpp)
add_executable(irsim ${APP_SOURCES})
target_include_directories(irsim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} /usr/include/stb)
target_link_libraries(irsim PRIVATE irsim_curricula irsim_assessment irsim_sim stb)
target_compile_definitions(irsim PRIVATE IRSIM_CONTENT_DIR="${IRSIM_CONTENT_DIR}"
                                         IRSIM_VERSION="${PROJECT_VERSION}")
