# irsim_assessment: metrics, scoring, the trainee store (an SQLite file or a PostgreSQL server), replays and reports.
# SQLite, libpq, libsodium, cairo and zlib are PRIVATE: no public header names them (DESIGN.md, "Folders").
file(GLOB_RECURSE ASSESS_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(irsim_assessment STATIC ${ASSESS_SOURCES})
add_library(irsim::assessment ALIAS irsim_assessment)
target_include_directories(irsim_assessment PUBLIC include PRIVATE src)
find_package(SQLite3 REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
# libpq (Debian libpq-dev): the store's PostgreSQL backend, for a program's trainers at many sites
pkg_check_modules(PQ REQUIRED IMPORTED_TARGET GLOBAL libpq)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
# zlib (Debian zlib1g-dev) deflates the replay records (a 10-minute attempt within 2 MB)
find_package(ZLIB REQUIRED)
target_link_libraries(irsim_assessment PUBLIC irsim_sim
                      PRIVATE SQLite::SQLite3 PkgConfig::PQ PkgConfig::SODIUM PkgConfig::CAIRO ZLIB::ZLIB nlohmann_json::nlohmann_json)
