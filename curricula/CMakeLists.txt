# irsim_curricula: curriculum and exercise files and their loader/validator.
file(GLOB_RECURSE CURRICULA_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(irsim_curricula STATIC ${CURRICULA_SOURCES})
add_library(irsim::curricula ALIAS irsim_curricula)
target_include_directories(irsim_curricula PUBLIC include PRIVATE src)
target_link_libraries(irsim_curricula PUBLIC irsim_assessment irsim_sim)
