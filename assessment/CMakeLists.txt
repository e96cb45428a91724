# irsim_assessment: metrics, scoring, the SQLite trainee store, replays and reports.
file(GLOB_RECURSE ASSESS_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(irsim_assessment STATIC ${ASSESS_SOURCES})
add_library(irsim::assessment ALIAS irsim_assessment)
target_include_directories(irsim_assessment PUBLIC include PRIVATE src)
target_link_libraries(irsim_assessment PUBLIC irsim_sim)
