find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(hddcal_tests
  core/test_rotation.cpp
  io/test_io.cpp
  io/test_readers.cpp
  io/test_iaga2002.cpp
  simulation/test_simulation.cpp
  simulation/test_bore_simulation.cpp
  simulation/test_storm_simulation.cpp
  estimation/test_ml_calibrator.cpp
  estimation/test_paper_calibrator.cpp
  estimation/test_field_variation.cpp
  simulation/test_montecarlo.cpp
  navigation/survey/test_survey.cpp
  navigation/survey/test_reference_shots.cpp
  navigation/tracking/test_tracking.cpp
  navigation/survey/test_survey_uncertainty.cpp
  navigation/tracking/test_fix_uncertainty.cpp
  navigation/tracking/test_demodulation.cpp
  navigation/borepath/test_path_uncertainty.cpp
  navigation/borepath/test_owsg_models.cpp
  navigation/borepath/test_fix_selection.cpp
  navigation/borepath/test_path_pipeline.cpp
  navigation/borepath/test_path_conditioning.cpp
  navigation/borepath/test_path_fusion.cpp
  navigation/borepath/test_intersect.cpp
  navigation/borepath/test_closest_approach.cpp
  navigation/borepath/test_path_locator.cpp
  navigation/borepath/test_separation.cpp
  navigation/borepath/test_separation_iscwsa.cpp
  records/test_calibration_records.cpp
  navigation/test_horizontal_ellipse.cpp
  navigation/survey/test_interference.cpp
  navigation/survey/test_geomagnetic_model.cpp
  navigation/borepath/test_tool_model.cpp
  navigation/tracking/test_epoch_fix.cpp
  core/test_sensor_model.cpp
  output/test_report.cpp
  output/test_export.cpp
  output/test_as_built_export.cpp
  estimation/test_general_calibrator.cpp
  estimation/test_rotations_model.cpp
  estimation/test_nonlinear.cpp
  estimation/test_solver_ends.cpp
  estimation/test_robust_fit.cpp
  estimation/test_thermal.cpp
  procedure/test_segment.cpp
  procedure/test_coverage.cpp
  job/test_job.cpp
  job/test_live_job.cpp
)
target_link_libraries(hddcal_tests PRIVATE hddcal::hddcal GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json hddcal_warnings)
# The private estimation headers (src/) and Ceres for the tests of the models' residuals.
target_include_directories(hddcal_tests PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(hddcal_tests PRIVATE Ceres::ceres SQLite::SQLite3 PROJ::proj pugixml::pugixml PkgConfig::DXFLIB)
target_compile_definitions(hddcal_tests PRIVATE HDDCAL_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
if(HDDCAL_PCH)
  target_precompile_headers(hddcal_tests PRIVATE <gtest/gtest.h> <Eigen/Core> <Eigen/Dense> <ceres/ceres.h>
                                                 <fmt/format.h> <nlohmann/json.hpp> <string> <vector>)
endif()
# GCC 12 sees Ceres' numeric differentiation (FixedArray) as maybe uninitialised when inlined
# into this test: a false positive in a header the project does not own (a pragma in the file
# does not reach it through the precompiled header).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(estimation/test_rotations_model.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
endif()
gtest_discover_tests(hddcal_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

add_test(NAME cli_bad_input COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/bad_input.sh $<TARGET_FILE:hddcal_cli> ${CMAKE_CURRENT_SOURCE_DIR}/data)
add_test(NAME cli_calibrate_roundtrip COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/calibrate.sh $<TARGET_FILE:hddcal_cli> ${CMAKE_CURRENT_SOURCE_DIR}/data)
add_test(NAME install_and_consume COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/install.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(install_and_consume PROPERTIES TIMEOUT 900)
# The driller's screen: the page in headless Chromium over its DevTools protocol, and the
# server's safety and load on the loopback (docs/steer.md).
add_test(NAME cli_steer_browser COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/steer_browser.py $<TARGET_FILE:hddcal_cli>)
add_test(NAME cli_steer_server COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/steer_server.py $<TARGET_FILE:hddcal_cli> 6 20)
set_tests_properties(cli_steer_browser cli_steer_server PROPERTIES LABELS "optimized;release_only" TIMEOUT 300)
add_test(NAME cli_as_built COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/as_built.sh $<TARGET_FILE:hddcal_cli>)
add_test(NAME cli_export COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/export.sh $<TARGET_FILE:hddcal_cli> ${CMAKE_CURRENT_SOURCE_DIR}/data)
add_test(NAME cli_track COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/track.sh $<TARGET_FILE:hddcal_cli> ${CMAKE_CURRENT_SOURCE_DIR}/data)
add_test(NAME cli_report COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/report.sh $<TARGET_FILE:hddcal_cli> ${CMAKE_CURRENT_SOURCE_DIR}/data ${PROJECT_BINARY_DIR}/test-artifacts)
set_tests_properties(cli_report PROPERTIES TIMEOUT 900 LABELS "optimized;release_only")
add_test(NAME cli_sap6_real_recordings COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/sap6.sh $<TARGET_FILE:hddcal_cli> ${CMAKE_CURRENT_SOURCE_DIR}/data)
set_tests_properties(cli_sap6_real_recordings PROPERTIES LABELS "optimized;release_only")
add_test(NAME cli_segment COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/segment.sh $<TARGET_FILE:hddcal_cli>)
add_test(NAME layers COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py ${PROJECT_SOURCE_DIR})
# The repository stands alone: no path outside it, no issue numbers, no reference to a file it lacks.
add_test(NAME docs_stand_alone COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_docs.py ${PROJECT_SOURCE_DIR})
# No function over 70 lines.
add_test(NAME function_length COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_function_length.py ${PROJECT_SOURCE_DIR})
add_test(NAME cli_hostile_input COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/hostile.sh $<TARGET_FILE:hddcal_cli> ${CMAKE_CURRENT_SOURCE_DIR}/data)
add_test(NAME cli_tracklog COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/tracklog.sh $<TARGET_FILE:hddcal_cli> ${CMAKE_CURRENT_SOURCE_DIR}/data)
add_test(NAME cli_thermal COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/thermal.sh $<TARGET_FILE:hddcal_cli>)
add_test(NAME cli_path COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/path.sh $<TARGET_FILE:hddcal_cli> ${CMAKE_CURRENT_SOURCE_DIR}/data)
add_test(NAME cli_path_hdd COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/path_hdd.sh $<TARGET_FILE:hddcal_cli> ${CMAKE_CURRENT_SOURCE_DIR}/data)
add_test(NAME cli_fusion COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/fusion.sh $<TARGET_FILE:hddcal_cli> ${CMAKE_CURRENT_SOURCE_DIR}/data)
add_test(NAME cli_bore COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/bore.sh $<TARGET_FILE:hddcal_cli> ${CMAKE_CURRENT_SOURCE_DIR}/data)
add_test(NAME cli_interference COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/interference.sh $<TARGET_FILE:hddcal_cli>)
add_test(NAME cli_hostile_input_2 COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/hostile2.sh $<TARGET_FILE:hddcal_cli> ${CMAKE_CURRENT_SOURCE_DIR}/data)
add_test(NAME cli_intersect COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/intersect.sh $<TARGET_FILE:hddcal_cli>)
add_test(NAME cli_separation COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/separation.sh $<TARGET_FILE:hddcal_cli> ${CMAKE_CURRENT_SOURCE_DIR}/data)
add_test(NAME cli_records COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/records.sh $<TARGET_FILE:hddcal_cli>)
add_test(NAME cli_mistakes COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/mistakes.sh $<TARGET_FILE:hddcal_cli>)
add_test(NAME cli_interrupt COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/interrupt.sh $<TARGET_FILE:hddcal_cli>)
add_test(NAME cli_models COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/models.sh $<TARGET_FILE:hddcal_cli> ${CMAKE_CURRENT_SOURCE_DIR}/data)
add_test(NAME cli_units COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/units.sh $<TARGET_FILE:hddcal_cli>)
add_test(NAME cli_mutations COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/mutations.sh $<TARGET_FILE:hddcal_cli> 12)
add_test(NAME cli_job COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/job.sh $<TARGET_FILE:hddcal_cli>)
add_test(NAME cli_reference COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/reference.sh $<TARGET_FILE:hddcal_cli> ${CMAKE_CURRENT_SOURCE_DIR}/data)
add_test(NAME cli_site_field COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/site_field.sh $<TARGET_FILE:hddcal_cli> ${CMAKE_CURRENT_SOURCE_DIR}/data)
# What needs the optimized, unsanitized build (scripts/test.sh runs these in Release, every test
# in the sanitizer build): the install, the hostile inputs' time and memory limits, and how soon
# a job stops on SIGTERM. The
# Python tests (python/CMakeLists.txt) carry the label too.
set_tests_properties(install_and_consume cli_interrupt PROPERTIES LABELS optimized)
# Behaviour on a crew's slips and broken inputs, run in the Release stage (scripts/test.sh): the
# readers' memory safety on such inputs is the hostile input's, the fuzzers' and every other
# test's under the sanitizers.
set_tests_properties(cli_hostile_input_2 cli_mistakes cli_mutations PROPERTIES LABELS "optimized;release_only")
