# irsim: the executable. ImGui screens, renderers, platform (GLFW window or OSMesa offscreen), CLI.
find_package(glfw3 REQUIRED)
set(IMGUI_BACKENDS /usr/share/doc/libimgui-dev/examples/backends)
file(GLOB APP_SOURCES CONFIGURE_DEPENDS *.cpp cli/*.cpp render/*.cpp platform/*.cpp ui/*.cpp)
add_executable(irsim ${APP_SOURCES} ${IMGUI_BACKENDS}/imgui_impl_glfw.cpp ${IMGUI_BACKENDS}/imgui_impl_opengl3.cpp)
# the OpenGL 3 backend takes its GL entry points from the gl3w table that platform/gl.cpp fills
# from GLFW or OSMesa (IMGUI_IMPL_OPENGL_LOADER_CUSTOM + the loader header forced in)
set_source_files_properties(${IMGUI_BACKENDS}/imgui_impl_opengl3.cpp PROPERTIES
  COMPILE_DEFINITIONS IMGUI_IMPL_OPENGL_LOADER_CUSTOM
  COMPILE_OPTIONS "-include;/usr/include/imgui/backends/imgui_impl_opengl3_loader.h;-w")
set_source_files_properties(${IMGUI_BACKENDS}/imgui_impl_glfw.cpp PROPERTIES
  COMPILE_DEFINITIONS GLFW_INCLUDE_NONE COMPILE_OPTIONS "-w")
target_include_directories(irsim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} /usr/include/stb /usr/include/imgui /usr/include/imgui/backends)
target_link_libraries(irsim PRIVATE irsim_curricula irsim_assessment irsim_sim imgui stb glfw OSMesa ${CMAKE_DL_LIBS})
target_compile_definitions(irsim PRIVATE IRSIM_CONTENT_DIR="${IRSIM_CONTENT_DIR}"
                                         IRSIM_VERSION="${PROJECT_VERSION}")
