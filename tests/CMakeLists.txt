# One GoogleTest executable per module, mirroring the folders; benchmarks under bench/.
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB SIM_TESTS CONFIGURE_DEPENDS sim/*.cpp)
file(GLOB SUPPORT_SOURCES CONFIGURE_DEPENDS support/*.cpp)
list(REMOVE_ITEM SUPPORT_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/support/alloc_counter.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/support/build_paths.cpp)
# IRSIM_SOURCE_DIR and IRSIM_EXE for the test and benchmark files that use them: one object
# compiled with the paths (support/build_paths.h), so the rest hit ccache in any clone
add_library(irsim_build_paths OBJECT support/build_paths.cpp)
target_compile_definitions(irsim_build_paths PRIVATE IRSIM_BUILD_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                           IRSIM_BUILD_EXE="$<TARGET_FILE:irsim>")
target_include_directories(irsim_build_paths PRIVATE support)
function(irsim_build_paths target)
  target_link_libraries(${target} PRIVATE irsim_build_paths)
  target_compile_options(${target} PRIVATE -include ${CMAKE_SOURCE_DIR}/tests/support/build_paths.h)
endfunction()
# the counting global operator new (support/alloc_counter.h), only in the executables that check
# a path allocates nothing: objects, so the replacement is always linked in
add_library(irsim_alloc_counter OBJECT support/alloc_counter.cpp)
target_include_directories(irsim_alloc_counter PUBLIC support)
add_library(irsim_test_support STATIC ${SUPPORT_SOURCES})
target_include_directories(irsim_test_support PUBLIC support ${CMAKE_SOURCE_DIR}/sim/src)
target_link_libraries(irsim_test_support PUBLIC irsim_sim GTest::gtest)
set_source_files_properties(support/content.cpp PROPERTIES COMPILE_DEFINITIONS "IRSIM_CONTENT_DIR=\"${IRSIM_CONTENT_DIR}\"")

add_executable(sim_tests ${SIM_TESTS})
find_package(ZLIB REQUIRED)  # the centreline tests write zlib-compressed .vtp files as VTK does
target_link_libraries(sim_tests PRIVATE irsim_test_support irsim_alloc_counter GTest::gtest_main Eigen3::Eigen ZLIB::ZLIB)  # Eigen: dense reference solves
gtest_discover_tests(sim_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "-WallMeshEveryPreset.*" PROPERTIES TIMEOUT 600)
# every shipped anatomy and preset meshed (~55 s; ctest meshes one of each kind): validation
gtest_discover_tests(sim_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "WallMeshEveryPreset.*" PROPERTIES TIMEOUT 900 LABELS validation)

# the step allocates nothing: counted by the global operator new of its own executable
add_executable(alloc_tests alloc/step_alloc_test.cpp)
target_link_libraries(alloc_tests PRIVATE irsim_test_support irsim_alloc_counter GTest::gtest_main)
gtest_discover_tests(alloc_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# the soak: 1 simulated minute per shipped anatomy in ctest (label soak), the full 10 minutes
# under the validation label (./test.sh -L validation)
add_executable(soak_tests soak/soak_test.cpp)
target_link_libraries(soak_tests PRIVATE irsim_test_support GTest::gtest_main)
gtest_discover_tests(soak_tests DISCOVERY_TIMEOUT 60 TEST_PREFIX "short."
                     PROPERTIES TIMEOUT 600 LABELS soak ENVIRONMENT IRSIM_SOAK_SECONDS=60)
gtest_discover_tests(soak_tests DISCOVERY_TIMEOUT 60 TEST_PREFIX "full."
                     PROPERTIES TIMEOUT 1500 LABELS validation)
# the imported real anatomies (issue 27), the same way: one simulated minute each in ctest, ten
# under the label validation
add_executable(imported_soak_tests soak/imported_soak_test.cpp)
target_link_libraries(imported_soak_tests PRIVATE irsim_test_support GTest::gtest_main)
gtest_discover_tests(imported_soak_tests DISCOVERY_TIMEOUT 60 TEST_PREFIX "short."
                     PROPERTIES TIMEOUT 600 LABELS soak ENVIRONMENT IRSIM_SOAK_SECONDS=60)
gtest_discover_tests(imported_soak_tests DISCOVERY_TIMEOUT 60 TEST_PREFIX "full."
                     PROPERTIES TIMEOUT 3600 LABELS validation)

file(GLOB APP_TESTS CONFIGURE_DEPENDS app/*.cpp curricula/*.cpp)  # curricula/: the validator with the shipped content
if(APP_TESTS)
  # the commands run in-process (irsim_app); executable_test.cpp alone runs the binary (IRSIM_EXE)
  set(IRSIM_AS_EXERCISED "SimulatePhysics.MicrowireRolledCcw45TakesTheMca:SimulatePhysics.MicrowireRolled210TakesTheAca")
  add_executable(app_tests ${APP_TESTS})
  target_link_libraries(app_tests PRIVATE irsim_app irsim_test_support irsim_alloc_counter GTest::gtest_main nlohmann_json::nlohmann_json stb)
  target_include_directories(app_tests PRIVATE /usr/include/stb /usr/include/imgui)  # imgui: the live screen driven through its input state
  irsim_build_paths(app_tests)
  add_dependencies(app_tests irsim)
  # the jigsaw's wall meshes are cached in the build tree, meshed once for the whole run
  gtest_discover_tests(app_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "-SimulatePhysicsOtherHands.*:HapticLoopback.*:${IRSIM_AS_EXERCISED}" PROPERTIES TIMEOUT 600
                       ENVIRONMENT "IRSIM_CACHE=${CMAKE_BINARY_DIR}/wall-cache")
  # real UDP at 1 kHz on the wall clock: alone on the machine, since a stall of the loop beside another
  # test's CPU (a silence, then a re-home) is what they would measure
  gtest_discover_tests(app_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "HapticLoopback.*" PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE
                       ENVIRONMENT "IRSIM_CACHE=${CMAKE_BINARY_DIR}/wall-cache")
  # the shipped physics scripts with other hands and rolls (~40 s; ctest runs the scripts themselves),
  # and the MCA and ACA scripts (23 and 24 s), which ctest runs as neuro-microcatheter-mca's expert
  # and, from its run, its wrong-branch novice (the same hands under fluoroscopy:
  # Exercises/ShippedExpert.PassesWithinItsEconomy/neuro_microcatheter_mca: the wire into the M1 or
  # on, or rolled 210 deg into the A1, the microcatheter at the terminus, no perforation or rupture)
  gtest_discover_tests(app_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "SimulatePhysicsOtherHands.*:${IRSIM_AS_EXERCISED}" PROPERTIES TIMEOUT 900
                       LABELS validation ENVIRONMENT "IRSIM_CACHE=${CMAKE_BINARY_DIR}/wall-cache")
  # every exercise's expert case with each branch also run on its own, held to the forked run's state
  # hashes, score and end (ci_gate.h's ProvesTheFork; ctest proves it on neuro-m2-select only)
  gtest_discover_tests(app_tests DISCOVERY_TIMEOUT 60 TEST_PREFIX "prove." TEST_FILTER "Exercises/ShippedExpert.*" PROPERTIES TIMEOUT 1200
                       LABELS validation ENVIRONMENT "IRSIM_PROVE_FORK=1")
  # the full perturbed-expert and engagement grids (issue 21): label validation, which test.sh
  # leaves out unless asked (./test.sh -L validation); about 25 min of CPU on these cores
  add_executable(validation_tests validation/perturbed_grid_test.cpp validation/replay_size_test.cpp validation/shipped_gaming_test.cpp app/engagement_grid.cpp)
  target_link_libraries(validation_tests PRIVATE irsim_app irsim_test_support GTest::gtest_main)
  target_include_directories(validation_tests PRIVATE app)
  irsim_build_paths(validation_tests)
  gtest_discover_tests(validation_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 3600 LABELS validation)
endif()

# the renderers' image tests on OSMesa renders (irsim_app; the commands run in-process)
file(GLOB RENDER_TESTS CONFIGURE_DEPENDS render/*.cpp)
add_executable(render_tests ${RENDER_TESTS})
target_link_libraries(render_tests PRIVATE irsim_app irsim_test_support GTest::gtest_main nlohmann_json::nlohmann_json)
irsim_build_paths(render_tests)
target_include_directories(render_tests PRIVATE ${NIFTI_INCLUDE_DIR})
add_dependencies(render_tests irsim)
gtest_discover_tests(render_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# the trainee store and reports (assessment/): SQLite used directly only to damage files in tests
file(GLOB ASSESSMENT_TESTS CONFIGURE_DEPENDS assessment/*.cpp)
find_package(SQLite3 REQUIRED)
add_executable(assessment_tests ${ASSESSMENT_TESTS})
# zlib: a test writes an irsim-replay/1 record (the layout before therapy commands) byte by byte
find_package(ZLIB REQUIRED)
# libpq: the PostgreSQL runs create and drop their databases on the test cluster (pg_test.h)
target_link_libraries(assessment_tests PRIVATE irsim_assessment SQLite::SQLite3 PkgConfig::PQ ZLIB::ZLIB GTest::gtest_main)
target_include_directories(assessment_tests PRIVATE support)  # files.h
irsim_build_paths(assessment_tests)
gtest_discover_tests(assessment_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "-Postgres.*:PostgresOffline.*" PROPERTIES TIMEOUT 600)
# The store's suite again on PostgreSQL 15: a throwaway cluster on a Unix socket (fixture
# pg_cluster, tests/assessment/pg_cluster.sh) started before and stopped after; if it cannot
# start, the pg. tests fail (ctest runs no test whose fixture setup failed, and says so). The
# tests of the SQLite file itself (damaged pages, WAL, file modes, the size quota) stay SQLite's.
# in /tmp, one per build tree: the server runs as the postgres user, who may not enter the
# checkout's folders (a clone under /root or in a 0700 temporary folder)
string(MD5 IRSIM_PG_HASH "${CMAKE_BINARY_DIR}")
string(SUBSTRING "${IRSIM_PG_HASH}" 0 12 IRSIM_PG_HASH)
set(IRSIM_PG_DIR /tmp/irsim_pg_${IRSIM_PG_HASH})
add_test(NAME pg_cluster_start COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/assessment/pg_cluster.sh start ${IRSIM_PG_DIR})
add_test(NAME pg_cluster_stop COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/assessment/pg_cluster.sh stop ${IRSIM_PG_DIR})
set_tests_properties(pg_cluster_start PROPERTIES FIXTURES_SETUP pg_cluster TIMEOUT 120)
set_tests_properties(pg_cluster_stop PROPERTIES FIXTURES_CLEANUP pg_cluster TIMEOUT 60)
# the cases of a server gone away (pg_offline_test.cpp) halt and resume a cluster of their own,
# one for all of them (a start costs seconds): they take turns on it (RESOURCE_LOCK)
set(IRSIM_PGO_DIR /tmp/irsim_pgo_${IRSIM_PG_HASH})
add_test(NAME pg_offline_start COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/assessment/pg_cluster.sh start ${IRSIM_PGO_DIR})
add_test(NAME pg_offline_stop COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/assessment/pg_cluster.sh stop ${IRSIM_PGO_DIR})
set_tests_properties(pg_offline_start PROPERTIES FIXTURES_SETUP pg_offline TIMEOUT 120)
set_tests_properties(pg_offline_stop PROPERTIES FIXTURES_CLEANUP pg_offline TIMEOUT 60)
gtest_discover_tests(assessment_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "PostgresOffline.*"
                     PROPERTIES TIMEOUT 600 FIXTURES_REQUIRED pg_offline RESOURCE_LOCK pg_offline
                     ENVIRONMENT IRSIM_TEST_PG_OFFLINE=${IRSIM_PGO_DIR})
# the file's own cases (they open the SQLite file beside the store: damage, locks, WAL, modes,
# old file schemas); their server counterparts are the Postgres.* cases (pg_store_test.cpp)
set(IRSIM_PG_SQLITE_ONLY
    AccountsTest.AnOlderDatabaseGainsTheFlagsWithEveryAccountActive
    StoreTest.AFileThatIsNotADatabaseIsRefusedAndLeftAlone
    StoreTest.AnotherProgramsSqliteFileIsRefusedAndLeftAlone
    StoreTest.ACorruptDatabaseIsRefusedAndNotChanged
    StoreTest.ANewerSchemaIsRefusedAndNotChanged
    StoreTest.ALockedDatabaseWaitsThenSaysSoAndLosesNothing
    StoreTest.AFullDiskDuringAWriteStoresNothingOfItAndKeepsTheRest
    StoreTest.ATruncatedOrEditedReplayRecordIsRefusedAndTheRestKept
    StoreTest.ASchemaOneFileMigratesAndKeepsItsAttempts
    StoreTest.AnAttemptIsStoredOnlyAgainstTheRegisteredContent
    StoreTest.AnEditedRecordWithARecomputedChecksumFailsTheMac
    StoreTest.WhatIsNotADatabaseIsRefusedAndLeftAsItWas
    StoreTest.AnUpgradeRegistersTheShippedExercisesAndSignsTheRecords
    StoreTest.NewDatabaseHasWalForeignKeysAndTheSchemaVersion
    StoreTest.ANewDatabaseIsReadableByItsOwnerOnly
    StoreTest.AnOlderSchemaIsMigrated
    StoreTest.AMissingFileIsNotCreatedUnlessAsked
    StoreTest.PasswordsAreStoredAsArgon2idAtInteractiveLimitsOrStronger)
list(JOIN IRSIM_PG_SQLITE_ONLY ":" IRSIM_PG_SQLITE_ONLY)
gtest_discover_tests(assessment_tests DISCOVERY_TIMEOUT 60 TEST_PREFIX "pg." TEST_FILTER "-${IRSIM_PG_SQLITE_ONLY}:Postgres.Fifty*:PostgresOffline.*"
                     PROPERTIES TIMEOUT 600 FIXTURES_REQUIRED pg_cluster ENVIRONMENT IRSIM_TEST_PG_HOST=${IRSIM_PG_DIR})
# the full 50 writers x 20 attempts (the short one, 4 x 5, is in the run above)
gtest_discover_tests(assessment_tests DISCOVERY_TIMEOUT 60 TEST_PREFIX "pg." TEST_FILTER "Postgres.Fifty*"
                     PROPERTIES TIMEOUT 1200 LABELS validation FIXTURES_REQUIRED pg_cluster
                     ENVIRONMENT IRSIM_TEST_PG_HOST=${IRSIM_PG_DIR})
# the trainee-database commands, run as the irsim program
add_executable(store_cli_tests assessment/cli/store_cli_test.cpp)
target_link_libraries(store_cli_tests PRIVATE PkgConfig::PQ GTest::gmock GTest::gtest_main)
target_include_directories(store_cli_tests PRIVATE support assessment)  # files.h, pg_test.h
irsim_build_paths(store_cli_tests)
add_dependencies(store_cli_tests irsim)
gtest_discover_tests(store_cli_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "-StoreCliOffline.*" PROPERTIES TIMEOUT 600)
# the commands while the server is away: on the cluster of the PostgresOffline cases, in turn
gtest_discover_tests(store_cli_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "StoreCliOffline.*"
                     PROPERTIES TIMEOUT 600 FIXTURES_REQUIRED pg_offline RESOURCE_LOCK pg_offline
                     ENVIRONMENT IRSIM_TEST_PG_OFFLINE=${IRSIM_PGO_DIR})
# the file's own cases, and (ctest time) the two that run exercises for minutes: their storing is
# the same Store calls the pg. assessment cases make
set(IRSIM_PG_CLI_SQLITE_ONLY "StoreCli.TheDefaultLocation*:StoreCli.AForeignFileIsRefusedWithItsName:StoreCli.OnlyTheCreatingCommandsMakeADatabase:StoreCli.RunStoresTheScoredAttempt:StoreCli.DemoDatabaseFromRealRuns")
# the slower half of the commands on the server (~200 s of argon2id logins and processes) under
# the validation label only; their stores' calls are the pg. assessment cases'
set(IRSIM_PG_CLI_LONG "StoreCli.FeedbackListFollowsTheAccessRules:StoreCli.TwentyTraineesStartAtOnce:StoreCli.ARefusedCommandChangesNothing:StoreCli.PasswdUnlockAndDeactivate:StoreCli.AKilledCommandLeavesAllOrNothing:StoreCli.UserImportRefusesBadRowsThenGivesOneTimePasswords:StoreCli.AForgedExerciseFileIsRefusedAndStoresNothing")
gtest_discover_tests(store_cli_tests DISCOVERY_TIMEOUT 60 TEST_PREFIX "pg." TEST_FILTER "-${IRSIM_PG_CLI_SQLITE_ONLY}:${IRSIM_PG_CLI_LONG}:StoreCliOffline.*"
                     PROPERTIES TIMEOUT 600 FIXTURES_REQUIRED pg_cluster ENVIRONMENT IRSIM_TEST_PG_HOST=${IRSIM_PG_DIR})
gtest_discover_tests(store_cli_tests DISCOVERY_TIMEOUT 60 TEST_PREFIX "pg." TEST_FILTER "${IRSIM_PG_CLI_LONG}"
                     PROPERTIES TIMEOUT 900 LABELS validation FIXTURES_REQUIRED pg_cluster
                     ENVIRONMENT IRSIM_TEST_PG_HOST=${IRSIM_PG_DIR})

# the README and docs/: links lead to files, irsim commands in code blocks exist, citations resolve
add_executable(docs_tests docs/docs_test.cpp)
target_link_libraries(docs_tests PRIVATE GTest::gtest_main)
target_include_directories(docs_tests PRIVATE support)  # files.h
irsim_build_paths(docs_tests)
add_dependencies(docs_tests irsim)
gtest_discover_tests(docs_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

if(IRSIM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
